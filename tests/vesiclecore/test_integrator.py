"""Time integrators: RKC2 coefficients, stability, order, and agreement with the paper's RK4."""

import numpy as np
import pytest

from vesiclecore.config import SimulationParameters, rkc2_stages_for
from vesiclecore.integrator import RKC2Stepper, rkc2_coefficients
from vesiclecore.io import open_run_file
from vesiclecore.simulation import Simulation


def _amplification(z, stages):
    """R(z) of RKC2 for y' = λ y, z = λ dt, from the same recurrence as the stepper."""
    mu_tilde_1, coefficients = rkc2_coefficients(stages)
    y0 = 1.0
    previous2, previous = y0, y0 + mu_tilde_1 * z * y0
    for mu, nu, mu_tilde, gamma_tilde in coefficients:
        current = ((1 - mu - nu) * y0 + mu * previous + nu * previous2 + mu_tilde * z * previous
                   + gamma_tilde * z * y0)
        previous2, previous = previous, current
    return previous


@pytest.mark.parametrize("stages", [3, 5, 9, 16])
def test_rkc2_is_second_order_and_stable_on_its_real_interval(stages):
    for z in (-1e-2, -2e-2):
        # local error O(z³): the z² term of e^z is matched
        assert abs(_amplification(z, stages) - np.exp(z)) < 0.2 * abs(z) ** 3
    beta = 0.65 * (stages**2 - 1)  # β(s) ≈ (2/3)(1 − 4/195)(s² − 1) for damping 2/13
    zs = np.linspace(-beta, 0.0, 2001)
    assert max(abs(_amplification(z, stages)) for z in zs) <= 1.0 + 1e-12


def test_stage_count_covers_the_spectral_radius():
    for dt, radius in ((5e-3, 5000.0), (1e-2, 2e4), (1e-3, 10.0)):
        s = rkc2_stages_for(dt, radius)
        assert 0.653 * (s - 1) ** 2 >= dt * radius
        assert all(abs(_amplification(-dt * r, s)) <= 1.0 + 1e-12
                   for r in np.linspace(0, radius, 200))


class _LinearModel:
    """dφ/dt = −k φ, dσ/dt = −σ/2: a stand-in with known solution for the stepper's plumbing."""

    class grid:  # noqa: N801
        shape = (2, 2, 2)

    def __init__(self, k):
        self.k = k

    def begin_step(self):
        pass

    def rates(self, phi, sigma, dphi, dsigma):
        dphi[...] = -self.k * phi
        dsigma[...] = -0.5 * sigma


@pytest.mark.parametrize("dt", [0.02, 0.01])
def test_stepper_converges_at_second_order_on_a_stiff_linear_problem(dt):
    errors = []
    for step in (dt, dt / 2):
        stepper = RKC2Stepper(_LinearModel(300.0), 300.0)
        phi, sigma = np.ones((2, 2, 2)), np.ones((2, 2, 2))
        for _ in range(round(1.0 / step)):
            stepper.step(phi, sigma, step)
        assert abs(phi).max() < 0.1  # the stiff mode (k dt = 3–6) is damped, not amplified
        errors.append(abs(sigma[0, 0, 0] - np.exp(-0.5)))
    assert 3.0 < errors[0] / errors[1] < 5.0


def test_rkc2_reproduces_the_rk4_run(tmp_path):
    """Shear run on a small grid: RKC2 at a 3.6× longer step follows RK4 within 1e-3 rad and
    1.5e-4 in energy (measured: 8.5e-5 rad and 1.01e-4, all of it in the start-up while σ
    builds; with two more stages per step, 9.7e-5), with fewer rate evaluations."""
    common = dict(reduced_volume=0.9, capillary_number=0.5, interface_width=0.25,
                  grid_points=24, width_to_spacing=1.0, initial_inclination=0.4, end_time=0.1,
                  output_interval=0.02, snapshot_interval=1.0, fftw_planning="estimate")
    runs = {}
    for integrator in ("rk4", "rkc2"):
        params = SimulationParameters(**common, time_integrator=integrator)
        simulation = Simulation(params, tmp_path / f"{integrator}.nc")
        simulation.run()
        runs[integrator] = (open_run_file(tmp_path / f"{integrator}.nc"),
                            simulation.model.evaluations)
    (rk4, rk4_evaluations), (rkc, rkc_evaluations) = runs["rk4"], runs["rkc2"]
    np.testing.assert_allclose(rk4["time"], rkc["time"], atol=1e-12)
    assert np.abs(rkc["inclination_angle"] - rk4["inclination_angle"]).max() < 1e-3
    assert (np.abs(rkc["bending_energy"] / rk4["bending_energy"] - 1)).max() < 1.5e-4
    assert rkc_evaluations < 0.5 * rk4_evaluations
