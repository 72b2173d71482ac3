name: missing-face
modules: [m1, m2, m3]
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
  - {active: m3, passive: m2, orientation: 0}
