# The reduced volume held in shear: tank-treading runs at τ = 0.7, 0.8 and 0.95 (ε = 0.1) whose
# measured τ of the φ = 0 surface is compared with the nominal one over the whole run, start-up
# included (docs/physics.md, "Area constraint"; the criterion |τ_meas − τ| < 0.003).
#
#   snakemake --cores all --configfile config/shear_reduced_volume.yaml
#
# Each run starts from the prolate spheroid in the flow (no seed: the start-up, while σ builds
# and the shape relaxes under shear, is the hardest part for the constraints) and runs to a
# strain of 5 (10 τ_κ at C_κ = 0.5), stopping once θ has settled. The membrane is that of the
# regime map (config/phase_diagram.yaml) with the constraints on the φ = 0 surface
# (constraint_surface: level_set, conserve_volume). The largest |τ_meas − τ| of each run is the
# sweep dataset's reduced_volume_deviation (results/sweep.nc).
#
# Cost on one core of the project's 2-core machine (72³ grid): ≈ 10–30 min per run.

sweeps:
  shear:
    description: Tank-treading at C_kappa = 0.5, lambda = 1, from the prolate spheroid.
    grid:
      reduced_volume: [0.7, 0.8, 0.95]
    parameters:
      initial_shape: prolate
      initial_inclination: 0.4
      capillary_number: 0.5
      viscosity_ratio: 1.0
      end_time: 10.0
      stop_when_settled: true
      settle_window: 2.0
      output_interval: 0.02
      snapshot_interval: 1.0

parameters:
  interface_width: 0.1
  width_to_spacing: 1.2
  box_length: 6.0              # the τ = 0.7 spheroid (long axis 2.47 R) with its interface zone
  tension_source_weight: profile
  area_relaxation_time: 0.02
  tension_warm_start: 0.05
  tension_grid_damping: 200.0
  conserve_volume: true
  constraint_surface: level_set

simulate:
  threads: 1
