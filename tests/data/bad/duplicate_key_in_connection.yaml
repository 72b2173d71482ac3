name: duplicate-key-in-a-connection
modules: [m1, m2]
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0, face: C3}
