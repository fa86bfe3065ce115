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
# - head toss (absorption, on its own event): the single-sided 8 m waves of
#   single_sided_waves.yaml roll the body at 1.74 Hz and the occupant's head, 0.65 m above
#   the seat, swings with it.  Its Wd-weighted lateral acceleration `head_ay_aw` (tilt's
#   gravity share included, as the vestibular system senses it) is graded on the same
#   comfort scale as the studs' a_v: absorption holds both single-sided inputs, each
#   m/s^2 of either costing 1.5 points (the two events share what one event's a_v cost
#   alone, 2 points).  On the cats' eyes the roll is above 8 Hz, carried by the dampers,
#   and its share stays inside seat_av; the waves are where an anti-roll bar reaches the
#   occupant (18 -> 22 mm front bar: head_ay_aw 0.618 -> 0.758 m/s^2 at kerb_2front);
# - the other terms are sized so that each contributes 0.5-2 points on the bundled
#   hatchback, as proving-ground experience weighs them against the a_w term: peak
#   seat acceleration and jerk for single impacts (absorption), peak jounce-bumper force
#   front and rear (the driver feels the bumper knock on potholes), pitch rate, pitch
#   acceleration and settling after the cross ditch (ride balance);
# - with these numbers the bundled vehicle grades 4-9 on every metric at both ballasts
#   and lower at GVM on jounce bumper (tests/test_ride.py checks it).
schema: rh-exudyn/ride-grading
version: 1
description: default ISO 2631-anchored weight matrix on every seat axis (total value), head toss on single-sided waves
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
      seat_av: -1.5                  # per m/s^2 of seat total value
      seat_peak: -0.2                # per m/s^2 of peak seat acceleration (the stud's hit)
      seat_jerk_peak: -0.003         # per m/s^3: the sharpness of the hit
    also:                            # the second single-sided input, graded into the same metric
      single_sided_waves:
        head_ay_aw: -1.5             # per m/s^2 of the head's Wd-weighted lateral acceleration
    note: single-wheel inputs, impacts (cats' eyes) and head toss (single-sided waves)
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
