# Head-toss event: four 1-cos waves on the left track only, smooth road on the right.
# At 50 km/h the 8 m waves twist the body at 1.74 Hz, near the bundled car's roll
# frequency: the body rolls and the occupant's head swings with it.  Unlike the cats'
# eyes (short studs that excite the wheels above 8 Hz, where the dampers carry the
# body), this input reaches the occupant through the suspension's roll stiffness, so a
# stiffer anti-roll bar costs ride here (docs/ride.md, "What a stiffer front bar costs").
# Graded as part of absorption (the grading's `also:`), not a fifth ride metric.
schema: rh-exudyn/scenario
version: 1
name: single_sided_waves
description: four 40 mm, 8 m waves on the left track at 50 km/h (head toss, graded in absorption)
speed: 50 km/h
duration: 3.5 s          # 32 m of waves from 3 m, then ~1 s of the body settling
time_step: 1 ms          # smooth 8 m waves: no impact, the pave's step
seed: 20240605
enveloping: tandem
road:
  type: single_sided_waves
  wavelength: 8 m
  height: 40 mm
  waves: 4
  side: left
  lead_in: 3 m
  run_out: 12 m
