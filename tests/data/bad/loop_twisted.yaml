# The ring of four of ../ring4.yaml, but the closing dock asks for orientation 2: m4 is where the dock
# needs it, upside down.
name: loop-with-a-twisted-closing-dock
modules: [m1, m2, m3, m4]
connections:
  - {active: m2, passive: m1, face: C1, orientation: 0}
  - {active: m3, passive: m2, face: C1, orientation: 0}
  - {active: m4, passive: m3, face: C1, orientation: 0}
  - {active: m1, passive: m4, face: C1, orientation: 2}
