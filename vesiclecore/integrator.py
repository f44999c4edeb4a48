"""Time steppers of the state (φ, σ): classical RK4 (Appendix C of the paper) and RKC2.

``rkc2`` (the default) is the second-order Runge–Kutta–Chebyshev scheme, whose stage count absorbs
the stiffness of tension, bending and phase-field relaxation; ``rk4`` is the paper's scheme with
its step set by those processes (docs/physics.md, "Time integration"). The flow is slaved to the
state (quasi-static Stokes), so the velocity is recomputed at every stage inside the rate
evaluation.

Both steppers call ``interrupt_check()`` (a no-op unless the owner sets one) before every stage:
a signal is then honoured within a step of many stages. When it raises, the step is abandoned
and (φ, σ) hold the state at the step's start again.

Every step starts with the Stokes solver's history of earlier solutions forgotten (the λ ≠ 1
initial guess is combined from the solutions of the step's own stages), so that a step depends on
its start state only and a resumed run repeats an uninterrupted one bit for bit.

The steppers own all their scratch arrays; the linear combinations are fused Numba kernels (one
pass over both fields per stage). The rate at the start of a step can be computed ahead
(``prepare``) for diagnostics and is then reused as the first stage.
"""

from __future__ import annotations

import numba
import numpy as np

from vesiclecore._runtime import jit_parallel
from vesiclecore.config import rkc2_stages_for
from vesiclecore.model import VesicleModel

__all__ = ["RK4Stepper", "RKC2Stepper", "rkc2_coefficients", "RKC2_ERROR_ORDER"]

#: RKC2's local error estimate (:meth:`RKC2Stepper.step_with_error`) is O(dt³)
RKC2_ERROR_ORDER = 3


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


def _no_interrupt() -> None:
    """Default ``interrupt_check`` of the steppers: never interrupts."""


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
        self.interrupt_check = _no_interrupt

    @property
    def rate_ready(self) -> bool:
        """Whether the rate at the current state is held (from :meth:`prepare`)."""
        return self._first_rate_ready

    def prepare(self, phi: np.ndarray, sigma: np.ndarray) -> None:
        """Evaluate the rates at the current state; the model then holds its geometry and flow."""
        self.model.begin_step()
        self.model.rates(phi, sigma, self._k_phi, self._k_sigma)
        self._first_rate_ready = True

    def step(self, phi: np.ndarray, sigma: np.ndarray, dt: float) -> None:
        """Advance the state (φ, σ) in place by one RK4 step."""
        model = self.model
        k_phi, k_sigma = self._k_phi, self._k_sigma
        acc_phi, acc_sigma = self._acc_phi, self._acc_sigma
        st_phi, st_sigma = self._stage_phi, self._stage_sigma
        if not self._first_rate_ready:
            model.begin_step()
            model.rates(phi, sigma, k_phi, k_sigma)
        self._first_rate_ready = False
        # (φ, σ) change only in _finish: an interrupt before it leaves the step's start state
        _stage(phi, sigma, k_phi, k_sigma, 0.5 * dt, acc_phi, acc_sigma, 1.0, st_phi, st_sigma, True)
        self.interrupt_check()
        model.rates(st_phi, st_sigma, k_phi, k_sigma)
        _stage(phi, sigma, k_phi, k_sigma, 0.5 * dt, acc_phi, acc_sigma, 2.0, st_phi, st_sigma, False)
        self.interrupt_check()
        model.rates(st_phi, st_sigma, k_phi, k_sigma)
        _stage(phi, sigma, k_phi, k_sigma, dt, acc_phi, acc_sigma, 2.0, st_phi, st_sigma, False)
        self.interrupt_check()
        model.rates(st_phi, st_sigma, k_phi, k_sigma)
        _finish(phi, sigma, acc_phi, acc_sigma, k_phi, k_sigma, dt)


# ----------------------------------------------------------------------------- RKC2
#: damping of the Runge–Kutta–Chebyshev polynomial (Sommeijer, Shampine & Verwer 1997)
RKC_DAMPING = 2.0 / 13.0


