"""The adaptive time step of RKC2: the controller, the error estimate, and whole adaptive runs."""

import math

import numpy as np
import pytest

from vesiclecore.config import SimulationParameters
from vesiclecore.integrator import RKC2Stepper
from vesiclecore.io import open_run_file
from vesiclecore.limits import MAX_RKC_STAGES
from vesiclecore.observers import EverySimulatedTime
from vesiclecore.simulation import Simulation
from vesiclecore.stability import rkc2_stages_for
from vesiclecore.step_control import (
    MAX_STEP_GROWTH,
    MAX_STEP_SHRINK,
    STEP_SAFETY,
    advection_time_step,
    landing_time_step,
    max_flow_speed,
    proposed_time_step,
    stage_limited_time_step,
)


def test_the_next_step_follows_the_third_order_error_within_its_bounds():
    assert proposed_time_step(0.01, 1.0) == pytest.approx(STEP_SAFETY * 0.01)
    assert proposed_time_step(0.01, 1.0 / 8.0) == pytest.approx(2.0 * STEP_SAFETY * 0.01)
    assert proposed_time_step(0.01, 1e-12) == pytest.approx(MAX_STEP_GROWTH * 0.01)
    assert proposed_time_step(0.01, 0.0) == pytest.approx(MAX_STEP_GROWTH * 0.01)
    assert proposed_time_step(0.01, 1e6) == pytest.approx(MAX_STEP_SHRINK * 0.01)
    assert proposed_time_step(0.01, math.nan) == pytest.approx(MAX_STEP_SHRINK * 0.01)
    # a missed tolerance always shrinks the step
    assert all(proposed_time_step(0.01, r) < 0.01 for r in (1.0001, 2.0, 50.0))


def test_a_step_lands_on_the_output_time_without_a_sliver():
    assert landing_time_step(0.01, 0.03) == (0.01, False)
    assert landing_time_step(0.02, 0.03) == (0.015, False)   # two equal steps, not 0.02 + 0.01
    assert landing_time_step(0.03, 0.03) == (0.03, True)
    assert landing_time_step(0.05, 0.03) == (0.03, True)


def test_the_advection_bound_counts_the_shear_at_the_box_edge_and_the_measured_flow():
    # 0.5 h / (γ L/2 + max|u|)
    assert advection_time_step(0.1, 0.5, 4.8, 0.3) == pytest.approx(0.05 / 1.5)
    assert advection_time_step(0.1, 0.0, 4.8, 0.0) == math.inf
    velocity = np.zeros((3, 4, 4, 4))
    velocity[:, 1, 2, 3] = (1.0, 2.0, 2.0)
    assert max_flow_speed(velocity) == pytest.approx(3.0)


def test_the_stage_limit_bounds_the_step():
    for radius in (1e3, 1e5, 1e7):
        dt = stage_limited_time_step(radius)
        assert rkc2_stages_for(dt * (1 - 1e-9), radius) <= MAX_RKC_STAGES
        assert rkc2_stages_for(dt * 1.05, radius) > MAX_RKC_STAGES


class _DecayModel:
    """dφ/dt = −φ, dσ/dt = −σ/2 on a 2³ grid: RKC2's local error is known exactly."""

    class grid:  # noqa: N801
        shape = (2, 2, 2)

    def begin_step(self):
        pass

    def rates(self, phi, sigma, dphi, dsigma):
        dphi[...] = -phi
        dsigma[...] = -0.5 * sigma


def _estimate_and_error(dt, stages_radius=50.0):
    stepper = RKC2Stepper(_DecayModel(), stages_radius)
    phi, sigma = np.full((2, 2, 2), 0.5), np.full((2, 2, 2), 3.0)
    estimate = stepper.step_with_error(phi, sigma, dt)
    error_phi = abs(phi[0, 0, 0] - 0.5 * math.exp(-dt))
    error_sigma = abs(sigma[0, 0, 0] - 3.0 * math.exp(-0.5 * dt)) / 3.0
    return estimate, max(error_phi, error_sigma), stepper, phi


@pytest.mark.parametrize("dt", [0.2, 0.1])
def test_the_error_estimate_measures_the_local_error_at_third_order(dt):
    estimate, error, _stepper, _phi = _estimate_and_error(dt)
    assert 0.2 < estimate / error < 5.0
    estimate_half, _error, _stepper, _phi = _estimate_and_error(dt / 2)
    assert 6.0 < estimate / estimate_half < 10.0  # O(dt³)


