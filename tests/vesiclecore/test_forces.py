"""Membrane forces: twins, no bending force on a sphere, Helfrich ≈ variational, tension force."""

import numpy as np
import pytest

from vesiclecore import forces as fo
from vesiclecore import geometry as ge
from vesiclecore.config import SimulationParameters
from vesiclecore.initial_state import ellipsoid_phase_field
from vesiclecore.model import VesicleModel

from .conftest import sphere_phase_field


def _model(grid_points=40, width=0.12, tau=0.9, bending="helfrich"):
    p = SimulationParameters(reduced_volume=tau, interface_width=width, grid_points=grid_points,
                             width_to_spacing=1.0, bending_force=bending, fftw_planning="estimate")
    return p, VesicleModel(p, p.grid())


def test_kernel_equals_numpy_twin(rng):
    p, model = _model(24, 0.25)
    grid = model.grid
    phi = ellipsoid_phase_field(grid.coordinates, p.initial_semi_axes(), p.interface_width)
    sigma = rng.standard_normal(grid.shape)
    model.geometry(phi)
    force = model.forces(sigma).copy()
    # the force pass completes Δ_s ĉ: compare with the twins' Laplace–Beltrami operator
    lb = ge.projected_divergence_reference(
        ge.projected_gradient_reference(model.mean_curvature, model.normal, grid.spacing),
        model.normal, grid.spacing)
    np.testing.assert_allclose(model.laplace_beltrami_mean, lb, atol=1e-9 * np.abs(lb).max())
    grad_sigma, ref = fo.membrane_force_reference(
        sigma, model.grad_phi, model.normal, model.gate, model.surface_delta,
        model.mean_curvature, model.gaussian_curvature, lb, grid.spacing)
    assert np.abs(grad_sigma).max() > 1.0  # the tension gradient enters the compared force
    np.testing.assert_allclose(force, ref, atol=1e-9 * np.abs(ref).max())
    out = np.zeros_like(force)
    fo.variational_bending_force(model.mean_curvature, model.absgrad, model.grad_phi, model.normal,
                                 model.gate, grid.spacing, p.interface_width,
                                 np.zeros_like(force), out)
    ref = fo.variational_bending_force_reference(model.mean_curvature, model.absgrad,
                                                 model.grad_phi, model.normal, model.gate,
                                                 grid.spacing, p.interface_width)
    np.testing.assert_allclose(out, ref, atol=1e-9 * np.abs(ref).max())


def test_sphere_feels_no_bending_force():
    """½ ĉ(ĉ² − 4Ĝ) + Δ_s ĉ vanishes on a sphere: |F_c| is small against a shape that bends."""
    p, model = _model(48, 0.1, tau=0.9)
    grid = model.grid  # 48³, h = 0.1
    model.geometry(sphere_phase_field(grid, 1.0, 0.1))
    sphere = np.abs(model.forces(np.zeros(grid.shape))).max()
    phi = ellipsoid_phase_field(grid.coordinates, p.initial_semi_axes(), p.interface_width)
    model.geometry(phi)
    prolate = np.abs(model.forces(np.zeros(grid.shape))).max()
    assert sphere < 0.05 * prolate, (sphere, prolate)


def _bending_flow(width, points, bending):
    p = SimulationParameters(reduced_volume=0.95, interface_width=width, grid_points=points,
                             box_length=5.0, bending_force=bending, fftw_planning="estimate")
    model = VesicleModel(p, p.grid())
    phi = ellipsoid_phase_field(model.grid.coordinates, p.initial_semi_axes(), width)
    model.geometry(phi)
    model.forces(np.zeros(model.grid.shape))
    return model.stokes.solve_uniform().copy()


def test_helfrich_and_variational_forms_converge_to_each_other():
    """Eq. 8 and Eq. A13 agree to leading order in ε: the flows they drive (what moves the
    membrane) differ by 17 % at ε = 0.1 and by under half of that at ε = 0.067."""
    differences = []
    for width, points in ((0.1, 48), (0.2 / 3, 72)):
        helfrich = _bending_flow(width, points, "helfrich")
        variational = _bending_flow(width, points, "variational")
        differences.append(np.linalg.norm(variational - helfrich) / np.linalg.norm(helfrich))
    assert differences[0] < 0.25
    assert differences[1] < 0.5 * differences[0]


def test_uniform_tension_on_a_sphere_is_a_laplace_pressure():
    """σ = const: F_σ = σ ĉ n̂ δ; its integral over the membrane, ∫ F·n̂ dV ≈ −2σ/R · 4πR²."""
    _p, model = _model(48, 0.1)
    grid = model.grid
    phi = sphere_phase_field(grid, 1.0, 0.1)
    model.geometry(phi)
    sigma = np.full(grid.shape, 3.0)
    force = model.stokes.force
    model.forces(sigma)
    normal_force = np.sum((force * model.normal).sum(axis=0)) * grid.cell_volume
    bending = model.forces(np.zeros(grid.shape))
    normal_bending = np.sum((bending * model.normal).sum(axis=0)) * grid.cell_volume
    tension_part = normal_force - normal_bending
    assert tension_part == pytest.approx(-2 * 3.0 * 4 * np.pi, rel=0.03)
    # tangential part vanishes for a uniform tension
    model.forces(sigma)
    tangential = force - (force * model.normal).sum(axis=0) * model.normal
    assert np.abs(tangential).max() < 1e-10


