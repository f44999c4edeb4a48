# Medium validation (same structure as config/validation.yaml), sized for about 2.5 hours of the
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
    initial_shape: prolate
    tolerance: 0.03
    parameters:
      capillary_number: 0.0
      end_time: 2.0
      stop_when_settled: true
      settle_window: 0.5
      settle_tolerance: 1.0e-3
    branch_scan:
      # The oblate branch, relaxed like the prolate one where 2 τ_κ suffice, and where a
      # discocyte must form out of the initial spheroid (τ = 0.8, 0.7) up to 10 τ_κ with the
      # phase-field relaxation weakened to τ_φ = 1: at τ_φ = 0.2 the under-resolved rim loses
      # area steadily (τ = 0.7: −3, −1, −0.2 %/τ_κ at ε = 0.15, 0.125, 0.1), which raises τ and
      # keeps the shape convex (docs/physics.md, "Phase-field relaxation and the oblate rim").
      - {initial_shape: oblate, reduced_volume: [0.95, 0.9, 0.85, 0.6],
         interface_width: [0.15, 0.125, 0.1]}
      - {initial_shape: oblate, reduced_volume: [0.8, 0.7], interface_width: [0.125, 0.1],
         end_time: 10.0, settle_window: 1.0, phase_field_relaxation_time: 1.0}

  tank_treading:
    # Two widths in an L = 7.5 box: the default boxes (L = 4.8-5.4) hold the shape but not its
    # periodic images, whose pull makes θ drift by 0.3-0.8 °/τ_κ (box scan).
    interface_width: [0.15, 0.1]
    reduced_volume: [0.95, 0.9, 0.85, 0.8]
    capillary_number: 0.5
    box_length: 7.5
    parameters:
      end_time: 4.0                 # strain 2
      initial_inclination: 0.4
      stop_when_settled: true
      settle_window: 1.0            # 0.5 τ_κ stopped the runs on the plateau near t ≈ 1.8
      settle_tolerance: 1.0e-3
    box_scan: {reduced_volume: 0.9, interface_width: [0.15, 0.1], box_length: [4.8, 6.0]}
    capillary_scan:
      - {reduced_volume: 0.9, interface_width: 0.15, capillary_number: 0.25, end_time: 4.0}
      # with the default τ_σ = 400 the grid-scale tension mode also grows at C_κ = 1, from a
      # strain of ≈ 1.5 on (failure at t = 2.9 in this box); τ_σ = 1 damps it
      - {reduced_volume: 0.9, interface_width: 0.15, capillary_number: 1.0, end_time: 4.0,
         tension_diffusion_time: 1.0}

  tumbling:
    interface_width: [0.2, 0.15]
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
    width_overrides:
      # At ε = 0.15 (40³) a run costs about 3× one at ε = 0.2. Runs outside this search put the
      # threshold in [11.5, 14] (notes below): its ends are simulated again, then bisected twice,
      # to t = 1.5 (strain 3) in the same L = 6 box as at ε = 0.2.
      0.15:
        bracket: [11.5, 14.0]
        steps: 2
        parameters: {end_time: 1.5, box_length: 6.0}

  inextensibility:
    interface_width: [0.15, 0.125, 0.1]
    reduced_volume: 0.9
    capillary_number: 0.5
    parameters: {end_time: 1.5, initial_inclination: 0.4}

