# Medium validation (same structure as config/validation.yaml), sized for about an hour of the
# project's 2-core machine:
#   VESICLE_VALIDATION_CONFIG=config/validation_medium.yaml snakemake validate --cores 2
# Three interface widths ε = 0.15, 0.125, 0.1 at ε/h = 1.0 (grids 32³–64³), relaxation to 2 τ_κ,
# shear with the settle stop (strain ≤ 2), all six reduced volumes on both branches, and a
# 3-step bisection of the tumbling threshold at ε = 0.2 inside a simulated bracket.

name: medium
title: Medium validation
description: >-
  Three interface widths (ε = 0.15, 0.125, 0.1 at ε/h = 1.0); relaxation to 2 τ_κ; shear with the
  settle stop up to a strain of 2; a 3-step bisection of the tumbling threshold at ε = 0.2 inside a simulated bracket.
report: docs/validation.md
figures: docs/validation

parameters:
  width_to_spacing: 1.0
  time_integrator: rkc2
  output_interval: 0.02
  snapshot_interval: 1.0
  max_area_drift: 0.25
  max_volume_drift: 0.25

cases:
  sphere:
    interface_width: [0.2, 0.15, 0.125, 0.1]
    reduced_volume: 1.0
    parameters: {capillary_number: 0.0, initial_shape: sphere, end_time: 0.3}

  equilibrium:
    interface_width: [0.15, 0.125, 0.1]
    reduced_volume: [0.95, 0.9, 0.85, 0.8, 0.7, 0.6]
    initial_shape: [prolate, oblate]
    tolerance: 0.03
    parameters:
      capillary_number: 0.0
      end_time: 2.0
      stop_when_settled: true
      settle_window: 0.5
      settle_tolerance: 1.0e-3

  tank_treading:
    interface_width: [0.15, 0.125, 0.1]
    reduced_volume: [0.95, 0.9, 0.85, 0.8]
    capillary_number: 0.5
    parameters:
      end_time: 4.0                 # strain 2
      initial_inclination: 0.4
      stop_when_settled: true
      settle_window: 1.0            # 0.5 τ_κ stopped the runs on the plateau near t ≈ 1.8
      settle_tolerance: 1.0e-3
    box_scan: {reduced_volume: 0.9, interface_width: [0.15, 0.1], box_length: [6.0, 7.5]}
    capillary_scan: {reduced_volume: 0.9, interface_width: 0.15, capillary_number: [0.25, 1.0],
                     end_time: 4.0}

  tumbling:
    interface_width: 0.2
    reduced_volume: 0.9
    capillary_number: 2.0
    # λ = 5.5 tank-treads here with a fitted Keller–Skalak B = 1.31 (well above 1): at ε = 0.2
    # the diffuse interface weakens the contrast, and the KS form through that point puts λ_c
    # near 14. The ends are simulated; a high end that still tank-treads doubles once.
    bracket: [5.5, 20.0]
    check_bracket: true
    max_expansions: 1
    steps: 3
    decision_fraction: 0.5
    parameters:
      end_time: 2.5                 # strain 5
      output_interval: 0.01
      initial_inclination: 0.4
      stokes_tolerance: 1.0e-5
      # At C_κ = 2 the paper's weak tension diffusion (τ_σ = 400) lets a grid-scale tension
      # mode grow from the outer gate layers (docs/physics.md, "Tension regularisation at
      # high C_κ"); τ_σ = 1 (D_σ = 1 R²/τ_κ) keeps it damped.
      tension_diffusion_time: 1.0
      stop_when_settled: true
      settle_window: 0.5
      settle_tolerance: 1.0e-3

  inextensibility:
    interface_width: [0.15, 0.125, 0.1]
    reduced_volume: 0.9
    capillary_number: 0.5
    parameters: {end_time: 1.5, initial_inclination: 0.4}

# Shown at the top of the report: what this run is and what the full validation adds.
scope: |
  **This is the medium validation** (`config/validation_medium.yaml`: 59 runs and a bisection,
  1 h 11 min of wall time with `--cores 2` on the project's shared 2-core machine, next to a
  benchmark run). Interface widths ε = 0.15, 0.125, 0.1 at ε/h = 1.0 (grids 30³–80³),
  relaxation to at most 2 τ_κ and shear to at most a strain of 3, both with the settle stop
  (window 0.5 τ_κ, tolerance 10⁻³), all six reduced volumes on both branches, box and C_κ scans
  at ε = 0.15, and a bisection of the tumbling threshold at ε = 0.2 whose bracket ends are taken
  from theory. The full validation (`config/validation.yaml`, ε/h = 1.2, relaxation to 4 τ_κ,
  strain 10, bracket ends simulated) needs of the order of a day of one core.

