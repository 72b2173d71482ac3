# Each module docks its C0 onto the previous module's C1 (N = 0): every dock turns the chain by a quarter
# turn in the same plane, so after four docks m5 lands in m1's lattice cell (m1-m4 make a 2x2 square).
name: two-modules-in-one-cell
modules: [m1, m2, m3, m4, m5]
connections:
  - {active: m2, passive: m1, face: C1, orientation: 0}
  - {active: m3, passive: m2, face: C1, orientation: 0}
  - {active: m4, passive: m3, face: C1, orientation: 0}
  - {active: m5, passive: m4, face: C1, orientation: 0}
