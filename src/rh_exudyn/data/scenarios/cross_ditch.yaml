# Ride-balance event: a cross ditch on both tracks at once, then >= 3 s of flat road
# (METHOD section 2).
schema: rh-exudyn/scenario
version: 1
name: cross_ditch
description: 1-cos cross ditch 80 mm deep, 2.5 m long, 40 km/h, then flat (ride balance)
ride_metric: ride_balance
speed: 40 km/h
duration: 4.2 s          # ditch under the rear axle at ~0.7 s, then >= 3 s of flat road
time_step: 1 ms
seed: 20240604
enveloping: tandem
road:
  type: cross_ditch
  depth: 80 mm
  ditch_length: 2.5 m
  lead_in: 2 m
  run_out: 45 m
