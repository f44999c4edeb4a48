"""The membrane's stretch and tension carried along the normals: the source read at the foot
points on φ = 0 (``tension_source_extension: normal``) and σ relaxed towards its foot-point value
(``tension_extension_strain``)."""

import math

import numpy as np
import pytest

from vesiclecore.config import SimulationParameters
from vesiclecore.geometry import gate_function
from vesiclecore.grid import Grid
from vesiclecore.simulation import Simulation
from vesiclecore.source_extension import (
    add_extension_relaxation,
    add_foot_point_source,
    at_foot_points,
)


def _planar_membrane(points=32, box=4.0, width=0.2, offset=0.37):
    """φ = tanh((x − x₀)/(√2 ε)) with n̂ = x̂, its gate, and the grid."""
    grid = Grid(points, box)
    z, y, x = grid.mesh()
    phi = np.tanh((x - offset) / (math.sqrt(2.0) * width)) + 0.0 * y + 0.0 * z
    normal = np.zeros((3,) + grid.shape)
    normal[0] = 1.0
    gate = np.vectorize(gate_function)(phi)
    return grid, phi, normal, gate, offset


def test_the_foot_point_of_a_planar_membrane_is_on_its_zero_level_set():
    """A stretch linear in x and y is read at x₀ on every level set of the gate (trilinear
    interpolation is exact for it); outside the gate each point keeps its own."""
    width = 0.2
    grid, phi, normal, gate, offset = _planar_membrane(width=width)
    z, y, x = grid.mesh()
    stretch = (0.3 + 0.7 * x - 0.2 * y + 0.0 * z) * np.ones(grid.shape)
    out = np.full(grid.shape, np.nan)
    at_foot_points(phi, gate, normal, stretch, width, grid.spacing, out)
    inside = gate > 0.0
    assert inside.sum() > 6 * grid.points**2  # several level sets on each side of φ = 0
    expected = (0.3 + 0.7 * offset - 0.2 * y + 0.0 * z) * np.ones(grid.shape)
    np.testing.assert_allclose(out[inside], expected[inside], atol=1e-12)
    np.testing.assert_array_equal(out[~inside], stretch[~inside])


def test_the_foot_point_source_replaces_each_level_sets_stretch_by_the_membranes():
    rng = np.random.default_rng(3)
    grid, phi, _normal, gate, _offset = _planar_membrane()
    stretch, foot = rng.normal(size=grid.shape), rng.normal(size=grid.shape)
    for weight in (0.0, 1.0):
        dsigma = rng.normal(size=grid.shape)
        expected = dsigma + 250.0 * gate * (1.0 - weight * phi**2) * (foot - stretch)
        add_foot_point_source(phi, gate, stretch, foot, 250.0, weight, dsigma)
        np.testing.assert_allclose(dsigma, expected, rtol=1e-13, atol=1e-12)


def _median_stretch(extension):
    parameters = SimulationParameters(
        reduced_volume=0.9, capillary_number=0.5, interface_width=0.2, grid_points=32,
        fftw_planning="estimate", output_interval=0.05, snapshot_interval=1.0, end_time=0.6,
        initial_inclination=0.4, tension_source_weight="profile", tension_grid_damping=200.0,
        area_relaxation_time=0.02, conserve_volume=True, tension_source_extension=extension)
    simulation = Simulation(parameters)
    assert simulation.run().status == "completed"
    late = [s.membrane_stretch for s in simulation.samples if s.time > 0.3]
    return float(np.median(late)) / parameters.shear_rate


def test_the_membranes_stretch_drives_the_tension_and_the_membrane_stretches_less():
    """With the grid damping of σ on, the membrane keeps a stretch that each level set's own
    source pays for (docs/physics.md, "What sets the membrane's stretch"); driven by the
    membrane's own stretch, the tension holds the membrane several times tighter."""
    own, extended = _median_stretch("none"), _median_stretch("normal")
    assert extended < 0.5 * own, (own, extended)


