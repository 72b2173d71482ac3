# The chain of same_cell.yaml traversed from m5: m1 is placed last, by the first dock, into m5's cell.
name: two-modules-in-one-cell-from-m5
modules: [m1, m2, m3, m4, m5]
base: m5
connections:
  - {active: m2, passive: m1, face: C1, orientation: 0}
  - {active: m3, passive: m2, face: C1, orientation: 0}
  - {active: m4, passive: m3, face: C1, orientation: 0}
  - {active: m5, passive: m4, face: C1, orientation: 0}
