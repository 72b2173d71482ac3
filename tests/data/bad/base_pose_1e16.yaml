# Far enough that a 0.1 m cube is below double precision's step there.
modules: [m1, m2]
base_pose:
  xyz: [1e16, 0, 0.05]
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
