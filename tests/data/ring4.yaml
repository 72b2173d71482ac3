# A ring of four modules in a 2x2 square (Fig. 2c has more; four is the smallest ring on the lattice):
# each module docks its C0 onto the next one's C1 with N = 0, a quarter turn per dock; the fourth dock
# closes the loop.
name: ring-of-four
modules: [m1, m2, m3, m4]
connections:
  - {active: m2, passive: m1, face: C1, orientation: 0}
  - {active: m3, passive: m2, face: C1, orientation: 0}
  - {active: m4, passive: m3, face: C1, orientation: 0}
  - {active: m1, passive: m4, face: C1, orientation: 0}
