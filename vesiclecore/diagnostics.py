"""Diagnostics of one state: what the run file records as time series (docs/interfaces.md).

Area, volume and reduced volume are those of the φ = 0 surface (marching cubes); the diffuse
integrals V_d = ∫(1 − φ)/2 dV and A_d = ∫|∇φ|/2 dV, which carry O(ε²) biases but are what the
model conserves, are kept as extra diagnostics. E_b = κ/2 ∫(ĉ − c0)² δ_shape dV (Eq. 5).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vesiclecore.geometry import projected_divergence
from vesiclecore.model import VesicleModel
from vesiclecore.operators import gradient, laplacian
from vesiclecore.shape_measures import (
    gyration_tensor,
    inclination_angle,
    membrane_mesh,
    mesh_area_volume,
    principal_semi_axes,
    reduced_volume,
    values_on_membrane,
)
from vesiclecore.spectral_stretch import SpectralStretch
from vesiclecore.step_control import max_flow_speed

__all__ = ["Sample", "measure", "MEMBRANE_PHI", "tension_budget", "TENSION_BUDGET_TERMS",
           "TENSION_BUDGET_STRETCHES", "spectral_surface_divergence", "membrane_stretches"]

#: points with |φ| below this value (|r| ≲ 0.8 ε) count as "on the membrane" for the local stretch
MEMBRANE_PHI = 0.5


@dataclass(frozen=True)
class Sample:
    """Diagnostics of one state (units: R, τ_κ, κ)."""

    time: float
    volume: float
    area: float
    reduced_volume_measured: float
    diffuse_volume: float
    diffuse_area: float
    bending_energy: float
    inclination_angle: float
    semi_axes: tuple[float, float, float]
    max_local_stretch: float
    membrane_stretch: float
    tension_mean: float
    velocity_max: float


def measure(time: float, phi: np.ndarray, sigma: np.ndarray, model: VesicleModel) -> Sample:
    """Return the diagnostics of (φ, σ); the model must hold the geometry and flow of this state
    (call ``RK4Stepper.prepare`` first)."""
    grid = model.grid
    h = grid.spacing
    dv = grid.cell_volume
    p = model.parameters
    vertices, faces = membrane_mesh(phi, h)
    area, volume = mesh_area_volume(vertices, faces)
    delta = model.surface_delta
    curvature = model.mean_curvature - p.spontaneous_curvature
    bending_energy = 0.5 * float(np.sum(curvature * curvature * delta)) * dv
    gyration = gyration_tensor(phi, h)
    semi_axes, _axes = principal_semi_axes(gyration)
    membrane = np.abs(phi) < MEMBRANE_PHI
    stretch = float(np.max(np.abs(model.surface_divergence[membrane]))) if membrane.any() else 0.0
    # the same on the φ = 0 surface itself: the shell |φ| < 0.5 adds the O(ε) stretch of the
    # level sets off the membrane, which the sharp limit does not have
    membrane_stretch = float(np.max(np.abs(values_on_membrane(model.surface_divergence,
                                                              vertices, h))))
    weight = float(np.sum(delta))
    tension = float(np.sum(sigma * delta)) / weight if weight > 0 else 0.0
    speed = max_flow_speed(model.velocity)
    return Sample(
        time=float(time),
        volume=volume,
        area=area,
        reduced_volume_measured=reduced_volume(volume, area),
        diffuse_volume=model.diffuse_volume(phi),
        diffuse_area=model.diffuse_area(),
        bending_energy=bending_energy,
        inclination_angle=inclination_angle(gyration),
        semi_axes=tuple(float(a) for a in semi_axes),
        max_local_stretch=stretch,
        membrane_stretch=membrane_stretch,
        tension_mean=tension,
        velocity_max=speed,
    )


#: the terms of ∂σ/∂t that :func:`tension_budget` separates, in the order of Eq. 12 and its options
TENSION_BUDGET_TERMS = ("source", "advection", "diffusion", "grid_damping",
                        "normal_relaxation", "extension", "relaxation_stretch", "area_constraint")


#: the stretches ∇_s·v (1/τ_κ) that :func:`tension_budget` returns beside the terms: with the
#: stencil gradient of Appendix C and with the flow's exact gradient (:func:`membrane_stretches`)
TENSION_BUDGET_STRETCHES = ("stretch", "stretch_spectral")


def tension_budget(phi: np.ndarray, sigma: np.ndarray, model: VesicleModel) -> dict[str, np.ndarray]:
    """Return the terms of ∂σ/∂t (κ/R²/τ_κ) on the φ = 0 surface, one value per mesh vertex.

    ∂σ/∂t = T f (1 − wφ²)∇_s·v − v·∇σ + D_σ∇²σ − D(−∇²)^m σ [+ ∇·(f D_n n̂ n̂·∇σ)]
    [+ f (σ(x₀) − σ)/τ_e] [+ T f ε̇_φ] [+ area constraint]
    (Eq. 12 with the options of :mod:`vesiclecore.model`), each term under its name in
    :data:`TENSION_BUDGET_TERMS` (absent options as zeros), ``total`` the model's own ∂σ/∂t and
    ``stretch`` ∇_s·v (1/τ_κ) with the stencil gradient of Appendix C, ``stretch_spectral`` the
    same with the exact gradient of the computed flow (the source reads the one that
    ``tension_stretch_gradient`` names). Where σ is steady the source, and so the membrane's
    stretch ∇_s·v, balances the others: the budget says which one sets the residual stretch.
    Evaluates the rates of (φ, σ) once (the model then holds that state's geometry and flow).
    """
    p = model.parameters
    grid = model.grid
    h = grid.spacing
    dphi = np.zeros_like(phi)
    total = np.zeros_like(sigma)
    model.rates(phi, sigma, dphi, total)
    stiffness = p.resolved_tension_stiffness
    profile_weight = 1.0 if p.tension_source_weight == "profile" else 0.0
    stretch = (model.foot_point_stretch(phi) if p.tension_source_extension == "normal"
               else model.surface_divergence)  # the stretch the source reads
    terms = {"source": stiffness * model.gate * (1.0 - profile_weight * phi * phi) * stretch}
    grad_sigma = gradient(sigma, h)
    u = model.velocity
    applied = p.shear_rate * grid.coordinates[None, :, None]
    terms["advection"] = -((u[0] + applied) * grad_sigma[0] + u[1] * grad_sigma[1]
                           + u[2] * grad_sigma[2])
    terms["diffusion"] = p.tension_diffusivity * laplacian(sigma, h)
    optional = {
        "grid_damping": (p.tension_grid_damping > 0.0,
                         lambda out: model._add_grid_damping(sigma, out)),
        "normal_relaxation": (p.tension_normal_relaxation_time is not None,
                              lambda out: model._add_normal_relaxation(sigma, out)),
        "extension": (p.tension_extension_strain is not None,
                      lambda out: model._add_extension_relaxation(phi, sigma, out)),
        "relaxation_stretch": (p.tension_source == "interface", model._add_relaxation_stretch),
        "area_constraint": (p.area_relaxation_time is not None, model._add_area_constraint),
    }
    for name, (active, add) in optional.items():
        term = np.zeros_like(sigma)
        if active:
            add(term)
        terms[name] = term
    terms["total"] = total
    stretches = _stretch_fields(model)
    terms["stretch"], terms["stretch_spectral"] = stretches["stencil"], stretches["spectral"]
    vertices, _faces = membrane_mesh(phi, h)
    return {name: values_on_membrane(field, vertices, h) for name, field in terms.items()}


def spectral_surface_divergence(velocity: np.ndarray, normal: np.ndarray, shear_rate: float,
                                grid) -> np.ndarray:
    """Return ∇_s·v = (1 − n̂n̂):∇v (1/τ_κ) with ∇v the exact derivative of the flow's Fourier
    series, v = u + γ y x̂ (``velocity`` the disturbance u, (3, z, y, x), components (x, y, z)):
    :class:`vesiclecore.spectral_stretch.SpectralStretch` plus the imposed shear's −γ n_x n_y.
    Unlike the model's stencil (Appendix C), which sees a grid-scale mode hardly at all, it sees
    the flow's grid-scale part too.
    """
    stretch = SpectralStretch(grid, planning="estimate").fill(velocity, normal, np.empty(grid.shape))
    return stretch - shear_rate * normal[0] * normal[1]


def membrane_stretches(phi: np.ndarray, sigma: np.ndarray, model: VesicleModel) -> dict[str, np.ndarray]:
    """Return ∇_s·v (1/τ_κ) on the φ = 0 vertices at the state (φ, σ), read two ways: ``stencil``,
    with the isotropic stencil of Appendix C (what the source reads by default), and
    ``spectral``, with the exact gradient of the flow (:func:`spectral_surface_divergence`),
    whatever ``tension_stretch_gradient`` the model has. Evaluates the rates once."""
    model.rates(phi, sigma, np.zeros_like(phi), np.zeros_like(sigma))
    h = model.grid.spacing
    vertices, _faces = membrane_mesh(phi, h)
    return {name: values_on_membrane(field, vertices, h)
            for name, field in _stretch_fields(model).items()}


def _stretch_fields(model: VesicleModel) -> dict[str, np.ndarray]:
    """∇_s·v (1/τ_κ) on the grid of the model's last rate evaluation, ``stencil`` and ``spectral``."""
    p, grid = model.parameters, model.grid
    stencil = np.empty(grid.shape)
    projected_divergence(model.velocity, model.normal, grid.spacing, stencil)
    stencil -= p.shear_rate * model.normal[0] * model.normal[1]  # the imposed shear's part
    return {"stencil": stencil,
            "spectral": spectral_surface_divergence(model.velocity, model.normal, p.shear_rate,
                                                    grid)}
