# Does the tension hold? τ = 0.9 at ε = 0.15 under shear, λ = 1 and 5, C_κ = 0.5 … 10, each to a
# strain of 20 without a settle stop, with the regime map's numerics (config/phase_diagram.yaml)
# and the membrane's tension carried off φ = 0: the source read at the foot points
# (tension_source_extension: normal) and σ of every level set relaxed towards σ at its foot
# point in τ_e = 0.02/γ (tension_extension_strain; docs/physics.md, "Extending the membrane's
# tension off φ = 0"). One setting for every C_κ: no per-run tuning. The sweeps *_faster run
# every point again at τ_e = 0.005/γ, which held the membrane less tight wherever both ran (as
# tight at C_κ = 10, λ = 5) and drifts at C_κ = 10, λ = 1; they stay out of the sweep dataset.
# The sweeps *_spectral run every point with the source's stretch taken from the exact gradient of
# the flow (tension_stretch_gradient: spectral; docs/physics.md, "The stretch that the stencil
# does not see"), also out of the sweep dataset.
#
#   snakemake --cores all --configfile config/tension_extension.yaml
#   snakemake --cores all --configfile config/tension_extension.yaml tension_report
#
# The report (docs/tension_extension.md) gives, over the second half of each run, the area drift
# per unit strain, the largest stretch |∇_s·v| on φ = 0 over γ and the range of τ_meas.
# The relaxed shape that seeds the runs is that of config/phase_diagram.yaml (same run).
# Cost on one core (48³): ≈ 0.3 min per strain unit at λ = 1, C_κ ≤ 2; ≈ 0.6 min at C_κ = 10,
# two to three times that at λ = 5.

sweeps:
  equilibrium:
    description: The relaxed tau = 0.9 shape that seeds every shear run.
    grid:
      reduced_volume: 0.9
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

  hold_c05:
    description: C_kappa = 0.5 to strain 20.
    grid: &viscosity_ratios
      viscosity_ratio: [1.0, 5.0]
    parameters: &hold
      capillary_number: 0.5
      end_time: 40.0
      stop_when_settled: false
      output_interval: 0.05
      snapshot_interval: 2.0
      tension_source_extension: normal
      tension_extension_strain: 0.02
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  hold_c1:
    description: C_kappa = 1 to strain 20.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 1.0
      end_time: 20.0
      output_interval: 0.025
      snapshot_interval: 1.0
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  hold_c2:
    description: C_kappa = 2 to strain 20.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 2.0
      end_time: 10.0
      output_interval: 0.0125
      snapshot_interval: 0.5
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  hold_c5:
    description: C_kappa = 5 to strain 20.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 5.0
      end_time: 4.0
      output_interval: 0.005
      snapshot_interval: 0.2
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  hold_c10:
    description: C_kappa = 10 to strain 20.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 10.0
      end_time: 2.0
      output_interval: 0.0025
      snapshot_interval: 0.1
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  hold_c10_faster:
    # at C_κ = 10, λ = 1 γ τ_e = 0.005 drifts from a stretch of 0.05 γ at strain 6 to 0.26 γ at
    # strain 15–20, where γ τ_e = 0.02 holds 0.10 γ steadily (docs/physics.md)
    description: C_kappa = 10 to strain 20 with the extension at gamma tau_e = 0.005.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 10.0
      end_time: 2.0
      output_interval: 0.0025
      snapshot_interval: 0.1
      tension_extension_strain: 0.005
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    in_sweep_dataset: false     # the points of hold_c10

  hold_c05_faster:
    description: C_kappa = 0.5 to strain 20 with the extension at gamma tau_e = 0.005.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      tension_extension_strain: 0.005
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    in_sweep_dataset: false     # the points of hold_c05

  hold_c1_faster:
    description: C_kappa = 1 to strain 20 with the extension at gamma tau_e = 0.005.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 1.0
      end_time: 20.0
      output_interval: 0.025
      snapshot_interval: 1.0
      tension_extension_strain: 0.005
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    in_sweep_dataset: false     # the points of hold_c1

  hold_c2_faster:
    description: C_kappa = 2 to strain 20 with the extension at gamma tau_e = 0.005.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 2.0
      end_time: 10.0
      output_interval: 0.0125
      snapshot_interval: 0.5
      tension_extension_strain: 0.005
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    in_sweep_dataset: false     # the points of hold_c2

  hold_c5_faster:
    description: C_kappa = 5 to strain 20 with the extension at gamma tau_e = 0.005.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 5.0
      end_time: 4.0
      output_interval: 0.005
      snapshot_interval: 0.2
      tension_extension_strain: 0.005
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    in_sweep_dataset: false     # the points of hold_c5

  hold_c05_spectral:
    description: C_kappa = 0.5 to strain 20, the source's stretch from the flow's exact gradient.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 0.5
      end_time: 40.0
      output_interval: 0.05
      snapshot_interval: 2.0
      tension_stretch_gradient: spectral
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    in_sweep_dataset: false     # the points of hold_c05

  hold_c1_spectral:
    description: C_kappa = 1 to strain 20, the source's stretch from the flow's exact gradient.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 1.0
      end_time: 20.0
      output_interval: 0.025
      snapshot_interval: 1.0
      tension_stretch_gradient: spectral
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    in_sweep_dataset: false     # the points of hold_c1

  hold_c2_spectral:
    description: C_kappa = 2 to strain 20, the source's stretch from the flow's exact gradient.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 2.0
      end_time: 10.0
      output_interval: 0.0125
      snapshot_interval: 0.5
      tension_stretch_gradient: spectral
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    in_sweep_dataset: false     # the points of hold_c2

  hold_c5_spectral:
    description: C_kappa = 5 to strain 20, the source's stretch from the flow's exact gradient.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 5.0
      end_time: 4.0
      output_interval: 0.005
      snapshot_interval: 0.2
      tension_stretch_gradient: spectral
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    in_sweep_dataset: false     # the points of hold_c5

  hold_c10_spectral:
    description: C_kappa = 10 to strain 20, the source's stretch from the flow's exact gradient.
    grid: *viscosity_ratios
    parameters:
      <<: *hold
      capillary_number: 10.0
      end_time: 2.0
      output_interval: 0.0025
      snapshot_interval: 0.1
      tension_stretch_gradient: spectral
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    in_sweep_dataset: false     # the points of hold_c10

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
  tension: docs/tension_extension
