name: self-dock
modules: [m1, m2]
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
  - {active: m1, passive: m1, face: C1, orientation: 0}
