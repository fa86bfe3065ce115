# Jounce-bumper event: a series of potholes on both tracks (METHOD section 2).
schema: rh-exudyn/scenario
version: 1
name: potholes
description: 60 mm potholes on both tracks at irregular spacing, 40 km/h (jounce bumper)
ride_metric: jounce_bumper
speed: 40 km/h
duration: 4 s            # five potholes over ~30 m plus settling
time_step: 0.5 ms        # bumper contact and lift-off: 0.5 ms (EXUDYN notes: 2 % peak error)
seed: 20240603
enveloping: tandem
road:
  type: potholes
  length: 30 m
  depth: 60 mm
  pothole_length: 0.5 m
  edge_length: 50 mm
  mean_spacing: 6 m
  spacing_jitter: 0.5
  tracks: both
  lead_in: 3 m
