# Six free M²rBot modules standing upright on their wheels, 0.3 m apart in two rows of three, all facing +y
# (C0 forward) — the modules of examples/scenes/six-free.yaml — asked to build the caterpillar of
# examples/scenes/caterpillar.yaml (a straight chain of six). docs/world-format.md describes every key.
name: six-free
floor: {size: [2, 2]}          # m, centred at the origin
assemblies:
  - {assembly: {modules: [f1]}, pose: {x: -0.3, y: 0.15}}
  - {assembly: {modules: [f2]}, pose: {x: 0.0, y: 0.15}}
  - {assembly: {modules: [f3]}, pose: {x: 0.3, y: 0.15}}
  - {assembly: {modules: [f4]}, pose: {x: -0.3, y: -0.15}}
  - {assembly: {modules: [f5]}, pose: {x: 0.0, y: -0.15}}
  - {assembly: {modules: [f6]}, pose: {x: 0.3, y: -0.15}}
simulation:
  time_step: 0.01              # s per physics step
  seed: 7                      # every random stream of the run derives from it
  duration: 600                # s of simulated time at most
  record_rate: 10              # Hz: frames per simulated second in the recording
  behaviour: idle              # what a module without a task does: idle or wander
noise: {ultrasonic: 0.003, infrared_bearing: 0.01, infrared_intensity: 0.02}
faults: {dock_failure: 0, sensor_dropout: 0}
goal: ../scenes/caterpillar.yaml   # a scene or assembly file, relative to this file: its configuration
