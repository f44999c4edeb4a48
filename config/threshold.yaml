# The tumbling threshold λ_c of a τ = 0.9 vesicle at C_κ = 0.5 and 2, at three interface widths
# ε = 0.2, 0.15, 0.1, and its limit ε → 0 (docs/threshold.md: the table, the figure, the fits).
#
#   snakemake --cores all --configfile config/threshold.yaml
#   snakemake --cores all --configfile config/threshold.yaml \
#       threshold_report        # docs/threshold.md and docs/threshold/ from the results
#
# λ_c at each width comes from settled tank-treading angles below the threshold: near λ_c the
# steady angle of Keller–Skalak's theory closes as θ² ∝ (λ_c − λ) (cos 2θ = 1/B with B falling
# linearly through 1), so θ² extrapolated to zero over λ gives λ_c without having to run the
# slow marginal state itself (analysis/threshold.py). The runs use the numerics of the regime
# map (config/phase_diagram.yaml: same parameters, so its ε = 0.15 runs are reused): the tension
# that holds under strong shear, the volume multiplier, ε/h = 1.2 in a box of 6 R (36³, 48³
# and 72³ points for the three widths).
#
# Cost on one core of the project's 2-core machine: ≈ 3 min per run at ε = 0.2, 7–10 min at
# ε = 0.15 and 35–60 min at ε = 0.1 (C_κ = 0.5).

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

  threshold_c05:
    description: C_kappa = 0.5, tank-treading angles below the threshold at three widths.
    grid:
      viscosity_ratio: [3.0, 5.0, 7.0]
      interface_width: [0.2, 0.15, 0.1]
    parameters: &shear
      capillary_number: 0.5
      end_time: 44.0
      stop_when_settled: true
      settle_window: 4.0          # τ_κ: 2 strain units
      output_interval: 0.05
      snapshot_interval: 2.0
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  threshold_c2:
    description: C_kappa = 2, tank-treading angles below the threshold at three widths.
    grid:
      viscosity_ratio: [3.0, 5.0, 7.0]
      interface_width: [0.2, 0.15, 0.1]
    parameters: &c2
      <<: *shear
      capillary_number: 2.0
      end_time: 16.5
      settle_window: 2.5
      output_interval: 0.0125
      snapshot_interval: 0.5
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  threshold_c05_bound:
    description: C_kappa = 0.5 at lambda = 10, strain 32 without a settle stop, the upper bound.
    grid:
      viscosity_ratio: 10.0
      interface_width: [0.2, 0.15]
    parameters:
      <<: *shear
      end_time: 64.0
      stop_when_settled: false    # θ ≈ 0 for 4 τ_κ is the marginal state at ε = 0.15, not a steady angle
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  threshold_c2_bound:
    description: C_kappa = 2 at lambda = 10, strain 33, the upper bound.
    grid:
      viscosity_ratio: 10.0
      interface_width: [0.2, 0.15]
    parameters:
      <<: *c2
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  # Tumbling observed at the finest width, not only bounded: λ = 15, twice that width's λ_c,
  # to a strain of 30 (two half-turns of ≈ 12 strain units after the first passage through 0).
  tumbling_c2_fine:
    description: C_kappa = 2, lambda = 15 at eps = 0.1, strain 30 without a settle stop.
    grid:
      viscosity_ratio: 15.0
      interface_width: 0.1
    parameters:
      <<: *c2
      end_time: 15.0
      stop_when_settled: false
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]

  # What the box adds to the shift: config/threshold_box.yaml, the same study in a box of 7.5 R.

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
