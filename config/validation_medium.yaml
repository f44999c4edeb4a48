# Medium validation (same structure as config/validation.yaml), sized for about an hour of the
# project's 2-core machine:
#   VESICLE_VALIDATION_CONFIG=config/validation_medium.yaml snakemake validate --cores 2
# Three interface widths ε = 0.15, 0.125, 0.1 at ε/h = 1.0 (grids 32³–64³), relaxation to 2 τ_κ,
# shear with the settle stop (strain ≤ 3), all six reduced volumes on both branches, and a
# 4-step bisection of the tumbling threshold at ε = 0.2.

name: medium
title: Medium validation
description: >-
  Three interface widths (ε = 0.15, 0.125, 0.1 at ε/h = 1.0); relaxation to 2 τ_κ; shear with the
  settle stop up to a strain of 3; a 4-step bisection of the tumbling threshold at ε = 0.2.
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
      end_time: 6.0                 # strain 3
      initial_inclination: 0.4
      stop_when_settled: true
      settle_window: 0.5
      settle_tolerance: 1.0e-3
    box_scan: {reduced_volume: 0.9, interface_width: 0.15, box_length: [6.0, 7.5]}
    capillary_scan: {reduced_volume: 0.9, interface_width: 0.15, capillary_number: [0.25, 1.0],
                     end_time: 6.0}

  tumbling:
    interface_width: 0.2
    reduced_volume: 0.9
    capillary_number: 2.0
    bracket: [2.0, 9.0]
    check_bracket: false            # the ends are taken from theory (below 2.14 / above 5.27)
    steps: 4
    decision_fraction: 0.5
    parameters:
      end_time: 2.5                 # strain 5
      output_interval: 0.01
      initial_inclination: 0.4
      stokes_tolerance: 1.0e-5
      stop_when_settled: true
      settle_window: 0.5
      settle_tolerance: 1.0e-3

  inextensibility:
    interface_width: [0.15, 0.125, 0.1]
    reduced_volume: 0.9
    capillary_number: 0.5
    parameters: {end_time: 1.5, initial_inclination: 0.4}

scope: |
  To be written from the run.

notes: |
  To be written from the run.
