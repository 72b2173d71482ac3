# Two `connections:` blocks (a merge gone wrong): one of them would be silently dropped.
name: duplicate-key
modules: [m1, m2, m3]
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
connections:
  - {active: m3, passive: m2, face: C2, orientation: 0}
