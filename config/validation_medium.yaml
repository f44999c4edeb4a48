# Medium validation (same structure as config/validation.yaml), sized for about an hour of the
# project's 2-core machine:
#   snakemake --cores 1 --configfile config/catalog.yaml catalog_so_far     # section 2's input
#   VESICLE_VALIDATION_CONFIG=config/validation_medium.yaml snakemake validate --cores 2
# Section 2 (equilibrium shapes) is read from the shape catalog (config/catalog.yaml: ε = 0.15 to
# 0.05 at ε/h = 1.2, every branch relaxed until settled), whatever of it has finished. The other
# sections run here: interface widths ε = 0.15, 0.125, 0.1 at ε/h = 1.0 (grids 24³–80³), shear
# with the settle stop (strain ≤ 2) in L = 7.5 boxes, and the tumbling threshold bisected at
# ε = 0.2 and 0.15 inside simulated brackets.

name: medium
title: Medium validation
description: >-
  The equilibrium shapes from the shape catalog (ε = 0.15–0.05 at ε/h = 1.2, relaxed until
  settled); interface widths ε = 0.15, 0.125, 0.1 at ε/h = 1.0 for the rest; shear with the settle
  stop up to a strain of 2 in L = 7.5 boxes; the tumbling threshold bisected at ε = 0.2 and 0.15
  inside simulated brackets.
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
  **This is the medium validation** (`config/validation_medium.yaml`: 25 runs, the four bracket
  ends among them, and five bisection steps, on the project's shared 2-core machine with
  `--cores 2`; section 2 runs nothing here). *Section 2* reads the shape catalog
  (`config/catalog.yaml`, docs/catalog.md: prolate, convex oblate, discocyte and stomatocyte
  branches at ε = 0.15, 0.1, 0.075, 0.05 at ε/h = 1.2, two points also at 0.035, each run
  relaxed until its energy is within 10⁻³ of the limit of its approach, with the area and volume
  of the φ = 0 surface held), as far
  as it has run (`results/catalog_so_far`, the runs not yet run listed in the section); its wall
  times are the catalog runs'. *The other sections*: interface widths ε = 0.15, 0.125, 0.1 at
  ε/h = 1.0 (grids 24³–80³). Shear at ε = 0.15 and 0.1 in L = 7.5 boxes to a strain of 2 with the
  settle stop (window 1 τ_κ); box scans L = 4.8 and 6 at τ = 0.9; a C_κ scan at ε = 0.15. The
  tumbling threshold at C_κ = 2 (τ_σ = 1) at ε = 0.2 (3 bisection steps) and ε = 0.15 (2 steps),
  each inside a simulated bracket. The 30 runs' wall times (listed per section) add up to 1.6 h
  of one core; with `--cores 2` the config took 51 min (2026-12-17, AMD EPYC), with a 180³
  catalog relaxation and a benchmark sharing the machine. The full validation
  (`config/validation.yaml`: ε/h = 1.2, strain 10, box scan to L = 11, four steps per threshold
  search, section 2 from the complete catalog) is several times this size and has not been run
  on the current code.

