"""Stokes solver: manufactured solutions, divergence-free flow, relaxation ↔ direct ↔ GMRES."""

import numpy as np
import pytest

from vesiclecore.grid import Grid
from vesiclecore.stokes import StokesConvergenceError, StokesSolver

from .conftest import sphere_phase_field


def _spectral_divergence(u, grid):
    kz, ky, kx = grid.wavenumbers
    spec = [np.fft.rfftn(u[c]) for c in range(3)]
    div = 1j * (kx[None, None, :] * spec[0] + ky[None, :, None] * spec[1]
                + kz[:, None, None] * spec[2])
    return np.fft.irfftn(div, s=grid.shape, axes=(0, 1, 2))


def test_direct_solve_reproduces_a_manufactured_flow():
    """F = −η Δu + ∇p for a known divergence-free u and any p: the solve returns u to round-off."""
    grid = Grid(24, 2 * np.pi)
    z, y, x = grid.mesh()
    ones = np.ones(grid.shape)
    u = np.stack([(np.sin(y) + np.cos(2 * z)) * ones, np.sin(z + x) * ones, np.cos(x) * ones])
    laplacian = np.stack([-(np.sin(y) + 4 * np.cos(2 * z)) * ones, -2 * np.sin(z + x) * ones,
                          -np.cos(x) * ones])
    grad_p = np.stack([np.cos(x) * np.sin(y) * ones, np.sin(x) * np.cos(y) * ones, 0 * ones])
    viscosity = 1.7
    solver = StokesSolver(grid, viscosity, viscosity, planning="estimate")
    solver.force[...] = -viscosity * laplacian + grad_p
    result = solver.solve_uniform()
    np.testing.assert_allclose(result, u, atol=1e-13)
    assert np.abs(_spectral_divergence(result, grid)).max() < 1e-13


def _membrane_problem(ratio, n=24, shear=1.0):
    grid = Grid(n, 4.0)
    phi = sphere_phase_field(grid, 1.0, 0.3)
    z, y, x = grid.mesh()
    grad_phi = np.stack(np.gradient(phi, grid.spacing)[::-1])
    # a smooth force concentrated on the membrane, with a rotational part
    delta = 0.5 * np.sqrt((grad_phi**2).sum(axis=0))
    force = np.stack([np.sin(y) * delta, np.cos(x) * z * delta, x * y * delta])
    solver = StokesSolver(grid, ratio, 1.0, shear_rate=shear, planning="estimate", tolerance=1e-11)
    solver.force[...] = force
    return grid, phi, grad_phi, force, solver


def test_relaxation_scheme_converges_to_the_direct_solution():
    """Eq. C9 with a finite pseudo-step s approaches the exact solution (λ = 1) geometrically.

    At λ = 1 the explicit part vanishes and each Fourier mode of the error contracts by
    1/(1 + s η k²) per iteration, so the RMS error falls at least by q = 1/(1 + s η k_min²) per
    iteration (k_min = 2π/L). The iteration counts keep every compared error far above round-off:
    the outcome must not depend on which FFT algorithm the planner (or its wisdom) picked.
    """
    grid, phi, grad_phi, force, solver = _membrane_problem(1.0)
    exact = solver.solve_uniform().copy()
    pseudo_time_step = 2.0
    contraction = 1.0 / (1.0 + pseudo_time_step * (2.0 * np.pi / grid.box_length) ** 2)
    counts = (1, 2, 4, 8)
    errors = []
    for iterations in counts + (60,):
        solver.force[...] = force
        relaxed = solver.relax(phi, grad_phi, pseudo_time_step=pseudo_time_step,
                               iterations=iterations)
        errors.append(np.sqrt(np.mean((relaxed - exact) ** 2) / np.mean(exact**2)))
    assert min(errors[: len(counts)]) > 1e-9  # far from round-off
    for i in range(len(counts) - 1):
        bound = errors[i] * contraction ** (counts[i + 1] - counts[i])
        assert errors[i + 1] <= bound * (1 + 1e-9), (counts[i], errors[i], errors[i + 1])
    assert errors[-1] < 1e-12  # the fixed point is the direct solution


def test_gmres_and_relaxation_agree_with_viscosity_contrast():
    grid, phi, grad_phi, force, solver = _membrane_problem(3.0)
    gmres = solver.solve_contrast(phi, grad_phi).copy()
    assert solver.last_iterations < 60
    solver.force[...] = force
    relaxed = solver.relax(phi, grad_phi, pseudo_time_step=5.0, iterations=400)
    assert np.abs(relaxed - gmres).max() < 1e-6 * np.abs(gmres).max()
    assert np.abs(_spectral_divergence(gmres, grid)).max() < 1e-11


