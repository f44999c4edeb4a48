"""The membrane tension as a Lagrange multiplier of local inextensibility, for evaluation.

Eq. 12 makes σ a field that relaxes towards local inextensibility at the rate T: the membrane
stretches a little (∇_s·v ≠ 0) wherever the flow changes faster than σ can follow, and the grid
damping of σ leaves a residual stretch of its own (docs/physics.md, "What sets the membrane's
stretch"). The sharp model's tension is instead the Lagrange multiplier σ* for which the flow
leaves the membrane unstretched. At fixed φ the map σ ↦ ∇_s·v[σ] is affine (the force F_σ is
linear in σ, the Stokes flow linear in the force), so σ* solves a linear system with the Stokes
operator inside. This module solves it at one state and compares the flow it gives with that of
the run's own σ; it does not integrate in time with σ*.

The system, on the band B = {|φ| < ``band_phi``} (the shell where the tension source acts; the
level sets further out carry almost no force):

    W^½ (D[S x] − D[0]) = −W^½ D[0],   σ* = S x,

with D[σ] = (1 − n̂n̂):∇v the surface divergence of the flow of F_c + F_σ plus the shear (the
quantity of Eq. 12), W = f (1 − φ²) the tension source's weight, x the unknowns on B (zero
outside) and S a Gaussian smoothing of width ℓ = ``smoothing_cells`` h. S matters: σ patterns at
the grid scale (the mode behind the grid damping of σ) make almost no flow, so without it GMRES
stagnates and σ* carries grid-scale noise several times the size of the run's σ. Solved with
GMRES (scipy) from the run's σ.

The comparison: the stretch on the φ = 0 surface, σ on it, the velocity difference and the
rotation rate dθ/dt of the shape (from the gyration tensor of φ ± δ ∂φ/∂t) with either σ. A
settled tank-treading run has dθ/dt ≈ 0 with its own σ; the rate with σ* says where θ would go
if the membrane were exactly inextensible, and divided by the rate at which the run's θ
approached its steady value, by how much (a linear-response estimate).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse.linalg import LinearOperator, gmres

from vesiclecore.geometry import projected_divergence
from vesiclecore.model import VesicleModel
from vesiclecore.shape_measures import (
    gyration_tensor,
    inclination_angle,
    membrane_mesh,
    values_on_membrane,
)

__all__ = ["InextensibleTension", "InextensibleSolution", "compare_with_inextensible",
           "rotation_rate", "approach_rate", "INNER_TOLERANCE"]

#: the loosest λ ≠ 1 Stokes tolerance the solve accepts (its own is ≳ 10⁻³)
INNER_TOLERANCE = 1.0e-8


@dataclass(frozen=True)
class InextensibleSolution:
    """σ* (κ/R², whole grid), GMRES's final relative residual and the Stokes solves it took."""

    sigma: np.ndarray
    relative_residual: float
    stokes_solves: int


