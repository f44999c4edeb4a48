# Quick, coarse validation (same structure as config/validation.yaml, ~35 minutes on one core):
#   VESICLE_VALIDATION_CONFIG=config/validation_quick.yaml snakemake validate --cores 1
# Two coarse interface widths (ε = 0.25, 0.2 at ε/h = 1.0), short relaxation (0.5 τ_κ) and shear
# (strain 1.5), fewer reduced volumes, and a 2-step bisection of the tumbling threshold. Its numbers
# show whether the pipeline and the trends are right; converged values need the full config.

name: quick
title: Quick coarse validation
description: >-
  Two coarse interface widths (ε = 0.25, 0.2 at ε/h = 1.0); relaxation to 0.5 τ_κ; shear to a strain of 1.5; 2-step bisection of the tumbling threshold.
report: docs/validation.md
figures: docs/validation

parameters:
  width_to_spacing: 1.0
  time_integrator: rkc2
  output_interval: 0.01
  snapshot_interval: 0.5
  max_area_drift: 0.25
  max_volume_drift: 0.25

cases:
  sphere:
    interface_width: [0.3, 0.25, 0.2]
    reduced_volume: 1.0
    parameters: {capillary_number: 0.0, initial_shape: sphere, end_time: 0.2}

  equilibrium:
    interface_width: [0.25, 0.2]
    reduced_volume: [0.95, 0.85, 0.7]
    initial_shape: prolate
    tolerance: 0.03
    parameters: {capillary_number: 0.0, end_time: 0.5}
    branch_scan: {initial_shape: oblate, reduced_volume: 0.85, interface_width: [0.25, 0.2]}

  tank_treading:
    interface_width: [0.25, 0.2]
    reduced_volume: [0.95, 0.9, 0.8]
    capillary_number: 0.5
    parameters:
      end_time: 3.0                 # strain 1.5
      output_interval: 0.02
      initial_inclination: 0.4
      stop_when_settled: true
      settle_window: 1.0
      settle_tolerance: 2.0e-3
    box_scan: {reduced_volume: 0.9, box_length: 9.5}
    capillary_scan: {reduced_volume: 0.9, capillary_number: 1.0, end_time: 1.5}

  tumbling:
    interface_width: 0.25
    reduced_volume: 0.9
    capillary_number: 2.0
    bracket: [2.0, 8.0]
    check_bracket: false            # the ends are taken from theory (below 2.14 / above 5.27)
    steps: 2
    decision_fraction: 0.5
    parameters:
      end_time: 0.75                # strain 1.5
      output_interval: 0.01
      initial_inclination: 0.4
      stokes_tolerance: 1.0e-5

  inextensibility:
    interface_width: [0.25, 0.2]
    reduced_volume: 0.9
    capillary_number: 0.5
    parameters: {end_time: 1.0, initial_inclination: 0.4, output_interval: 0.02}

