name: orientation-4
modules: [m1, m2]
connections:
  - {active: m2, passive: m1, face: C3, orientation: 4}
