# A B-segment hatchback like the car of the source paper (Vilela and Tamai style study:
# MacPherson front with a 20 mm anti-roll bar, twist-beam rear, 20 N/mm springs, 30 psi
# tyres, kerb mass about 1100 kg).  Where the paper gives no number, the value is a
# plausible figure for this class of car; each line says where it comes from.
#
# Vehicle frame: origin on the ground below the centre of the front axle, x forward,
# y left, z up (ISO 8855); the rear axle is at x = -wheelbase.  Values are SI numbers or
# strings with units.  Suspension quantities are per corner unless said otherwise.
schema: rh-exudyn/vehicle
version: 1
name: compact_hatchback
description: B-segment hatchback, MacPherson front, twist-beam rear, 175/65 R14 tyres

body:
  sprung_mass: 960 kg          # kerb 1100 kg (paper's class) minus 140 kg unsprung (2x38 + 2x32)
  cg:                          # kerb sprung CG
    x: -0.97 m                 # 60/40 front/rear static split, usual for a front-drive B car
    y: 0.0 m                   # symmetric car
    z: 0.55 m                  # typical B-hatch sprung CG height (0.50-0.58 m)
  inertia:                     # about the sprung CG; radii of gyration 0.63/1.19/1.23 m
    roll: 380 kg m^2           # k_x ~ 0.63 m, published B-segment values 300-420 kg m^2
    pitch: 1350 kg m^2         # k_y ~ 1.19 m (about 0.49 L)
    yaw: 1450 kg m^2           # k_z ~ 1.23 m; yaw >= pitch for a car body

geometry:
  wheelbase: 2.42 m            # B-segment hatchback, 2.36-2.50 m

axles:
  front:
    track: 1.40 m              # B-segment front track
    roll_centre_height: 0.08 m # MacPherson at design position, 50-110 mm typical
    unsprung_mass: 38 kg       # wheel 14", tyre, hub, brake, half strut, half lower arm, driveshaft share
    spring:
      rate: 20 N/mm            # paper: 20 N/mm springs (Table 2 range 18-22 N/mm)
      installation_ratio: 0.95 # MacPherson coil on the strut: spring / wheel travel ~ 0.93-0.97
    damper:
      installation_ratio: 0.95 # damper on the same strut axis as the spring
      rebound:                 # at the damper; digressive, plausible B-car front strut
        velocity: m/s
        force: N
        points: [[0, 0], [0.05, 220], [0.1, 380], [0.3, 800], [0.6, 1200], [1.0, 1600]]
      compression:             # compression/rebound ~ 0.5, usual passenger-car split
        velocity: m/s
        force: N
        points: [[0, 0], [0.05, 110], [0.1, 190], [0.3, 400], [0.6, 600], [1.0, 800]]
    bumper:                    # polyurethane jounce bumper on the strut rod, progressive
      clearance: 57 mm         # at the bumper, kerb design position (about 60 mm wheel travel)
      installation_ratio: 0.95
      curve:
        deflection: mm
        force: N
        points: [[0, 0], [5, 300], [10, 800], [15, 1700], [20, 3200], [25, 6000], [30, 11000]]
    rebound_stop:              # internal rebound stop of the strut
      clearance: 66 mm         # about 70 mm wheel travel in extension from kerb design position
      installation_ratio: 0.95
      curve:
        deflection: mm
        force: N
        points: [[0, 0], [3, 500], [6, 1500], [10, 4000], [15, 10000]]
    anti_roll:
      type: bar                # paper: 20 mm front bar (Table 2 range 18-22 mm)
      diameter: 20 mm
      active_length: 0.75 m    # twisting length between the bushes
      lever_arm: 0.25 m        # bar arm length to the drop link
      shear_modulus: 80 GPa    # spring steel
      installation_ratio: 0.5  # drop link on the lower arm near mid-span: link / wheel travel
    tyre:                      # 175/65 R14
      pressure: 30 psi         # paper: 30 psi baseline (Table 2 range 26-34 psi)
      radial_stiffness:        # ~ 6-7 N/mm per psi around 190 N/mm, typical of 175/65 R14
        pressure: psi
        stiffness: N/mm
        points: [[26, 170], [30, 190], [34, 210]]
      cornering_stiffness:     # per tyre; typical 175/65 R14 carpet plots, load-sensitive
        pressure: psi
        load: N
        value: N/deg
        pressures: [26, 30, 34]
        loads: [2000, 3000, 4000, 5000]
        values:
          - [560, 700, 770, 800]
          - [550, 720, 820, 870]
          - [540, 730, 860, 930]
      aligning_stiffness:      # per tyre; pneumatic trail ~ 30-40 mm at 3 kN
        pressure: psi
        load: N
        value: N m/deg
        pressures: [26, 30, 34]
        loads: [2000, 3000, 4000, 5000]
        values:
          - [15, 26, 36, 44]
          - [14, 24, 33, 40]
          - [13, 22, 30, 36]
      camber_stiffness: 50 N/deg   # camber thrust ~ 1/14 of cornering stiffness, radial tyre
      damping: 100 N s/m       # small radial damping of a passenger tyre
      contact_length: 0.14 m   # at ~3.2 kN static load and 30 psi
      free_radius: 0.2916 m    # 175/65 R14: rim 14 x 25.4 / 2 = 177.8 mm + section height
                               # 0.65 x 175 = 113.75 mm -> 291.55 mm
    compliance:                # steer positive out of the turn (adds understeer on the front)
      roll_steer: 0.05         # deg/deg, mild roll understeer of a MacPherson front
      lateral_force_steer: 0.12 deg/kN   # compliance understeer from soft lower-arm rear bushes (ride-tuned)
      roll_camber: 0.8         # deg/deg, MacPherson loses camber with roll
      aligning_torque_steer: 0.0008 deg/Nm  # suspension (not column) compliance under aligning torque
  rear:
    track: 1.38 m              # B-segment rear track
    roll_centre_height: 0.25 m # twist beam: roll centre near the bushes' height
    unsprung_mass: 32 kg       # wheel, tyre, drum brake, part of the beam
    spring:
      rate: 20 N/mm            # paper: 20 N/mm springs
      installation_ratio: 0.95 # coil sits close to the wheel on the trailing arm
    damper:
      installation_ratio: 0.9  # damper slightly inboard/inclined on the trailing arm
      rebound:
        velocity: m/s
        force: N
        points: [[0, 0], [0.05, 200], [0.1, 340], [0.3, 720], [0.6, 1080], [1.0, 1450]]
      compression:
        velocity: m/s
        force: N
        points: [[0, 0], [0.05, 100], [0.1, 170], [0.3, 360], [0.6, 540], [1.0, 720]]
    bumper:
      clearance: 80 mm         # at the bumper, kerb; about 89 mm wheel travel; GVM static sag uses most of it
      installation_ratio: 0.9
      curve:
        deflection: mm
        force: N
        points: [[0, 0], [5, 300], [10, 800], [15, 1700], [20, 3200], [25, 6000], [30, 11000]]
    rebound_stop:
      clearance: 72 mm         # about 80 mm wheel travel in extension
      installation_ratio: 0.9
      curve:
        deflection: mm
        force: N
        points: [[0, 0], [3, 500], [6, 1500], [10, 4000], [15, 10000]]
    anti_roll:
      type: twist_beam
      torsional_stiffness: 2500 N m/rad   # the beam's own roll stiffness, open-section B-car beam
      added_wheel_rate: 5 N/mm            # factor x1 "rear axle anti-roll stiffness" 0-10 N/mm, mid-range
    tyre:
      pressure: 30 psi
      radial_stiffness:
        pressure: psi
        stiffness: N/mm
        points: [[26, 170], [30, 190], [34, 210]]
      cornering_stiffness:
        pressure: psi
        load: N
        value: N/deg
        pressures: [26, 30, 34]
        loads: [2000, 3000, 4000, 5000]
        values:
          - [560, 700, 770, 800]
          - [550, 720, 820, 870]
          - [540, 730, 860, 930]
      aligning_stiffness:
        pressure: psi
        load: N
        value: N m/deg
        pressures: [26, 30, 34]
        loads: [2000, 3000, 4000, 5000]
        values:
          - [15, 26, 36, 44]
          - [14, 24, 33, 40]
          - [13, 22, 30, 36]
      camber_stiffness: 50 N/deg
      damping: 100 N s/m
      contact_length: 0.12 m   # lighter rear load, shorter patch
      free_radius: 0.2916 m    # the same 175/65 R14 as the front (177.8 + 113.75 mm)
    compliance:                # twist beam: roll understeer, slight lateral-force oversteer
      roll_steer: -0.10        # deg/deg (negative = into the turn = roll understeer of a twist beam)
      lateral_force_steer: 0.02 deg/kN
      roll_camber: 0.5         # deg/deg
      aligning_torque_steer: 0.0005 deg/Nm