# Shown at the top of the report: what this run is and what the full validation adds.
scope: |
  **This is the medium validation** (`config/validation_medium.yaml`, 61 runs and a bisection on
  the project's shared 2-core machine with `--cores 2`). Interface widths ε = 0.15, 0.125, 0.1 at
  ε/h = 1.0 (grids 30³–80³); relaxation to at most 2 τ_κ with the settle stop (window 0.5 τ_κ);
  shear to a strain of 2 with the settle stop (window 1 τ_κ, tolerance 10⁻³ rad), which none of
  the default-box runs reached; all six reduced volumes on both branches; box scans at ε = 0.15
  and 0.1 and a C_κ scan at ε = 0.15; and a search of the tumbling threshold at ε = 0.2, C_κ = 2
  (simulated bracket ends, three bisection steps, tension diffusion τ_σ = 1). The sphere,
  relaxation and inextensibility runs took 1 h 11 min of wall time in all; the shear runs and
  the threshold search about 1 h 25 min (three invocations, one of them stopped to widen the tumbling bracket). The full validation (`config/validation.yaml`, ε/h = 1.2,
  relaxation up to 12 τ_κ, strain 10 in L = 7.5 boxes, the threshold at ε = 0.2 and 0.15) needs
  one to two days of one core.

# Shown at the end of the report: the reading of this run's numbers (markdown).
notes: |
  **What agrees.**
  - *Sphere.* E_b = 8πκ to 0.1 % and ĉR = −2 to 0.2 % from ε = 0.15 down; area and volume kept
    to ≤ 0.1 % over 0.3 τ_κ at rest; the energy error falls as h^3.1.
  - *Prolate branch.* After ε → 0 all five prolate points with τ from 0.95 to 0.7 are within the
    3 % criterion (−2.4 %, −1.9 %, −1.0 %, −1.7 %, +2.4 %). The remaining error is almost all
    the reduced volume: the φ = 0 surface loses area while the tension builds up, so the shapes
    end at τ_meas 0.01–0.03 above the nominal τ, where the reference energy is lower. Against the
    reference at each shape's own τ_meas the ε → 0 errors are −0.1 %, −0.3 %, −0.8 %, −0.9 %,
    +1.7 %. Every shape class is as expected (prolate, with the dumbbell variant from τ = 0.8
    down).
  - *Tank-treading, trend.* θ lies inside (0, 45°) and falls as τ falls, on every width and after
    ε → 0.
  - *Tank-treading in a large box.* The slow fall of θ in the default boxes is the periodic images:
    at τ = 0.9, ε = 0.15 the late slope of θ is −0.46 °/τ_κ at L = 5.4, −0.28 at L = 6 and
    +0.18 at L = 7.5, where the run settled at θ = 28.0° (the settle stop ended it at a
    strain of 1.6). At ε = 0.1 both larger boxes settled: θ = 26.1° at L = 6 and 27.4° at L = 7.5 (late slopes +0.14 and +0.19 °/τ_κ) against 24.1° and still falling (−0.36 °/τ_κ) in the default L = 4.8 box. Through ε = 0.15 and 0.1 at L = 7.5 the ε → 0 angle is 26.1°, −3.5 % against Keller–Skalak (at L = 6: 25.5°, −5.6 %). Keller–Skalak gives 27.0° for a prolate spheroid of this τ,
    small-deformation theory 23.7°.
  - *Tumbling threshold, bracketed.* At τ = 0.9, C_κ = 2, ε = 0.2 (30³, L = 6) λ = 5.5, 12.75 and
    16.375 tank-tread (fitted Keller–Skalak B = 1.313, 1.076, 1.015) and λ = 18.19 and 20 do not
    (B = 0.988, 0.962): λ_c ∈ [16.4, 18.2]. The Keller–Skalak form B(λ) fitted through the five
    B gives λ_c ≈ 17.2 with r = 0.61 and f2 = 0.10; all five steps are provisional (none settled
    or tumbled within a strain of 5; near λ_c the dynamics slow down, as they must).
  - *Local inextensibility, steady part.* Once the tension has built up (second half of each run)
    the max local stretch falls with ε: 0.0149, 0.0103, 0.0078 τ_κ⁻¹ (about ε^1.6), and the area
    drift is −0.14 %/τ_κ at ε = 0.15 and below 0.03 %/τ_κ at ε = 0.125 and 0.1.

  **What does not, and why.**
  - *Tumbling threshold against theory.* λ_c ≈ 17 is three times the Keller–Skalak value 5.27
    (small-deformation 2.14). The fitted f2 = 0.10 (a spheroid has 0.40) says the internal
    viscosity acts about four times more weakly than for a sharp membrane. At ε = 0.2 the interface
    is 0.28 R wide against a vesicle half-thickness of 0.8 R, so much of the interior has a viscosity
    between η_in and η_out. The width matters. Three runs at ε = 0.15 (40³, L = 6, to t = 1.5:
    `vesicle run --reduced-volume 0.9 --capillary-number 2 --viscosity-ratio λ --interface-width
    0.15 --width-to-spacing 1 --box-length 6 --end-time 1.5 --initial-inclination 0.4
    --tension-diffusion-time 1 --stokes-tolerance 1e-5`, 15–21 min each) give B = 1.088 at λ = 9,
    1.021 at λ = 11.5 and 0.969 at λ = 14, so λ_c ∈ [11.5, 14] there. With B fitted over the same window
    (t = 0.75–1.5) at both widths, the Keller–Skalak form puts λ_c at 16.5 for ε = 0.2 (f2 = 0.108)
    and 12.4 for ε = 0.15 (f2 = 0.143, three points). If f2 is linear in ε, its ε → 0 value is ≈ 0.25, and
    λ_c ≈ 7.6: a rough estimate, not a validated number, though it is of the Keller–Skalak order.
    A bisection at two or more widths, ε ≤ 0.15, is needed. It costs about three times the ε = 0.2
    search per width (about 1 h of one core at ε = 0.2). C_κ = 2 and the L = 6 box also shift
    λ_c. Neither effect is separated here.
  - *Tension regularisation.* At C_κ = 2 the paper's tension diffusion (τ_σ = 400 τ_κ) does not
    damp a grid-scale tension mode that grows from the outer gate layers (docs/physics.md,
    "Tension regularisation at high C_κ"): the first medium run failed at λ = 5.5. The search
    uses τ_σ = 1. At λ = 1 that changes θ by 0.03° against τ_σ = 4 (27.87° and 27.90° over
    t = 0.75–1.5) but halves the area loss (−1.8 % and −3.9 % over 1.5 τ_κ). The C_κ = 2 runs
    therefore carry an area change of about 1 % per τ_κ, which raises τ by the same order.
  - *Tank-treading angles in the default boxes are not settled.* The boxes that hold the initial
    shape (L = 4.5–6) give θ still falling by 0.3–0.8 °/τ_κ at a strain of 2 (table). The ε → 0
    values built on them (30.5°, 21.8°, 19.6°, 18.0° for τ = 0.95–0.8; −5 % to −19 % against
    Keller–Skalak) inherit both the image effect and the widths' different boxes. They validate
    the trend only. Converged angles need L ≳ 7.5 R at every width (≈ 2–4× the cost of these
    runs) and a strain of 5–10.
  - *Oblate branch.* On the finest width E_b is within 0.2–2.6 % of the reference for
    τ = 0.95–0.7. After ε → 0 the values overshoot (+8.6 % to +63 % below τ = 0.9), even against the
    reference at τ_meas (+6 % to +51 %). The error at τ_meas *grows* as ε falls (e.g. τ = 0.7:
    −3.6 %, +1.7 %, +5.8 %), because the shapes on the finer grids are further from equilibrium
    after 2 τ_κ. They are still convex, where the reference is a discocyte below τ ≈ 0.88. Relaxing
    longer helps, but slowly: at τ = 0.7, ε = 0.125, 6 τ_κ (`vesicle run --reduced-volume 0.7
    --capillary-number 0 --interface-width 0.125 --width-to-spacing 1 --initial-shape oblate
    --end-time 6`) E_b/8πκ falls from 1.656 at t = 2 to 1.611 at t = 6, +1.3 % above the
    reference at its τ_meas = 0.744, and is still falling; the shape is still convex. The oblate
    branch needs relaxations of ≳ 10 τ_κ; the criterion applies to the prolate branch only.
  - *Inextensibility over the whole run.* The start-up, while σ grows from zero, changes the area
    by −0.29 %, −0.30 %, −0.35 % at ε = 0.15, 0.125, 0.1, and the max local stretch is set by the
    first samples (0.10–0.17). Neither falls with ε over this range. It is a property of starting
    from σ = 0, not of the steady scheme.