# Shown at the top of the report: what this run is and what the full validation adds.
scope: |
  **This is the quick, coarse validation** (`config/validation_quick.yaml`, sized for about 35
  minutes of one core on the project's shared 2-core machine). Interface widths ε = 0.25 and 0.2
  at ε/h = 1.0 (grids 20³–32³), relaxation to only 0.5 τ_κ, shear to a strain of γt = 1.5 (box
  and C_κ scans at ε = 0.25 only), three reduced volumes on the prolate branch and one on the oblate branch, and a
  2-step bisection whose bracket ends are taken from theory instead of being simulated. Most runs
  have not settled by their end time, so their regime is `undetermined` and their values are
  provisional; with two widths this close together and this far from 0 a linear ε → 0 fit
  amplifies the noise by about 6. These numbers test the pipeline and the trends, not the
  converged values. Measured: 21 runs and the 2-step bisection took 29 minutes of wall time
  with `--cores 1` while other work kept the machine's load at 4–5 (per-run wall times below).

  The full validation (`config/validation.yaml`, the same target) adds: three widths ε = 0.2,
  0.15, 0.1 at ε/h = 1.2 (the paper's ratio; grids up to ~100³); relaxation to 4 τ_κ; all six
  reduced volumes 0.95–0.6 on both branches; tank-treading at all four τ = 0.95–0.8, at three
  widths, to a strain of 10 with the settle stop; a box scan L = 7.5, 9, 11 and a C_κ scan 0.25,
  1, 2 at τ = 0.9; a 5-step bisection with both bracket ends simulated; the inextensibility case
  at three widths. It needs of the order of a day of one core (λ ≠ 1 costs ~10× per step).

# Shown at the end of the report: the reading of this run's numbers (markdown). Written for the
# quick run's results; revise it with the full run.
notes: |
  **What agrees.** The sphere keeps E_b = 8πκ to 0.8 % (ε = 0.2) and its curvature ĉR = −2 to
  2 %, with area and volume drifts of ≤ 0.1 % over 0.2 τ_κ; the error falls fast with h (3 %
  at ε = 0.25, 7 % at ε = 0.3). On the finest quick width (ε = 0.2) the prolate energies are
  within 1.1–2.3 % of the reference for τ = 0.95, 0.85 and 0.7 (inside the 3 % tolerance, but on
  one width, not after ε → 0), and every shape class is right (prolate on the prolate
  branch, oblate on the oblate branch, though still convex at τ = 0.85 where the reference shape
  is a discocyte). Tank-treading at λ = 1 lies inside (0, 45°) and θ falls
  with τ on the finest width; at τ = 0.95 and ε = 0.2 the run settles at θ = 30.5°, 1.7 % below the
  small-deformation value (31.0°) and 5.7 % below Keller–Skalak (32.3°); at τ = 0.9, 27.9°
  against 27.0° (KS), not yet settled. The local stretch and the area drift fall steeply from
  ε = 0.25 to ε = 0.2 (area drift under shear 4.6 → 0.8 % per τ_κ, max stretch 0.26 → 0.14).

  **What does not, and why.**
  - *The ε → 0 extrapolation fails the 3 % criterion* for every prolate τ (+11 % to +61 %):
    between ε = 0.25 and 0.2 the energies still change by 4–19 %, so these widths are far from
    the asymptotic regime, and a straight line through two such points (noise amplification ≈ 6)
    overshoots. At ε = 0.25 with ε/h = 1.0 the interface is about two cells wide and the
    diffuse energy misses curvature at the tips and rims (oblate τ = 0.85 gives E_b < 8πκ at
    ε = 0.25, impossible for a closed surface). The full config (ε = 0.2, 0.15, 0.1 at
    ε/h = 1.2) is needed for this criterion; the quick run neither passes nor refutes it.
  - *Area and volume are not conserved at the coarse width.* At rest the φ = 0 surface loses up to
    10 % of area and volume in 0.5 τ_κ at ε = 0.25 (τ = 0.7, oblate), 1–3.5 % at ε = 0.2;
    the sphere loses almost nothing, so the loss is driven by curvature (the phase-field
    relaxation smooths sharp tips of an under-resolved interface). Under shear the loss grows
    to ≈ 5 %/τ_κ at ε = 0.25, the measured reduced volume rises (0.89 → 0.93 at τ = 0.9), and
    four shear runs failed after 1.2–2.9 τ_κ (volume or area drift beyond 25 %, or φ leaving
    [−1.5, 1.5]): τ = 0.9, τ = 0.8 and the C_κ = 1 scan at ε = 0.25, and τ = 0.8 at ε = 0.2. Their θ (in the tables, marked
    failed) belongs to a rounder vesicle than the nominal τ: at τ = 0.8 the 24.7° is 25 % above
    Keller–Skalak. A larger tension stiffness does not help (T = 5000 instead of 500 failed
    sooner in a trial run); a finer interface does (case 5).
  - *Short runs.* Relaxation to 0.5 τ_κ leaves every equilibrium run `undetermined` (still
    relaxing), and a strain of 1.5 is short of the 5–10 that θ needs to settle from its initial
    23°; the box (L = 9.5 vs 7.5: +2.9°) and C_κ (1 vs 0.5: +4.4°) scans compare unsettled and
    partly failed runs and measure nothing yet.
  - *Tumbling threshold.* Both bisection steps (λ = 5 and 6.5 at C_κ = 2, ε = 0.25) were still
    tank-treading after a strain of 1.5 (θ slowly rising, fitted Keller–Skalak B = 1.7 and 1.5),
    so λ_c ∈ [6.5, 8] — above Keller–Skalak (5.27) and far above the small-deformation value
    (2.14, outside its range of validity at τ = 0.9). The verdicts are provisional: the runs are
    short, start close to the tank-treading angle, and lose ≈ 5 % of their volume (τ rises
    towards 0.9+, and λ_c grows with τ: 6.95 at τ = 0.95 in Keller–Skalak). The upper bracket
    end 8 was assumed, not simulated.

  **For the full run:** ε/h = 1.2 and ε down to 0.1; relaxation to ≥ 4 τ_κ; shear to a strain of
  10; both bracket ends simulated. Watch the area drift (case 5): if it stays above ~1 %/τ_κ under
  shear at ε = 0.15, θ(τ) and λ_c need a fix in the solver (e.g. volume/area control) before they
  can be validated.
