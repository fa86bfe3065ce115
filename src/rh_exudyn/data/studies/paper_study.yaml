# The paper's study (Vilela et al., section 3, Table 2): eight suspension factors in a
# resolution-V 2^(8-2) fractional factorial crossed with the ballast noise factor
# (64 x 2 = 128 evaluations of the four ride events, the head-toss waves + the handling metrics), response
# surface by backward elimination, robust optimum and a confirmation run.
# The vehicle, targets, grading and events are bundled files named by name, so a copy
# (`rh-exudyn show paper_study > my_study.yaml`) works from any folder; a path instead
# is relative to the study file.
schema: rh-exudyn/study
version: 1
name: paper_study
description: Table 2 factors, ballast as noise, RSM and optimisation of f(optimisation)
vehicle: compact_hatchback
targets: targets
grading: ride_grading
events: [belgian_blocks, cats_eyes, single_sided_waves, potholes, cross_ditch]  # the waves: head toss, in absorption

factors:                       # Table 2; natural values with units; `parameter` is the vehicle path
  - name: x1
    label: rear axle anti-roll stiffness (added to the twist beam)
    parameter: rear.anti_roll.added_wheel_rate
    low: 0 N/mm                # no bar
    high: 10 N/mm
    limits: [null, 18 N/mm]    # 0 is no bar (a hard floor); 18 N/mm: the stiffest bar the twist beam's
                               # brackets take, about 2.5x the beam's own roll stiffness
  - name: x2
    label: front spring stiffness
    parameter: front.spring.rate
    low: 18 N/mm
    high: 22 N/mm
    limits: [15 N/mm, 28 N/mm] # the strut's spring pocket and coil bind; 28 N/mm puts the front
                               # ride frequency near 1.3 Hz at kerb, the top of the B-segment range
  - name: x3
    label: rear spring stiffness
    parameter: rear.spring.rate
    low: 18 N/mm
    high: 22 N/mm
    limits: [15 N/mm, 28 N/mm] # the rear spring seat's packaging; a rear ride frequency that stays
                               # above the front's (flat ride) across the range
  - name: x4
    label: front anti-roll bar diameter
    parameter: front.anti_roll.diameter
    low: 18 mm
    high: 22 mm
    limits: [16 mm, 25 mm]     # the subframe's bar clamps and drop links take 16-25 mm solid bars;
                               # beyond, a hollow bar or new bushes (a new part, not a tune)
  - name: x5
    label: front tyre inflation pressure
    parameter: front.tyre.pressure
    low: 26 psi
    high: 34 psi                # no limits: the tyre tables span 26-34 psi only (the placard range)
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
    limits: [-30 %, 40 %]      # the valving range of the same damper body (shim stack and piston)
  - name: x8
    label: rear shock damping
    parameter: rear.damper.scale
    mode: relative
    low: -20 %
    high: 20 %
    limits: [-30 %, 40 %]      # as the front

noise:
  name: ballast
  levels: [kerb_2front, gvm]   # coded -1, +1

design:
  type: fractional_factorial   # or face_centred_composite
  resolution: 5                # 2^(8-2), generators chosen and checked by rh_exudyn.doe
  centre_points: 2            # per ballast level: the curvature check of the bilinear surface
  seed: 20240610               # run-order randomisation of the batch

response: f_optimisation
rsm:
  alpha: 0.05                  # backward elimination threshold
optimisation:
  criterion: mean              # mean | worst | mean-kstd over the ballast levels
  k: 1.0
  excursion_budget: 150        # simulations past the box (factors with limits) when the optimum sits on a bound

tolerances:                    # production scatter for the robustness analysis (optional section)
  # value: natural unit of the factor or % of its centre value (dampers: of the nominal damping);
  # normal: value = sigma, uniform: +- value
  - {factor: x2, value: 5 %, distribution: uniform}      # front spring rate +-5 %
  - {factor: x3, value: 5 %, distribution: uniform}      # rear spring rate +-5 %
  - {factor: x4, value: 0.05 mm, distribution: normal}   # front bar diameter, +-0.1 mm at 2 sigma
  - {factor: x5, value: 1 psi, distribution: uniform}    # front tyre pressure +-1 psi
  - {factor: x6, value: 1 psi, distribution: uniform}    # rear tyre pressure +-1 psi
  - {factor: x7, value: 10 %, distribution: uniform}     # front damping +-10 %
  - {factor: x8, value: 10 %, distribution: uniform}     # rear damping +-10 %
