"""Stokes flow in the periodic box, solved in Fourier space with pyFFTW (Appendix C, Eqs. C2–C9).

The velocity is v = v_applied + u with the imposed shear v_applied = γ (y − y_c) x̂ and u periodic.
The flow is quasi-static (the Su → 0 limit of Eq. C2: the inertia ε_v of the paper only serves its
relaxation scheme), so u is slaved to the instantaneous membrane force F:

    ∇·[η(φ)(∇v + ∇vᵀ)] − ∇p + F = 0,  ∇·u = 0,  η(φ) = η_out (1 + φ)/2 + η_in (1 − φ)/2.

- Uniform viscosity (λ = 1): the exact solution per mode, u_k = (1 − k̂k̂)·F_k/(η k²), k ≠ 0
  (``solve_uniform``).
- Viscosity contrast: the splitting of Eq. C4 with a constant reference viscosity η_ref moved to
  the implicit side. Its fixed point
      u = S[F + E(u) + E_a],  S g = FFT⁻¹[(1 − k̂k̂)·g_k/(η_ref k²)],
      E(u) = (η − η_ref) Δu + η'(φ) ∇φ·(∇u + ∇uᵀ),  E_a = η'(φ) ∇φ·(∇v_a + ∇v_aᵀ),
  is the Stokes solution; Eq. C9 is the pseudo-time iteration of this map (``relax``). Production
  runs solve the same fixed-point equation A u = b, A = 1 − S E, b = S(F + E_a), by restarted
  GMRES for the correction to an initial guess u₀ (``solve_contrast``):
      r₀ = S(F + E_a + E(u₀)) − u₀ = b − A u₀        (one sweep of the map),
      A δ = r₀ by GMRES from δ = 0,  u = u₀ + δ,
  until the GMRES residual estimate ‖b − A u‖ ≤ tol ‖u₁‖, u₁ = u₀ + r₀ the velocity after that
  one sweep (‖u₁‖ ≈ ‖u‖ for any usable guess; ‖b‖ from a cold start). A solve of k iterations
  costs k + 1 applications of S E (six transforms and one stencil pass each). Every iterate is
  divergence-free: u₀ is (a combination of) earlier solutions and every Krylov vector an output
  of S, so an inexact solve never breaks volume conservation. η_ref = (η_in + η_out)/2 minimises
  the contraction factor |η − η_ref|/η_ref of the splitting, which the relaxation needs; GMRES
  needs the same iterations for any constant η_ref (η_out, the mean or η_in: 10 at λ = 2, 24–25
  at λ = 10 from a cold start to 10⁻⁸), but η_ref is part of the discretisation (S inverts the
  spectral Laplacian, E holds the stencil one): another η_ref moves the solution by 0.3–2 %.
- Initial guess: the warm start (the previous velocity) or, with ``history`` = m > 0, the
  combination Σ c_i u_i of the last m solutions whose sources s_i = F_i + E_a,i best match the
  new one, c = argmin ‖s − Σ c_i s_i‖ (least squares in L², the Gram matrix kept up to date).
  The forces of successive Runge–Kutta stages lie close to the span of the last few, so the
  initial residual falls from ‖r₀‖/‖u₁‖ ≈ 5·10⁻³ (warm start) to ≈ 10⁻⁶ (m = 6, τ = 0.9,
  C_κ = 0.5, 48³). The guess only sets where GMRES starts: the tolerance is met from the fresh
  residual r₀ either way. The history describes one trajectory: it is dropped when the warm
  start passed in is not the solver's own last solution, on a cold start, and by
  :meth:`StokesSolver.forget_history` (which a time loop that must repeat bit for bit from a
  checkpoint calls where a checkpoint can be taken, i.e. before every step).

The solver owns its pyFFTW plans and aligned buffers, built once (FFTW wisdom is reused across runs,
see :mod:`vesiclecore.fftw`). Callers write the force into :attr:`StokesSolver.force` and read the
velocity from :attr:`StokesSolver.velocity`; the contrast solve leaves the force buffer untouched
(its transforms run on a work buffer of their own).
"""