# Shown at the end of the report: the reading of this run's numbers (markdown).
notes: |
  **What agrees.**
  - *Sphere.* E_b = 8πκ to 0.1 % and ĉR = −2 to 0.2 % from ε = 0.15 down; area and volume kept
    to ≤ 0.1 % over 0.3 τ_κ at rest; the energy error falls as h^3.1.
  - *Equilibrium shapes, prolate and oblate branches.* After ε → 0 (the ε² law through the
    widths of its asymptotic range, those whose rates ΔE/Δ(ε²) agree within a factor 2: three or
    four down to ε = 0.05, four down to 0.035 for the discocyte at τ = 0.7) all 14 points with τ from 0.6 to 0.95
    are within 1 % of the exact axisymmetric energies, at the nominal τ and at the measured τ
    alike (the area constraint and the volume multiplier keep τ_meas within 0.0007 of τ at the
    finest width): prolate −0.1 % at τ = 0.95, 0.9, 0.85 and 0.8, +0.1 % at 0.7, −0.5 % at 0.65
    and 0.6; convex oblate −0.2 % and −0.1 % at τ = 0.95 and 0.9; discocytes −0.0 %, −0.0 %,
    +0.1 %, +0.5 %, +0.3 % at τ = 0.85, 0.8, 0.7, 0.65, 0.6. The shape at the finest width is the
    expected one everywhere: prolate (the dumbbell variant from τ = 0.8 down), convex oblate at
    τ ≥ 0.9, discocyte below. The law spread (the straight line's intercept against the ε²
    law's) is the systematic error bar of each limit: 0.4–1.9 % from τ = 0.8 up, 2.4–3.5 % below.
    The width rule was tested by prediction: from the widths 0.075–0.15 it keeps, the ε² law
    predicts the energies at ε = 0.05 of every prolate and convex oblate point within 0.4 %
    (docs/catalog.md, "The asymptotic range").
  - *Stomatocytes.* Relaxed from a cup, they stay stomatocytes with an open neck at τ = 0.65 and
    0.6 at ε = 0.075 and 0.05, at τ = 0.55 at ε = 0.05 and 0.035, and at τ = 0.5 at ε = 0.05; at
    ε = 0.1 the neck closes (τ = 0.65, 0.6, 0.55: `pinched`, left out of the fits). The
    two-width limits at τ = 0.65, 0.6 and 0.55 are −0.6 %, +0.8 % and −0.7 % off, with a law
    spread of 5 %, and no error bar of their own.
  - *The oblate/stomatocyte crossing* after ε → 0 is at τ = 0.585 ± 0.004 (published 0.591,
    −0.9 %). Its uncertainty leaves out the errors of the three two-width limits beside it (the
    stomatocytes at τ = 0.55 and 0.6, the discocyte at 0.55), which have none; at ε = 0.05 alone
    the crossing is at 0.559.
  - *Tank-treading angles (L = 7.5).* θ lies inside (0, 45°) and falls as τ falls, on both widths
    and after ε → 0: 31.4°, 26.1°, 22.3°, 17.8° at τ = 0.95, 0.9, 0.85, 0.8 against Keller–Skalak
    32.3°, 27.0°, 23.0°, 19.7° (−2.9 %, −3.5 %, −2.9 %, −9.8 %). Only τ = 0.8 at ε = 0.1 is still
    drifting (−0.37 °/τ_κ at a strain of 2); the other late slopes are within ±0.22 °/τ_κ.
  - *Periodic images.* At τ = 0.9 the ε → 0 angle grows with the box: 24.2°, 25.8°, 26.1° at
    L = 4.8, 6, 7.5 (the default boxes, 4.8–5.4, hold the shape but not its images). The images
    act through their stresslets, whose lattice sum scales with the volume fraction, so
    θ(L) = θ_∞ + c/L³: θ_∞ = 26.9°, −0.5 % against Keller–Skalak (small deformation: 23.7°).
  - *Tumbling threshold at two widths.* At τ = 0.9, C_κ = 2, L = 6: λ_c ∈ [16.4, 18.2] at ε = 0.2
    (30³, to strain 5) and λ_c ∈ [12.1, 12.75] at ε = 0.15 (40³, to strain 3); the Keller–Skalak
    form fitted through each width's steps gives 17.2 and 12.4. The steps' B(λ) curves are smooth
    and each search's bracket ends were simulated. The coupling between internal flow and
    rotation, 1/(λ_c − 1) = r·f2 in Keller–Skalak's theory, grows as the interface sharpens (f2 =
    0.10 → 0.145 against 0.40 for a sharp spheroid). Extrapolated linearly in ε it gives
    λ_c(ε → 0) ≈ 7.0, of the order of Keller–Skalak's 5.27. With two widths this limit is an
    estimate, not a converged value; docs/threshold.md has the three-width study at C_κ = 0.5
    and 2 from settled verdicts.
  - *Local inextensibility, steady part.* Once the tension has built up (second half of each run)
    the max local stretch falls with ε: 0.0149, 0.0103, 0.0078 τ_κ⁻¹ (about ε^1.6), and the area
    drift is −0.14 %/τ_κ at ε = 0.15 and below 0.03 %/τ_κ at ε = 0.125 and 0.1.

  **What does not, and why.**
  - *The discocytes between ε = 0.1 and 0.05.* Their energy falls faster at the finer widths (the
    rate ΔE/Δ(ε²) roughly doubles from the 0.075–0.1 pair to the 0.05–0.075 pair, the thin centre
    being a few ε thick), so from ε = 0.075 and 0.1 the ε² law predicts E at 0.05 0.2–3 % too
    high. At τ = 0.55 the rates differ by more than the factor 2 and the limit rests on ε = 0.05
    and 0.075 alone, with no error bar (−1.6 %). At τ = 0.7 a run at ε = 0.035 (144³) brought
    the finest rate to 9.3, within the factor of the others, and the limit rests on four widths
    (+0.1 % ± 0.4 %).
  - *The prolate/oblate crossing* after ε → 0 is at τ = 0.640 ± 0.009, 1.8 % below the published
    0.652. The two branches' energies differ by only ≈ 2 per unit τ there, so the crossing moves
    by 0.005 for each 0.5 % of either limit: the −0.5 % of the prolate limit at τ = 0.65 is most
    of the distance.
  - *The stomatocytes at τ = 0.55 and 0.5.* At τ = 0.55 and ε = 0.075 the cup's neck (0.13 R
    from the axis, 1.7 ε) closes and the run fails; at ε = 0.05 the stomatocyte is +6.0 % off and
    at 0.035 (144³, 6199 s) +2.6 %, so its limit rests on those two widths. At τ = 0.5 the run at
    ε = 0.1 fails (t = 2.2, the tension's grid mode) and the one at 0.075 pinches (two nested
    vesicles); at ε = 0.05 the cup stays open, +6.6 % off, and τ = 0.5 has no ε → 0 value. No
    stomatocyte limit rests on three widths yet.
  - *Tumbling verdicts are provisional.* No bisection step settled or tumbled within its strain
    of 3–5 (only the λ = 5.5 bracket end at ε = 0.2 settled, at 20.3°): near λ_c the relaxation of
    θ slows down, and every verdict comes from the Keller–Skalak B fitted to the second half of
    θ(t) (B = 0.993 and 1.007 on the two sides of the last ε = 0.15 bracket). The widths were also
    run to different strains (5 and 3), so their B come from different windows. The C_κ = 2 runs
    carry an area change of about 1 % per τ_κ from the tension diffusion τ_σ = 1 that keeps them
    stable (docs/physics.md, "Tension regularisation at high C_κ"), and the L = 6 box and
    C_κ = 2 shift λ_c by amounts not separated here. The threshold study of docs/threshold.md
    replaces τ_σ = 1 by the grid damping of σ and runs every λ to a settled angle.
  - *Tension mode at C_κ = 1.* With the paper's τ_σ = 400 the grid-scale tension mode also grows
    at C_κ = 1, later than at C_κ = 2: in the L = 7.5 box at ε = 0.15 the max local stretch rose
    from 0.09 at t = 1 to 41 at t = 2.8 and the run failed at t = 2.92. The C_κ scan runs C_κ = 1
    with τ_σ = 1: θ = 28.4° there (strain 4, still falling by 0.31 °/τ_κ) against 28.0° at
    C_κ = 0.5 and at C_κ = 0.25. The C_κ = 0.25 run reached only a strain of 1 and is still
    rising (+0.74 °/τ_κ). Within these drifts θ does not depend on C_κ between 0.25 and 1,
    as expected for a shape this close to its relaxed one.
  - *Tank-treading at the finest width.* Between ε = 0.15 and 0.1 θ falls by 0.1–1.9°, more at
    lower τ. For τ ≤ 0.9 the finest-width angles lie 1.3–9.5 % above Keller–Skalak and the
    two-width ε → 0 values 3–10 % below it, so the theory lies between them and the remaining gap
    is the extrapolation from two widths, plus the slow drift at τ = 0.8. At τ = 0.95 both are
    2–3 % below.
  - *Inextensibility over the whole run.* The start-up, while σ grows from zero, changes the area
    by −0.29 %, −0.30 %, −0.35 % at ε = 0.15, 0.125, 0.1, and the max local stretch is set by the
    first samples (0.33, 0.63, 0.17). Neither falls with ε over this range. It is a property of
    starting from σ = 0, not of the steady scheme (`tension_warm_start` builds σ before t = 0;
    docs/physics.md, "Area constraint").
