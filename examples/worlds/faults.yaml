# Eight free modules wandering around a crate, with every kind of fault of docs/world-format.md: one latch
# stroke in ten fails although aligned, one sensor reading in fifty is lost, and two modules die. The goal
# is self-assembly: two snakes of three modules (examples/assemblies/snake.yaml connects its modules the same
# way), built from any six of the eight; the other two (and any dead one) stay where they are.
name: faults
floor: {size: [2.4, 2.4]}
obstacles:
  - {name: crate, center: [0, 0, 0.1], size: [0.3, 0.3, 0.2]}
assemblies:
  - {assembly: {modules: [w1]}, pose: {x: -0.8, y: -0.8}}
  - {assembly: {modules: [w2]}, pose: {x: 0.0, y: -0.8, yaw: 0.5}}
  - {assembly: {modules: [w3]}, pose: {x: 0.8, y: -0.8, yaw: 1.0}}
  - {assembly: {modules: [w4]}, pose: {x: -0.8, y: 0.0, yaw: 1.5}}
  - {assembly: {modules: [w5]}, pose: {x: 0.8, y: 0.0, yaw: 2.0}}
  - {assembly: {modules: [w6]}, pose: {x: -0.8, y: 0.8, yaw: 2.5}}
  - {assembly: {modules: [w7]}, pose: {x: 0.0, y: 0.8, yaw: 3.0}}
  - {assembly: {modules: [w8]}, pose: {x: 0.8, y: 0.8, yaw: -2.5}}
simulation: {time_step: 0.01, seed: 3, duration: 300, record_rate: 20, behaviour: wander}
faults:
  dock_failure: 0.1            # probability that a latch stroke fails although aligned
  sensor_dropout: 0.02         # probability that one sensor reading is lost
  deaths:                      # modules that stop for good at a time, s
    - {module: w3, time: 20}
    - {module: w6, time: 45.5}
goal:
  assembly:                    # inline, in the schema of docs/assembly-format.md (or a file name)
    name: caterpillar3
    modules: [s1, s2, s3]
    connections:
      - {active: s2, passive: s1, face: C2, orientation: 0}
      - {active: s3, passive: s2, face: C2, orientation: 0}
  count: 2                     # copies to build; without it, as many as the modules allow
