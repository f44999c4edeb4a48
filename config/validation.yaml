# Full validation of the solver against the reference values of the literature
# (docs/validation.md; reference values: analysis/data/equilibrium_shapes_c0.csv and
# analysis.theory, from the project's literature notes). Not a sweep config: it is read by
# workflow/rules/validate.smk only, and selected with the environment variable
# VESICLE_VALIDATION_CONFIG (default: this file).
#
#   snakemake validate --cores 1                                   # this config: 1–2 days of CPU
#   VESICLE_VALIDATION_CONFIG=config/validation_quick.yaml snakemake validate --cores 1
#   VESICLE_VALIDATION_CONFIG=config/validation_medium.yaml snakemake validate --cores 2   # ~1 h
#
# Every case runs at several interface widths ε with the grid spacing h = ε / width_to_spacing,
# and the report extrapolates to ε → 0 (analysis.extrapolation.fit_sharp_interface_limit).
# Keys of a case: the axes reduced_volume, capillary_number, viscosity_ratio, interface_width,
# box_length, initial_shape (each a number, a list or {start, stop, num[, spacing]}; the case's
# runs are their product) and `parameters` (fixed solver parameters, docs/interfaces.md).

name: full                          # results/validation/<name>/ holds the runs
title: Full validation
description: >-
  Three interface widths per case (ε = 0.2, 0.15, 0.1 at ε/h = 1.2), the equilibrium shapes from
  the complete shape catalog (every branch at ε = 0.15-0.05), shear to a strain of 10 in
  L = 7.5 boxes, and a 4-step bisection of the tumbling threshold at two widths (ε = 0.2, 0.15).
report: docs/validation.md          # the generated report
figures: docs/validation            # its figures (PNG), linked from the report

# Solver parameters shared by all cases (a case's `parameters` and axes override them).
parameters:
  width_to_spacing: 1.2             # ε/h, the paper's ratio
  time_integrator: rkc2
  output_interval: 0.02             # τ_κ between time-series samples
  snapshot_interval: 1.0            # τ_κ between φ snapshots (the final state is always kept)
  max_area_drift: 0.25              # let drifting runs finish: case 5 reports the drift
  max_volume_drift: 0.25

cases:
  # 1. A sphere at rest: E_b = 8πκ, curvature −2/R, no force, area and volume kept.
  sphere:
    interface_width: [0.2, 0.15, 0.1]
    reduced_volume: 1.0
    parameters: {capillary_number: 0.0, initial_shape: sphere, end_time: 1.0}

  # 2. Equilibrium shapes without flow: read from the complete shape catalog
  #    (`snakemake --configfile config/catalog.yaml results/catalog` beforehand): every branch
  #    (prolate, convex oblate, discocyte, stomatocyte) at ε = 0.15-0.05, E_b/(8πκ) after
  #    ε → 0 against the reference table, the branch crossings; the prolate and oblate branches
  #    (τ 0.6-0.95) must be within `tolerance`. No runs of its own.
  equilibrium:
    catalog: results/catalog
    tolerance: 0.01

  # 3. Tank-treading at λ = 1: θ(τ) at C_κ = 0.5, in (0, 45°), falling as τ falls; plus the
  #    dependence on the box size and on C_κ at τ = 0.9 (at the widest interface width).
  tank_treading:
    interface_width: [0.2, 0.15, 0.1]
    reduced_volume: [0.95, 0.9, 0.85, 0.8]
    capillary_number: 0.5
    box_length: 7.5                 # the default boxes (4.5–6 R) keep θ falling (images)
    parameters:
      end_time: 20.0                # strain γ t = 10
      initial_inclination: 0.4
      stop_when_settled: true
      settle_window: 1.0
      settle_tolerance: 2.0e-3
    box_scan: {reduced_volume: 0.9, box_length: [6.0, 9.0, 11.0]}
    # From C_κ = 1 on, runs beyond a strain of ≈ 1.5 need the stronger tension diffusion
    # (docs/physics.md, "Tension regularisation at high C_κ")
    capillary_scan:
      - {reduced_volume: 0.9, capillary_number: 0.25, end_time: 20.0}
      - {reduced_volume: 0.9, capillary_number: [1.0, 2.0], end_time: 10.0,
         tension_diffusion_time: 1.0}

  # 4. Tumbling threshold at τ = 0.9: bisection in λ (each step one run; the bracket halves
  #    around the boundary). Theory: small-deformation 2.14, Keller-Skalak 5.27.
  tumbling:
    # two widths: λ_c falls from ≈ 17 (ε = 0.2) to ≈ 12.4 (ε = 0.15) in the medium validation
    # (ε/h = 1.0), docs/validation.md; the brackets hold those values with room for ε/h = 1.2
    interface_width: [0.2, 0.15]
    reduced_volume: 0.9
    capillary_number: 2.0
    bracket: [12.0, 22.0]           # [λ tank-treading, λ beyond]; check_bracket runs the ends
    check_bracket: true
    max_expansions: 2               # a bracket that misses λ_c is widened (× expansion_factor)
    expansion_factor: 2.0
    steps: 4
    width_overrides:
      0.15: {bracket: [9.0, 16.0]}
    decision_fraction: 0.5          # the last half of θ(t) decides an unsettled run
    parameters:
      end_time: 5.0                 # strain 10
      initial_inclination: 0.4
      stokes_tolerance: 1.0e-5
      # At C_κ = 2 the paper's weak tension diffusion (τ_σ = 400) lets a grid-scale tension
      # mode grow from the outer gate layers (docs/physics.md, "Tension regularisation at
      # high C_κ"); τ_σ = 1 (D_σ = 1 R²/τ_κ) keeps it damped.
      tension_diffusion_time: 1.0
      stop_when_settled: true
      settle_window: 1.0
      settle_tolerance: 2.0e-3

  # 5. Local inextensibility under shear: max local stretch and area drift versus ε.
  inextensibility:
    interface_width: [0.2, 0.15, 0.1]
    reduced_volume: 0.9
    capillary_number: 0.5
    parameters: {end_time: 4.0, initial_inclination: 0.4}
