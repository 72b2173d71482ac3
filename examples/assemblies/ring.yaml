# A ring (Fig. 2c): six modules in a closed loop lying flat on the floor, a 2 x 3 rectangle. Each module's
# C0 is docked onto the next one's passive face; the last dock (r6 onto r1) closes the loop, and it meets
# exactly, so the file is valid and reported as a loop. Corner modules take the dock on a side face (C1),
# the two straight ones on C2.
name: ring
modules: [r1, r2, r3, r4, r5, r6]
base: r1
connections:
  - {active: r1, passive: r2, face: C2, orientation: 0}
  - {active: r2, passive: r3, face: C1, orientation: 0}
  - {active: r3, passive: r4, face: C1, orientation: 0}
  - {active: r4, passive: r5, face: C2, orientation: 0}
  - {active: r5, passive: r6, face: C1, orientation: 0}
  - {active: r6, passive: r1, face: C1, orientation: 0}   # closes the loop
