# Free modules and an assembly on a 3 x 3 m floor with two box obstacles: a wall along the top and a crate
# near the middle. The assembly is the quadruped of examples/assemblies/, turned a quarter turn, with its joints
# given by module id (the others stay at 0).
name: obstacles
floor: {size: [3, 3]}
obstacles:
  - {name: wall, center: [0, 1.2, 0.15], size: [2.0, 0.1, 0.3], yaw: 0}
  - {name: crate, center: [0.5, 0.2, 0.1], size: [0.3, 0.2, 0.2], yaw: 0.4}   # yaw: rad about z
assemblies:
  - file: ../assemblies/quadruped.yaml
    pose: {x: -0.6, y: -0.5, yaw: 1.5707963267948966}
    joints: {leg_fl: -0.2}   # rad: the front left leg lifted off the floor
  - {assembly: {modules: [f1]}, pose: {x: 0.2, y: 0.7}}
  - {assembly: {modules: [f2]}, pose: {x: 0.9, y: -0.4, yaw: 3.141592653589793}}
  - {assembly: {modules: [f3]}, pose: {x: -0.9, y: 0.6, yaw: -0.7853981633974483}}