# Shown at the end of the report: the reading of this run's numbers (markdown).
notes: |
  **What agrees.**
  - *Sphere.* E_b = 8πκ to 0.1 % and ĉR = −2 to 0.2 % from ε = 0.15 down; area and volume kept
    to ≤ 0.1 % over 0.3 τ_κ at rest; the energy error falls as h^3.1.
  - *Prolate branch.* After ε → 0 all five prolate points with τ from 0.95 to 0.7 are within the
    3 % criterion (−2.4 %, −1.9 %, −1.0 %, −1.7 %, +2.4 %), and so are the finest-width values
    (−2.2 % to +1.6 %). The energies change by less than 2 % between the three widths, so the
    extrapolation is well conditioned here. Every shape class is as expected (prolate, with the
    dumbbell variant from τ = 0.8 down).
  - *Oblate branch on the finest width.* E_b is within 0.2–2.6 % of the reference for
    τ = 0.95–0.7 on ε = 0.1.
  - *Tank-treading.* θ lies inside (0, 45°) and falls as τ falls, on every width and after
    ε → 0; on the finest width θ(τ = 0.85) = 22.9° and θ(τ = 0.8) = 19.9° are within 1 % of
    Keller–Skalak, θ(0.9) = 24.4° lies between the small-deformation (23.7°) and KS (27.0°)
    values.

  **What does not, and why.**
  - *Oblate branch after ε → 0* (+8.6 % to +63 % below τ = 0.9): the oblate energies still rise
    by 5–15 % from ε = 0.15 to ε = 0.1 (the rims of the discocytes are under-resolved at the
    coarse widths; τ_meas at ε = 0.15 is 0.03–0.06 above nominal because the φ = 0 surface lost
    area), so the linear fit overshoots. At ε = 0.15 the τ = 0.6 oblate run failed (drift
    beyond 25 %). Finer widths are needed on this branch; the criterion applies to the prolate
    branch only. The oblate shapes stay convex after 2 τ_κ (the reference is a discocyte below
    τ ≈ 0.88): the relaxation is too short for the biconcave dimple to form.
  - *Tank-treading angles are not settled.* The settle stop (range of θ below 10⁻³ rad over
    0.5 τ_κ) ended most runs at a strain of ≈ 0.9, on the plateau near the maximum that θ
    passes after its initial rise; the analysis' stricter classifier calls them `undetermined`.
    A separate measurement at τ = 0.9, ε = 0.1 (docs/performance.md) shows θ falling afterwards
    by ≈ 0.2° per τ_κ (24.44° at t = 1.6, 24.20° at t = 3), so θ at each width is uncertain by a
    few tenths of a degree and the ε → 0 values (which amplify the differences) by a few
    degrees: 33.2° at τ = 0.95 (+2.8 % against KS) but 21.9° at τ = 0.9 (−19 %). The stop
    criterion needs a longer window (or the strain-10 runs of the full config) before these
    numbers validate anything beyond the trend.
  - *Box size matters.* At τ = 0.9, ε = 0.15, θ rises from 25.6° (L = 5.4) to 26.4° (L = 6) and
    27.9° (L = 7.5): the periodic images of the default boxes (1.5–2 vesicle lengths) lower θ by
    ≈ 2–3°, which is as large as the differences between widths. Converged angles need
    L ≳ 7.5 R. C_κ changes θ by +0.2° (0.25) and −1.2° (1.0), both unsettled.
  - *Tumbling threshold: no result.* The only bisection step (λ = 5.5, C_κ = 2, ε = 0.2, 30³)
    failed at t = 1.45 (φ left [−1.5, 1.5]): from t ≈ 0.8 the max local stretch grew from 0.8 to
    110 and the area by 20 %, a tension instability of this coarse, strongly sheared,
    high-viscosity-contrast case (T = C_κ/C_T = 2000). The bracket [2, 9] therefore stays as
    assumed; λ_c is not measured. Diagnostic runs at the same τ, C_κ, ε (30³, to t = 1): the
    instability is not the viscosity contrast and not the time integrator — at λ = 1 it appears
    earlier (failure at t = 0.58, stretch 1.2 → 60, area +17 %), and RK4 with a 9× smaller step
    fails the same way at the same time. It is a grid-scale mode of the tension field that the
    weak tension diffusion of C13 (τ_σ = 400 τ_κ) does not damp at this C_κ: with τ_σ = 10 the
    same run stays stable (stretch ≤ 1.2, falling to 0.25) but loses 3 % of its area per τ_κ;
    with T = 500 instead of C_κ/C_T = 2000 it survives to t = 1 with the stretch rising again.
    Measuring λ_c needs this fixed in the solver (a tension regularisation that scales with C_κ
    and h, or a finer width) before the bisection is worth its cost.
  - *Inextensibility does not improve with ε over this range.* The area drift is −0.2 to
    −0.3 % per τ_κ at all three widths and the max local stretch 0.10–0.17 (its maximum is
    set by the first samples, while the tension builds up; the time mean falls, 0.020 → 0.016).
    At ε = 0.1 the drift of θ above is of the same origin: the area the φ = 0 surface loses
    slowly rounds the vesicle.
