# A 2 x 2 x 2 x 2 grid over the four sweep axes, for dry runs (16 simulations).
sweeps:
  grid:
    description: Every axis with two values.
    grid:
      reduced_volume: [0.8, 0.9]
      capillary_number: [0.0, 1.0]
      viscosity_ratio: {start: 1, stop: 5, num: 2}
      interface_width: [0.1, 0.2]
    parameters:
      end_time: 0.5
