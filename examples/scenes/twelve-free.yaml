# Twelve free M²rBot modules standing upright on their wheels on a circle of radius 1.1 m about the floor's
# centre, each facing the centre (C0 forward): the start of the main job's twelve-module build
# (examples/assemblies/two-branch-12.yaml), which the swarm simulator also executes with the MuJoCo physics.
# docs/scene-format.md describes every key.
name: twelve-free
floor: {size: [3, 3]}          # m, centred at the origin
assemblies:
  - {assembly: {modules: [f1]}, pose: {x: 1.1000, y: 0.0000, yaw: 1.5708}}
  - {assembly: {modules: [f2]}, pose: {x: 0.9526, y: 0.5500, yaw: 2.0944}}
  - {assembly: {modules: [f3]}, pose: {x: 0.5500, y: 0.9526, yaw: 2.6180}}
  - {assembly: {modules: [f4]}, pose: {x: 0.0000, y: 1.1000, yaw: 3.1416}}
  - {assembly: {modules: [f5]}, pose: {x: -0.5500, y: 0.9526, yaw: -2.6180}}
  - {assembly: {modules: [f6]}, pose: {x: -0.9526, y: 0.5500, yaw: -2.0944}}
  - {assembly: {modules: [f7]}, pose: {x: -1.1000, y: 0.0000, yaw: -1.5708}}
  - {assembly: {modules: [f8]}, pose: {x: -0.9526, y: -0.5500, yaw: -1.0472}}
  - {assembly: {modules: [f9]}, pose: {x: -0.5500, y: -0.9526, yaw: -0.5236}}
  - {assembly: {modules: [f10]}, pose: {x: -0.0000, y: -1.1000, yaw: -0.0000}}
  - {assembly: {modules: [f11]}, pose: {x: 0.5500, y: -0.9526, yaw: 0.5236}}
  - {assembly: {modules: [f12]}, pose: {x: 0.9526, y: -0.5500, yaw: 1.0472}}
