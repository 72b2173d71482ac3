# A twelve-module two-branch robot lying on its wheels: from the base t1 run two branches, the spine t2..t6
# (t2's C0 on t1's C2, then each C0 on the previous module's C2) and the arm b1..b6 (b1's C0 on t1's side
# face C1, then each on the previous one's C2), every dock with orientation 0 so that every module stands
# upright on its wheels and free modules docking from the floor can build it (docs/planner.md, "Docking
# from the floor"). The main job builds it from examples/scenes/twelve-free.yaml and executes the plan in
# the swarm simulator with both physics.
name: two-branch-12
modules: [t1, t2, t3, t4, t5, t6, b1, b2, b3, b4, b5, b6]
base: t1
connections:
  - {active: t2, passive: t1, face: C2, orientation: 0}
  - {active: t3, passive: t2, face: C2, orientation: 0}
  - {active: t4, passive: t3, face: C2, orientation: 0}
  - {active: t5, passive: t4, face: C2, orientation: 0}
  - {active: t6, passive: t5, face: C2, orientation: 0}
  - {active: b1, passive: t1, face: C1, orientation: 0}
  - {active: b2, passive: b1, face: C2, orientation: 0}
  - {active: b3, passive: b2, face: C2, orientation: 0}
  - {active: b4, passive: b3, face: C2, orientation: 0}
  - {active: b5, passive: b4, face: C2, orientation: 0}
  - {active: b6, passive: b5, face: C2, orientation: 0}