def rkc2_coefficients(stages: int, damping: float = RKC_DAMPING):
    """Return (μ̃_1, [(μ_j, ν_j, μ̃_j, γ̃_j) for j = 2..s]) of the second-order RKC scheme.

    Chebyshev polynomials T_j at w0 = 1 + damping/s², w1 = T_s'(w0)/T_s''(w0),
    b_j = T_j''(w0)/T_j'(w0)² (b_0 = b_1 = b_2), a_j = 1 − b_j T_j(w0);
    μ_j = 2 b_j w0/b_{j−1}, ν_j = −b_j/b_{j−2}, μ̃_j = 2 b_j w1/b_{j−1}, γ̃_j = −a_{j−1} μ̃_j.
    """
    s = int(stages)
    if s < 2:
        raise ValueError(f"rkc stages = {s}: must be >= 2")
    w0 = 1.0 + damping / s**2
    t, dt_, d2t = [1.0, w0], [0.0, 1.0], [0.0, 0.0]
    for j in range(2, s + 1):
        t.append(2 * w0 * t[j - 1] - t[j - 2])
        dt_.append(2 * t[j - 1] + 2 * w0 * dt_[j - 1] - dt_[j - 2])
        d2t.append(4 * dt_[j - 1] + 2 * w0 * d2t[j - 1] - d2t[j - 2])
    w1 = dt_[s] / d2t[s]
    b = [0.0] * (s + 1)
    for j in range(2, s + 1):
        b[j] = d2t[j] / dt_[j] ** 2
    b[0] = b[1] = b[2]
    a = [1.0 - b[j] * t[j] for j in range(s + 1)]
    stages_out = []
    for j in range(2, s + 1):
        mu = 2 * b[j] * w0 / b[j - 1]
        nu = -b[j] / b[j - 2]
        mu_tilde = 2 * b[j] * w1 / b[j - 1]
        stages_out.append((mu, nu, mu_tilde, -a[j - 1] * mu_tilde))
    return b[1] * w1, stages_out


@jit_parallel
def _rkc_first(y0_a, y0_b, f0_a, f0_b, c, out_a, out_b):
    flat = y0_a.size
    ya, yb = y0_a.reshape(flat), y0_b.reshape(flat)
    fa, fb = f0_a.reshape(flat), f0_b.reshape(flat)
    oa, ob = out_a.reshape(flat), out_b.reshape(flat)
    for idx in numba.prange(flat):
        oa[idx] = ya[idx] + c * fa[idx]
        ob[idx] = yb[idx] + c * fb[idx]


@jit_parallel
def _rkc_stage(y0_a, y0_b, y1_a, y1_b, y2_a, y2_b, f_a, f_b, f0_a, f0_b, c0, c1, c2, cf, cf0):
    """y2 ← c0 y0 + c1 y1 + c2 y2 + cf F(y1) + cf0 F(y0), in place over y2 (both fields)."""
    flat = y0_a.size
    ya0, yb0 = y0_a.reshape(flat), y0_b.reshape(flat)
    ya1, yb1 = y1_a.reshape(flat), y1_b.reshape(flat)
    ya2, yb2 = y2_a.reshape(flat), y2_b.reshape(flat)
    fa, fb = f_a.reshape(flat), f_b.reshape(flat)
    fa0, fb0 = f0_a.reshape(flat), f0_b.reshape(flat)
    for idx in numba.prange(flat):
        ya2[idx] = c0 * ya0[idx] + c1 * ya1[idx] + c2 * ya2[idx] + cf * fa[idx] + cf0 * fa0[idx]
        yb2[idx] = c0 * yb0[idx] + c1 * yb1[idx] + c2 * yb2[idx] + cf * fb[idx] + cf0 * fb0[idx]


