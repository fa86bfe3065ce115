# The small batch-test study with centre points (curvature check and axial augmentation).
schema: rh-exudyn/study
version: 1
name: mini_study_centre
vehicle: compact_hatchback          # bundled files by name
targets: targets
grading: ride_grading
events: [belgian_blocks.yaml, cats_eyes.yaml, single_sided_waves.yaml, potholes.yaml, cross_ditch.yaml]
factors:
  - {name: x2, parameter: front.spring.rate, low: 18 N/mm, high: 22 N/mm, label: front spring}
  - {name: x4, parameter: front.anti_roll.diameter, low: 18 mm, high: 22 mm, label: front bar}
  - {name: x7, parameter: front.damper.scale, mode: relative, low: -20 %, high: 20 %, label: front damping}
noise: {name: ballast, levels: [kerb_2front, gvm]}
design: {type: full_factorial, seed: 3, centre_points: 2}
response: f_optimisation
rsm: {alpha: 0.1}   # the mini study's curvature has p ~ 0.06: significant at 0.1, so the axial points are added