from __future__ import annotations

import logging
import math

import numba
import numpy as np
import pyfftw

from vesiclecore._runtime import jit_parallel, jit_point
from vesiclecore.fftw import make_plans
from vesiclecore.grid import Grid
from vesiclecore.limits import GMRES_RESTART
from vesiclecore.operators import grad_at, lap_at, neighbour_tables

__all__ = ["StokesSolver", "StokesConvergenceError"]

log = logging.getLogger(__name__)

#: relative cut-off of the singular values of the history's Gram matrix (the sources of successive
#: stages are nearly collinear; the guess needs no more than a well-conditioned part of the span)
_GRAM_CUTOFF = 1e-12


class StokesConvergenceError(RuntimeError):
    """The iterative Stokes solve did not reach its tolerance."""


@jit_parallel
def _project_and_divide(spec, kz, ky, kx, viscosity, shift, scale):
    """Replace g_k by (1 − k̂k̂)·g_k · scale / (shift + η k²); zero the k = 0 and Nyquist modes."""
    nz, ny, nx = spec.shape[1], spec.shape[2], spec.shape[3]
    half_z, half_y, last_x = nz // 2, ny // 2, nx - 1
    for i in numba.prange(nz):
        for j in range(ny):
            for k in range(nx):
                if i == half_z or j == half_y or (k == last_x and nz % 2 == 0):
                    spec[0, i, j, k] = 0.0
                    spec[1, i, j, k] = 0.0
                    spec[2, i, j, k] = 0.0
                    continue
                k2 = kx[k] * kx[k] + ky[j] * ky[j] + kz[i] * kz[i]
                if k2 == 0.0:
                    spec[0, i, j, k] = 0.0
                    spec[1, i, j, k] = 0.0
                    spec[2, i, j, k] = 0.0
                    continue
                gx, gy, gz = spec[0, i, j, k], spec[1, i, j, k], spec[2, i, j, k]
                kdotg = (kx[k] * gx + ky[j] * gy + kz[i] * gz) / k2
                factor = scale / (shift + viscosity * k2)
                spec[0, i, j, k] = (gx - kx[k] * kdotg) * factor
                spec[1, i, j, k] = (gy - ky[j] * kdotg) * factor
                spec[2, i, j, k] = (gz - kz[i] * kdotg) * factor


