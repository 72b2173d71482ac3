name: unknown-base
modules: [m1, m2]
base: m7
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
