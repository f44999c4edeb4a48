"""Fixtures for the solver tests: small grids and analytic shapes."""

import numpy as np
import pytest

from vesiclecore.grid import Grid


def sphere_phase_field(grid: Grid, radius: float, width: float) -> np.ndarray:
    """φ = tanh((r − R)/(√2 ε)) for a sphere at the box centre."""
    z, y, x = grid.mesh()
    r = np.sqrt(x**2 + y**2 + z**2)
    return np.tanh((r - radius) / (np.sqrt(2.0) * width))


@pytest.fixture
def rng():
    return np.random.default_rng(20261215)