@jit_parallel
def _rkc_error_slabs(y0_a, y0_b, y1_a, y1_b, f0_a, f0_b, f1_a, f1_b, dt, out):
    """Per slab i of the first axis: max |est| of both fields, max |y0_b|, and a sum that is NaN
    where any estimate is not finite; est = 4/5 (y0 − y1) + 2/5 dt (F(y0) + F(y1))."""
    n, m, q = y0_a.shape
    for i in numba.prange(n):
        error_a = 0.0
        error_b = 0.0
        size_b = 0.0
        finite = 0.0
        for j in range(m):
            for k in range(q):
                est_a = abs(0.8 * (y0_a[i, j, k] - y1_a[i, j, k])
                            + 0.4 * dt * (f0_a[i, j, k] + f1_a[i, j, k]))
                est_b = abs(0.8 * (y0_b[i, j, k] - y1_b[i, j, k])
                            + 0.4 * dt * (f0_b[i, j, k] + f1_b[i, j, k]))
                error_a = max(error_a, est_a)
                error_b = max(error_b, est_b)
                size_b = max(size_b, abs(y0_b[i, j, k]))
                finite += 0.0 * (est_a + est_b)
        out[0, i] = error_a
        out[1, i] = error_b
        out[2, i] = size_b
        out[3, i] = finite


