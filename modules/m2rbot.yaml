# M²rBot module (Wang, Zhang, Ge 2015), as m2r models it. docs/module-model.md explains every number.
# Units: SI (m, kg, rad, N·m, s). Coordinates are in the module frame: origin at the centre of the joint
# axis, which is also the centre of the cube. At alpha = 0 both frames coincide with the module frame.
name: M2rBot
edge: 0.1                      # l: cube edge = lattice pitch [m]
frames:
  - name: a                    # U_a, the inner frame: carries C0, the latch motor and the wheels
    mass: 0.5                  # half of the paper's 1 kg module
    com: [0, 0.025, 0]         # modelled as a uniform solid half cube, y in [0, l/2]
    inertia:                   # about the COM: m/12 * (b^2 + c^2) for a 0.1 x 0.05 x 0.1 block
      ixx: 5.208333333333334e-4
      iyy: 8.333333333333335e-4
      izz: 5.208333333333334e-4
      ixy: 0
      ixz: 0
      iyz: 0
    boxes:
      - {name: body, center: [0, 0.025, 0], size: [0.08, 0.05, 0.1]}
  - name: b                    # U_b, the outer frame: a U whose base carries C2, whose arms carry C1 and C3
    mass: 0.5
    com: [0, -0.025, 0]        # uniform solid half cube, y in [-l/2, 0]
    inertia:
      ixx: 5.208333333333334e-4
      iyy: 8.333333333333335e-4
      izz: 5.208333333333334e-4
      ixy: 0
      ixz: 0
      iyz: 0
    boxes:
      - {name: base, center: [0, -0.045, 0], size: [0.08, 0.01, 0.1]}
      # The arms turn in their own plane about the joint axis: 0.07 x 0.07 squares stay inside the
      # module's cube (corner radius 0.0495 < l/2) at every angle, like the real frame's rounded arms.
      - {name: arm_left, center: [-0.045, 0, 0], size: [0.01, 0.07, 0.07]}
      - {name: arm_right, center: [0.045, 0, 0], size: [0.01, 0.07, 0.07]}
joint:                         # U_b relative to U_a: rotation by alpha about `axis` through `point`
  axis: [1, 0, 0]
  point: [0, 0, 0]
  lower: -1.5707963267948966   # -90 deg
  upper: 1.5707963267948966    # +90 deg
  effort: 1.5                  # 35YF geared stepper, rated torque [N·m]
  velocity: 1.0                # speed limit [rad/s]
# Faces: origin at the face centre, `normal` outward, `x_axis` the key direction in the face plane.
# Docking C0 of module i onto face Ck of module j with orientation N puts j's face frame at
# Rz(N * orientation_step) * Rx(pi) in i's C0 frame: faces back to back, then N quarter turns about C0's
# normal. With these frames that reproduces Table 1 (T = Transy(l) I_k O_k^N) literally.
faces:
  - {name: C0, frame: a, role: active,  origin: [0, 0.05, 0],  normal: [0, 1, 0],  x_axis: [1, 0, 0]}
  - {name: C1, frame: b, role: passive, origin: [-0.05, 0, 0], normal: [-1, 0, 0], x_axis: [0, -1, 0], orientations: [0, 1, 2, 3]}
  - {name: C2, frame: b, role: passive, origin: [0, -0.05, 0], normal: [0, -1, 0], x_axis: [1, 0, 0],  orientations: [0, 1, 2, 3]}
  - {name: C3, frame: b, role: passive, origin: [0.05, 0, 0],  normal: [1, 0, 0],  x_axis: [0, 1, 0],  orientations: [0, 1, 2, 3]}
orientation_step: 1.5707963267948966   # rad per N, about the active face's outward normal
collision_margin: 0.0005       # boxes shrink by this on every side in the collision check [m]
wheels:                        # differential drive under U_a; forward is +y, towards C0
  frame: a
  radius: 0.02
  track: 0.07
  max_speed: 0.15
  max_acceleration: 0.5        # rim acceleration limit of the driven wheels [m/s^2] (not in the paper)
  friction: 0.8                # wheel/floor Coulomb coefficient (rubber on a hard floor; not in the paper)
  # Lowest points of the 2 driven wheels and 2 passive casters, in U_a's frame: 2 mm below the cube, so that
  # an upright module stands on them alone; they straddle the joint axis (y = 0), under which the module's
  # COM lies at alpha = 0 (docs/module-model.md, "Floor contact").
  contacts:
    - {name: driven_left,  kind: driven,  point: [-0.035, 0.025, -0.052]}
    - {name: driven_right, kind: driven,  point: [0.035, 0.025, -0.052]}
    - {name: caster_left,  kind: passive, point: [-0.035, -0.025, -0.052]}
    - {name: caster_right, kind: passive, point: [0.035, -0.025, -0.052]}
frame_friction: 0.4            # frame (collision box)/floor Coulomb coefficient (plastic on a hard floor)
# Sensors (the paper's Fig. 1: ultrasonic sensor, infrared receiver and micro-switch on C0, infrared
# emitters on the passive faces). The paper gives no figures: these are m2r's choices, typical of hobby
# ultrasonic rangers and IR beacons (docs/module-model.md, "Sensors").
sensors:
  ultrasonic:                  # range finder on C0, looking along its outward normal
    half_angle: 0.2618         # cone half-angle about C0's normal [rad] (15 deg)
    min_range: 0.02            # closer echoes read as this [m]
    max_range: 2.0             # no echo reads as this [m]
    rays: 5                    # ray casts across the cone (odd, 1..63: one on the axis)
    noise: 0.003               # standard deviation of the range noise [m]
    rate: 20                   # readings per second [Hz]
  infrared:                    # receiver on C0; every passive face carries an emitter
    receiver_half_angle: 0.5236   # receiver cone about C0's normal [rad] (30 deg)
    emitter_half_angle: 1.0472    # each emitter's cone about its face normal [rad] (60 deg)
    max_range: 1.0             # beyond it nothing is received [m]
    bearing_noise: 0.01        # standard deviation of the bearing [rad]
    intensity_noise: 0.02      # relative standard deviation of the intensity
    rate: 20                   # [Hz]
  micro_switch:                # on C0: closes when a surface ahead is this close, faces parallel
    travel: 0.002              # [m]
# The docking latch (the paper's Fig. 3): the latch motor on C0 drives four shafts along a sine-acceleration
# groove into the partner's pin holes; the groove's end is a singular point, so the lock holds unpowered.
# The times and tolerances are m2r's choices (docs/module-model.md, "Latch").
latch:
  lock_time: 1.0               # one stroke, lock or release [s]
  lateral_tolerance: 0.004     # offset of C0's centre from the face centre, in the face plane [m]
  angular_tolerance: 0.05      # angle between C0's frame and the ideal docked frame [rad]
