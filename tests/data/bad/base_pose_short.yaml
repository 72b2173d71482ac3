name: base-pose-xyz-of-two
modules: [m1]
base_pose: {xyz: [0, 0.05], rpy: [0, 0, 0]}
