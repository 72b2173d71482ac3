name: duplicate-id
modules:
  - m1
  - m2
  - m1
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