seat:                          # driver's seat: where ISO 2631-1 measures (the seat surface) on the body
  x: -1.05 m                   # about 1.05 m behind the front axle
  y: 0.37 m                    # left-hand drive: driver on the left
  z: 0.45 m                    # seat-surface height: H-point ~0.55 m above the ground for a
                               # B hatch (SAE J1100 H5), the cushion surface under the seat pad
                               # ~0.1 m below it; 0.09 m below the sprung CG at kerb_2front

steering:
  ratio: 16.5                  # overall steering-wheel / road-wheel ratio, manual rack B car
  column_compliance: 0.003 deg/Nm  # column + rack compliance, per N m of total front aligning moment

test_conditions:
  speed: 100 km/h              # frequency responses (METHOD section 4)
  radius: 40 m                 # constant-radius steady-state test
  lateral_acceleration: 0.4 g  # where the steady-state gradients are read

ballasts:
  kerb_2front:
    description: kerb plus driver and front passenger (2 x 75 kg, ISO 2416 occupant mass)
    masses:
      - {name: driver, mass: 75 kg, x: -1.05 m, y: 0.37 m, z: 0.50 m}
      - {name: front_passenger, mass: 75 kg, x: -1.05 m, y: -0.37 m, z: 0.50 m}
  gvm:
    description: gross vehicle mass, 1510 kg (kerb 1100 kg + 410 kg payload)
    masses:
      - {name: driver, mass: 75 kg, x: -1.05 m, y: 0.37 m, z: 0.50 m}
      - {name: front_passenger, mass: 75 kg, x: -1.05 m, y: -0.37 m, z: 0.50 m}
      - {name: rear_left, mass: 70 kg, x: -1.90 m, y: 0.45 m, z: 0.52 m}
      - {name: rear_centre, mass: 70 kg, x: -1.90 m, y: 0.0 m, z: 0.52 m}
      - {name: rear_right, mass: 70 kg, x: -1.90 m, y: -0.45 m, z: 0.52 m}
      - {name: luggage, mass: 50 kg, x: -2.85 m, y: 0.0 m, z: 0.60 m}
