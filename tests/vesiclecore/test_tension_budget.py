"""The tension budget: the terms of ∂σ/∂t on the membrane, and the parameters of a run file."""

import json

import numpy as np
import pytest

from vesiclecore import cli
from vesiclecore.config import SimulationParameters
from vesiclecore.diagnostics import (
    TENSION_BUDGET_STRETCHES,
    TENSION_BUDGET_TERMS,
    spectral_surface_divergence,
    tension_budget,
)
from vesiclecore.geometry import projected_divergence
from vesiclecore.grid import Grid
from vesiclecore.io import load_state, mismatched_parameters, parameters_from_attributes
from vesiclecore.model import VesicleModel
from vesiclecore.simulation import Simulation

#: a short shear run with every option of the σ equation that the budget separates
SHEAR = dict(reduced_volume=0.9, capillary_number=1.0, interface_width=0.25, grid_points=24,
             width_to_spacing=1.0, fftw_planning="estimate", output_interval=0.02,
             snapshot_interval=0.04, end_time=0.04, initial_inclination=0.4,
             tension_source_weight="profile", tension_grid_damping=200.0,
             tension_grid_damping_order=3, tension_normal_relaxation_time=0.05,
             tension_extension_strain=0.05, area_relaxation_time=0.02, conserve_volume=True)


@pytest.fixture(scope="module")
def shear_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("budget") / "shear.nc"
    Simulation(SimulationParameters(**SHEAR), path).run()
    return path


def test_a_run_file_gives_back_the_parameters_it_was_run_with(shear_run):
    dataset, *_ = load_state(shear_run)
    parameters = parameters_from_attributes(dataset.attrs)
    written = SimulationParameters(**SHEAR).to_dict()
    assert mismatched_parameters(dataset.attrs, parameters.to_dict(), ("threads",)) == []
    for name in SHEAR:
        assert parameters.to_dict()[name] == pytest.approx(written[name]), name
    assert parameters.conserve_volume is True and parameters.stop_when_settled is False


def test_the_budget_terms_add_up_to_the_models_rate_on_the_membrane(shear_run):
    """Every term of ∂σ/∂t is accounted for: their sum is the model's own ∂σ/∂t at the mesh
    vertices, with each option's term present and non-zero."""
    dataset, phi, sigma, _u = load_state(shear_run)
    parameters = parameters_from_attributes(dataset.attrs)
    terms = tension_budget(phi, sigma, VesicleModel(parameters, parameters.grid()))
    total = sum(terms[name] for name in TENSION_BUDGET_TERMS)
    scale = np.abs(terms["source"]).max()
    np.testing.assert_allclose(total, terms["total"], atol=1e-9 * scale)
    for name in ("source", "advection", "diffusion", "grid_damping", "normal_relaxation",
                 "extension", "area_constraint"):
        assert np.abs(terms[name]).max() > 1e-6 * scale, name
    assert not terms["relaxation_stretch"].any()  # tension_source "flow": no such term


def test_with_the_source_read_at_the_foot_points_the_budget_still_adds_up(shear_run):
    """``tension_source_extension: normal``: the source term is the membrane's stretch carried
    to each level set, and the terms still sum to the model's ∂σ/∂t."""
    dataset, phi, sigma, _u = load_state(shear_run)
    parameters = parameters_from_attributes(dataset.attrs)
    extended = parameters.replace(tension_source_extension="normal")
    terms = tension_budget(phi, sigma, VesicleModel(extended, extended.grid()))
    own = tension_budget(phi, sigma, VesicleModel(parameters, parameters.grid()))
    total = sum(terms[name] for name in TENSION_BUDGET_TERMS)
    scale = np.abs(terms["source"]).max()
    np.testing.assert_allclose(total, terms["total"], atol=1e-9 * scale)
    assert np.abs(terms["source"] - own["source"]).max() > 1e-3 * scale