def _spectral_residual(u, phi, force, ratio, shear, grid):
    """Transverse part of F + ∇·[η(φ)(∇v + ∇vᵀ)], with spectral derivatives in flux form."""
    kz, ky, kx = grid.wavenumbers
    k = [kx[None, None, :], ky[None, :, None], kz[:, None, None]]
    eta = 0.5 * (1 + phi) + ratio * 0.5 * (1 - phi)
    spec = [np.fft.rfftn(u[c]) for c in range(3)]
    axes = (0, 1, 2)
    grad = [[np.fft.irfftn(1j * k[b] * spec[a], s=grid.shape, axes=axes) for b in range(3)]
            for a in range(3)]
    grad[0][1] = grad[0][1] + shear  # ∂_y v_x of the applied flow
    stress = [[eta * (grad[a][b] + grad[b][a]) for b in range(3)] for a in range(3)]
    total = []
    for a in range(3):
        div = sum(1j * k[b] * np.fft.rfftn(stress[a][b]) for b in range(3))
        total.append(np.fft.rfftn(force[a]) + div)
    k2 = k[0] ** 2 + k[1] ** 2 + k[2] ** 2
    k2[0, 0, 0] = 1.0
    kdot = (k[0] * total[0] + k[1] * total[1] + k[2] * total[2]) / k2
    transverse = [np.fft.irfftn(total[a] - k[a] * kdot, s=grid.shape, axes=(0, 1, 2)) for a in range(3)]
    return np.sqrt(sum(t**2 for t in transverse))


@pytest.mark.parametrize("ratio", [0.3, 4.0])
def test_contrast_solution_satisfies_an_independent_residual(ratio):
    """The flux-form momentum balance, evaluated spectrally (not with the solver's stencils),
    is small against the force and shrinks as the grid is refined."""
    residuals = []
    for n in (24, 48):
        grid, phi, grad_phi, force, solver = _membrane_problem(ratio, n)
        u = solver.solve_contrast(phi, grad_phi)
        residual = _spectral_residual(u, phi, force, ratio, 1.0, grid)
        residuals.append(np.sqrt(np.mean(residual**2)) / np.sqrt(np.mean(force**2)))
    assert residuals[0] < 0.2
    assert residuals[1] < 0.4 * residuals[0]  # second order: ≈ 1/4


def _relative_error(u, reference):
    return np.sqrt(np.mean((u - reference) ** 2) / np.mean(reference**2))


@pytest.mark.parametrize("ratio", [0.3, 4.0])
def test_contrast_solve_is_as_accurate_as_its_tolerance_promises(ratio):
    """From a cold start and from the warm start of a neighbouring problem, the velocity of a
    solve to `tolerance` is within η_ref/min(η_in, η_out) · tolerance of a 10⁻¹² solve (the
    bound of the module docstring), and divergence-free whatever the tolerance."""
    grid, phi, grad_phi, force, solver = _membrane_problem(ratio)
    tight = solver.solve_contrast(phi, grad_phi).copy()  # 1e-11, cold
    solver.tolerance = 1e-13
    solver.solve_contrast(phi, grad_phi, initial_guess=tight)
    tight = solver.velocity.copy()
    # a neighbouring problem: the force of a slightly moved, rescaled membrane
    solver.force[...] = 1.02 * np.roll(force, 1, axis=3)
    neighbour = solver.solve_contrast(phi, grad_phi).copy()
    bound = solver.reference_viscosity / min(ratio, 1.0)
    for tolerance in (1e-4, 1e-6):
        solver.tolerance = tolerance
        for guess in (None, neighbour):
            solver.force[...] = force
            u = solver.solve_contrast(phi, grad_phi, initial_guess=guess)
            assert solver.last_residual <= tolerance
            assert _relative_error(u, tight) < bound * tolerance, (tolerance, guess is None)
            assert np.abs(_spectral_divergence(u, grid)).max() < 1e-11
            np.testing.assert_array_equal(solver.force, force)  # the caller's input is kept


def _moving_force_problem(history):
    """Forces F_n = cos(n/3) F_a + sin(n/3) F_b on one membrane: every solution lies in the span
    of three (u_a, u_b and the applied shear's), so the history's guess is exact after three."""
    grid, phi, grad_phi, force, solver = _membrane_problem(2.0)
    solver = StokesSolver(grid, 2.0, 1.0, shear_rate=1.0, planning="estimate", tolerance=1e-8,
                          history=history)
    other = np.roll(force, 3, axis=1)[::-1]
    forces = [np.cos(n / 3) * force + np.sin(n / 3) * other for n in range(6)]
    return grid, phi, grad_phi, forces, solver


