name: c0-as-passive-face
modules: [m1, m2]
connections:
  - {active: m2, passive: m1, face: C0, orientation: 0}
