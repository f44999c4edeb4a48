"""The inextensible (Lagrange-multiplier) tension: its solve, the rotation rate, the approach fit."""

import math

import numpy as np
import pytest

from vesiclecore.config import SimulationParameters
from vesiclecore.grid import Grid
from vesiclecore.inextensible_tension import (
    InextensibleTension,
    approach_rate,
    compare_with_inextensible,
    rotation_rate,
)
from vesiclecore.initial_state import initial_phase_field_of
from vesiclecore.model import VesicleModel
from vesiclecore.operators import gradient

#: a small sheared prolate: 24³, ε = h = 0.25
SMALL = dict(reduced_volume=0.9, capillary_number=0.5, interface_width=0.25, grid_points=24,
             width_to_spacing=1.0, fftw_planning="estimate", initial_inclination=0.4)


def _state():
    parameters = SimulationParameters(**SMALL)
    grid = parameters.grid()
    return parameters, grid, initial_phase_field_of(parameters, grid.coordinates)


def test_the_inextensible_tension_removes_the_stretch_of_the_membrane():
    """From σ = 0 (a membrane free to stretch) the solve finds the σ* that leaves φ = 0 almost
    unstretched by the shear, while the flow with σ = 0 stretches it at a sizeable fraction of γ.
    (On this coarse grid the level sets near |φ| = 0.9 cannot all be made inextensible with the
    φ = 0 surface: the band's residual stays near 0.1–0.2 while φ = 0 is 10× less stretched.)"""
    parameters, grid, phi = _state()
    model = VesicleModel(parameters, grid)
    solver = InextensibleTension(model, tolerance=1e-3, max_restarts=4)
    report = compare_with_inextensible(phi, np.zeros_like(phi), model, solver)
    assert report["relative_residual"] < 0.3
    free, constrained = report["dynamic"], report["inextensible"]
    assert free["stretch_rms"] > 0.1  # a free membrane stretches at ≳ 10 % of the shear rate
    assert constrained["stretch_rms"] < 0.15 * free["stretch_rms"]
    assert constrained["stretch_max"] < 0.25 * free["stretch_max"]
    assert constrained["sigma_std"] > 0.0 and report["velocity_difference_max"] > 0.0


def test_rotation_rate_of_a_rigid_rotation_is_its_angular_velocity():
    """∂φ/∂t = −v·∇φ of a rigid rotation about z at ω turns the inclination at the rate the
    initial shapes' inclinations say, ±ω."""
    parameters, grid, phi = _state()
    z, y, x = grid.mesh()
    omega = 0.7
    grad = gradient(phi, grid.spacing)
    # v = ω ẑ × r = ω (−y, x, 0); the gradient's components are (x, y, z)
    dphi = -(-omega * y * grad[0] + omega * x * grad[1])
    measured = rotation_rate(phi, dphi, grid.spacing)
    delta = 1e-3
    turned = initial_phase_field_of(parameters, grid.coordinates, inclination=0.4 + delta)
    back = initial_phase_field_of(parameters, grid.coordinates, inclination=0.4 - delta)
    per_inclination = rotation_rate(phi, (turned - back) / (2 * delta), grid.spacing)
    assert per_inclination == pytest.approx(1.0, rel=0.02)
    assert abs(measured) == pytest.approx(omega, rel=0.03)


def test_approach_rate_recovers_the_rate_of_an_exponential_approach():
    times = np.linspace(0.0, 10.0, 201)
    angles = 0.4 - 0.3 * np.exp(-0.6 * times)
    assert approach_rate(times, angles) == pytest.approx(0.6, rel=1e-3)
    assert math.isnan(approach_rate(times[:3], angles[:3]))


@pytest.mark.parametrize("bad, name", [({"band_phi": 1.5}, "band_phi"),
                                       ({"tolerance": 0.0}, "tolerance"),
                                       ({"restart": 0}, "restart"),
                                       ({"smoothing_cells": -1.0}, "smoothing_cells")])
def test_bad_solver_settings_are_refused_by_name(bad, name):
    parameters = SimulationParameters(**SMALL)
    model = VesicleModel(parameters, Grid(parameters.resolved_grid_points,
                                          parameters.resolved_box_length))
    with pytest.raises(ValueError, match=name):
        InextensibleTension(model, **bad)


def test_a_loose_stokes_tolerance_at_a_viscosity_contrast_is_refused():
    """At λ ≠ 1 the inner Stokes solve must be exact to well below the outer tolerance."""
    parameters = SimulationParameters(**{**SMALL, "viscosity_ratio": 3.0})
    model = VesicleModel(parameters, parameters.grid())
    with pytest.raises(ValueError, match="stokes_tolerance"):
        InextensibleTension(model)
    tight = parameters.replace(stokes_tolerance=1e-9)
    InextensibleTension(VesicleModel(tight, tight.grid()))