def test_grid_damping_of_the_tension_damps_the_grid_modes_only():
    """``tension_grid_damping`` r: −D₄∇⁴σ damps σ's (π/h, π/h, 0) mode at exactly r (the largest
    eigenvalue of the discrete Laplacian) and a mode of the box's wavelength L = 5 R (q = 1.26/R,
    the membrane's scale) more than 10⁴ times less, so the physical tension is left alone."""
    rate = 200.0
    p = SimulationParameters(reduced_volume=1.0, initial_shape="sphere", interface_width=0.2,
                             grid_points=32, box_length=5.0, tension_grid_damping=rate,
                             fftw_planning="estimate")
    model = VesicleModel(p, p.grid())
    i, j, _k = np.indices(p.grid().shape)
    for mode, low, high in (((-1.0) ** (i + j), rate * (1 - 1e-9), rate * (1 + 1e-9)),
                            (np.cos(2 * np.pi * i / 32), 0.0, rate * 1e-4)):
        dsigma = np.zeros_like(mode)
        model._add_grid_damping(3.0 + mode, dsigma)  # a uniform tension is not damped at all
        damping = np.abs(dsigma).max()  # the mode's amplitude is 1
        assert low <= damping <= high, damping
        np.testing.assert_allclose(dsigma, -damping * mode, atol=1e-9 * rate)


@pytest.mark.parametrize("order", [2, 3, 4])
def test_grid_damping_of_every_order_damps_the_grid_mode_at_its_rate(order):
    """−r(−∇²/Λ)^m σ decays the (π/h, π/h, 0) mode at exactly r for every order m, and leaves a
    uniform tension alone."""
    rate = 200.0
    p = SimulationParameters(reduced_volume=1.0, initial_shape="sphere", interface_width=0.2,
                             grid_points=32, box_length=5.0, tension_grid_damping=rate,
                             tension_grid_damping_order=order, fftw_planning="estimate")
    model = VesicleModel(p, p.grid())
    i, j, _k = np.indices(p.grid().shape)
    mode = (-1.0) ** (i + j)
    dsigma = np.zeros_like(mode)
    model._add_grid_damping(3.0 + mode, dsigma)
    np.testing.assert_allclose(dsigma, -rate * mode, rtol=1e-9, atol=1e-9 * rate)


def test_higher_order_grid_damping_spares_the_tension_profile_across_the_membrane():
    """σ's profile across a membrane of width ε = 1.2 h (a sech² bump of width √2 ε along x) is
    what the ∇⁴ damping erodes, and what the σ source then restores as a membrane stretch: the
    ∇⁶ and ∇⁸ dampings of the same grid-mode rate erode it at least 2 and 4 times less."""
    rate = 200.0
    damping = {}
    for order in (2, 3, 4):
        p = SimulationParameters(reduced_volume=1.0, initial_shape="sphere", interface_width=0.15,
                                 grid_points=40, box_length=5.0, tension_grid_damping=rate,
                                 tension_grid_damping_order=order, fftw_planning="estimate")
        grid = p.grid()
        model = VesicleModel(p, grid)
        x = grid.coordinates[None, None, :] * np.ones(grid.shape)
        profile = 1.0 / np.cosh(x / (np.sqrt(2.0) * p.interface_width)) ** 2
        dsigma = np.zeros_like(profile)
        model._add_grid_damping(profile, dsigma)
        damping[order] = np.abs(dsigma).max()
    # measured: 1.9 %, 0.85 % and 0.45 % of the rate for m = 2, 3, 4
    assert damping[2] > 2.0 * damping[3] > 3.6 * damping[4]
    assert damping[2] < 0.03 * rate


def test_normal_relaxation_of_the_tension_flattens_it_along_the_normals_only():
    """``tension_normal_relaxation_time`` τ_n: ∇·(f D_n n̂ n̂·∇σ) relaxes a tension that varies
    across the shell of a sphere (along n̂) at a rate ≈ 1/τ_n and leaves one that varies along
    the membrane (constant along the normals) almost alone."""
    p = SimulationParameters(reduced_volume=1.0, initial_shape="sphere", interface_width=0.15,
                             grid_points=40, box_length=5.0, fftw_planning="estimate",
                             tension_normal_relaxation_time=0.05)
    grid = p.grid()
    model = VesicleModel(p, grid)
    x = grid.coordinates
    zz, yy, xx = np.meshgrid(x, x, x, indexing="ij")
    radius = np.sqrt(xx**2 + yy**2 + zz**2)
    phi = np.tanh((radius - 1.0) / (np.sqrt(2.0) * p.interface_width))
    model.geometry(phi)
    shell = np.abs(phi) < 0.5
    across = np.tanh((radius - 1.0) / p.interface_width)      # varies along n̂ only
    along = zz / radius                                       # constant along n̂
    rates = {}
    for name, sigma in (("across", across), ("along", along)):
        dsigma = np.zeros_like(sigma)
        model._add_normal_relaxation(sigma, dsigma)
        rates[name] = np.abs(dsigma[shell]).max()
    # a tanh of width ε relaxes at ≈ D_n/ε² = 1/τ_n (its curvature term 2/ε at |r − 1| ≈ ε/2)
    assert 0.3 / p.tension_normal_relaxation_time < rates["across"] < 3.0 / p.tension_normal_relaxation_time
    assert rates["along"] < 0.02 * rates["across"]
