# Handling targets and scoring of the study (paper Table 3; METHOD section 5).
#
# Each handling metric, keyed as `rh-exudyn handling --json` reports it, has a shape:
#   nominal: 10 at the target, 0 at target - tolerance_below and target + tolerance_above
#            (or `tolerance` for a symmetric band), linear in between (paper figure 8);
#   higher:  0 at or below `floor`, 10 at or above the target (figure 9);
#   lower:   10 at or below the target, 0 at or above `ceiling` (figure 10).
# Values are plain numbers in the unit the metric's name carries.  The targets are the
# paper's; the zero-score points are ours (the paper gives none), chosen as the values a
# ride-and-handling engineer would call unacceptable for a B-segment hatchback, and
# checked against the bundled compact_hatchback so that it scores neither all 10 nor
# all 0 (docs/handling.md lists its scores).  `weight` is p_i of eq. (12) (all 1 in the
# study).  The steering sensitivity is scored in its constant-speed form (the paper's
# constant-radius 1/(K r) has a pole at neutral steer; it is still reported).  Any other
# metric of `rh-exudyn schema targets` (the ISO 7401 transient ones...) can be scored by
# adding an entry like these.
schema: rh-exudyn/targets
version: 1
name: paper_table3
description: Table 3 targets of Vilela et al., zero points for a B-segment hatchback

applies_to:                    # a car outside gets a warning that the zero points may not suit it
  vehicle_class: b_segment
  mass: [950, 1700]            # kg, kerb to GVM of B-segment cars (bundled: 1250 kerb+2, 1510 GVM)
  wheelbase: [2.3, 2.65]       # m, B-segment hatchbacks (bundled: 2.42 m)

aggregation: weighted_mean     # or derringer_suich (weighted geometric mean)
balance_constant: 2            # c of h(s) = (10 + c)/(s + c), figure 11; null = no balance factor

weights:                       # eq. (13): p_ride, p_handling (the study's balanced 1 / 1)
  ride: 1
  handling: 1

handling:
  roll_gradient_deg_per_g:
    shape: lower
    target: 5.0                # Table 3
    ceiling: 7.0               # 7 deg/g is SUV-soft for a car; the paper's car (4.56) scores 10,
                               # the bundled one (5.72 kerb, 6.51 GVM, compliant form) 6.4 / 2.4
    weight: 1
  understeer_gradient_deg_per_g:
    shape: nominal
    target: 2.5                # Table 3
    tolerance_below: 1.5       # 0 at 1.0 deg/g: a near-neutral car loses its stability margin
    tolerance_above: 2.0       # 0 at 4.5 deg/g: heavy, unresponsive understeer (the paper's car,
                               # 3.92, scores 2.9; the bundled one 3.86 / 3.22 scores 3.2 / 6.4)
    weight: 1
  steering_sensitivity_constant_speed_g_per_100deg:
    # constant-speed form 1/((L/V^2 + K) r) at the test speed: finite for a neutral car,
    # unlike Table 3's constant-radius 1/(K r) (1.5 g/100 deg), which has a pole at K = 0
    # and reads -65 or +242 g/100 deg on near-neutral cars (docs/handling.md)
    shape: nominal
    target: 1.4                # what Table 3's understeer target (2.5 deg/g) gives at 100 km/h
                               # with a 2.42 m wheelbase and a 16.5 steering ratio (1.42)
    tolerance_below: 0.6       # 0 at 0.8 g/100 deg (125 deg of wheel per g, K ~ 5.8 deg/g at
                               # this ratio): sluggish, a lot of wheel for little response
    tolerance_above: 1.0       # 0 at 2.4 g/100 deg (42 deg of wheel per g: a near-neutral car,
                               # 3.4 at K = 0, or a 10:1 rack): twitchy.  Bundled: 1.08 / 1.22
                               # -> 4.6 / 6.9
    weight: 1
  roll_peak_ratio:
    shape: lower
    target: 1.5                # Table 3
    ceiling: 2.5               # 2.5 means a roll damping ratio ~0.2: a floaty, lagging body
                               # (the paper's car, 2.24, scores 2.6; the bundled 1.27 / 1.31, 10)
    weight: 1
  lateral_accel_bandwidth_hz:
    shape: higher
    target: 1.2                # Table 3
    floor: 0.5                 # 0.5 Hz: a sluggish car at 100 km/h; the bundled 1.01 / 0.88 Hz
                               # (yaw-roll model) scores 7.3 / 5.5
    weight: 1

ride_weights:                  # p of f(ride) over the ride grades (METHOD section 2)
  harshness: 1
  absorption: 1
  jounce_bumper: 1
  ride_balance: 1
