# Absorption event: cats' eyes 50 mm high on the left track only, smooth road on the
# right (METHOD section 2).
schema: rh-exudyn/scenario
version: 1
name: cats_eyes
description: 50 mm road studs on the left track at 50 km/h (absorption)
ride_metric: absorption
speed: 50 km/h
duration: 4 s            # six studs over 30 m plus settling after the last one
time_step: 0.5 ms        # single-wheel impacts: 0.5 ms keeps peaks within ~2 %
seed: 20240602
enveloping: tandem
road:
  type: cats_eyes
  length: 30 m
  height: 50 mm
  stud_length: 0.15 m
  spacing: 5 m
  side: left
  lead_in: 3 m
