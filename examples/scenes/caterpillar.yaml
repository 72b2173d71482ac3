# A caterpillar: a straight chain of six modules, each docking its C0 onto the previous module's C2 with
# orientation 0, so that every module stands upright on its wheels. The chain runs along -y from c1;
# the pose puts c1 (the base) at y = 0.25 m, so the chain is centred on the floor.
name: caterpillar
assemblies:
  - assembly:
      name: caterpillar
      modules: [c1, c2, c3, c4, c5, c6]
      connections:
        - {active: c2, passive: c1, face: C2, orientation: 0}
        - {active: c3, passive: c2, face: C2, orientation: 0}
        - {active: c4, passive: c3, face: C2, orientation: 0}
        - {active: c5, passive: c4, face: C2, orientation: 0}
        - {active: c6, passive: c5, face: C2, orientation: 0}
    pose: {x: 0, y: 0.25, yaw: 0}
    joints: [0, 0, 0, 0, 0, 0]   # rad, in the order of `modules`