# E(u)_a = (η − η_ref) Δu_a + η' Σ_b ∂_bφ (∂_b u_a + ∂_a u_b), one component per point body: the
# body of all three components at once was too large to vectorise (9.8 ms against 4.6 ms for the
# three bodies at 48³, one thread). The unused derivatives of grad_at are removed by the compiler.
def _contrast_x_point(ux, uy, uz, phi, px, py, pz, coefficients, out,
                      i, im, ip, j, jm, jp, k, km, kp):
    (offset, eta_prime, inv12h, inv6h2) = coefficients
    jx = grad_at(ux, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    dy = grad_at(uy, i, im, ip, j, jm, jp, k, km, kp, inv12h)[0]
    dz = grad_at(uz, i, im, ip, j, jm, jp, k, km, kp, inv12h)[0]
    strain = px[i, j, k] * (2.0 * jx[0]) + py[i, j, k] * (jx[1] + dy) + pz[i, j, k] * (jx[2] + dz)
    excess = offset + eta_prime * phi[i, j, k]
    out[i, j, k] = (excess * lap_at(ux, i, im, ip, j, jm, jp, k, km, kp, inv6h2)
                    + eta_prime * strain)


def _contrast_y_point(ux, uy, uz, phi, px, py, pz, coefficients, out,
                      i, im, ip, j, jm, jp, k, km, kp):
    (offset, eta_prime, inv12h, inv6h2) = coefficients
    jy = grad_at(uy, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    dx = grad_at(ux, i, im, ip, j, jm, jp, k, km, kp, inv12h)[1]
    dz = grad_at(uz, i, im, ip, j, jm, jp, k, km, kp, inv12h)[1]
    strain = px[i, j, k] * (jy[0] + dx) + py[i, j, k] * (2.0 * jy[1]) + pz[i, j, k] * (jy[2] + dz)
    excess = offset + eta_prime * phi[i, j, k]
    out[i, j, k] = (excess * lap_at(uy, i, im, ip, j, jm, jp, k, km, kp, inv6h2)
                    + eta_prime * strain)


def _contrast_z_point(ux, uy, uz, phi, px, py, pz, coefficients, out,
                      i, im, ip, j, jm, jp, k, km, kp):
    (offset, eta_prime, inv12h, inv6h2) = coefficients
    jz = grad_at(uz, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    dx = grad_at(ux, i, im, ip, j, jm, jp, k, km, kp, inv12h)[2]
    dy = grad_at(uy, i, im, ip, j, jm, jp, k, km, kp, inv12h)[2]
    strain = px[i, j, k] * (jz[0] + dx) + py[i, j, k] * (jz[1] + dy) + pz[i, j, k] * (2.0 * jz[2])
    excess = offset + eta_prime * phi[i, j, k]
    out[i, j, k] = (excess * lap_at(uz, i, im, ip, j, jm, jp, k, km, kp, inv6h2)
                    + eta_prime * strain)


_contrast_x_at, _contrast_x_at_row_end = jit_point(_contrast_x_point)
_contrast_y_at, _contrast_y_at_row_end = jit_point(_contrast_y_point)
_contrast_z_at, _contrast_z_at_row_end = jit_point(_contrast_z_point)


@jit_parallel
def _contrast_kernel(u, phi, grad_phi, offset, eta_prime, h, plus, minus, out):
    """out = E(u) = (offset + η'φ) Δu + η' ∇φ·(∇u + ∇uᵀ), offset + η'φ = η(φ) − η_ref."""
    n = phi.shape[0]
    coefficients = (offset, eta_prime, 1.0 / (12.0 * h), 1.0 / (6.0 * h * h))
    ux, uy, uz = u[0], u[1], u[2]
    px, py, pz = grad_phi[0], grad_phi[1], grad_phi[2]
    ox, oy, oz = out[0], out[1], out[2]
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            _contrast_x_at_row_end(ux, uy, uz, phi, px, py, pz, coefficients, ox,
                                   i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _contrast_x_at(ux, uy, uz, phi, px, py, pz, coefficients, ox,
                               i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _contrast_x_at_row_end(ux, uy, uz, phi, px, py, pz, coefficients, ox,
                                   i, im, ip, j, jm, jp, n - 1, n - 2, 0)
            _contrast_y_at_row_end(ux, uy, uz, phi, px, py, pz, coefficients, oy,
                                   i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _contrast_y_at(ux, uy, uz, phi, px, py, pz, coefficients, oy,
                               i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _contrast_y_at_row_end(ux, uy, uz, phi, px, py, pz, coefficients, oy,
                                   i, im, ip, j, jm, jp, n - 1, n - 2, 0)
            _contrast_z_at_row_end(ux, uy, uz, phi, px, py, pz, coefficients, oz,
                                   i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _contrast_z_at(ux, uy, uz, phi, px, py, pz, coefficients, oz,
                               i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _contrast_z_at_row_end(ux, uy, uz, phi, px, py, pz, coefficients, oz,
                                   i, im, ip, j, jm, jp, n - 1, n - 2, 0)


@jit_parallel
def _contrast_source(force, grad_phi, shear_term, out):
    """out = F + E_a with E_a = η'γ (∂_yφ, ∂_xφ, 0) (∂_y v_x = γ); shear_term = η'γ."""
    n = force.shape[1]
    for i in numba.prange(n):
        for j in range(n):
            for k in range(n):
                out[0, i, j, k] = force[0, i, j, k] + shear_term * grad_phi[1, i, j, k]
                out[1, i, j, k] = force[1, i, j, k] + shear_term * grad_phi[0, i, j, k]
                out[2, i, j, k] = force[2, i, j, k]


# Vector operations of GMRES and of the guess, compiled rather than left to NumPy's BLAS: with a
# BLAS thread pool (NumPy imported before this package, so that _environment could not limit it)
# a 3·48³ dot product took 8 ms instead of 0.12 ms and the solve was dominated by them.
@jit_parallel
def _dot(a, b):
    """⟨a, b⟩ of two flat arrays."""
    total = 0.0
    for i in numba.prange(a.size):
        total += a[i] * b[i]
    return total


@jit_parallel
def _orthogonalise(basis, count, w, coefficients):
    """Modified Gram–Schmidt: for k < count, c_k = ⟨basis[k], w⟩, w ← w − c_k basis[k]."""
    size = w.size
    for k in range(count):
        v = basis[k]
        c = 0.0
        for i in numba.prange(size):
            c += v[i] * w[i]
        for i in numba.prange(size):
            w[i] -= c * v[i]
        coefficients[k] = c


@jit_parallel
def _add_combination(x, basis, weights):
    """x ← x + Σ_k weights[k] basis[k], k < weights.size."""
    size = x.size
    for k in range(weights.size):
        v = basis[k]
        c = weights[k]
        for i in numba.prange(size):
            x[i] += c * v[i]


class StokesSolver:
    """Quasi-static Stokes solver on a periodic grid with imposed shear and viscosity contrast.

    Parameters
    ----------
    grid : the periodic grid.
    viscosity_inside, viscosity_outside : η_in, η_out in units of η_out (so η_out = 1).
    shear_rate : γ in 1/τ_κ (= C_κ).
    threads : FFTW threads.
    planning : FFTW planner effort, ``"measure"`` or ``"estimate"``.
    tolerance : relative residual of the iterative (contrast) solve, ‖b − A u‖/‖u₁‖ (module
        docstring); the velocity error is at most ≈ η_ref/min(η_in, η_out) times it (measured:
        0.4–2.5 times it for λ = 2–10).
    max_iterations : GMRES iterations of one solve (all restart cycles together) before
        :class:`StokesConvergenceError`.
    history : number m of earlier solutions that the initial guess is combined from (0: the warm
        start as given).
    """

    def __init__(
        self,
        grid: Grid,
        viscosity_inside: float = 1.0,
        viscosity_outside: float = 1.0,
        shear_rate: float = 0.0,
        threads: int = 1,
        planning: str = "measure",
        tolerance: float = 1e-8,
        max_iterations: int = 400,
        history: int = 0,
    ):
        self.grid = grid
        self.viscosity_inside = float(viscosity_inside)
        self.viscosity_outside = float(viscosity_outside)
        self.reference_viscosity = 0.5 * (self.viscosity_inside + self.viscosity_outside)
        self.shear_rate = float(shear_rate)
        self.tolerance = float(tolerance)
        self.max_iterations = int(max_iterations)
        if history < 0:
            raise ValueError(f"history = {history}: must be >= 0")
        self.history = int(history)
        shape, spec_shape = grid.shape, grid.spectral_shape
        self.force = pyfftw.empty_aligned((3,) + shape, dtype="float64")
        self.velocity = pyfftw.empty_aligned((3,) + shape, dtype="float64")
        self._spectrum = pyfftw.empty_aligned((3,) + spec_shape, dtype="complex128")
        self._threads = threads
        self._forward, self._backward, self.planning = make_plans(
            self.force, self._spectrum, self.velocity, threads=threads, planning=planning
        )
        self.force[...] = 0.0
        self.velocity[...] = 0.0
        self._kz, self._ky, self._kx = grid.wavenumbers
        self._plus, self._minus = neighbour_tables(grid.points)
        # made by the first contrast solve or relaxation (a λ = 1 run never needs them); np.empty
        # touches no page, so only the Krylov vectors a solve uses count towards the memory in use
        self._work = None  # E(u) [+ F + E_a] in, S of it out, with plans of its own
        self._forward_work = self._backward_work = None
        self._source = None
        self._basis = None
        self._history_sources = None
        self._history_velocities = None
        self._gram = np.zeros((self.history, self.history))
        self._history_count = 0
        self._history_last = -1
        #: GMRES iterations of the last solve, and of all solves together with their number
        self.last_iterations = 0
        self.total_iterations = 0
        self.solves = 0
        #: ‖b − A u₀‖/‖u₁‖ of the initial guess and the residual estimate reached, last solve
        self.last_initial_residual = math.nan
        self.last_residual = math.nan
        self.fft_count = 0
        #: called after every GMRES iteration; the simulation sets one that raises on a signal
        self.interrupt_check = lambda: None

    @property
    def uniform(self) -> bool:
        """True when η_in = η_out, so that the direct solve is exact."""
        return self.viscosity_inside == self.viscosity_outside

    @property
    def _eta_prime(self) -> float:
        """η'(φ) = (η_out − η_in)/2."""
        return 0.5 * (self.viscosity_outside - self.viscosity_inside)

    # ----------------------------------------------------------------------------- transforms
    def _invert(self, forward, backward, viscosity: float, shift: float = 0.0) -> None:
        """Apply FFT⁻¹[(1 − k̂k̂)·g_k/(shift + η k²)] through one pair of plans (six transforms):
        ``forward``/``backward`` read and write either :attr:`force` → :attr:`velocity` or the
        contrast solve's work buffer in place."""
        for plan in forward:
            plan.execute()
        _project_and_divide(self._spectrum, self._kz, self._ky, self._kx, viscosity, shift,
                            1.0 / float(self.grid.points) ** 3)
        for plan in backward:
            plan.execute()
        self.fft_count += 6

    def _work_buffer(self) -> np.ndarray:
        """The transform buffer of the contrast solve and the relaxation, planned on first use.

        Its plans leave :attr:`force` and :attr:`velocity` alone: the force stays the caller's
        input and the velocity holds the GMRES iterate.
        """
        if self._work is None:
            self._work = pyfftw.empty_aligned(self.velocity.shape, dtype="float64")
            self._forward_work, self._backward_work, _ = make_plans(
                self._work, self._spectrum, self._work, threads=self._threads,
                planning=self.planning)
        return self._work

    def _invert_work(self, shift: float = 0.0) -> None:
        """work ← FFT⁻¹[(1 − k̂k̂)·work_k/(shift + η_ref k²)] in place."""
        self._invert(self._forward_work, self._backward_work, self.reference_viscosity, shift)

    # ----------------------------------------------------------------------------- solves
    def solve_uniform(self) -> np.ndarray:
        """Solve η Δu − ∇p + F = 0 exactly for the force in :attr:`force` (η = η_out = η_in)."""
        self._invert(self._forward, self._backward, self.viscosity_outside)
        self.last_iterations = 1
        return self.velocity

    def _contrast_term(self, u: np.ndarray, phi, grad_phi, out: np.ndarray) -> np.ndarray:
        """out = E(u) (a stencil pass over the three components of u)."""
        _contrast_kernel(u, phi, grad_phi, self.viscosity_outside - self._eta_prime
                         - self.reference_viscosity, self._eta_prime, self.grid.spacing,
                         self._plus, self._minus, out)
        return out

    def _fill_source(self, grad_phi) -> np.ndarray:
        """The source s = F + E_a of the force in :attr:`force`, in the solver's own buffer."""
        if self._source is None:
            self._source = np.empty(self.velocity.shape)
        _contrast_source(self.force, grad_phi, self._eta_prime * self.shear_rate, self._source)
        return self._source

    def forget_history(self) -> None:
        """Drop the earlier solutions: the next solve starts from the warm start passed to it."""
        self._history_count = 0
        self._history_last = -1

    def _guess_from_history(self, source: np.ndarray, x: np.ndarray):
        """x ← Σ c_i u_i, c = argmin ‖s − Σ c_i s_i‖, when x holds the last solution.

        Returns the inner products ⟨s_i, s⟩ (reused for the Gram matrix) or None when there is no
        usable history (x is then left as it is).
        """
        count = self._history_count
        if count == 0:
            return None
        if not np.array_equal(x, self._history_velocities[self._history_last]):
            self.forget_history()  # a warm start from elsewhere: another trajectory
            return None
        sources = self._history_sources
        products = np.array([_dot(sources[i], source) for i in range(count)])
        weights = np.linalg.lstsq(self._gram[:count, :count], products, rcond=_GRAM_CUTOFF)[0]
        x[...] = 0.0
        _add_combination(x, self._history_velocities, weights)
        return products

    def _remember(self, source: np.ndarray, x: np.ndarray, products) -> None:
        """Store (s, u) of a finished solve in the history, oldest entry first to go."""
        m = self.history
        if self._history_sources is None:
            self._history_sources = np.empty((m, source.size))
            self._history_velocities = np.empty((m, source.size))
        count = self._history_count
        if products is None:  # no guess was made from the history: the products are still due
            products = np.array([_dot(self._history_sources[i], source) for i in range(count)])
        slot = count if count < m else (self._history_last + 1) % m
        self._history_sources[slot] = source
        self._history_velocities[slot] = x
        for i in range(count):
            if i != slot:
                self._gram[slot, i] = self._gram[i, slot] = products[i]
        self._gram[slot, slot] = _dot(source, source)
        self._history_count = min(count + 1, m)
        self._history_last = slot

    def solve_contrast(self, phi, grad_phi, initial_guess=None) -> np.ndarray:
        """Solve the variable-viscosity Stokes problem for the force in :attr:`force` by GMRES.

        ``phi``, ``grad_phi``: the viscosity profile ψ ∈ [−1, 1] of η = η_ref + η'ψ and its
        gradient (the phase field and ∇φ, or the model's sharpened profile of them).

        ``initial_guess`` (3, N, N, N) warm-starts the iteration (the previous velocity, usually
        :attr:`velocity` itself); None starts from u = 0 and drops the history. Raises
        :class:`StokesConvergenceError` when the tolerance is not reached in ``max_iterations``
        iterations or the residual is not finite.
        """
        shape = self.velocity.shape
        u = self.velocity
        x = u.reshape(-1)
        source = self._fill_source(grad_phi)
        products = None
        if initial_guess is None:
            self.forget_history()
            u[...] = 0.0
        else:
            if initial_guess is not u:
                u[...] = initial_guess
            if self.history:
                products = self._guess_from_history(source.reshape(-1), x)
        if self._basis is None:
            self._basis = np.empty((GMRES_RESTART + 1, u.size))
        basis = self._basis
        work = self._work_buffer()
        w = work.reshape(-1)
        restart = GMRES_RESTART
        # column j of the Hessenberg matrix, rotated; R its upper triangle; g the rotated β e₁
        column = np.zeros(restart + 1)
        triangle = np.zeros((restart, restart))
        cosines, sines = np.zeros(restart), np.zeros(restart)
        iterations = 0
        target = None
        try:
            while True:
                # r = S(s + E(x)) − x = b − A x: one sweep of the fixed-point map
                self._contrast_term(u, phi, grad_phi, work)
                work += source
                self._invert_work()
                if target is None:
                    scale = math.sqrt(_dot(w, w))
                    target = self.tolerance * scale
                np.subtract(w, x, out=basis[0])
                beta = math.sqrt(_dot(basis[0], basis[0]))
                if not math.isfinite(beta):
                    raise StokesConvergenceError(
                        f"Stokes solve with viscosity_ratio = {self.viscosity_inside:g}: the "
                        "residual is not finite (the force or the phase field is)")
                if iterations == 0:
                    self.last_initial_residual = beta / scale if scale > 0.0 else 0.0
                if beta <= target:  # x + r, one sweep further than x, is then accepted
                    x[...] = w
                    self.last_residual = beta / scale if scale > 0.0 else 0.0
                    break
                basis[0] *= 1.0 / beta
                g = np.zeros(restart + 1)
                g[0] = beta
                for j in range(restart):
                    # A v_j = v_j − S E(v_j)
                    self._contrast_term(basis[j].reshape(shape), phi, grad_phi, work)
                    self._invert_work()
                    np.subtract(basis[j], w, out=basis[j + 1])
                    _orthogonalise(basis, j + 1, basis[j + 1], column)
                    norm = math.sqrt(_dot(basis[j + 1], basis[j + 1]))
                    column[j + 1] = norm
                    if norm > 0.0:
                        basis[j + 1] *= 1.0 / norm
                    for k in range(j):  # the earlier Givens rotations
                        a, b = column[k], column[k + 1]
                        column[k] = cosines[k] * a + sines[k] * b
                        column[k + 1] = -sines[k] * a + cosines[k] * b
                    a, b = column[j], column[j + 1]
                    radius = math.hypot(a, b)
                    cosines[j], sines[j] = (a / radius, b / radius) if radius > 0.0 else (1.0, 0.0)
                    triangle[: j, j] = column[: j]
                    triangle[j, j] = radius
                    g[j + 1] = -sines[j] * g[j]
                    g[j] = cosines[j] * g[j]
                    iterations += 1
                    self.interrupt_check()
                    estimate = abs(g[j + 1])
                    if not math.isfinite(estimate):
                        raise StokesConvergenceError(
                            f"Stokes solve with viscosity_ratio = {self.viscosity_inside:g}: the "
                            "GMRES residual is not finite")
                    if estimate <= target or norm == 0.0 or iterations >= self.max_iterations:
                        break
                size = j + 1
                weights = np.zeros(size)  # back substitution R y = g
                for row in range(size - 1, -1, -1):
                    weights[row] = (g[row] - triangle[row, row + 1:size] @ weights[row + 1:]) \
                        / triangle[row, row]
                _add_combination(x, basis, weights)
                self.last_residual = estimate / scale
                if estimate <= target or norm == 0.0:
                    break
                if iterations >= self.max_iterations:
                    raise StokesConvergenceError(
                        f"Stokes solve with viscosity_ratio = {self.viscosity_inside:g} did not "
                        f"converge to {self.tolerance:g} in {iterations} GMRES iterations "
                        f"(residual {self.last_residual:.3g})")
                # restart: the true residual of the new x, from the top
        finally:  # also when interrupt_check raised
            self.last_iterations = iterations
            self.total_iterations += iterations
            self.solves += 1
        if self.history:
            self._remember(source.reshape(-1), x, products)
        return self.velocity

    def relax(self, phi, grad_phi, pseudo_time_step: float, iterations: int, initial_guess=None):
        """Iterate the relaxation scheme of Eq. C9 ``iterations`` times with pseudo-step dt/ε_v.

        u^{m+1}_k = (1 − k̂k̂)·[u^m + s (F + E(u^m) + E_a)]_k / (1 + s η_ref k²), s = dt/ε_v.
        Its fixed point is the Stokes solution; used to verify :meth:`solve_contrast`.
        """
        u = np.zeros(self.velocity.shape) if initial_guess is None else np.array(initial_guess)
        s = float(pseudo_time_step)
        source = self._fill_source(grad_phi)
        work = self._work_buffer()
        for _ in range(int(iterations)):
            # (u + s Q)/(1 + s η k²) = (u/s + Q)/(1/s + η k²), Q = F + E(u) + E_a
            self._contrast_term(u, phi, grad_phi, work)
            work += source
            work += u / s
            self._invert_work(shift=1.0 / s)
            u[...] = work
        self.velocity[...] = u
        return self.velocity
