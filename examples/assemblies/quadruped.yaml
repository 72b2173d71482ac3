# A quadruped (Fig. 2b): a spine of two modules, each carrying two one-module legs on its side faces.
# The legs' joint axes run along the spine (world y), so each leg swings up and down like a crawler's.
name: quadruped
modules: [spine1, spine2, leg_fl, leg_fr, leg_rl, leg_rr]
base: spine1
connections:
  - {active: spine2, passive: spine1, face: C2, orientation: 0}  # spine2 behind spine1 (-y)
  - {active: leg_fl, passive: spine1, face: C1, orientation: 0}  # front left  (-x)
  - {active: leg_fr, passive: spine1, face: C3, orientation: 0}  # front right (+x)
  - {active: leg_rl, passive: spine2, face: C1, orientation: 0}  # rear left
  - {active: leg_rr, passive: spine2, face: C3, orientation: 0}  # rear right