class InextensibleTension:
    """Solve for the σ* that makes ∇_s·v vanish on the band |φ| < ``band_phi`` (module docs).

    ``tolerance`` is GMRES's relative residual; ``restart`` its Krylov dimension and
    ``max_restarts`` the number of restarts, so at most ``restart · max_restarts`` Stokes solves.
    At λ ≠ 1 each of them is itself iterative, and this solve needs them exact to well below its
    own tolerance (a loose inner solve makes the operator noisy and the outer GMRES stall, at a
    residual of 8–14 % with the runs' 10⁻⁵): the model's ``stokes_tolerance`` must be at most
    :data:`INNER_TOLERANCE`.
    """

    def __init__(self, model: VesicleModel, band_phi: float = 0.9, smoothing_cells: float = 2.0,
                 tolerance: float = 3.0e-3, restart: int = 60, max_restarts: int = 5):
        checks = (("band_phi", band_phi, 0.0 < band_phi < 1.0, "in (0, 1)"),
                  ("smoothing_cells", smoothing_cells, smoothing_cells >= 0.0, ">= 0"),
                  ("tolerance", tolerance, 0.0 < tolerance < 1.0, "in (0, 1)"),
                  ("restart", restart, isinstance(restart, int) and restart >= 1,
                   "an integer >= 1"),
                  ("max_restarts", max_restarts,
                   isinstance(max_restarts, int) and max_restarts >= 1, "an integer >= 1"))
        for name, value, ok, allowed in checks:
            if not ok:
                raise ValueError(f"{name} = {value!r}: must be {allowed}")
        inner = model.parameters.stokes_tolerance
        if not model.parameters.uses_direct_stokes and inner > INNER_TOLERANCE:
            raise ValueError(
                f"stokes_tolerance = {inner:g}: the inextensible tension needs the model's Stokes "
                f"solve to at most {INNER_TOLERANCE:g} (parameters.replace(stokes_tolerance=...))")
        self.model = model
        self.band_phi = band_phi
        self.tolerance = tolerance
        self.restart = restart
        self.max_restarts = max_restarts
        grid = model.grid
        k_z, k_y, k_x = grid.wavenumbers  # of the r2c transform
        squared = k_z[:, None, None] ** 2 + k_y[None, :, None] ** 2 + k_x[None, None, :] ** 2
        self._filter = np.exp(-squared * (smoothing_cells * grid.spacing) ** 2)
        self._divergence = np.zeros(grid.shape)

    def surface_divergence(self, phi: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        """D[σ] = (1 − n̂n̂):∇v (1/τ_κ) of the flow of F_c + F_σ and the shear; the model must
        hold the geometry of φ. Returns an internal buffer."""
        model = self.model
        model.forces(sigma)
        velocity = model.solve_flow(phi)
        projected_divergence(velocity, model.normal, model.grid.spacing, self._divergence)
        self._divergence -= (model.parameters.shear_rate
                             * model.normal[0] * model.normal[1])  # the shear's own part
        return self._divergence

    def _smooth(self, field: np.ndarray) -> np.ndarray:
        return np.fft.irfftn(np.fft.rfftn(field) * self._filter, s=field.shape, axes=(0, 1, 2))

    def solve(self, phi: np.ndarray, guess: np.ndarray | None = None) -> InextensibleSolution:
        """σ* at φ, GMRES started from x = ``guess`` on the band (default 0)."""
        model = self.model
        model.geometry(phi)
        band = np.abs(phi) < self.band_phi
        weight = np.sqrt(model.gate[band] * (1.0 - phi[band] ** 2))
        unsmoothed = np.zeros_like(phi)

        def smoothed(x):
            unsmoothed[band] = x
            return self._smooth(unsmoothed)

        free = self.surface_divergence(phi, np.zeros_like(phi))[band].copy()
        solves = [1]

        def apply(x):
            solves[0] += 1
            return weight * (self.surface_divergence(phi, smoothed(x))[band] - free)

        size = int(band.sum())
        operator = LinearOperator((size, size), matvec=apply, dtype=float)
        rhs = -weight * free
        start = guess[band] if guess is not None else None
        x, _info = gmres(operator, rhs, x0=start, rtol=self.tolerance, restart=self.restart,
                         maxiter=self.max_restarts)
        residual = float(np.linalg.norm(apply(x) - rhs) / np.linalg.norm(rhs))
        return InextensibleSolution(smoothed(x), residual, solves[0])


def rotation_rate(phi: np.ndarray, dphi: np.ndarray, spacing: float,
                  delta: float = 1.0e-3) -> float:
    """dθ/dt (rad/τ_κ) of the shape's inclination under ∂φ/∂t = ``dphi`` (central difference of
    the gyration-tensor angle over ±``delta`` τ_κ)."""
    after = inclination_angle(gyration_tensor(phi + delta * dphi, spacing))
    before = inclination_angle(gyration_tensor(phi - delta * dphi, spacing))
    return float((after - before) / (2.0 * delta))


def approach_rate(times, angles, start_time: float = 1.0) -> float:
    """Rate k (1/τ_κ) of θ(t) = θ∞ + A e^(−k t), fitted to the samples from ``start_time`` on:
    how fast the run's angle approached its steady value (nan if the fit fails)."""
    from scipy.optimize import curve_fit

    times = np.asarray(times, dtype=float)
    angles = np.asarray(angles, dtype=float)
    late = times >= start_time
    if late.sum() < 5:
        return math.nan

    def model(t, steady, amplitude, rate):
        return steady + amplitude * np.exp(-rate * (t - start_time))

    try:
        fitted, _ = curve_fit(model, times[late], angles[late],
                              p0=(angles[-1], angles[late][0] - angles[-1], 0.5), maxfev=20000)
    except RuntimeError:
        return math.nan
    return float(fitted[2]) if fitted[2] > 0 else math.nan


def compare_with_inextensible(phi: np.ndarray, sigma: np.ndarray, model: VesicleModel,
                              solver: InextensibleTension | None = None) -> dict:
    """The flow of the run's σ against that of σ* at one state (module docs).

    Returns ``dynamic`` and ``inextensible`` entries, each with the stretch ∇_s·v on the φ = 0
    surface (``stretch_max``, ``stretch_rms``, in units of the shear rate, or 1/τ_κ at C_κ = 0),
    σ on it (``sigma_mean``, ``sigma_std``, κ/R²) and ``rotation_rate`` dθ/dt (rad/τ_κ), and
    ``velocity_difference_max`` / ``_rms`` (R/τ_κ) on φ = 0, ``relative_residual`` and
    ``stokes_solves`` of the solve.
    """
    solver = solver or InextensibleTension(model)
    p = model.parameters
    h = model.grid.spacing
    rate = p.shear_rate if p.shear_rate > 0.0 else 1.0
    solution = solver.solve(phi, guess=sigma)
    vertices, _faces = membrane_mesh(phi, h)
    report = {"relative_residual": solution.relative_residual,
              "stokes_solves": solution.stokes_solves, "vertices": int(len(vertices))}
    velocities = {}
    for name, field in (("dynamic", sigma), ("inextensible", solution.sigma)):
        dphi = np.zeros_like(phi)
        dsigma = np.zeros_like(phi)
        model.rates(phi, field, dphi, dsigma)  # ∂φ/∂t, its flow and its ∇_s·v
        stretch = values_on_membrane(model.surface_divergence, vertices, h) / rate
        on_membrane = values_on_membrane(field, vertices, h)
        velocities[name] = model.velocity.copy()
        report[name] = {
            "stretch_max": float(np.max(np.abs(stretch))),
            "stretch_rms": float(np.sqrt(np.mean(stretch**2))),
            "sigma_mean": float(on_membrane.mean()),
            "sigma_std": float(on_membrane.std()),
            "rotation_rate": rotation_rate(phi, dphi, h),
        }
    difference = np.sqrt(np.sum((velocities["inextensible"] - velocities["dynamic"]) ** 2, axis=0))
    on_membrane = values_on_membrane(difference, vertices, h)
    report["velocity_difference_max"] = float(on_membrane.max())
    report["velocity_difference_rms"] = float(np.sqrt(np.mean(on_membrane**2)))
    return report
