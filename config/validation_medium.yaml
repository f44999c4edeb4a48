# Medium validation (same structure as config/validation.yaml), sized for about 6 hours of the
# project's 2-core machine:
#   VESICLE_VALIDATION_CONFIG=config/validation_medium.yaml snakemake validate --cores 2
# Interface widths ε = 0.15, 0.125, 0.1 at ε/h = 1.0 (grids 30³–80³), relaxation to 2 τ_κ (the
# oblate branch at τ = 0.8, 0.7 to 10 τ_κ; from the discocyte down to ε = 0.05 in up to 6 τ_κ),
# shear with the settle stop (strain ≤ 2) in L = 7.5 boxes, all six reduced volumes on both
# branches, and the tumbling threshold bisected at ε = 0.2 and 0.15 inside simulated brackets.

name: medium
title: Medium validation
description: >-
  Interface widths ε = 0.15, 0.125, 0.1 at ε/h = 1.0; relaxation to 2 τ_κ (oblate τ = 0.8, 0.7:
  10 τ_κ; the oblate branch from the discocyte at ε = 0.125–0.05 up to 6 τ_κ); shear with the
  settle stop up to a strain of 2 in L = 7.5 boxes; the tumbling threshold bisected at ε = 0.2
  and 0.15 inside simulated brackets.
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
    # Read from the shape catalog (config/catalog.yaml: every branch at ε = 0.15-0.05, ε/h = 1.2,
    # relaxed until settled), whatever of it has finished: build it first with
    #   snakemake --cores 1 --configfile config/catalog.yaml catalog_so_far
    catalog: results/catalog_so_far
    tolerance: 0.01                 # on the prolate and oblate branches, τ = 0.6-0.95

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
  **This is the medium validation** (`config/validation_medium.yaml`: 75 runs, the four bracket
  ends among them, and five bisection steps, on the project's shared 2-core machine with
  `--cores 2`). Interface widths ε = 0.15, 0.125, 0.1 at ε/h = 1.0 (grids 30³–80³). Relaxation
  to at most 2 τ_κ with the settle stop (window 0.5 τ_κ); the oblate branch at τ = 0.8 and 0.7
  from the spheroid instead to 10 τ_κ at ε = 0.125 and 0.1 with τ_φ = 1, and from the discocyte
  at τ = 0.85–0.6 to at most 6 τ_κ (window 1 τ_κ) at ε = 0.125, 0.1, 0.075, 0.05 with τ_φ = 1.
  Shear at ε = 0.15 and 0.1 in L = 7.5 boxes to a strain of 2 with the settle stop (window
  1 τ_κ); box scans L = 4.8 and 6 at τ = 0.9; a C_κ scan at ε = 0.15. The tumbling threshold at
  C_κ = 2 (τ_σ = 1) at ε = 0.2 (3 bisection steps) and ε = 0.15 (2 steps), each inside a
  simulated bracket. The 80 runs' wall times (listed per section) add up to 11.5 h of one core,
  measured while up to six runs shared the two cores; on its own the config takes about 6 h
  with `--cores 2`, the bisections' steps running one after another. The full validation
  (`config/validation.yaml`: ε/h = 1.2, the oblate branch at ε = 0.125–0.075 from both starts,
  relaxation up to 12 τ_κ, strain 10, box scan to L = 11, four steps per threshold search)
  needs one to two days of one core.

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
  - *Oblate branch from the discocyte.* Relaxed from a biconcave disc (`initial_shape:
    discocyte`, dimple depth 0.25, τ_φ = 1), the shapes at τ = 0.8, 0.7, 0.6 settle within 2–4 τ_κ
    as discocytes (dimple 0.08, 0.31, 0.41 on the finest grid). τ = 0.85 ends as a nearly flat
    disc at τ_meas = 0.873, its dimple falling from 0.034 at ε = 0.125 to 0.007 at ε = 0.05, below
    the classifier's 0.03: the reference branch turns biconcave only below τ ≈ 0.88, so its
    dimple there is shallow, and the report's "no discocyte" at τ = 0.85 is this threshold. Against the reference at each shape's own τ_meas the finest width,
    ε = 0.05 (80³), is +0.3 %, +0.7 %, +1.2 %, +2.8 % off at τ = 0.85, 0.8, 0.7, 0.6, and the
    ε → 0 fits of those errors are −0.6 %, −0.3 %, +1.4 %, −0.6 %. The error at a width falls
    once the disc's thin centre spans many interface widths: at τ = 0.6 (centre 0.45 R thick)
    it is +6.9 %, +6.8 %, +2.8 % at 5.1, 6.6, 8.9 ε; at τ = 0.8 (0.9 R) +3.1 %, +2.0 %, +0.7 % at
    8.8, 12, 18 ε (docs/physics.md, "Phase-field relaxation and the oblate rim").
  - *Tank-treading angles (L = 7.5).* θ lies inside (0, 45°) and falls as τ falls, on both widths
    and after ε → 0: 31.4°, 26.1°, 22.3°, 18.3° at τ = 0.95, 0.9, 0.85, 0.8 against Keller–Skalak
    32.3°, 27.0°, 23.0°, 19.7° (−2.8 %, −3.5 %, −2.9 %, −7.0 %). Only τ = 0.8 at ε = 0.1 is still
    drifting (−0.37 °/τ_κ at a strain of 2); the other late slopes are within ±0.22 °/τ_κ.
  - *Periodic images.* At τ = 0.9 the ε → 0 angle grows with the box: 24.8°, 25.5°, 26.1° at
    L = 4.8, 6, 7.5 (the default boxes, 4.8–5.4, hold the shape but not its images). The images
    act through their stresslets, whose lattice sum scales with the volume fraction, so
    θ(L) = θ_∞ + c/L³: θ_∞ = 26.4°, −2.1 % against Keller–Skalak (small deformation: 23.7°).
  - *Tumbling threshold at two widths.* At τ = 0.9, C_κ = 2, L = 6: λ_c ∈ [16.4, 18.2] at ε = 0.2
    (30³, to strain 5) and λ_c ∈ [12.1, 12.75] at ε = 0.15 (40³, to strain 3); the Keller–Skalak
    form fitted through each width's steps gives 17.2 and 12.4. The steps' B(λ) curves are smooth
    and each search's bracket ends were simulated. The coupling between internal flow and
    rotation, 1/(λ_c − 1) = r·f2 in Keller–Skalak's theory, grows as the interface sharpens (f2 =
    0.10 → 0.145 against 0.40 for a sharp spheroid). Extrapolated linearly in ε it gives
    λ_c(ε → 0) ≈ 7.0, of the order of Keller–Skalak's 5.27. With two widths this limit is an
    estimate, not a converged value.
  - *Local inextensibility, steady part.* Once the tension has built up (second half of each run)
    the max local stretch falls with ε: 0.0149, 0.0103, 0.0078 τ_κ⁻¹ (about ε^1.6), and the area
    drift is −0.14 %/τ_κ at ε = 0.15 and below 0.03 %/τ_κ at ε = 0.125 and 0.1.

  **What does not, and why.**
  - *Tumbling verdicts are provisional.* No step settled or tumbled within its strain of 3–5: near
    λ_c the relaxation of θ slows down, and every verdict comes from the Keller–Skalak B fitted to
    the second half of θ(t) (B = 0.993 and 1.007 on the two sides of the last ε = 0.15 bracket).
    The widths were also run to different strains (5 and 3), so their B come from different
    windows. The C_κ = 2 runs carry an area change of about 1 % per τ_κ from the tension diffusion
    τ_σ = 1 that keeps them stable (docs/physics.md, "Tension regularisation at high C_κ"), and
    the L = 6 box and C_κ = 2 shift λ_c by amounts not separated here. A third width (ε = 0.1,
    about 1.5 h per step on one core) would test the linear-in-ε coupling.
  - *Tension mode at C_κ = 1.* With the paper's τ_σ = 400 the grid-scale tension mode also grows
    at C_κ = 1, later than at C_κ = 2: in the L = 7.5 box at ε = 0.15 the max local stretch rose
    from 0.09 at t = 1 to 41 at t = 2.8 and the run failed at t = 2.92. The C_κ scan runs C_κ = 1
    with τ_σ = 1: θ = 28.5° there (strain 4, still falling by 0.31 °/τ_κ) against 28.0° at
    C_κ = 0.5 and at C_κ = 0.25. The C_κ = 0.25 run reached only a strain of 1 and is still
    rising (+0.74 °/τ_κ). Within these drifts θ does not depend on C_κ between 0.25 and 1,
    as expected for a shape this close to its relaxed one.
  - *Tank-treading at the finest width.* Between ε = 0.15 and 0.1 θ falls by 0.1–1.7°, more at
    lower τ. For τ ≤ 0.9 the finest-width angles lie 1.3–10 % above Keller–Skalak and the
    two-width ε → 0 values 3–7 % below it, so the theory lies between them and the remaining gap
    is the extrapolation from two widths, plus the slow drift at τ = 0.8. At τ = 0.95 both are
    2–3 % below.
  - *Oblate branch at the nominal τ.* The shapes lose 0.3–1.9 % of their area while the tension
    builds up from σ = 0 (most of it within 0.5 τ_κ; most at τ = 0.85, whose disc start is
    furthest from its relaxed shape), so they end at τ_meas 0.006–0.023 above the nominal τ.
    Compared at the nominal τ, the discocyte runs at ε = 0.05 are −3.7 %, −1.9 %, 0.0 %, +2.0 %
    off; the ε → 0 fits of the energies themselves (−4.5 %, −2.3 %, −0.2 %, +5.7 %) mix that
    drift with the thin-centre error of the coarse widths, whose errors do not fall
    monotonically. The comparison at τ_meas is the one that separates the energy from the
    reduced volume. The 3 % criterion applies to the prolate branch only.
  - *Oblate branch from the spheroid.* Above τ = 0.88 the oblate shapes are convex as they should
    be, and E_b is within −1.8 % and +1.7 % of the reference after ε → 0 (+0.7 % and +2.9 % at
    τ_meas). Below, the convex spheroid forms its dimples slowly. (1) At the default τ_φ = 0.2
    the rim, a ring of radius 0.1–0.28 R, erodes at coarse widths (τ = 0.7: −2.9, −1.0, −0.2 %
    of area per τ_κ at ε = 0.15, 0.125, 0.1), because the phase-field relaxation moves an
    interface curved on a scale of a few ε independently of the flow; that raises τ and keeps
    the shape on the convex oblate shapes of higher τ (docs/physics.md). The τ = 0.85 and 0.6
    spheroid runs (2 τ_κ, τ_φ = 0.2) are under-relaxed, and their ε → 0 values (+8.6 %, +63 %)
    are not results. (2) With τ_φ = 1 the erosion stops, and after 10 τ_κ at τ = 0.8 and 0.7
    shallow dimples have formed: 0.017 and 0.027 at ε = 0.125, 0.04 and 0.085 at ε = 0.1 (the
    latter classified discocytes by the dimple measure, though V/V_hull is still above 0.98).
    They are 2.1–2.9 % and 2.0–4.5 % above the reference at their τ_meas (0.83 and 0.73), and
    the error falls by only 0.1–0.2 % per τ_κ. Continued for 15 τ_κ more
    (`vesicle run --seed-run results/validation/medium/runs/<run>.nc --end-time 15` with the
    run's own parameters), the ε = 0.1 run at τ = 0.7 reaches a settled discocyte at
    τ_meas = 0.735, +3.8 % above the reference there: the same error as the discocyte start at
    that width (+3.9 %), so the two starts agree and the difference from the reference is the
    width. The discocyte start reaches that state in 2 τ_κ instead of ≈ 25.
  - *Inextensibility over the whole run.* The start-up, while σ grows from zero, changes the area
    by −0.29 %, −0.30 %, −0.35 % at ε = 0.15, 0.125, 0.1, and the max local stretch is set by the
    first samples (0.10–0.17). Neither falls with ε over this range. It is a property of starting
    from σ = 0, not of the steady scheme.
