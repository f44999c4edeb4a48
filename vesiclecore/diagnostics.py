"""Diagnostics of one state: what the run file records as time series (docs/interfaces.md).

Area, volume and reduced volume are those of the φ = 0 surface (marching cubes); the diffuse
integrals V_d = ∫(1 − φ)/2 dV and A_d = ∫|∇φ|/2 dV, which carry O(ε²) biases but are what the
model conserves, are kept as extra diagnostics. E_b = κ/2 ∫(ĉ − c0)² δ_shape dV (Eq. 5).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vesiclecore.model import VesicleModel
from vesiclecore.shape_measures import (
    gyration_tensor,
    inclination_angle,
    membrane_mesh,
    mesh_area_volume,
    principal_semi_axes,
    reduced_volume,
)

__all__ = ["Sample", "measure", "MEMBRANE_PHI"]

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
    weight = float(np.sum(delta))
    tension = float(np.sum(sigma * delta)) / weight if weight > 0 else 0.0
    speed = float(np.sqrt(np.max(np.sum(model.velocity**2, axis=0))))
    return Sample(
        time=float(time),
        volume=volume,
        area=area,
        reduced_volume_measured=reduced_volume(volume, area),
        diffuse_volume=float(np.sum(0.5 * (1.0 - phi))) * dv,
        diffuse_area=model.diffuse_area(),
        bending_energy=bending_energy,
        inclination_angle=inclination_angle(gyration),
        semi_axes=tuple(float(a) for a in semi_axes),
        max_local_stretch=stretch,
        tension_mean=tension,
        velocity_max=speed,
    )
