# The tumbling threshold λ_c of a τ = 0.9 vesicle at C_κ = 0.5, as config/threshold.yaml, in a
# periodic box of 7.5 R instead of 6 R: what the vesicle's periodic images add to the finite-ε
# shift of λ_c (docs/physics.md, "What the shift is made of"). Its report is docs/threshold_box.md;
# compared width by width with docs/threshold.md, it gives the box's part of λ_c(ε).
#
#   snakemake --cores all --configfile config/threshold_box.yaml
#   snakemake --cores all --configfile config/threshold_box.yaml threshold_report
#
# ε/h = 1.2 as in config/threshold.yaml, so the grids are 45³ (ε = 0.2) and 60³ (ε = 0.15):
# (7.5/6)³ ≈ 2 times the points of the 6 R box. The ε = 0.15 pair (the relaxed shape and λ = 7)
# is the box check of config/threshold.yaml (same parameters, same runs). ε = 0.1 would be 90³,
# about 2.5 h per run on one core, and is not part of this study.
#
# Cost on one core: ≈ 5–7 min per run at ε = 0.2 (18 min for λ = 10, which runs to t = 64
# without a settle stop) and 13–18 min at ε = 0.15.

sweeps:
  equilibrium:
    description: The relaxed tau = 0.9 shape at each width in a box of 7.5 R, which seeds its shear runs.
    grid:
      reduced_volume: 0.9
      interface_width: [0.2, 0.15]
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

  threshold_c05:
    description: C_kappa = 0.5, tank-treading angles below the threshold in a box of 7.5 R.
    grid:
      viscosity_ratio: [3.0, 5.0, 7.0]
      interface_width: [0.2, 0.15]
    parameters: &shear
      capillary_number: 0.5
      end_time: 44.0
      stop_when_settled: true
      settle_window: 4.0          # τ_κ: 2 strain units
      output_interval: 0.05
      snapshot_interval: 2.0
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  threshold_c05_bound:
    description: C_kappa = 0.5 at lambda = 10, strain 32 without a settle stop, in a box of 7.5 R.
    grid:
      viscosity_ratio: 10.0
      interface_width: 0.2
    parameters:
      <<: *shear
      end_time: 64.0
      stop_when_settled: false
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

parameters:
  interface_width: 0.15
  width_to_spacing: 1.2
  box_length: 7.5
  tension_source_weight: profile
  area_relaxation_time: 0.02
  tension_grid_damping: 200.0
  conserve_volume: true

simulate:
  threads: 1

reports:
  threshold: docs/threshold_box
