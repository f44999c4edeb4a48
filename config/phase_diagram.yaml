# The regime map of a τ = 0.9 vesicle in simple shear: viscosity ratio λ × capillary number C_κ
# at interface width ε = 0.15 (docs/phase_diagram.md: the figure, the table and what ran).
#
#   snakemake --cores all --configfile config/phase_diagram.yaml
#   snakemake --cores all --configfile config/phase_diagram.yaml \
#       phase_diagram_report     # docs/phase_diagram.md and docs/phase_diagram/ from the results
#
# Every shear run starts from the relaxed τ = 0.9 shape (seed_from) and runs to a strain γt of
# about 33 (one sweep per C_κ; 22 below the threshold at C_κ = 0.5), long enough for two
# half-turns of a tumbler (≈ 12 strain units each near the threshold), stopping early once θ has
# settled (tank-treading): θ within settle_tolerance (1e-3 rad) over settle_window, 5 strain units
# (2 at C_κ = 0.5 below the threshold; no settle stop at C_κ = 0.5 from λ = 10 up). Shorter windows
# stopped the λ = 10 runs at θ ≈ 0 after 2.8 τ_κ (C_κ = 2) and 5.6 τ_κ (C_κ = 0.5), where a
# marginal or swinging state cannot yet be told from tank-treading. λ = 12.5 at C_κ ≥ 1 sits
# between the marginal λ = 10 and the tumbling λ = 15, where swinging is looked for.
# The membrane uses the tension of docs/physics.md that holds under strong shear and keeps the
# reduced volume: the source weighted like the force ("Tension source weight"), the area
# constraint ("Area constraint") and the grid damping of σ ("Tension regularisation at high
# C_κ"); the volume multiplier (conserve_volume) keeps the volume, which otherwise grows by
# ≈ 0.1 % per strain unit in these long runs (docs/phase_diagram.md).
#
# Cost on one core of the project's 2-core machine (48³ grid): a λ = 1 run ≈ 0.7 s per strain
# unit at C_κ = 2, a λ ≥ 5 run 20–30 s per τ_κ at C_κ = 0.5 and ≈ 2.3 min per τ_κ at C_κ = 5.
# The whole map took 8.6 core-hours (the sum of the wall times in docs/phase_diagram.md, two or
# three runs side by side on the 2-core machine, 2026-12-16/17).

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

  shear_c05:
    description: C_kappa = 0.5, strain 22, below the threshold.
    grid:
      viscosity_ratio: [1.0, 3.0, 5.0, 7.0]
    parameters: &shear
      capillary_number: 0.5
      end_time: 44.0
      stop_when_settled: true
      settle_window: 4.0          # τ_κ: 2 strain units
      output_interval: 0.05
      snapshot_interval: 2.0
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  shear_c05_threshold:
    description: C_kappa = 0.5, strain 32, near and beyond the threshold (no settle stop).
    grid:
      viscosity_ratio: [10.0, 15.0]
    parameters:
      <<: *shear
      end_time: 64.0
      stop_when_settled: false    # θ ≈ 0 for 4 τ_κ is the marginal state at λ = 10, not a steady angle
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  shear_c1:
    description: C_kappa = 1, strain 33.
    grid: &viscosity_ratios
      viscosity_ratio: [1.0, 3.0, 5.0, 7.0, 10.0, 12.5, 15.0]
    parameters:
      <<: *shear
      capillary_number: 1.0
      end_time: 33.0
      settle_window: 5.0          # 5 strain units
      output_interval: 0.025
      snapshot_interval: 1.0
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  shear_c2:
    description: C_kappa = 2, strain 33.
    grid: *viscosity_ratios
    parameters:
      <<: *shear
      capillary_number: 2.0
      end_time: 16.5
      settle_window: 2.5
      output_interval: 0.0125
      snapshot_interval: 0.5
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  shear_c5:
    description: C_kappa = 5, strain 33.
    grid:
      viscosity_ratio: [1.0, 3.0, 5.0, 7.0, 10.0, 15.0]
    parameters:
      <<: *shear
      capillary_number: 5.0
      end_time: 6.6
      settle_window: 1.0
      output_interval: 0.005
      snapshot_interval: 0.2
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  shear_c5_swinging:
    description: C_kappa = 5 at lambda = 11, strain 132, where theta swings.
    grid:
      viscosity_ratio: 11.0
    parameters: &c5_swinging
      <<: *shear
      capillary_number: 5.0
      end_time: 26.4              # six swings: three to settle into the swinging, three to classify
      settle_window: 1.0          # as shear_c5: a swinging θ never settles, so it runs to the end
      output_interval: 0.005
      snapshot_interval: 0.2
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  shear_c5_beyond:
    description: C_kappa = 5 at lambda = 12.5, strain 66, two swings before it tumbles.
    grid:
      viscosity_ratio: 12.5
    parameters:
      <<: *c5_swinging
      end_time: 13.2
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  shear_c10:
    # the membrane stretches in bursts here (up to 0.6 γ on φ = 0; docs/physics.md, "Tension
    # regularisation at high C_κ"): the verdicts at C_κ = 10 are not yet to be trusted
    description: C_kappa = 10 at lambda = 1 and 5, strain 33 (the tension under the strongest shear).
    grid:
      viscosity_ratio: [1.0, 5.0]
    parameters: &c10
      <<: *shear
      capillary_number: 10.0
      end_time: 3.3
      settle_window: 0.5          # 5 strain units
      output_interval: 0.0025
      snapshot_interval: 0.1
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  shear_c10_swinging:
    description: C_kappa = 10 at lambda = 12.5, strain 66, where theta swings.
    grid:
      viscosity_ratio: 12.5
    parameters:
      <<: *c10
      end_time: 6.6
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

parameters:
  interface_width: 0.15
  width_to_spacing: 1.2
  box_length: 6.0              # holds the long axis (≈ 1.7 R) turned in any direction
  tension_source_weight: profile
  area_relaxation_time: 0.02
  tension_grid_damping: 200.0
  conserve_volume: true

simulate:
  threads: 1
