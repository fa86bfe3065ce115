# Harshness event: Belgian blocks (pave), METHOD section 2.
# Blocks ~0.15 m long with random heights (sigma 5 mm), independent left/right tracks.
schema: rh-exudyn/scenario
version: 1
name: belgian_blocks
description: Belgian-block pave at 50 km/h, independent tracks (harshness)
ride_metric: harshness
speed: 50 km/h
duration: 6 s            # 83 m of pave at 50 km/h: enough for stable RMS/VDV of the seat
time_step: 1 ms          # random road: 1 ms holds seat RMS within 5e-5 of a converged run
seed: 20240601
enveloping: tandem
road:
  type: belgian_blocks
  length: 90 m
  block_length: 0.15 m
  height_sigma: 5 mm
  chamfer: 5 mm
  correlated: false
  lead_in: 2 m
