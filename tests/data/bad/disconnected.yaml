name: disconnected
modules: [m1, m2, m3, m4]
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
  - {active: m4, passive: m3, face: C2, orientation: 0}
