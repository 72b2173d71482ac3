name: base-pose-rpy-not-a-number
modules: [m1]
base_pose:
  xyz: [0, 0, 0.05]
  rpy: [0, zero, 0]
