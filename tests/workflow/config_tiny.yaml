# A tiny real sweep for the end-to-end test: 4 simulations on a 20³ grid, 25 time steps each.
# Physically meaningless resolution (ε = 0.3 R, h = 0.375 R); it exercises every rule, seeding,
# and a sweep dataset with holes (the four axes as dims, not every combination simulated).
sweeps:
  equilibrium:
    grid:
      reduced_volume: [0.9, 0.95]
    parameters:
      capillary_number: 0.0
  shear:
    grid:
      reduced_volume: [0.9]
      viscosity_ratio: [1.0, 4.0]
    parameters:
      capillary_number: 0.5
    seed_from: equilibrium

parameters:
  grid_points: 20
  interface_width: 0.3
  width_to_spacing: 0.8
  end_time: 0.05
  output_interval: 0.01
  snapshot_interval: 0.05
  fftw_planning: estimate

simulate:
  threads: 1
