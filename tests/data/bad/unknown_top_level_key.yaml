name: typo
modules: [m1, m2]
conections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
