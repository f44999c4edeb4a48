"""Classical fourth-order Runge–Kutta for the state (φ, σ), as in Appendix C of the paper.

The flow is slaved to the state (quasi-static Stokes), so the velocity is recomputed at every stage
inside the rate evaluation. The stepper owns all its scratch arrays; the linear combinations are
fused Numba kernels (one pass over both fields per stage). The rate at the start of a step can be
computed ahead (``prepare``) for diagnostics and is then reused as the first stage.
"""

from __future__ import annotations

import numba
import numpy as np

from vesiclecore._runtime import jit_parallel
from vesiclecore.model import VesicleModel

__all__ = ["RK4Stepper"]


@jit_parallel
def _stage(y0_a, y0_b, k_a, k_b, c, acc_a, acc_b, w, stage_a, stage_b, first):
    """acc (+)= w k; stage = y0 + c k (both fields, one pass)."""
    flat = y0_a.size
    ya, yb = y0_a.reshape(flat), y0_b.reshape(flat)
    ka, kb = k_a.reshape(flat), k_b.reshape(flat)
    aa, ab = acc_a.reshape(flat), acc_b.reshape(flat)
    sa, sb = stage_a.reshape(flat), stage_b.reshape(flat)
    for idx in numba.prange(flat):
        if first:
            aa[idx] = w * ka[idx]
            ab[idx] = w * kb[idx]
        else:
            aa[idx] += w * ka[idx]
            ab[idx] += w * kb[idx]
        sa[idx] = ya[idx] + c * ka[idx]
        sb[idx] = yb[idx] + c * kb[idx]


@jit_parallel
def _finish(y_a, y_b, acc_a, acc_b, k_a, k_b, dt):
    """y += dt/6 (acc + k4) with acc = k1 + 2 k2 + 2 k3."""
    flat = y_a.size
    ya, yb = y_a.reshape(flat), y_b.reshape(flat)
    aa, ab = acc_a.reshape(flat), acc_b.reshape(flat)
    ka, kb = k_a.reshape(flat), k_b.reshape(flat)
    scale = dt / 6.0
    for idx in numba.prange(flat):
        ya[idx] += scale * (aa[idx] + ka[idx])
        yb[idx] += scale * (ab[idx] + kb[idx])


class RK4Stepper:
    """Advance (φ, σ) in place by classical RK4 steps of size dt."""

    def __init__(self, model: VesicleModel):
        self.model = model
        shape = model.grid.shape
        self._k_phi = np.zeros(shape)
        self._k_sigma = np.zeros(shape)
        self._acc_phi = np.zeros(shape)
        self._acc_sigma = np.zeros(shape)
        self._stage_phi = np.zeros(shape)
        self._stage_sigma = np.zeros(shape)
        self._first_rate_ready = False

    def prepare(self, phi: np.ndarray, sigma: np.ndarray) -> None:
        """Evaluate the rates at the current state; the model then holds its geometry and flow."""
        self.model.rates(phi, sigma, self._k_phi, self._k_sigma)
        self._first_rate_ready = True

    def step(self, phi: np.ndarray, sigma: np.ndarray, dt: float) -> None:
        """Advance the state (φ, σ) in place by one RK4 step."""
        model = self.model
        k_phi, k_sigma = self._k_phi, self._k_sigma
        acc_phi, acc_sigma = self._acc_phi, self._acc_sigma
        st_phi, st_sigma = self._stage_phi, self._stage_sigma
        if not self._first_rate_ready:
            model.rates(phi, sigma, k_phi, k_sigma)
        self._first_rate_ready = False
        _stage(phi, sigma, k_phi, k_sigma, 0.5 * dt, acc_phi, acc_sigma, 1.0, st_phi, st_sigma, True)
        model.rates(st_phi, st_sigma, k_phi, k_sigma)
        _stage(phi, sigma, k_phi, k_sigma, 0.5 * dt, acc_phi, acc_sigma, 2.0, st_phi, st_sigma, False)
        model.rates(st_phi, st_sigma, k_phi, k_sigma)
        _stage(phi, sigma, k_phi, k_sigma, dt, acc_phi, acc_sigma, 2.0, st_phi, st_sigma, False)
        model.rates(st_phi, st_sigma, k_phi, k_sigma)
        _finish(phi, sigma, acc_phi, acc_sigma, k_phi, k_sigma, dt)
