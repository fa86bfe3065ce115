# The paper's study with a face-centred composite design: the 2^(8-2) factorial part,
# 16 axial points at +-1 and a centre point, crossed with the ballast noise factor
# (81 x 2 = 162 evaluations).  Use it when the centre points of paper_study.yaml show
# significant curvature: the quadratic terms then enter the response surface.
# Paths are relative to this file.
schema: rh-exudyn/study
version: 1
name: paper_study_fcc
description: Table 2 factors, ballast as noise, face-centred composite for a quadratic surface
vehicle: ../vehicles/compact_hatchback.yaml
targets: ../vehicles/targets.yaml
grading: ../scenarios/ride_grading.yaml
events:
  - ../scenarios/belgian_blocks.yaml
  - ../scenarios/cats_eyes.yaml
  - ../scenarios/single_sided_waves.yaml   # head toss, graded in absorption
  - ../scenarios/potholes.yaml
  - ../scenarios/cross_ditch.yaml

factors:                       # Table 2; natural values with units; `parameter` is the vehicle path
  - name: x1
    label: rear axle anti-roll stiffness (added to the twist beam)
    parameter: rear.anti_roll.added_wheel_rate
    low: 0 N/mm                # no bar
    high: 10 N/mm
  - name: x2
    label: front spring stiffness
    parameter: front.spring.rate
    low: 18 N/mm
    high: 22 N/mm
  - name: x3
    label: rear spring stiffness
    parameter: rear.spring.rate
    low: 18 N/mm
    high: 22 N/mm
  - name: x4
    label: front anti-roll bar diameter
    parameter: front.anti_roll.diameter
    low: 18 mm
    high: 22 mm
  - name: x5
    label: front tyre inflation pressure
    parameter: front.tyre.pressure
    low: 26 psi
    high: 34 psi
  - name: x6
    label: rear tyre inflation pressure
    parameter: rear.tyre.pressure
    low: 26 psi
    high: 34 psi
  - name: x7
    label: front shock damping
    parameter: front.damper.scale
    mode: relative             # nominal curve x (1 + value)
    low: -20 %
    high: 20 %
  - name: x8
    label: rear shock damping
    parameter: rear.damper.scale
    mode: relative
    low: -20 %
    high: 20 %

noise:
  name: ballast
  levels: [kerb_2front, gvm]   # coded -1, +1

design:
  type: face_centred_composite  # 2^(8-2) factorial + 16 axial + centre: quadratic terms
  resolution: 5                # 2^(8-2), generators chosen and checked by rh_exudyn.doe
  centre_points: 1
  seed: 20240610               # run-order randomisation of the batch

response: f_optimisation
rsm:
  alpha: 0.05                  # backward elimination threshold
optimisation:
  criterion: mean              # mean | worst | mean-kstd over the ballast levels
  k: 1.0
