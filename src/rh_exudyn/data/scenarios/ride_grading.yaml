# Default ride grading: one weight row per ride metric of the method (METHOD section 5).
#   grade = clip(offset + sum_j weight_j * feature_j, 0, 10), higher is better.
# Features are SI (names and units in rh_exudyn.ride.FEATURES / docs/ride.md); every
# weight is negative, so grades fall as accelerations, forces and pitch motion rise.
# The seat is graded on every axis the 7-DOF body has (ISO 2631-1 seat surface, comfort:
# fore-aft and lateral Wd, vertical Wk, roll and pitch We); the vertical-only grading of
# the paper stays bundled as ride_grading_vertical.yaml, for comparison.
#
# Where the numbers come from (no expert ratings are bundled; replace this file with
# `rh-exudyn calibrate-ride RATINGS.csv --out GRADING.yaml` once a programme has them):
# - comfort is anchored on the ISO 2631-1 Annex C comfort scale, read on the point
#   vibration total value seat_av = sqrt(ax^2 + ay^2 + az^2 + (0.63 roll)^2 + (0.4 pitch)^2)
#   of the weighted r.m.s. (clause 8.2, comfort factors at the seat surface; the scale
#   applies to the total value, clause 8.2.3 / Annex C): an a_v of 0 gives 10 and each
#   1 m/s^2 costs 3.5 (harshness) or 2 (absorption) points, so a_v = 0.315 / 0.63 / 1.0 /
#   1.6 m/s^2 ("not" / "a little" / "fairly" / "uncomfortable") reads about 8.9 / 7.8 /
#   6.5 / 4.4 on the pave before the damper term.  On the bundled car seat_av is 0.5 %
#   above the vertical seat_aw (the other axes are small beside it and add in quadrature);
# - head toss (absorption): the single-sided studs roll the body and the occupant's head,
#   about 0.6 m above the body's roll reference, swings with it: its Wd-weighted lateral
#   acceleration is about 1.2 m/s^2 per rad/s^2 of We-weighted roll on the cats' eyes
#   (bundled car, a rigid point 0.6 m up: docs/ride.md), so it is graded like the seat's
#   a_w, 2 points per m/s^2 of it: 2.5 points per rad/s^2 of roll_acc_we_rms, added
#   linearly (in the total value the roll adds in quadrature and costs almost nothing);
# - the other terms are sized so that each contributes 0.5-2 points on the bundled
#   hatchback, as proving-ground experience weighs them against the a_w term: peak
#   seat acceleration and jerk for single impacts (absorption), peak jounce-bumper force
#   front and rear (the driver feels the bumper knock on potholes), pitch rate, pitch
#   acceleration and settling after the cross ditch (ride balance);
# - with these numbers the bundled vehicle grades 4-9 on every metric at both ballasts
#   and lower at GVM on jounce bumper (tests/test_ride.py checks it).
schema: rh-exudyn/ride-grading
version: 1
description: default ISO 2631-anchored weight matrix on every seat axis (total value, head toss)
metrics:
  harshness:
    event: belgian_blocks
    offset: 10.0
    weights:
      seat_av: -3.5                  # per m/s^2 of ISO 2631-1 seat total value (Annex C anchor)
      damper_force_rms_front: -0.0015  # per N: harsh front dampers transmit the pave
    note: filtering of small high-frequency inputs
  absorption:
    event: cats_eyes
    offset: 10.0
    weights:
      seat_av: -2.0                  # per m/s^2 of seat total value
      roll_acc_we_rms: -2.5          # per rad/s^2 of We-weighted roll: head toss
      seat_peak: -0.2                # per m/s^2 of peak seat acceleration (the stud's hit)
      seat_jerk_peak: -0.003         # per m/s^3: the sharpness of the hit
    note: single-wheel impact with medium obstacles, head toss included
  jounce_bumper:
    event: potholes
    offset: 9.5
    weights:
      seat_peak: -0.3                # per m/s^2
      bumper_force_peak_front: -0.0004  # per N: 1 kN of bumper knock costs 0.4 points
      bumper_force_peak_rear: -0.0004
    note: pothole impacts felt through the jounce bumpers
  ride_balance:
    event: cross_ditch
    offset: 10.0
    weights:
      pitch_rate_peak_after: -6.0    # per rad/s of pitch rate after the ditch
      pitch_settling_time: -1.2      # per s until pitch stays within 10 % of its peak
      pitch_acc_peak: -0.12          # per rad/s^2
    note: pitch stability over the long wave of a cross ditch
