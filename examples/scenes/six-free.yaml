# Six free M²rBot modules standing upright on their wheels, 0.3 m apart in two rows of three, all facing +y
# (C0 forward). docs/scene-format.md describes every key.
name: six-free
floor: {size: [2, 2]}          # m, centred at the origin
assemblies:
  - {assembly: {modules: [f1]}, pose: {x: -0.3, y: 0.15}}
  - {assembly: {modules: [f2]}, pose: {x: 0.0, y: 0.15}}
  - {assembly: {modules: [f3]}, pose: {x: 0.3, y: 0.15}}
  - {assembly: {modules: [f4]}, pose: {x: -0.3, y: -0.15}}
  - {assembly: {modules: [f5]}, pose: {x: 0.0, y: -0.15}}
  - {assembly: {modules: [f6]}, pose: {x: 0.3, y: -0.15}}