def test_a_rejected_step_restores_the_start_and_an_accepted_one_hands_on_its_rate():
    _estimate, _error, stepper, phi = _estimate_and_error(0.1)
    stepper.reject(phi, np.full((2, 2, 2), 3.0))
    np.testing.assert_array_equal(phi, 0.5)
    assert stepper.rate_ready
    _estimate, _error, stepper, phi = _estimate_and_error(0.1)
    stepper.accept()
    assert stepper.rate_ready
    np.testing.assert_allclose(stepper._f0_phi, -phi)  # the rate at the new state


def test_a_non_finite_step_gives_a_nan_estimate():
    class Exploding(_DecayModel):
        def rates(self, phi, sigma, dphi, dsigma):
            dphi[...] = math.inf
            dsigma[...] = 0.0

    stepper = RKC2Stepper(Exploding(), 10.0)
    assert math.isnan(stepper.step_with_error(np.zeros((2, 2, 2)), np.zeros((2, 2, 2)), 0.1))


#: a small shear case (the grid of tests/vesiclecore/test_simulation.py)
SHEAR = dict(interface_width=0.25, grid_points=24, width_to_spacing=1.0, fftw_planning="estimate",
             reduced_volume=0.9, capillary_number=0.5, initial_inclination=0.4, end_time=0.3,
             output_interval=0.05, snapshot_interval=0.1)


def test_an_adaptive_run_follows_a_small_fixed_step_at_the_same_sample_times(tmp_path):
    runs = {}
    for name, options in (("small", dict(time_step=0.001)),
                          ("adaptive", dict(time_step_control="adaptive",
                                            time_step_tolerance=1e-4))):
        simulation = Simulation(SimulationParameters(**SHEAR, **options), tmp_path / f"{name}.nc")
        assert simulation.run().status == "completed"
        runs[name] = (open_run_file(tmp_path / f"{name}.nc"), simulation)
    (small, _), (adaptive, simulation) = runs["small"], runs["adaptive"]
    np.testing.assert_allclose(adaptive["time"], small["time"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(adaptive["snapshot_time"], small["snapshot_time"], atol=1e-12)
    assert np.abs(adaptive["inclination_angle"] - small["inclination_angle"]).max() < 1e-3
    assert np.abs(adaptive["bending_energy"] / small["bending_energy"] - 1).max() < 1e-4
    # the step follows the run: short while the tension builds up, longer afterwards
    low, high = simulation.adaptive_step.time_step_range
    assert low < 0.5 * high
    assert "adaptive dt" in adaptive.attrs["time_integrator_description"]
    assert adaptive.attrs["adaptive_time_step"] > 0


def test_a_looser_tolerance_takes_fewer_steps(tmp_path):
    steps = []
    for tolerance in (1e-5, 1e-3):
        params = SimulationParameters(**SHEAR, time_step_control="adaptive",
                                      time_step_tolerance=tolerance)
        steps.append(Simulation(params).run().steps_taken)
    assert steps[1] < steps[0]


def test_adaptive_steps_need_rkc2():
    with pytest.raises(ValueError, match="time_step_control = 'adaptive' with time_integrator"):
        SimulationParameters(**SHEAR, time_integrator="rk4", time_step_control="adaptive")
    with pytest.raises(ValueError, match="time_step_tolerance"):
        SimulationParameters(**SHEAR, time_step_control="adaptive", time_step_tolerance=0.0)


def test_the_checkpoint_interval_of_an_adaptive_run_is_counted_in_simulated_time(tmp_path):
    clock = {"t": 0.0}
    schedule = EverySimulatedTime(0.1, lambda: clock["t"])
    fired = []
    for t in (0.03, 0.09, 0.1, 0.14, 0.26, 0.29, 0.31):
        clock["t"] = t
        fired.append(schedule.due(0, 0.0))
    assert fired == [False, False, True, False, True, False, True]
    # a whole run: checkpoints every 0.1 τ_κ of simulated time, whatever the step
    params = SimulationParameters(**SHEAR, time_step_control="adaptive", checkpoint_interval=0.1)
    simulation = Simulation(params, tmp_path / "run.nc")
    times = []
    simulation.write_checkpoint = lambda interrupted=False: times.append(simulation.time)
    assert simulation.run().status == "completed"
    assert len(times) == 3 and all(t >= 0.1 * (k + 1) - 1e-12 for k, t in enumerate(times))