def test_an_unknown_extension_is_refused_by_name():
    with pytest.raises(ValueError, match="tension_source_extension"):
        SimulationParameters(tension_source_extension="tangential")


def test_the_extension_relaxes_each_level_sets_tension_towards_the_membranes():
    """σ(x, y) = a + b x + c y on a planar membrane at x₀: the extension's rate is
    f (σ(x₀, y) − σ)/τ_e = −f b (x − x₀)/τ_e (trilinear interpolation is exact for it), zero on
    φ = 0 and outside the gate, and the rate has the sign that removes σ's variation along n̂."""
    grid, phi, normal, gate, offset = _planar_membrane()
    z, y, x = grid.mesh()
    sigma = (2.0 + 5.0 * x - 3.0 * y + 0.0 * z) * np.ones(grid.shape)
    at_foot = np.empty(grid.shape)
    at_foot_points(phi, gate, normal, sigma, 0.2, grid.spacing, at_foot)
    dsigma = np.zeros(grid.shape)
    add_extension_relaxation(gate, sigma, at_foot, 40.0, dsigma)
    expected = -40.0 * gate * 5.0 * (x - offset)
    np.testing.assert_allclose(dsigma, expected, atol=1e-10)
    assert (dsigma[gate == 0.0] == 0.0).all()
    outer = (gate > 0.5) & (x > offset + 0.3)
    assert outer.any() and (dsigma[outer] < 0.0).all()


def _shell_spread_of_tension(strain):
    """rms over the shell (0.1 < |φ| < 0.9) of σ − σ(x₀) after a short C_κ = 5 run with the
    source at the foot points, in units of the rms of σ there; and the run's automatic dt."""
    parameters = SimulationParameters(
        reduced_volume=0.9, capillary_number=5.0, interface_width=0.2, grid_points=32,
        fftw_planning="estimate", output_interval=0.01, snapshot_interval=0.1, end_time=0.15,
        initial_inclination=0.4, tension_source_weight="profile", tension_grid_damping=200.0,
        area_relaxation_time=0.02, conserve_volume=True, tension_source_extension="normal",
        tension_extension_strain=strain)
    simulation = Simulation(parameters)
    assert simulation.run().status == "completed"
    phi, sigma, model = simulation.phi, simulation.sigma, simulation.model
    model.geometry(phi)
    at_foot = np.empty_like(sigma)
    at_foot_points(phi, model.gate, model.normal, sigma, parameters.interface_width,
                   simulation.grid.spacing, at_foot)
    shell = (np.abs(phi) > 0.1) & (np.abs(phi) < 0.9)
    spread = np.sqrt(np.mean((sigma - at_foot)[shell] ** 2) / np.mean(sigma[shell] ** 2))
    return spread, simulation.time_step, parameters


def test_the_extension_carries_the_membranes_tension_across_the_shell():
    """Under strong shear the level sets of the shell are sheared past each other and their
    tensions drift apart; with the extension every level set carries the tension of the
    membrane at its foot point, within a small fraction of σ."""
    spread_without, _dt, _p = _shell_spread_of_tension(None)
    spread_with, dt, parameters = _shell_spread_of_tension(0.02)
    assert spread_with < 0.3 * spread_without, (spread_without, spread_with)
    assert dt <= parameters.extension_time_step_limit  # 2 τ_e = 0.008 < 0.01 at C_κ = 5


def test_a_time_step_beyond_the_extensions_stable_range_is_refused():
    with pytest.raises(ValueError, match="tension_extension_strain = 0.005"):
        SimulationParameters(capillary_number=10.0, tension_extension_strain=0.005,
                             time_step=0.002, interface_width=0.2, grid_points=32)


def test_the_extension_of_a_run_without_shear_is_refused_by_name():
    with pytest.raises(ValueError, match="tension_extension_strain = 0.005 with capillary_number"):
        SimulationParameters(capillary_number=0.0, tension_extension_strain=0.005)
    with pytest.raises(ValueError, match="tension_extension_strain"):
        SimulationParameters(capillary_number=1.0, tension_extension_strain=-1.0)
