# The paper's two-branch robot of six modules (Fig. 2a, assembly of link bodies Fig. 6) — our reading.
#
# The paper does not give the geometry; this reading is the one consistent with everything it does say:
#  * "the base is U_a of module 1": m1 is fixed by its U_a. The paper's base acceleration
#    V̇_0 = [0, -g, 0, ...] puts gravity along the base's -y... or +y: its y axis is vertical. Here m1 stands
#    with C0 (+y) on the floor and its U_b above (base_pose rpy = [-90°, 0, 0]), so U_b's face C2 points up.
#  * two branches that move "at the same speed in opposite directions", with link bodies 2<->5 and 3<->6
#    corresponding: branch 1 is the column m2, m3 stacked on m1's C2; branch 2 is the column m5, m6 stacked
#    on m4, which sits beside m1 on its face C3.
#  * "link body 4 is not moved by the others, so q_4 = 0": m4 is the connector that carries branch 2; with
#    q_4 = 0 its torque is the sinusoid that joint 1's motion induces (Fig. 11).
#  * joint 1 carries all five other modules, so it has the largest torque, which grows with the range
#    coefficient A as the columns lean (Fig. 10 and the A = 0.1 claim).
#  * "joints 3 and 6 have identical torque curves" (Fig. 10) and "the COMs of link bodies 3 and 6 have the
#    same X curves and overlapping Y and Z curves" (Fig. 9): branch 2 is a copy of branch 1 displaced along
#    joint 1's axis, so that A_5 = -A_2 turns its bodies the same way in the world. That needs joint 5's
#    axis opposite to joint 2's: m5 sits on m4's C1 at N = 2 (at N = 0 the branches mirror each other and
#    both claims fail; `m2r paper --readings` scores every face and orientation of the five docks,
#    docs/paper-reproduction.md).
# Joints 1, 2, 3, 5, 6 turn about the world x axis (one vertical plane; joints 5 and 6 point opposite to
# joints 1, 2 and 3); m4's axis is vertical.
# Link bodies: 0 = {m1.a} (fixed), 1 = {m1.b, m2.a, m4.a}, 2 = {m2.b, m3.a}, 3 = {m3.b},
#              4 = {m4.b, m5.a}, 5 = {m5.b, m6.a}, 6 = {m6.b}.
name: two-branch
modules: [m1, m2, m3, m4, m5, m6]
base: m1
base_pose: {xyz: [0, 0, 0.05], rpy: [-1.5707963267948966, 0, 0]}
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}   # m2 on top of m1
  - {active: m3, passive: m2, face: C2, orientation: 0}   # m3 on top of m2
  - {active: m4, passive: m1, face: C3, orientation: 0}   # m4 beside m1 (+x); its C1 faces up
  - {active: m5, passive: m4, face: C1, orientation: 2}   # m5 on top of m4, turned half a turn: axis 5 = -axis 2
  - {active: m6, passive: m5, face: C2, orientation: 0}   # m6 on top of m5
