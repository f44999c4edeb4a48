# The tumbling threshold λ_c of a τ = 0.9 vesicle at C_κ = 0.5, as config/threshold.yaml, with the
# grid damping of σ of order 4 (−r(−∇²/Λ)⁴σ) instead of the ∇⁴ of order 2: the same damping of
# σ's grid modes, less of its profile across the shell, and so a smaller stretch of the membrane
# (docs/physics.md, "What sets the membrane's stretch"). Its report is docs/threshold_order4.md.
#
#   snakemake --cores all --configfile config/threshold_order4.yaml
#   snakemake --cores all --configfile config/threshold_order4.yaml threshold_report
#
# The relaxed shapes that seed the shear runs are those of config/threshold.yaml (same
# parameters, same runs). Cost on one core: as config/threshold.yaml (≈ 3, 8 and 45 min per run at
# ε = 0.2, 0.15 and 0.1).

sweeps:
  equilibrium:
    description: The relaxed tau = 0.9 shape at each width, which seeds its shear runs.
    grid:
      reduced_volume: 0.9
      interface_width: [0.2, 0.15, 0.1]
    parameters:
      capillary_number: 0.0
      viscosity_ratio: 1.0
      initial_shape: prolate
      end_time: 6.0
      stop_when_settled: true
      settle_window: 1.0
      output_interval: 0.02
      snapshot_interval: 1.0
    in_sweep_dataset: false

  threshold_c05_order4:
    description: C_kappa = 0.5, tank-treading angles below the threshold, grid damping of order 4.
    grid:
      viscosity_ratio: [3.0, 5.0, 7.0]
      interface_width: [0.2, 0.15, 0.1]
    parameters:
      capillary_number: 0.5
      end_time: 44.0
      stop_when_settled: true
      settle_window: 4.0          # τ_κ: 2 strain units
      output_interval: 0.05
      snapshot_interval: 2.0
      tension_grid_damping_order: 4
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

parameters:
  interface_width: 0.15
  width_to_spacing: 1.2
  box_length: 6.0
  tension_source_weight: profile
  area_relaxation_time: 0.02
  tension_grid_damping: 200.0
  conserve_volume: true

simulate:
  threads: 1

reports:
  threshold: docs/threshold_order4