def test_the_history_guess_spans_the_solutions_of_earlier_stages():
    grid, phi, grad_phi, forces, solver = _moving_force_problem(history=4)
    plain = StokesSolver(grid, 2.0, 1.0, shear_rate=1.0, planning="estimate", tolerance=1e-8)
    exact = StokesSolver(grid, 2.0, 1.0, shear_rate=1.0, planning="estimate", tolerance=1e-13)
    for n, force in enumerate(forces):
        for s in (solver, plain, exact):
            s.force[...] = force
            s.solve_contrast(phi, grad_phi, initial_guess=s.velocity)
        if n >= 3:  # the force turned by 1/3 rad: the warm start is off by a third
            assert solver.last_initial_residual < 1e-6 < 1e-2 < plain.last_initial_residual
            assert solver.last_iterations <= 2 < plain.last_iterations
        # the guess sets where GMRES starts, not how far it goes
        bound = solver.reference_viscosity * solver.tolerance
        assert _relative_error(solver.velocity, exact.velocity) < bound
    assert solver.solves == len(forces) and solver.total_iterations < plain.total_iterations


def test_a_foreign_warm_start_or_forget_history_repeats_a_fresh_solver_bit_for_bit():
    """What a checkpointed run relies on: the history never outlives the trajectory it
    describes. A warm start that is not the solver's last solution, or one after
    ``forget_history``, gives exactly what a solver without a history gives."""
    grid, phi, grad_phi, forces, solver = _moving_force_problem(history=4)
    for force in forces[:4]:
        solver.force[...] = force
        solver.solve_contrast(phi, grad_phi, initial_guess=solver.velocity)
    for forget, force in ((False, forces[4]), (True, forces[5])):
        fresh = StokesSolver(grid, 2.0, 1.0, shear_rate=1.0, planning="estimate",
                             tolerance=1e-8)
        fresh.force[...] = solver.force[...] = force
        # not the last solution; or the last solution, after forget_history
        guess = 0.5 * solver.velocity if not forget else solver.velocity.copy()
        if forget:
            solver.forget_history()
        expected = fresh.solve_contrast(phi, grad_phi, initial_guess=guess).copy()
        np.testing.assert_array_equal(solver.solve_contrast(phi, grad_phi, initial_guess=guess),
                                      expected)
        assert solver.last_iterations == fresh.last_iterations > 0


def test_contrast_solve_failures_are_reported_not_hidden():
    grid, phi, grad_phi, force, solver = _membrane_problem(4.0)
    calls = []
    solver.interrupt_check = lambda: calls.append(1)
    solver.tolerance, solver.max_iterations = 1e-12, 3
    with pytest.raises(StokesConvergenceError, match="did not converge"):
        solver.solve_contrast(phi, grad_phi)
    assert len(calls) == solver.last_iterations == 3  # one call per GMRES iteration
    solver.max_iterations = 400
    solver.force[...] = force
    solver.force[0, 3, 4, 5] = np.nan  # a blown-up state fails at once instead of iterating
    with pytest.raises(StokesConvergenceError, match="not finite"):
        solver.solve_contrast(phi, grad_phi)
    assert solver.last_iterations == 0


def test_sharpened_viscosity_profile_keeps_the_membrane_and_halves_the_transition():
    """``viscosity_width_ratio`` w = 0.5: ψ = tanh(2 artanh φ) changes sign where φ does, its
    transition zone (|ψ| < 0.9) holds half the points of φ's, and ∇ψ is the gradient of ψ (to the
    O(h²) of the stencil); w = 1 is the paper's η linear in φ, ψ = φ itself."""
    from vesiclecore.config import SimulationParameters
    from vesiclecore.model import VesicleModel

    common = dict(reduced_volume=1.0, initial_shape="sphere", interface_width=0.3,
                  grid_points=40, box_length=5.0, viscosity_ratio=5.0, fftw_planning="estimate")
    grid = Grid(40, 5.0)
    phi = sphere_phase_field(grid, 1.0, 0.3)
    paper = VesicleModel(SimulationParameters(**common), grid)
    paper.geometry(phi)
    profile, gradient = paper.viscosity_profile(phi)
    assert profile is phi and gradient is paper.grad_phi

    model = VesicleModel(SimulationParameters(**common, viscosity_width_ratio=0.5), grid)
    model.geometry(phi)
    psi, grad_psi = model.viscosity_profile(phi)
    assert np.array_equal(np.sign(psi), np.sign(phi))
    narrow, wide = np.count_nonzero(np.abs(psi) < 0.9), np.count_nonzero(np.abs(phi) < 0.9)
    assert 0.4 < narrow / wide < 0.6, (narrow, wide)
    # the exact profile: φ = tanh((r − 1)/(√2 ε)), so ψ = tanh(2(r − 1)/(√2 ε)) radially
    z, y, x = grid.mesh()
    r = np.sqrt(x**2 + y**2 + z**2)
    argument = 2.0 * (r - 1.0) / (np.sqrt(2.0) * 0.3)
    np.testing.assert_allclose(psi, np.tanh(argument), atol=1e-12)
    slope = (1.0 - np.tanh(argument) ** 2) * 2.0 / (np.sqrt(2.0) * 0.3)
    exact = np.stack([slope * x / r, slope * y / r, slope * z / r])
    error = np.abs(grad_psi - exact).max() / slope.max()
    assert error < 0.05, error  # the ∇φ stencil's own error here: 3 %
