# Quick, coarse validation (same structure as config/validation.yaml, ~35 minutes on one core):
#   VESICLE_VALIDATION_CONFIG=config/validation_quick.yaml snakemake validate --cores 1
# Two coarse interface widths (ε = 0.25, 0.2 at ε/h = 1.0), short relaxation (0.5 τ_κ) and shear
# (strain 1.5), fewer reduced volumes, and a 2-step bisection of the tumbling threshold. Its numbers
# show whether the pipeline and the trends are right; converged values need the full config.

name: quick
title: Quick coarse validation
description: >-
  Two coarse interface widths (ε = 0.25, 0.2 at ε/h = 1.0); relaxation to 0.5 τ_κ; shear at one
  width to a strain of 1.5; 2-step bisection of the tumbling threshold.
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
    interface_width: 0.25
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
  at ε/h = 1.0 (grids 24³–40³), relaxation to only 0.5 τ_κ, shear at a single width to a strain
  of γt = 1.5, three reduced volumes on the prolate branch and one on the oblate branch, and a
  2-step bisection whose bracket ends are taken from theory instead of being simulated. Most runs
  have not settled by their end time, so their regime is `undetermined` and their values are
  provisional; with two widths this close together and this far from 0 a linear ε → 0 fit
  amplifies the noise by about 6. These numbers test the pipeline and the trends, not the
  converged values.

  The full validation (`config/validation.yaml`, the same target) adds: three widths ε = 0.2,
  0.15, 0.1 at ε/h = 1.2 (the paper's ratio; grids up to ~100³); relaxation to 4 τ_κ; all six
  reduced volumes 0.95–0.6 on both branches; tank-treading at all four τ = 0.95–0.8, at three
  widths, to a strain of 10 with the settle stop; a box scan L = 7.5, 9, 11 and a C_κ scan 0.25,
  1, 2 at τ = 0.9; a 5-step bisection with both bracket ends simulated; the inextensibility case
  at three widths. It needs of the order of a day of one core (λ ≠ 1 costs ~10× per step).
