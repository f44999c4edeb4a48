"""The stretch ∇_s·u = (1 − n̂n̂):∇u of a flow with the exact gradient of its Fourier series.

The model's ∇_s·u (:func:`vesiclecore.geometry.projected_divergence`) differentiates u with the
isotropic stencil of Appendix C, which sees a mode of wavenumber q at ≈ 1 − (qh)²/6 of its size
and a grid-scale mode hardly at all. The Stokes flow is a Fourier series, so its gradient is
known exactly: with the strain rate E = (∇u + ∇uᵀ)/2, whose six components are

    Ê_ab = i (k_b û_a + k_a û_b) / 2        (three r2c and six c2r transforms),

∇_s·u = tr E − n̂·E·n̂. The Nyquist modes, whose derivative is not real, are left out.
``tension_stretch_gradient: spectral`` makes this the stretch that drives σ (docs/physics.md,
"The stretch that the stencil does not see"); :func:`vesiclecore.diagnostics.spectral_surface_divergence`
uses it to measure any run's state.
"""

from __future__ import annotations

import numpy as np
import pyfftw

from vesiclecore.fftw import make_plans
from vesiclecore.grid import Grid

__all__ = ["SpectralStretch"]

#: the strain components (a, b), a ≤ b, in the order of the two batches of three c2r transforms
_DIAGONAL = ((0, 0), (1, 1), (2, 2))
_OFF_DIAGONAL = ((0, 1), (0, 2), (1, 2))


class SpectralStretch:
    """(1 − n̂n̂):∇u on one grid, with pyFFTW plans and buffers of its own (units: 1/τ_κ)."""

    def __init__(self, grid: Grid, threads: int = 1, planning: str = "measure"):
        shape, spectral_shape = grid.shape, grid.spectral_shape
        self._velocity = pyfftw.empty_aligned((3,) + shape, dtype="float64")
        self._spectrum = pyfftw.empty_aligned((3,) + spectral_shape, dtype="complex128")
        self._strain_spectrum = pyfftw.empty_aligned((3,) + spectral_shape, dtype="complex128")
        self._strain = pyfftw.empty_aligned((3,) + shape, dtype="float64")
        # the solver's plan factory pairs each r2c with a c2r on the same spectrum: the forward
        # plans of the first pair and the backward plans of the second are the ones used
        self._forward, _unused, _ = make_plans(self._velocity, self._spectrum, self._strain,
                                               threads=threads, planning=planning)
        _unused, self._backward, _ = make_plans(self._velocity, self._strain_spectrum,
                                                self._strain, threads=threads, planning=planning)
        k_z, k_y, k_x = (k.copy() for k in grid.wavenumbers)
        nyquist = grid.points // 2
        k_z[nyquist] = k_y[nyquist] = k_x[nyquist] = 0.0  # the half axis ends at its Nyquist mode
        self._wavevector = (k_x[None, None, :], k_y[None, :, None], k_z[:, None, None])  # (x, y, z)
        self._factor = 0.5j / float(grid.points) ** 3  # E's ½ i and the c2r's normalisation

    def fill(self, velocity: np.ndarray, normal: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Write (1 − n̂n̂):∇u into ``out`` and return it; ``velocity`` and ``normal`` are
        (3, z, y, x) with components (x, y, z). The imposed shear is not included."""
        self._velocity[...] = velocity
        for plan in self._forward:
            plan.execute()
        out[...] = 0.0
        for batch in (_DIAGONAL, _OFF_DIAGONAL):
            for slot, (a, b) in enumerate(batch):
                np.multiply(self._wavevector[b], self._spectrum[a], out=self._strain_spectrum[slot])
                self._strain_spectrum[slot] += self._wavevector[a] * self._spectrum[b]
                self._strain_spectrum[slot] *= self._factor
            for plan in self._backward:
                plan.execute()  # c2r: strain_spectrum[slot] → strain[slot]
            for slot, (a, b) in enumerate(batch):
                weight = normal[a] * normal[b] * (1.0 if a == b else 2.0)
                if a == b:
                    out += self._strain[slot] * (1.0 - weight)  # tr E − n_a² E_aa
                else:
                    out -= self._strain[slot] * weight
        return out
