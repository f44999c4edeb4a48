"""Analysis of vesicle runs and sweeps: inclination, regimes, shape catalog, extrapolation, figures."""
