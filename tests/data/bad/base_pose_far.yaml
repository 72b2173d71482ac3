# The base 1.0000000000000002e6 m from the origin: beyond the limit of 1e6 m (docs/assembly-format.md).
modules: [m1, m2]
base_pose: {xyz: [1000000.0000000002, 0, 0.05]}
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