def test_the_budget_command_reports_every_term(shear_run, capsys):
    assert cli.main(["tension-budget", str(shear_run), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["unit"] == "T*shear_rate"
    assert set(report["terms"]) == set(TENSION_BUDGET_TERMS) | {"total"} | set(TENSION_BUDGET_STRETCHES)
    for name in TENSION_BUDGET_STRETCHES:  # in units of the shear rate, not of T γ
        assert 1e-3 < report["terms"][name]["max"] < 10.0, name
        assert report["terms"][name]["max"] >= report["terms"][name]["rms"] > 0.0


def _cellular_flow(grid, wavenumber):
    """A divergence-free flow in the x–y plane, u = (sin qx cos qy, −cos qx sin qy, 0), and the
    normals of the planes x = const, on which ∇_s·u = ∂_y u_y + ∂_z u_z = −q cos qx cos qy."""
    z, y, x = grid.mesh()
    q = wavenumber
    velocity = np.zeros((3,) + grid.shape)
    velocity[0] = np.sin(q * x) * np.cos(q * y) + 0.0 * z
    velocity[1] = -np.cos(q * x) * np.sin(q * y) + 0.0 * z
    normal = np.zeros((3,) + grid.shape)
    normal[0] = 1.0
    exact = -q * np.cos(q * x) * np.cos(q * y) + 0.0 * z
    return velocity, normal, exact


def test_the_spectral_stretch_is_exact_where_the_stencil_loses_the_grid_scale():
    """On a 2π box of 16 points the stencil of Appendix C sees 95 % of a cellular flow's stretch
    at wavenumber 1 (q h = 0.39) and 13 % at wavenumber 6 (q h = 2.4); the spectral derivative
    gives the exact value at both. The imposed shear adds −γ n_x n_y."""
    grid = Grid(points=16, box_length=2.0 * np.pi)
    h = grid.spacing
    for wavenumber, stencil_low in ((1, False), (6, True)):
        velocity, normal, exact = _cellular_flow(grid, wavenumber)
        spectral = spectral_surface_divergence(velocity, normal, 0.0, grid)
        np.testing.assert_allclose(spectral, exact, atol=1e-10 * wavenumber)
        stencil = np.zeros(grid.shape)
        projected_divergence(velocity, normal, h, stencil)
        ratio = np.abs(stencil).max() / np.abs(exact).max()
        assert (ratio < 0.5) if stencil_low else (ratio > 0.9), (wavenumber, ratio)
    tilted = np.zeros((3,) + grid.shape)
    tilted[0] = tilted[1] = np.sqrt(0.5)
    shear = spectral_surface_divergence(np.zeros((3,) + grid.shape), tilted, 2.0, grid)
    np.testing.assert_allclose(shear, -1.0, atol=1e-12)


def test_the_budget_command_refuses_a_file_that_is_not_a_run_file(tmp_path, capsys):
    bad = tmp_path / "not_a_run.nc"
    bad.write_text("text")
    assert cli.main(["tension-budget", str(bad)]) == cli.EXIT_BAD_INPUT
    assert "not_a_run.nc" in capsys.readouterr().err


def test_the_budget_command_refuses_a_state_without_a_membrane(shear_run, tmp_path, capsys):
    """A run whose final φ has no φ = 0 surface (the vesicle is lost) gets one line naming it,
    before the model is built, not a traceback from the mesh."""
    import xarray as xr

    lost = tmp_path / "lost.nc"
    with xr.open_dataset(shear_run) as dataset:
        dataset = dataset.load()
    dataset["phi_final"][...] = 1.0
    dataset.to_netcdf(lost)
    assert cli.main(["tension-budget", str(lost)]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "lost.nc" in err and "no φ = 0 surface" in err


def test_the_budget_command_compares_with_the_inextensible_tension(shear_run, capsys):
    """--inextensible adds the comparison: σ* stretches φ = 0 less than the run's own σ, and the
    angle-shift estimate is a number or, for a run too short to fit an approach, null (said so)."""
    assert cli.main(["tension-budget", str(shear_run), "--json", "--inextensible"]) == 0
    comparison = json.loads(capsys.readouterr().out)["inextensible"]
    assert (comparison["inextensible"]["stretch_rms"]
            < 0.5 * comparison["dynamic"]["stretch_rms"])
    assert comparison["stokes_solves"] > 1
    assert comparison["angle_shift_estimate_degrees"] is None  # 0.04 τ_κ: no approach to fit
    assert cli.main(["tension-budget", str(shear_run), "--inextensible"]) == 0
    assert "inextensible" in capsys.readouterr().out
