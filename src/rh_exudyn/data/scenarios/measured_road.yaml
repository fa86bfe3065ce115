# A measured road from a CSV file (columns x, z_left, z_right in m, linearly
# interpolated); the bundled file is an example: ISO 8608 class B roughness with a
# speed hump at 60 m.  Point `road.path` at your own profile (relative to this file).
schema: rh-exudyn/scenario
version: 1
name: measured_road
description: example measured profile (class B roughness + speed hump) at 60 km/h
speed: 60 km/h
duration: 7 s            # the rear axle leaves the 104 m profile after ~6.4 s
time_step: 1 ms
seed: 0                  # a measured road has no randomness
enveloping: tandem
road:
  type: csv
  path: data/example_road.csv
