"""The periodic cubic grid: geometry, coordinates and wavenumbers.

Arrays are indexed (z, y, x) with the vesicle centre at the box centre. Cell centres sit at
x_k = (k − (N − 1)/2) h, so the centre lies between the two middle cells and the grid is symmetric
under x → −x (no half-cell bias of the shapes or of the applied shear about the centre).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["Grid", "fft_friendly_size"]


def fft_friendly_size(minimum: int) -> int:
    """Return the smallest even n ≥ minimum whose prime factors are 2, 3 and 5 only."""
    n = max(int(np.ceil(minimum)), 8)
    while True:
        if n % 2 == 0:
            m = n
            for p in (2, 3, 5):
                while m % p == 0:
                    m //= p
            if m == 1:
                return n
        n += 1


@dataclass(frozen=True)
class Grid:
    """A periodic N³ grid of side ``box_length`` (in R)."""

    points: int
    box_length: float

    def __post_init__(self):
        if int(self.points) != self.points or self.points < 8 or self.points % 2:
            raise ValueError(f"grid_points = {self.points}: must be an even integer >= 8")
        if not self.box_length > 0:
            raise ValueError(f"box_length = {self.box_length}: must be > 0")

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.points, self.points, self.points)

    @property
    def spacing(self) -> float:
        """Grid spacing h in R."""
        return self.box_length / self.points

    @property
    def cell_volume(self) -> float:
        return self.spacing**3

    @cached_property
    def coordinates(self) -> np.ndarray:
        """1-D cell-centre coordinates in R (the same along x, y and z)."""
        n = self.points
        return (np.arange(n) - (n - 1) / 2.0) * self.spacing

    def mesh(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return broadcastable (z, y, x) coordinate arrays of shapes (N,1,1), (1,N,1), (1,1,N)."""
        c = self.coordinates
        return c[:, None, None], c[None, :, None], c[None, None, :]

    @cached_property
    def wavenumbers(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Angular wavenumbers (k_z, k_y, k_x) of the r2c transform, in 1/R (k_x is the half axis)."""
        n, d = self.points, self.spacing
        k_full = 2.0 * np.pi * np.fft.fftfreq(n, d=d)
        k_half = 2.0 * np.pi * np.fft.rfftfreq(n, d=d)
        return k_full, k_full.copy(), k_half

    @property
    def spectral_shape(self) -> tuple[int, int, int]:
        return (self.points, self.points, self.points // 2 + 1)
