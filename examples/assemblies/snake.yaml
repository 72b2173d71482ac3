# A snake (Fig. 2d): six modules in a straight line, each C0 on the previous one's C2 with orientation 1,
# so each module is turned a quarter turn about the line from the previous one: the joint axes alternate
# horizontal (pitch: x, -x) and vertical (yaw: z, -z).
name: snake
modules: [s1, s2, s3, s4, s5, s6]
base: s1
connections:
  - {active: s2, passive: s1, face: C2, orientation: 1}
  - {active: s3, passive: s2, face: C2, orientation: 1}
  - {active: s4, passive: s3, face: C2, orientation: 1}
  - {active: s5, passive: s4, face: C2, orientation: 1}
  - {active: s6, passive: s5, face: C2, orientation: 1}
