# A straight chain m3 - m2 - m1 along y (C0 onto C2, N = 0), then m1's C0 is docked onto m3: m1's C0 faces
# +y, away from m3, which sits two cells away on the other side. The closing dock cannot meet.
name: loop-that-does-not-meet
modules: [m1, m2, m3]
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
  - {active: m3, passive: m2, face: C2, orientation: 0}
  - {active: m1, passive: m3, face: C1, orientation: 0}
