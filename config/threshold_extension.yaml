# The tumbling threshold λ_c of a τ = 0.9 vesicle at C_κ = 0.5 and 2, as config/threshold.yaml,
# with the tension source read at each level set's foot point on φ = 0
# (tension_source_extension: normal):
# every level set of the shell is driven by the membrane's own stretch instead of its own, which
# holds the membrane about ten times tighter at C_κ = 0.5 (docs/physics.md, "Tension
# regularisation at high C_κ"). Its report is docs/threshold_extension.md.
#
#   snakemake --cores all --configfile config/threshold_extension.yaml
#   snakemake --cores all --configfile config/threshold_extension.yaml threshold_report
#
# The relaxed shapes that seed the shear runs are those of config/threshold.yaml (same
# parameters, same runs). Cost on one core: about that of config/threshold.yaml (≈ 3, 8 and 45 min
# per run at ε = 0.2, 0.15 and 0.1).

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

  threshold_c05_extension:
    description: C_kappa = 0.5, tank-treading angles below the threshold, the source at the foot points.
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
      tension_source_extension: normal
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  threshold_c2_extension:
    # alone the foot-point source is slowly unstable at C_κ = 2; relaxing σ along the normals at
    # γ τ_n = 0.1 holds it (docs/physics.md, "Tension regularisation at high C_κ")
    description: C_kappa = 2, tank-treading angles below the threshold, the source at the foot points.
    grid:
      viscosity_ratio: [3.0, 5.0, 7.0]
      interface_width: [0.2, 0.15, 0.1]
    parameters:
      capillary_number: 2.0
      end_time: 16.5
      stop_when_settled: true
      settle_window: 2.5
      output_interval: 0.0125
      snapshot_interval: 0.5
      tension_source_extension: normal
      tension_normal_relaxation_time: 0.05
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  threshold_c05_extension_bound:
    # strain 50: at ε = 0.15 a half-turn takes ≈ 32 τ_κ (16 strain units), so the second half of
    # the run, which the classifier reads, holds a complete one (docs/physics.md)
    description: C_kappa = 0.5 at lambda = 10, strain 50 without a settle stop, the upper bound.
    grid:
      viscosity_ratio: 10.0
      interface_width: 0.15
    parameters: &bound_c05
      capillary_number: 0.5
      end_time: 100.0
      stop_when_settled: false    # as config/threshold.yaml: θ ≈ 0 for 4 τ_κ can be a marginal state
      output_interval: 0.05
      snapshot_interval: 2.0
      tension_source_extension: normal
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  threshold_c05_extension_bound_wide:
    # strain 100: at ε = 0.2 θ swings between +23° and −27° with a period of ≈ 47 τ_κ while the
    # long semi-axis breathes (docs/physics.md); the classifier wants two periods in the second half
    description: C_kappa = 0.5 at lambda = 10 and eps = 0.2, strain 100 without a settle stop.
    grid:
      viscosity_ratio: 10.0
      interface_width: 0.2
    parameters:
      <<: *bound_c05
      end_time: 200.0
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  threshold_c2_extension_bound:
    description: C_kappa = 2 at lambda = 10 and eps = 0.2, strain 50 without a settle stop, the upper bound.
    grid:
      viscosity_ratio: 10.0
      interface_width: 0.2
    parameters: &bound_c2
      capillary_number: 2.0
      end_time: 25.0
      stop_when_settled: false
      output_interval: 0.0125
      snapshot_interval: 0.5
      tension_source_extension: normal
      tension_normal_relaxation_time: 0.05
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  threshold_c2_extension_bound_narrow:
    # strain 80: at ε = 0.15 θ swings by ±13.5° with a period of ≈ 8.9 τ_κ while the long
    # semi-axis breathes (docs/physics.md); the classifier wants two periods in the second half
    description: C_kappa = 2 at lambda = 10 and eps = 0.15, strain 80 without a settle stop.
    grid:
      viscosity_ratio: 10.0
      interface_width: 0.15
    parameters:
      <<: *bound_c2
      end_time: 40.0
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
  threshold: docs/threshold_extension
