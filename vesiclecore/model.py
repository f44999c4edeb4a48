"""The right-hand side of the phase-field vesicle model: one evaluation per Runge–Kutta stage.

Given the phase field φ and the tension σ = T ξ, :meth:`VesicleModel.rates` evaluates, in order:

1. ∇φ, |∇φ|, n̂, gate f, δ_shape (C14, C16)                       — a stencil and a point-wise pass
2. ĉ = −∇·n̂ (regularised) and Ĝ (Eqs. 2, 9)                      — one stencil pass over n̂
3. Δ_s ĉ (Eq. 10)                                                  — two stencil passes
4. F = F_c + F_σ (Eqs. 8 or A13, 7)                               — one stencil pass over σ
5. u from the Stokes solver (C8–C9), v = γ y x̂ + u                 — FFTs
6. ∇_s·v                                                           — one stencil pass over u
7. ∂φ/∂t (C11) and ∂σ/∂t (Eq. 12 with C13), ∇σ recomputed          — one stencil pass

The passes are split where fusing them was measured slower: a kernel body too large for the
loop vectoriser (e.g. ∇_s·v inside step 7, Δ_s ĉ inside step 4) runs 2–4× slower per point.

∂φ/∂t = −v·∇φ + ε_φ [φ(1 − φ²) + ε² (∇²φ + ĉ |∇φ|)]                                 (C11)
∂σ/∂t = −v·∇σ + T f ∇_s·v + D_σ ∇²σ,   ∇_s·v = (1 − n̂n̂):∇v                      (12, C13)

Options of the σ equation (docs/physics.md; all off by default, the paper's model):

- ``tension_source_weight = "profile"``: the source T f ∇_s·v becomes T f (1 − φ²) ∇_s·v, the
  profile of the force that answers σ ("Tension source weight");
- ``area_relaxation_time`` τ_A: + T f (A_d − A_d⁰)/(A_d⁰ τ_A), a global area constraint
  (:meth:`VesicleModel._add_area_constraint`, "Area constraint");
- ``tension_grid_damping``: − D(−∇²)^m σ (m = ``tension_grid_damping_order``, 2 by default:
  −D₄∇⁴σ), which damps σ's grid-scale modes (:meth:`VesicleModel._add_grid_damping`, "Tension
  regularisation at high C_κ");
- ``tension_normal_relaxation_time`` τ_n: + ∇·(f D_n n̂ n̂·∇σ), D_n = ε²/τ_n, which makes σ
  uniform along the normals across the shell (:meth:`VesicleModel._add_normal_relaxation`,
  "What sets the membrane's stretch");
- ``tension_source_extension = "normal"``: the source's stretch read at each level set's foot
  point on φ = 0, x − √2 ε artanh(φ) n̂, so that every level set is driven by the membrane's
  stretch (:meth:`VesicleModel._add_foot_point_source`, :mod:`vesiclecore.source_extension`);
- ``tension_extension_strain`` γ τ_e: + f (σ(x₀) − σ)/τ_e, which carries the membrane's σ to
  every level set of the gate along the normals (:meth:`VesicleModel._add_extension_relaxation`,
  "Extending the membrane's tension off φ = 0");
- ``tension_stretch_gradient = "spectral"``: the source's stretch from the exact gradient of the
  flow's Fourier series instead of the stencil (:mod:`vesiclecore.spectral_stretch`);
- ``constraint_surface = "level_set"``: the area constraint (and ``conserve_volume``) hold the
  area and volume of the φ = 0 surface instead of the diffuse integrals, through targets reset
  at every step (:meth:`VesicleModel.follow_level_set`, "Area constraint");
- ``tension_source = "interface"``: + T f ε̇_φ, the membrane average of the stretching −w ĉ of
  the level sets by their own motion w = −R_φ/|∇φ| under the phase-field relaxation
  R_φ = ε_φ[φ(1 − φ²) + ε²(∇²φ + ĉ|∇φ|)] (:meth:`VesicleModel._add_relaxation_stretch`,
  "Tension source").

The viscosity η = η_ref + η'ψ follows ψ = φ (the paper) or a sharpened profile of φ
(``viscosity_width_ratio``, :meth:`VesicleModel.viscosity_profile`, "Viscosity profile").

The fields of the last evaluation stay available on the model (``mean_curvature``,
``surface_delta``, ``surface_divergence``, ...) for diagnostics. Units: R, τ_κ, κ, η_out.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from vesiclecore._runtime import jit_parallel, jit_point
from vesiclecore.config import SimulationParameters
from vesiclecore.forces import membrane_force, variational_bending_force
from vesiclecore.geometry import (
    curvatures,
    laplace_beltrami,
    normal_field,
    projected_divergence,
)
from vesiclecore.grid import Grid
from vesiclecore.initial_state import initial_phase_field_of
from vesiclecore.limits import STOKES_HISTORY
from vesiclecore.observers import UnhealthyState
from vesiclecore.operators import divergence, grad_at, gradient, lap_at, laplacian, neighbour_tables
from vesiclecore.shape_measures import membrane_mesh, mesh_area_volume
from vesiclecore.source_extension import (
    add_extension_relaxation,
    add_foot_point_source,
    at_foot_points,
)
from vesiclecore.spectral_stretch import SpectralStretch
from vesiclecore.stokes import StokesSolver

__all__ = ["VesicleModel"]


def _rates_point(phi, sigma, grad_phi, normal, absgrad, gate, mean, ux, uy, uz,
                 applied, coefficients, surface_divergence, dphi, dsigma,
                 relaxation_stretch, i, im, ip, j, jm, jp, k, km, kp):
    # the scalars travel as one tuple: CPython passes calls of more than 30 arguments through
    # *args, which Numba cannot inline
    (shear_rate, relaxation_rate, width_squared, tension_stiffness, tension_diffusivity,
     profile_weight, inv12h, inv6h2) = coefficients
    # ∇_s·v = (1 − n̂n̂):∇u (its own pass, in surface_divergence) + the applied part −γ n_x n_y
    # (∂_y v_x = γ)
    sdiv = surface_divergence[i, j, k] - shear_rate * normal[0, i, j, k] * normal[1, i, j, k]
    surface_divergence[i, j, k] = sdiv
    vx = ux[i, j, k] + applied
    vy = uy[i, j, k]
    vz = uz[i, j, k]
    p = phi[i, j, k]
    adv_phi = vx * grad_phi[0, i, j, k] + vy * grad_phi[1, i, j, k] + vz * grad_phi[2, i, j, k]
    lap_phi = lap_at(phi, i, im, ip, j, jm, jp, k, km, kp, inv6h2)
    grad_norm = absgrad[i, j, k]
    relaxation = relaxation_rate * (
        p * (1.0 - p * p) + width_squared * (lap_phi + mean[i, j, k] * grad_norm)
    )
    dphi[i, j, k] = -adv_phi + relaxation
    # ĉ R_φ: its integral is twice the rate of change of the diffuse area by the relaxation
    relaxation_stretch[i, j, k] = mean[i, j, k] * relaxation
    sx, sy, sz = grad_at(sigma, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    adv_sigma = vx * sx + vy * sy + vz * sz
    lap_sigma = lap_at(sigma, i, im, ip, j, jm, jp, k, km, kp, inv6h2)
    dsigma[i, j, k] = (
        -adv_sigma + tension_stiffness * gate[i, j, k] * (1.0 - profile_weight * p * p) * sdiv
        + tension_diffusivity * lap_sigma
    )


_rates_at, _rates_at_row_end = jit_point(_rates_point)


@jit_parallel
def _rates_kernel(
    phi,
    sigma,
    grad_phi,
    normal,
    absgrad,
    gate,
    mean,
    u,
    y,
    shear_rate,
    relaxation_rate,
    width_squared,
    tension_stiffness,
    tension_diffusivity,
    profile_weight,
    h,
    plus,
    minus,
    surface_divergence,
    dphi,
    dsigma,
    relaxation_stretch,
):
    """∂φ/∂t (C11) and ∂σ/∂t (Eq. 12, C13) in one pass; also stores ∇_s·v."""
    n = phi.shape[0]
    inv12h = 1.0 / (12.0 * h)
    inv6h2 = 1.0 / (6.0 * h * h)
    ux, uy, uz = u[0], u[1], u[2]
    coefficients = (shear_rate, relaxation_rate, width_squared, tension_stiffness,
                    tension_diffusivity, profile_weight, inv12h, inv6h2)
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            applied = shear_rate * y[j]
            _rates_at_row_end(phi, sigma, grad_phi, normal, absgrad, gate, mean,
                              ux, uy, uz, applied, coefficients, surface_divergence, dphi, dsigma,
                              relaxation_stretch,
                              i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _rates_at(phi, sigma, grad_phi, normal, absgrad, gate, mean,
                          ux, uy, uz, applied, coefficients, surface_divergence, dphi, dsigma,
                              relaxation_stretch,
                          i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _rates_at_row_end(phi, sigma, grad_phi, normal, absgrad, gate, mean,
                              ux, uy, uz, applied, coefficients, surface_divergence, dphi, dsigma,
                              relaxation_stretch,
                              i, im, ip, j, jm, jp, n - 1, n - 2, 0)


@jit_parallel
def _sharpened_profile(phi, grad_phi, sharpness, profile, grad_profile):
    """ψ = tanh(s artanh φ) and ∇ψ = s (1 − ψ²)/(1 − φ²) ∇φ, with ψ = ±1, ∇ψ = 0 where
    |φ| ≥ 1 (s = 1/``viscosity_width_ratio``)."""
    n = phi.shape[0]
    for i in numba.prange(n):
        for j in range(n):
            for k in range(n):
                p = phi[i, j, k]
                if p >= 1.0 or p <= -1.0:
                    psi = 1.0 if p > 0.0 else -1.0
                    slope = 0.0
                else:
                    psi = math.tanh(sharpness * math.atanh(p))
                    slope = sharpness * (1.0 - psi * psi) / (1.0 - p * p)
                profile[i, j, k] = psi
                grad_profile[0, i, j, k] = slope * grad_phi[0, i, j, k]
                grad_profile[1, i, j, k] = slope * grad_phi[1, i, j, k]
                grad_profile[2, i, j, k] = slope * grad_phi[2, i, j, k]


@jit_parallel
def _normal_flux(grad_sigma, normal, gate, diffusivity, flux):
    """flux = f D_n (n̂·∇σ) n̂, the flux of the normal relaxation of σ (in place over ∇σ allowed)."""
    n = gate.shape[0]
    for i in numba.prange(n):
        for j in range(n):
            for k in range(n):
                nx, ny, nz = normal[0, i, j, k], normal[1, i, j, k], normal[2, i, j, k]
                along = diffusivity * gate[i, j, k] * (
                    nx * grad_sigma[0, i, j, k] + ny * grad_sigma[1, i, j, k]
                    + nz * grad_sigma[2, i, j, k])
                flux[0, i, j, k] = along * nx
                flux[1, i, j, k] = along * ny
                flux[2, i, j, k] = along * nz


class VesicleModel:
    """Evaluate the rates of (φ, σ) for one parameter set on one grid; owns all scratch fields."""

    def __init__(self, parameters: SimulationParameters, grid: Grid):
        self.parameters = parameters
        self.grid = grid
        shape = grid.shape
        self.grad_phi = np.zeros((3,) + shape)
        self.absgrad = np.zeros(shape)
        self.normal = np.zeros((3,) + shape)
        self.gate = np.zeros(shape)
        self.surface_delta = np.zeros(shape)
        self.mean_curvature = np.zeros(shape)
        self.gaussian_curvature = np.zeros(shape)
        self.laplace_beltrami_mean = np.zeros(shape)
        self.surface_divergence = np.zeros(shape)
        self._relaxation_stretch = np.zeros(shape)
        self._work = np.zeros((3,) + shape)
        self._plus, self._minus = neighbour_tables(grid.points)
        self._y = np.ascontiguousarray(grid.coordinates)
        self.stokes = StokesSolver(
            grid,
            viscosity_inside=parameters.viscosity_ratio,
            viscosity_outside=1.0,
            shear_rate=parameters.shear_rate,
            threads=parameters.threads,
            planning=parameters.fftw_planning,
            tolerance=parameters.stokes_tolerance,
            history=0 if parameters.uses_direct_stokes else STOKES_HISTORY,
        )
        self._direct = parameters.uses_direct_stokes
        self._spectral_stretch = (SpectralStretch(grid, parameters.threads, parameters.fftw_planning)
                                  if parameters.tension_stretch_gradient == "spectral" else None)
        self._viscosity_profile = self._viscosity_gradient = None
        self._laplacians = None
        self._normal_flux = self._normal_relaxation = None
        self._foot_stretch = None
        self._foot_sigma = None
        self.evaluations = 0
        #: True while the tension's warm start holds φ fixed (``rates`` then gives ∂φ/∂t = 0)
        self.phase_field_frozen = False
        #: A_d⁰ (R²): the diffuse area of the initial shape at the target τ on this grid
        self.target_diffuse_area = (
            self._initial_diffuse_area() if parameters.area_relaxation_time is not None else None)
        #: V_d⁰ (R³): the diffuse volume ∫(1 − φ)/2 dV that ``conserve_volume`` relaxes to when
        #: the constraints hold the φ = 0 surface (None: the diffuse volume is held as it is)
        self.target_diffuse_volume = None
        #: (A⁰, V⁰) (R², R³) of the initial shape's φ = 0 surface on this grid, held by
        #: ``constraint_surface = "level_set"`` (None otherwise)
        self.level_set_targets = (
            mesh_area_volume(*membrane_mesh(initial_phase_field_of(parameters, grid.coordinates),
                                            grid.spacing))
            if parameters.constraint_surface == "level_set" else None)
        self._step_started = False

    def _initial_diffuse_area(self) -> float:
        """½∫|∇φ| dV (R²) of the initial shape of the parameters (not of a seed run's state) on
        this grid: the reference of the area constraint. It is taken on the grid, not from the
        sharp area 4π τ^(−2/3) plus the profile's width correction (2π³/3) ε² of a tanh
        profile, because the discrete |∇φ| of a profile of ε/h ≈ 1 is 1–2 % below the continuum
        one; the same discretisation then measures the state and its reference."""
        self.geometry(initial_phase_field_of(self.parameters, self.grid.coordinates))
        return self.diffuse_area()

    def diffuse_area(self) -> float:
        """A_d = ½∫|∇φ| dV (R²) of the last evaluated φ: the membrane area to O(ε²)."""
        return 0.5 * float(self.absgrad.sum()) * self.grid.cell_volume

    @property
    def velocity(self) -> np.ndarray:
        """The periodic disturbance velocity u of the last evaluation (3, N, N, N), R/τ_κ."""
        return self.stokes.velocity

    def geometry(self, phi: np.ndarray) -> None:
        """Compute n̂, |∇φ|, f, δ_shape, ĉ, Ĝ and Δ_s ĉ for φ (steps 1–3)."""
        h = self.grid.spacing
        p = self.parameters
        normal_field(
            phi,
            h,
            p.interface_width,
            self.grad_phi,
            self.absgrad,
            self.normal,
            self.gate,
            self.surface_delta,
        )
        curvatures(self.normal, h, self.mean_curvature, self.gaussian_curvature)
        if p.bending_force == "helfrich":
            laplace_beltrami(
                self.mean_curvature, self.normal, h, self._work, self.laplace_beltrami_mean
            )

    def forces(self, sigma: np.ndarray) -> np.ndarray:
        """Fill the Stokes solver's force buffer with F_c + F_σ (step 4) and return it."""
        h = self.grid.spacing
        p = self.parameters
        force = self.stokes.force
        helfrich = p.bending_force == "helfrich"
        membrane_force(
            sigma,
            self.grad_phi,
            self.normal,
            self.gate,
            self.surface_delta,
            self.mean_curvature,
            self.gaussian_curvature,
            self.laplace_beltrami_mean,
            h,
            force,
            spontaneous_curvature=p.spontaneous_curvature,
            include_bending=helfrich,
        )
        if not helfrich:
            variational_bending_force(
                self.mean_curvature,
                self.absgrad,
                self.grad_phi,
                self.normal,
                self.gate,
                h,
                p.interface_width,
                self._work,
                force,
                spontaneous_curvature=p.spontaneous_curvature,
            )
        return force

    def solve_flow(self, phi: np.ndarray) -> np.ndarray:
        """Solve for u from the force buffer (step 5), warm-starting the contrast solve."""
        if self._direct:
            return self.stokes.solve_uniform()
        profile, grad_profile = self.viscosity_profile(phi)
        return self.stokes.solve_contrast(profile, grad_profile,
                                          initial_guess=self.stokes.velocity)

    def viscosity_profile(self, phi: np.ndarray):
        """ψ and ∇ψ (1/R) of the viscosity η(φ) = η_ref + η'ψ, η' = (η_out − η_in)/2
        (docs/physics.md, "Viscosity profile").

        The paper's η is linear in φ (ψ = φ, ``viscosity_width_ratio`` w = 1), so η changes over
        the whole profile φ = tanh(r/(√2ε)). ψ = tanh(artanh(φ)/w) is the same profile with the
        width w ε: the same sharp limit, a viscosity jump closer to the membrane. ∇ψ follows from
        ∇φ by the chain rule, dψ/dφ = (1 − ψ²)/(w(1 − φ²)), so no new stencil is needed; |φ| ≥ 1
        (over- and undershoots of the discrete profile) maps to ψ = ±1 with ∇ψ = 0.
        """
        ratio = self.parameters.viscosity_width_ratio
        if ratio == 1.0:
            return phi, self.grad_phi
        if self._viscosity_profile is None:
            self._viscosity_profile = np.empty_like(phi)
            self._viscosity_gradient = np.empty_like(self.grad_phi)
        _sharpened_profile(phi, self.grad_phi, 1.0 / ratio, self._viscosity_profile,
                           self._viscosity_gradient)
        return self._viscosity_profile, self._viscosity_gradient

    def begin_step(self) -> None:
        """Mark the start of a time step: the λ ≠ 1 Stokes solve forgets the solutions of earlier
        steps that its initial guess is combined from, so that a step depends on its start state
        only and a resumed run repeats an uninterrupted one bit for bit. The step's first
        evaluation then resets the targets of the level-set constraints (:meth:`follow_level_set`)."""
        self.stokes.forget_history()
        self._step_started = True

    def diffuse_volume(self, phi: np.ndarray) -> float:
        """V_d = ∫(1 − φ)/2 dV (R³): the enclosed volume to O(ε²)."""
        return 0.5 * (phi.size - float(phi.sum())) * self.grid.cell_volume

    def follow_level_set(self, phi: np.ndarray) -> None:
        """Set the diffuse targets A_d⁰, V_d⁰ so that the constraints hold the φ = 0 surface at the
        area A⁰ and volume V⁰ of the initial shape (``constraint_surface = "level_set"``;
        docs/physics.md, "Area constraint").

        The diffuse integrals differ from the φ = 0 surface's area and volume by O(ε²) offsets
        that depend on the shape (its curvature on the scale ε, the profile's distortion where
        the phase-field relaxation does not cancel the curvature flow), so holding A_d fixed lets
        the measured area move while the shape changes. With the offsets measured on the step's
        starting state (marching cubes, :func:`vesiclecore.shape_measures.membrane_mesh`),
        A_d⁰ = A⁰ + (A_d − A) and V_d⁰ = V⁰ + (V_d − V): the constraints' errors A_d − A_d⁰ and
        V_d − V_d⁰ are those of the φ = 0 surface, with the offset frozen over the step. The
        targets are functions of the state, so a resumed run needs nothing more from its
        checkpoint. In the sharp limit the offsets vanish and so does the difference from the
        diffuse constraints. Uses ``absgrad`` of the last geometry, which must be that of φ.
        """
        try:
            area, volume = mesh_area_volume(*membrane_mesh(phi, self.grid.spacing))
        except ValueError as error:  # no φ = 0 surface left: the run fails with this reason
            raise UnhealthyState(f"{error} (the level-set constraints)") from None
        area_0, volume_0 = self.level_set_targets
        self.target_diffuse_area = area_0 + (self.diffuse_area() - area)
        if self.parameters.conserve_volume:
            self.target_diffuse_volume = volume_0 + (self.diffuse_volume(phi) - volume)

    def rates(self, phi, sigma, dphi, dsigma) -> None:
        """Fill dphi = ∂φ/∂t and dsigma = ∂σ/∂t at the state (φ, σ)."""
        p = self.parameters
        self.geometry(phi)
        if self._step_started:
            self._step_started = False
            if self.level_set_targets is not None:
                self.follow_level_set(phi)
        self.forces(sigma)
        u = self.solve_flow(phi)
        if self._spectral_stretch is None:
            projected_divergence(u, self.normal, self.grid.spacing, self.surface_divergence)
        else:  # tension_stretch_gradient: spectral (the kernel adds the shear's −γ n_x n_y)
            self._spectral_stretch.fill(u, self.normal, self.surface_divergence)
        _rates_kernel(
            phi, sigma, self.grad_phi, self.normal, self.absgrad, self.gate, self.mean_curvature,
            u, self._y, p.shear_rate, 1.0 / p.phase_field_relaxation_time, p.interface_width**2,
            p.resolved_tension_stiffness, p.tension_diffusivity,
            1.0 if p.tension_source_weight == "profile" else 0.0,
            self.grid.spacing, self._plus, self._minus,
            self.surface_divergence, dphi, dsigma, self._relaxation_stretch,
        )
        if p.tension_grid_damping > 0.0:
            self._add_grid_damping(sigma, dsigma)
        if p.tension_normal_relaxation_time is not None:
            self._add_normal_relaxation(sigma, dsigma)
        if p.tension_source_extension == "normal":
            self._add_foot_point_source(phi, dsigma)
        if p.tension_extension_strain is not None:
            self._add_extension_relaxation(phi, sigma, dsigma)
        if p.tension_source == "interface":
            self._add_relaxation_stretch(dsigma)
        if p.area_relaxation_time is not None:
            self._add_area_constraint(dsigma)
        if p.conserve_volume:
            self._enforce_volume(phi, dphi)
        if self.phase_field_frozen:
            dphi[...] = 0.0
        self.evaluations += 1

    def foot_point_stretch(self, phi: np.ndarray) -> np.ndarray:
        """∇_s·v at the foot point on φ = 0 of every point of the gate, from the last evaluation's
        ``surface_divergence`` (:func:`vesiclecore.source_extension.at_foot_points`)."""
        if self._foot_stretch is None:
            self._foot_stretch = np.empty_like(phi)
        at_foot_points(phi, self.gate, self.normal, self.surface_divergence,
                       self.parameters.interface_width, self.grid.spacing, self._foot_stretch)
        return self._foot_stretch

    def _add_foot_point_source(self, phi: np.ndarray, dsigma: np.ndarray) -> None:
        """Move the source of Eq. 12 from each level set's stretch to the membrane's
        (``tension_source_extension: normal``): + T f (1 − wφ²)(∇_s·v(x₀) − ∇_s·v)."""
        p = self.parameters
        add_foot_point_source(phi, self.gate, self.surface_divergence,
                              self.foot_point_stretch(phi), p.resolved_tension_stiffness,
                              1.0 if p.tension_source_weight == "profile" else 0.0, dsigma)

    def _add_extension_relaxation(self, phi: np.ndarray, sigma: np.ndarray,
                                  dsigma: np.ndarray) -> None:
        """Add f (σ(x₀) − σ)/τ_e to ∂σ/∂t, τ_e = ``tension_extension_strain``/γ (docs/physics.md,
        "Extending the membrane's tension off φ = 0").

        Sharp-interface methods carry a surface field off its surface as a field constant along
        the normals. Here every point of the gate relaxes towards σ at its foot point x₀ on
        φ = 0 (trilinear interpolation, :func:`vesiclecore.source_extension.at_foot_points`) in
        ≈ τ_e, so that the level sets of the shell carry the membrane's tension, while on φ = 0
        itself x₀ = x and the term vanishes. Without it the tension varies across the shell:
        the level sets are sheared past each other with the tank-treading flow, and under
        strong shear that variation reaches the grid scale, where only the grid damping holds
        it, at the cost of a stretch of the membrane.
        """
        if self._foot_sigma is None:
            self._foot_sigma = np.empty_like(sigma)
        p = self.parameters
        at_foot_points(phi, self.gate, self.normal, sigma, p.interface_width, self.grid.spacing,
                       self._foot_sigma)
        add_extension_relaxation(self.gate, sigma, self._foot_sigma, p.tension_extension_rate,
                                 dsigma)

    def _add_relaxation_stretch(self, dsigma: np.ndarray) -> None:
        """Add T f ε̇_φ to ∂σ/∂t: the areal strain rate of the membrane by the phase-field
        relaxation, ε̇_φ = (dA_d/dt)_φ / A_d with (dA_d/dt)_φ = ½∫ ĉ R_φ dV and A_d = ½∫|∇φ| dV
        (tension_source "interface", docs/physics.md "Tension source").

        The flow's stretching enters σ point by point (∇_s·v, Eq. 12); the level sets' own motion
        under the relaxation R_φ = ε_φ[φ(1 − φ²) + ε²(∇²φ + ĉ|∇φ|)] stretches them too, by −w ĉ
        with w = −R_φ/|∇φ|, which the paper's σ does not see, so the area the relaxation removes
        is never restored. Its membrane average is used: the local form divides by |∇φ|, which
        is small in the gate's tails, and made the coupled system unstable.
        """
        diffuse_area = float(self.absgrad.sum())  # 2 A_d / dV
        if diffuse_area > 0.0:
            strain_rate = float(self._relaxation_stretch.sum()) / diffuse_area
            dsigma += (self.parameters.resolved_tension_stiffness * strain_rate) * self.gate

    def _add_grid_damping(self, sigma: np.ndarray, dsigma: np.ndarray) -> None:
        """Add −D(−∇²)^m σ to ∂σ/∂t, D = rate/Λ^m (``tension_grid_damping``, m =
        ``tension_grid_damping_order``; docs/physics.md, "Tension regularisation at high C_κ").

        The central differences of the force (∇_sσ) and of ∇_s·v do not see σ's 2h modes, so
        nothing in Eq. 12 damps them but the slow D_σ∇²σ, and under strong shear they grow. The
        operator damps them at the chosen rate while a mode of Laplacian eigenvalue μ is damped
        at (μ/Λ)^m times that rate (9·10⁻⁶ for q = 1/R at h = R/8 and m = 2): the grid-scale
        regularisation without the area cost of a large D_σ. σ's profile across the membrane is
        not that smooth: it varies over ≈ ε, close to the grid scale, and a sech² bump of width
        √2 ε at ε/h = 1.2 is damped at 1.9 % of the rate for m = 2, 0.45 % for m = 4. What the
        damping removes there the source T f (1 − φ²)∇_s·v restores, as a stretch of the
        membrane: a higher m leaves a smaller residual stretch.
        """
        h = self.grid.spacing
        if self._laplacians is None:
            self._laplacians = (np.empty_like(sigma), np.empty_like(sigma))
        first, second = self._laplacians
        order = self.parameters.tension_grid_damping_order
        laplacian(sigma, h, out=first)
        for _ in range(order - 1):
            laplacian(first, h, out=second)
            first, second = second, first
        # first = (∇²)^m σ; −D(−∇²)^m σ = −D(−1)^m (∇²)^m σ
        first *= self.parameters.tension_hyperdiffusivity(h) * (-1.0) ** order
        dsigma -= first

    def _add_normal_relaxation(self, sigma: np.ndarray, dsigma: np.ndarray) -> None:
        """Add ∇·(f D_n n̂ n̂·∇σ) to ∂σ/∂t, D_n = ε²/τ_n (``tension_normal_relaxation_time``;
        docs/physics.md, "Tension regularisation at high C_κ").

        Eq. 12 gives every level set in the gate its own tension, driven by its own stretch,
        while the force that answers σ is weighted by the profile: the outer level sets, weakly
        held, grow tensions of their own, and σ varies across the shell on the scale ε, which
        the grid damping then erodes at the cost of a stretch of the membrane. This diffusion
        along n̂ only relaxes σ towards a field constant along the normals — the extension of
        the membrane's tension off the membrane of sharp-interface methods — in a time ≈ τ_n,
        and leaves its variation along the membrane alone: n̂·∇σ = 0 for σ constant along the
        normals, so the sharp-interface limit is kept. Two stencil passes and a point-wise one.
        Measured, it stretches the membrane more: the source still penalises each level set's
        own stretch, which the flow makes differ across the shell, and rebuilds the difference
        that this term removes (docs/physics.md, "What sets the membrane's stretch").
        """
        h = self.grid.spacing
        if self._normal_flux is None:
            self._normal_flux = np.empty((3,) + sigma.shape)
            self._normal_relaxation = np.empty_like(sigma)
        flux = self._normal_flux
        gradient(sigma, h, out=flux)
        _normal_flux(flux, self.normal, self.gate, self.parameters.tension_normal_diffusivity,
                     flux)
        divergence(flux, h, out=self._normal_relaxation)
        dsigma += self._normal_relaxation

    def _add_area_constraint(self, dsigma: np.ndarray) -> None:
        """Add T f (A_d − A_d⁰)/(A_d⁰ τ_A) to ∂σ/∂t (``area_relaxation_time`` τ_A; docs/physics.md,
        "Area constraint").

        The penalty σ = T ξ answers a local stretch ξ, so any area lost while σ builds up (the
        start-up, the phase-field relaxation, discretisation) stays lost. This term integrates
        the global areal strain of the diffuse membrane into σ as well: σ then falls (the
        membrane is pushed outwards) until A_d is back at its reference, in a time ≈ τ_A, a
        proportional–integral control of the area in which the local penalty is the
        proportional part. A uniform change of σ along the membrane changes no tangential force,
        so the flow on the membrane is untouched at steady area. In the sharp limit A_d → A and
        the term is the relaxation of a global area multiplier, so that limit is kept.
        """
        strain = (self.diffuse_area() - self.target_diffuse_area) / self.target_diffuse_area
        p = self.parameters
        dsigma += (p.resolved_tension_stiffness * strain / p.area_relaxation_time) * self.gate

    def _enforce_volume(self, phi: np.ndarray, dphi: np.ndarray) -> None:
        """Add c f|∇φ| to ∂φ/∂t with c such that the diffuse volume V_d = ∫(1 − φ)/2 is constant,
        or, when the constraints hold the φ = 0 surface, relaxes to its target V_d⁰ in
        τ_A (``area_relaxation_time``): dV_d/dt = (V_d⁰ − V_d)/τ_A (:meth:`follow_level_set`).

        The continuous model conserves volume (∇·v = 0, and the relaxation term moves no level set
        to leading order); the discretisation loses a little (O(h²) per τ_κ). This correction is a
        uniform normal displacement of the membrane, the Lagrange multiplier of the volume
        constraint; it is off by default (the paper has none).
        """
        weight = self.gate * self.absgrad
        total_weight = float(weight.sum())
        if total_weight > 0.0:
            wanted_sum = 0.0  # Σ ∂φ/∂t: dV_d/dt = −½ Σ ∂φ/∂t dV
            if self.target_diffuse_volume is not None:
                volume_rate = ((self.target_diffuse_volume - self.diffuse_volume(phi))
                               / self.parameters.area_relaxation_time)
                wanted_sum = -2.0 * volume_rate / self.grid.cell_volume
            dphi -= ((float(dphi.sum()) - wanted_sum) / total_weight) * weight
