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
# study).
schema: rh-exudyn/targets
version: 1
name: paper_table3
description: Table 3 targets of Vilela et al., zero points for a B-segment hatchback

aggregation: weighted_mean     # or derringer_suich (weighted geometric mean)
balance_constant: 2            # c of h(s) = (10 + c)/(s + c), figure 11; null = no balance factor

weights:                       # eq. (13): p_ride, p_handling (the study's balanced 1 / 1)
  ride: 1
  handling: 1

handling:
  roll_gradient_deg_per_g:
    shape: lower
    target: 5.0                # Table 3
    ceiling: 7.0               # 7 deg/g is SUV-soft for a car; the paper's car (4.56) and the
                               # bundled one (4.45 kerb, 5.27 GVM) score 10 and ~8.7
    weight: 1
  understeer_gradient_deg_per_g:
    shape: nominal
    target: 2.5                # Table 3
    tolerance_below: 1.5       # 0 at 1.0 deg/g: a near-neutral car loses its stability margin
    tolerance_above: 2.0       # 0 at 4.5 deg/g: heavy, unresponsive understeer (the paper's car,
                               # 3.92, scores 2.9; the bundled one 3.52 / 3.20 scores 4.9 / 6.5)
    weight: 1
  steering_sensitivity_g_per_100deg:
    shape: nominal
    target: 1.5                # Table 3 (constant-radius form, eq. 8)
    tolerance_below: 0.75      # 0 at 0.75 g/100 deg: sluggish, a lot of wheel for little response
    tolerance_above: 1.5       # 0 at 3.0 g/100 deg: twitchy (bundled car: 1.72 / 1.89 -> 8.5 / 7.4)
    weight: 1
  roll_peak_ratio:
    shape: lower
    target: 1.5                # Table 3
    ceiling: 2.5               # 2.5 means a roll damping ratio ~0.2: a floaty, lagging body
                               # (the paper's car, 2.24, scores 2.6; the bundled 1.32 / 1.36, 10)
    weight: 1
  lateral_accel_bandwidth_hz:
    shape: higher
    target: 1.2                # Table 3
    floor: 0.5                 # 0.5 Hz: a sluggish car at 100 km/h; the bundled 0.84 / 0.79 Hz
                               # scores 4.8 / 4.1 (see docs/handling.md for why it is low)
    weight: 1

ride_weights:                  # p of f(ride) over the ride grades (METHOD section 2)
  harshness: 1
  absorption: 1
  jounce_bumper: 1
  ride_balance: 1