class RKC2Stepper:
    """Second-order Runge–Kutta–Chebyshev steps (Sommeijer, Shampine & Verwer 1997).

    The stiff processes of the model — membrane tension and bending relaxation, phase-field
    diffusion — have real negative eigenvalues of modulus up to ρ. RKC2 with s stages is stable
    for dt·ρ ≲ 0.653 s², against 2.785 for the four stages of RK4, so a step of s stages can be
    ~s²/4 times longer than the RK4 step at s/4 times its cost. The number of stages follows the
    spectral-radius estimate ρ of :func:`vesiclecore.config.time_step_limits` (the sum of the
    stiff rates, :attr:`~vesiclecore.stability.TimeStepLimits.stiff_spectral_radius`, with one
    stage of margin), and the accuracy is second order (verified against RK4 in the tests).
    Weakly damped advection modes grow by |R(iy)| − 1 per step: 2.2e-3 at the advection number
    y = dt|v|/h = 0.5 that the automatic dt keeps at the membrane and at the box edge
    (:func:`vesiclecore.stability.rkc2_time_step`).
    """

    def __init__(self, model: VesicleModel, spectral_radius: float):
        self.model = model
        self.spectral_radius = float(spectral_radius)
        shape = model.grid.shape
        self._f0_phi, self._f0_sigma = np.zeros(shape), np.zeros(shape)
        self._f_phi, self._f_sigma = np.zeros(shape), np.zeros(shape)
        self._y0_phi, self._y0_sigma = np.zeros(shape), np.zeros(shape)
        self._y1_phi, self._y1_sigma = np.zeros(shape), np.zeros(shape)
        self._first_rate_ready = False
        self._coefficients = {}
        self.last_stages = 0
        self.interrupt_check = _no_interrupt
        self._next_phi = self._next_sigma = None  # F at the end of a step (adaptive steps only)
        self._error_slabs = np.zeros((4, shape[0]))

    @property
    def rate_ready(self) -> bool:
        """Whether the rate at the current state is held (from :meth:`prepare` or the end of an
        accepted :meth:`step_with_error`): the model then holds that state's geometry and flow."""
        return self._first_rate_ready

    def prepare(self, phi: np.ndarray, sigma: np.ndarray) -> None:
        """Evaluate the rates at the current state; the model then holds its geometry and flow."""
        self.model.begin_step()
        self.model.rates(phi, sigma, self._f0_phi, self._f0_sigma)
        self._first_rate_ready = True

    def stages_for(self, dt: float) -> int:
        return rkc2_stages_for(dt, self.spectral_radius)

    def step(self, phi: np.ndarray, sigma: np.ndarray, dt: float) -> None:
        """Advance (φ, σ) in place by one RKC2 step (stage count from dt and ρ)."""
        s = self.stages_for(dt)
        if s not in self._coefficients:
            self._coefficients[s] = rkc2_coefficients(s)
        mu_tilde_1, stages = self._coefficients[s]
        model = self.model
        f0_a, f0_b = self._f0_phi, self._f0_sigma
        if not self._first_rate_ready:
            model.begin_step()
            model.rates(phi, sigma, f0_a, f0_b)
        self._first_rate_ready = False
        y0_a, y0_b = self._y0_phi, self._y0_sigma
        y0_a[...], y0_b[...] = phi, sigma
        # Two buffers alternate: Y_j overwrites Y_{j−2}, so Y_j lives in `even` for even j and in
        # `odd` for odd j; (phi, sigma) is chosen as the buffer that ends up holding Y_s.
        spare = (self._y1_phi, self._y1_sigma)
        even, odd = ((phi, sigma), spare) if s % 2 == 0 else (spare, (phi, sigma))
        if s % 2 == 1:
            even[0][...], even[1][...] = y0_a, y0_b  # Y_0 into the even buffer
        _rkc_first(y0_a, y0_b, f0_a, f0_b, mu_tilde_1 * dt, odd[0], odd[1])  # Y_1
        try:
            for j, (mu, nu, mu_tilde, gamma_tilde) in enumerate(stages, start=2):
                previous = odd if j % 2 == 0 else even  # Y_{j−1}
                target = even if j % 2 == 0 else odd  # holds Y_{j−2}, receives Y_j
                self.interrupt_check()
                model.rates(previous[0], previous[1], self._f_phi, self._f_sigma)
                _rkc_stage(y0_a, y0_b, previous[0], previous[1], target[0], target[1],
                           self._f_phi, self._f_sigma, f0_a, f0_b,
                           1.0 - mu - nu, mu, nu, mu_tilde * dt, gamma_tilde * dt)
        except BaseException:  # abandoned mid-step: (φ, σ) served as stage buffers
            phi[...], sigma[...] = y0_a, y0_b
            raise
        self.last_stages = s

    def step_with_error(self, phi: np.ndarray, sigma: np.ndarray, dt: float) -> float:
        """Advance (φ, σ) by one RKC2 step and return its local error estimate (dimensionless).

        The rate at the new state, which the next step starts from, is evaluated at once (the
        model's step then begins there), and with it the estimate of Sommeijer, Shampine &
        Verwer (1997), est = 4/5 (y_n − y_{n+1}) + 2/5 dt (F(y_n) + F(y_{n+1})), an O(dt³)
        estimate of the step's local error. Returned: its maximum over the grid, for φ as it is
        and for σ relative to max(1, max |σ_n|) (σ in κ/R²), the larger of the two; NaN if any
        estimate is not finite. Then :meth:`accept` or :meth:`reject` the step.
        """
        if self._next_phi is None:
            self._next_phi, self._next_sigma = np.zeros_like(phi), np.zeros_like(sigma)
        self.step(phi, sigma, dt)
        try:
            self.interrupt_check()
            self.model.begin_step()
            self.model.rates(phi, sigma, self._next_phi, self._next_sigma)
        except BaseException:  # the step is abandoned whole: (φ, σ) back at its start
            self.restore_start(phi, sigma)
            raise
        slabs = self._error_slabs
        _rkc_error_slabs(self._y0_phi, self._y0_sigma, phi, sigma, self._f0_phi, self._f0_sigma,
                         self._next_phi, self._next_sigma, float(dt), slabs)
        if not np.isfinite(slabs[3].sum()):
            return float("nan")
        return max(float(slabs[0].max()), float(slabs[1].max()) / max(1.0, float(slabs[2].max())))

    def accept(self) -> None:
        """Keep the step of :meth:`step_with_error`: its end rate is the next step's first."""
        self._f0_phi, self._next_phi = self._next_phi, self._f0_phi
        self._f0_sigma, self._next_sigma = self._next_sigma, self._f0_sigma
        self._first_rate_ready = True

    def restore_start(self, phi: np.ndarray, sigma: np.ndarray) -> None:
        """Put (φ, σ) back to the start of the last step."""
        phi[...], sigma[...] = self._y0_phi, self._y0_sigma
        self._first_rate_ready = False

    def reject(self, phi: np.ndarray, sigma: np.ndarray) -> None:
        """Undo the step of :meth:`step_with_error`: (φ, σ) back at its start, and the rate there
        evaluated again, so that the model's geometry, flow and level-set targets are those of
        that state (one extra evaluation per rejected step)."""
        self.restore_start(phi, sigma)
        self.prepare(phi, sigma)
