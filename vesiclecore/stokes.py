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
  runs solve the same fixed-point equation (1 − S E) u = S(F + E_a) with GMRES, warm-started from
  the previous velocity, to a relative tolerance (``solve_contrast``). η_ref = (η_in + η_out)/2
  minimises the contraction factor |η − η_ref|/η_ref of the splitting.

The solver owns its pyFFTW plans and aligned buffers, built once (FFTW wisdom is reused across runs,
see :mod:`vesiclecore.fftw`). Callers write the force into :attr:`StokesSolver.force` and read the
velocity from :attr:`StokesSolver.velocity`.
"""

from __future__ import annotations

import logging

import numba
import numpy as np
import pyfftw
from scipy.sparse.linalg import LinearOperator, gmres

from vesiclecore._runtime import jit_parallel, jit_point
from vesiclecore.fftw import make_plans
from vesiclecore.grid import Grid
from vesiclecore.limits import GMRES_RESTART
from vesiclecore.operators import grad_at, lap_at, neighbour_tables

__all__ = ["StokesSolver", "StokesConvergenceError"]

log = logging.getLogger(__name__)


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


def _viscous_explicit_point(ux, uy, uz, phi, grad_phi, force, eta_in, eta_out, eta_ref, eta_prime,
                            shear_rate, include_rhs, inv12h, inv6h2, out,
                            i, im, ip, j, jm, jp, k, km, kp):
    p = phi[i, j, k]
    excess = eta_out * 0.5 * (1.0 + p) + eta_in * 0.5 * (1.0 - p) - eta_ref
    gpx, gpy, gpz = grad_phi[0, i, j, k], grad_phi[1, i, j, k], grad_phi[2, i, j, k]
    # J[a][b] = ∂_b u_a
    jx = grad_at(ux, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    jy = grad_at(uy, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    jz = grad_at(uz, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    # [∇φ·(∇u + ∇uᵀ)]_a = Σ_b ∂_bφ (∂_b u_a + ∂_a u_b)
    sx = gpx * (2.0 * jx[0]) + gpy * (jx[1] + jy[0]) + gpz * (jx[2] + jz[0])
    sy = gpx * (jy[0] + jx[1]) + gpy * (2.0 * jy[1]) + gpz * (jy[2] + jz[1])
    sz = gpx * (jz[0] + jx[2]) + gpy * (jz[1] + jy[2]) + gpz * (2.0 * jz[2])
    ox = excess * lap_at(ux, i, im, ip, j, jm, jp, k, km, kp, inv6h2) + eta_prime * sx
    oy = excess * lap_at(uy, i, im, ip, j, jm, jp, k, km, kp, inv6h2) + eta_prime * sy
    oz = excess * lap_at(uz, i, im, ip, j, jm, jp, k, km, kp, inv6h2) + eta_prime * sz
    if include_rhs:
        # applied shear: ∂_y v_x = γ, so ∇φ·(∇v_a + ∇v_aᵀ) = γ (∂_yφ, ∂_xφ, 0)
        ox += force[0, i, j, k] + eta_prime * shear_rate * gpy
        oy += force[1, i, j, k] + eta_prime * shear_rate * gpx
        oz += force[2, i, j, k]
    out[0, i, j, k] = ox
    out[1, i, j, k] = oy
    out[2, i, j, k] = oz


_viscous_explicit_at, _viscous_explicit_at_row_end = jit_point(_viscous_explicit_point)


@jit_parallel
def _viscous_explicit_kernel(
    u, phi, grad_phi, force, eta_in, eta_out, eta_ref, shear_rate, include_rhs, h, plus, minus, out
):
    """out = E(u) [+ F + E_a]: the explicit part of Eq. C4 with the reference viscosity η_ref."""
    n = phi.shape[0]
    inv12h = 1.0 / (12.0 * h)
    inv6h2 = 1.0 / (6.0 * h * h)
    eta_prime = 0.5 * (eta_out - eta_in)
    ux, uy, uz = u[0], u[1], u[2]
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            _viscous_explicit_at_row_end(ux, uy, uz, phi, grad_phi, force, eta_in, eta_out, eta_ref,
                                         eta_prime, shear_rate, include_rhs, inv12h, inv6h2, out,
                                         i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _viscous_explicit_at(ux, uy, uz, phi, grad_phi, force, eta_in, eta_out, eta_ref,
                                     eta_prime, shear_rate, include_rhs, inv12h, inv6h2, out,
                                     i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _viscous_explicit_at_row_end(ux, uy, uz, phi, grad_phi, force, eta_in, eta_out, eta_ref,
                                         eta_prime, shear_rate, include_rhs, inv12h, inv6h2, out,
                                         i, im, ip, j, jm, jp, n - 1, n - 2, 0)


class StokesSolver:
    """Quasi-static Stokes solver on a periodic grid with imposed shear and viscosity contrast.

    Parameters
    ----------
    grid : the periodic grid.
    viscosity_inside, viscosity_outside : η_in, η_out in units of η_out (so η_out = 1).
    shear_rate : γ in 1/τ_κ (= C_κ).
    threads : FFTW threads.
    planning : FFTW planner effort, ``"measure"`` or ``"estimate"``.
    tolerance : relative residual of the iterative (contrast) solve.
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
        max_iterations: int = 200,
    ):
        self.grid = grid
        self.viscosity_inside = float(viscosity_inside)
        self.viscosity_outside = float(viscosity_outside)
        self.reference_viscosity = 0.5 * (self.viscosity_inside + self.viscosity_outside)
        self.shear_rate = float(shear_rate)
        self.tolerance = float(tolerance)
        self.max_iterations = int(max_iterations)
        shape, spec_shape = grid.shape, grid.spectral_shape
        self.force = pyfftw.empty_aligned((3,) + shape, dtype="float64")
        self.velocity = pyfftw.empty_aligned((3,) + shape, dtype="float64")
        self._spectrum = pyfftw.empty_aligned((3,) + spec_shape, dtype="complex128")
        self._forward, self._backward, self.planning = make_plans(
            self.force, self._spectrum, self.velocity, threads=threads, planning=planning
        )
        self.force[...] = 0.0
        self.velocity[...] = 0.0
        self._kz, self._ky, self._kx = grid.wavenumbers
        self._plus, self._minus = neighbour_tables(grid.points)
        self._explicit = np.empty((3,) + shape)
        self.last_iterations = 0
        self.fft_count = 0
        #: called after every GMRES iteration; the simulation sets one that raises on a signal
        self.interrupt_check = lambda: None

    @property
    def uniform(self) -> bool:
        """True when η_in = η_out, so that the direct solve is exact."""
        return self.viscosity_inside == self.viscosity_outside

    # ----------------------------------------------------------------------------- transforms
    def _apply_inverse_operator(self, source: np.ndarray, viscosity: float, shift=0.0) -> None:
        """velocity ← FFT⁻¹[(1 − k̂k̂)·source_k/(shift + η k²)].

        The forward plans read :attr:`force`: another ``source`` is first copied into that buffer
        (overwriting it), which is why the iterative solves keep their own copy of the force.
        """
        if source is not self.force:
            self.force[...] = source
        for plan in self._forward:
            plan.execute()
        _project_and_divide(
            self._spectrum,
            self._kz,
            self._ky,
            self._kx,
            viscosity,
            shift,
            1.0 / float(self.grid.points) ** 3,
        )
        for plan in self._backward:
            plan.execute()
        self.fft_count += 6

    # ----------------------------------------------------------------------------- solves
    def solve_uniform(self) -> np.ndarray:
        """Solve η Δu − ∇p + F = 0 exactly for the force in :attr:`force` (η = η_out = η_in)."""
        self._apply_inverse_operator(self.force, self.viscosity_outside)
        self.last_iterations = 1
        return self.velocity

    def explicit_part(self, u, phi, grad_phi, force, include_rhs, out) -> np.ndarray:
        """Fill out = E(u) [+ F + E_a], the explicit side of Eq. C4."""
        _viscous_explicit_kernel(
            u,
            phi,
            grad_phi,
            force,
            self.viscosity_inside,
            self.viscosity_outside,
            self.reference_viscosity,
            self.shear_rate,
            include_rhs,
            self.grid.spacing,
            self._plus,
            self._minus,
            out,
        )
        return out

    def solve_contrast(self, phi, grad_phi, initial_guess=None) -> np.ndarray:
        """Solve the variable-viscosity Stokes problem for the force in :attr:`force` by GMRES.

        ``initial_guess`` (3, N, N, N) warm-starts the iteration (the previous velocity).
        Raises :class:`StokesConvergenceError` when the tolerance is not reached.
        """
        shape = self.velocity.shape
        size = self.velocity.size
        force = self.force.copy()  # every matvec uses .force as the transforms' input buffer
        work = self._explicit

        rhs_source = self.explicit_part(np.zeros(shape), phi, grad_phi, force, True, work)
        self._apply_inverse_operator(rhs_source, self.reference_viscosity)
        rhs = self.velocity.reshape(-1).copy()

        def matvec(x):
            u = x.reshape(shape)
            self.explicit_part(u, phi, grad_phi, force, False, work)
            self._apply_inverse_operator(work, self.reference_viscosity)
            return x - self.velocity.reshape(-1)

        iterations = 0

        def count(_residual):
            nonlocal iterations
            iterations += 1
            self.interrupt_check()

        operator = LinearOperator((size, size), matvec=matvec, dtype=np.float64)
        x0 = None if initial_guess is None else np.asarray(initial_guess).reshape(-1)
        try:
            solution, info = gmres(
                operator,
                rhs,
                x0=x0,
                rtol=self.tolerance,
                atol=0.0,
                restart=GMRES_RESTART,
                maxiter=self.max_iterations,
                callback=count,
                callback_type="pr_norm",
            )
        finally:  # also when interrupt_check raised: the force buffer is the caller's input
            self.last_iterations = iterations
            self.force[...] = force
        if info != 0:
            raise StokesConvergenceError(
                f"Stokes solve with viscosity_ratio = {self.viscosity_inside:g} did not converge "
                f"to {self.tolerance:g} in {iterations} GMRES iterations"
            )
        self.velocity[...] = solution.reshape(shape)
        return self.velocity

    def relax(self, phi, grad_phi, pseudo_time_step: float, iterations: int, initial_guess=None):
        """Iterate the relaxation scheme of Eq. C9 ``iterations`` times with pseudo-step dt/ε_v.

        u^{m+1}_k = (1 − k̂k̂)·[u^m + s (F + E(u^m) + E_a)]_k / (1 + s η_ref k²), s = dt/ε_v.
        Its fixed point is the Stokes solution; used to verify :meth:`solve_contrast`.
        """
        force = self.force.copy()
        u = np.zeros(self.velocity.shape) if initial_guess is None else np.array(initial_guess)
        s = float(pseudo_time_step)
        work = self._explicit
        for _ in range(int(iterations)):
            self.explicit_part(u, phi, grad_phi, force, True, work)
            work *= s
            work += u
            # (u + s Q)/(1 + s η k²) = (u/s + Q)/(1/s + η k²) · (1/s)·s — written with shift = 1/s
            self._apply_inverse_operator(work / s, self.reference_viscosity, shift=1.0 / s)
            u[...] = self.velocity
        self.force[...] = force
        self.velocity[...] = u
        return self.velocity
