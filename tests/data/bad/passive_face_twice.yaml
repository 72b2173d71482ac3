name: passive-face-used-twice
modules: [m1, m2, m3]
connections:
  - {active: m2, passive: m1, face: C3, orientation: 0}
  - {active: m3, passive: m1, face: C3, orientation: 2}
