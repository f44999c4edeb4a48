# A tiny real sweep for the end-to-end test: 4 simulations on a 20³ grid, ~30 time steps each.
# Physically meaningless resolution (ε = 0.3 R, h = 0.375 R); it exercises every rule, seeding,
# both kinds of failed point, and a sweep dataset of exactly its runs (not every combination of
# the four axes simulated: the grid view has holes).
sweeps:
  equilibrium:
    grid:
      reduced_volume: [0.9]
    parameters:
      capillary_number: 0.0
  shear:
    grid:
      reduced_volume: [0.9]
      viscosity_ratio: [1.0]
    parameters:
      capillary_number: 0.5
    seed_from: equilibrium
  # Fails on purpose: an area-drift limit no run can meet. The solver writes a run file with
  # status = failed and exits non-zero.
  fragile:
    grid:
      reduced_volume: [0.95]
    parameters:
      capillary_number: 0.0
      viscosity_ratio: 2.0
      max_area_drift: 1.0e-12
  # Seeded from a failed run: the solver refuses the seed and writes no run file at all.
  after_fragile:
    grid:
      reduced_volume: [0.95]
    parameters:
      capillary_number: 0.5
      viscosity_ratio: 2.0
    seed_from: fragile

parameters:
  grid_points: 20
  interface_width: 0.3
  width_to_spacing: 0.8
  end_time: 0.06
  output_interval: 0.0025
  snapshot_interval: 0.06
  fftw_planning: estimate

simulate:
  threads: 1
