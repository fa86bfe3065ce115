# Shortened copy of the bundled event for fast batch tests.
# Head-toss event: 1-cos waves on the left track only (graded in absorption).
schema: rh-exudyn/scenario
version: 1
name: single_sided_waves
description: two 40 mm, 8 m waves on the left track at 50 km/h (head toss)
speed: 50 km/h
duration: 0.9 s
time_step: 2 ms
seed: 20240605
enveloping: tandem
road:
  type: single_sided_waves
  wavelength: 8 m
  height: 40 mm
  waves: 2
  side: left
  lead_in: 1 m
