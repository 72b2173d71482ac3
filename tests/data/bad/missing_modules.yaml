# `modules` is required
name: missing-modules
base: m1
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
