"""Whole runs: rest state of a sphere, failure detection, checkpoint/restart, seeding."""

import os
import signal

import numpy as np
import pytest

from vesiclecore.config import SimulationParameters
from vesiclecore.io import open_run_file
from vesiclecore.observers import tension_instability_hint
from vesiclecore.simulation import (
    RunInterrupted,
    Simulation,
    checkpoint_path,
)

#: a small grid; dt = 0.005 (two steps per sample) so that a run of a few samples has many steps
TINY = dict(interface_width=0.25, grid_points=24, width_to_spacing=1.0, fftw_planning="estimate",
            output_interval=0.01, snapshot_interval=0.02, rkc_max_time_step=0.005)


def _run(tmp_path, name="run.nc", **changes):
    params = SimulationParameters(**{**TINY, **changes})
    result = Simulation(params, tmp_path / name).run()
    return result, open_run_file(tmp_path / name)


def test_sphere_stays_at_rest(tmp_path):
    result, ds = _run(tmp_path, reduced_volume=1.0, initial_shape="sphere", end_time=0.05,
                      interface_width=0.2, grid_points=32, width_to_spacing=1.2)
    assert result.status == "completed"
    # on this coarse grid (ε/h = 1.2, h = R/6) the discretised sphere drives spurious currents
    # of a few 1e-3 that decay as the tension settles; the slow test checks 1e-3 at h = R/12
    assert ds["velocity_max"].max() < 5e-3
    assert ds["velocity_max"][-1] < 0.6 * ds["velocity_max"][0]
    for name in ("area", "volume"):
        drift = np.abs(ds[name] / ds[name][0] - 1).max()
        assert drift < 5e-3, (name, float(drift))
    assert ds["bending_energy"][-1] / (8 * np.pi) == pytest.approx(1.0, rel=0.03)
    assert ds.attrs["status"] == "completed" and ds.attrs["steps_taken"] == result.steps_taken
    np.testing.assert_allclose(ds["time"], np.arange(6) * 0.01, atol=1e-12)
    np.testing.assert_allclose(ds["snapshot_time"], [0.0, 0.02, 0.04, 0.05], atol=1e-12)


@pytest.mark.slow
def test_sphere_at_rest_for_half_a_bending_time(tmp_path):
    result, ds = _run(tmp_path, reduced_volume=1.0, initial_shape="sphere", end_time=0.5,
                      interface_width=0.1, grid_points=48, width_to_spacing=1.2,
                      output_interval=0.05, snapshot_interval=0.5)
    assert result.status == "completed"
    assert ds["velocity_max"].max() < 1e-3
    for name in ("area", "volume"):
        assert np.abs(ds[name] / ds[name][0] - 1).max() < 5e-3


def test_unstable_time_step_is_caught_and_reported(tmp_path):
    result, ds = _run(tmp_path, reduced_volume=0.9, time_step=0.05, check_time_step=False,
                      time_integrator="rk4",
                      end_time=2.0, output_interval=0.05, snapshot_interval=0.5,
                      max_area_drift=1.0, max_volume_drift=1.0)
    assert result.status == "failed"
    assert result.steps_taken < 20
    reason = ds.attrs["failure_reason"]
    assert "step" in reason and "t = " in reason
    assert ds.attrs["status"] == "failed"
    # the last good state is kept and is finite
    assert np.isfinite(ds["phi_final"]).all() and np.isfinite(ds["sigma_final"]).all()
    assert len(ds["time"]) >= 1


def test_area_drift_beyond_tolerance_fails_the_run(tmp_path):
    result, ds = _run(tmp_path, reduced_volume=0.9, capillary_number=5.0, tension_stiffness=20.0,
                      end_time=0.3, max_area_drift=0.002)
    assert result.status == "failed"
    assert "area drift" in ds.attrs["failure_reason"]


def _interrupt_after(simulation, steps):
    original = simulation.stepper.step
    count = {"n": 0}

    def step(*args):
        original(*args)
        count["n"] += 1
        if count["n"] == steps:
            os.kill(os.getpid(), signal.SIGTERM)

    simulation.stepper.step = step


#: the constraints on the φ = 0 surface, whose targets are reset from the state at every step
LEVEL_SET_CONSTRAINTS = dict(constraint_surface="level_set", area_relaxation_time=0.02,
                             conserve_volume=True)


@pytest.mark.parametrize(("integrator", "ratio", "stop_after", "options"),
                         [("rk4", 1.0, 7, {}), ("rk4", 1.0, 16, {}), ("rkc2", 1.0, 3, {}),
                          ("rkc2", 2.0, 4, {}), ("rkc2", 1.0, 3, LEVEL_SET_CONSTRAINTS),
                          ("rkc2", 1.0, 3, {"time_step_control": "adaptive"})])
def test_sigterm_checkpoint_and_restart_equal_an_uninterrupted_run(tmp_path, integrator, ratio,
                                                                  stop_after, options):
    """SIGTERM mid-run writes a checkpoint; rerunning resumes from it; the result is
    bit-identical to the uninterrupted run (same thread count; for λ ≠ 1 the checkpoint holds
    the GMRES warm start, so the iterative Stokes solve repeats exactly too; the level-set
    constraints' targets follow from the state, so they need nothing from the checkpoint; an
    adaptive run's checkpoint holds its next dt and the flow speed that bounds it)."""
    changes = dict(reduced_volume=0.95, capillary_number=0.5, end_time=0.04,
                   time_integrator=integrator, viscosity_ratio=ratio, **options)
    _result, reference = _run(tmp_path, "reference.nc", **changes)
    params = SimulationParameters(**{**TINY, **changes})
    target = tmp_path / "interrupted.nc"
    simulation = Simulation(params, target)
    _interrupt_after(simulation, stop_after)
    with pytest.raises(RunInterrupted):
        simulation.run()
    assert checkpoint_path(target).exists() and not target.exists()
    assert open_run_file(checkpoint_path(target)).attrs["status"] == "running"
    result = Simulation(params, target).run()
    assert result.status == "completed"
    assert not checkpoint_path(target).exists()
    resumed = open_run_file(target)
    np.testing.assert_array_equal(resumed["time"], reference["time"])
    for name in ("phi_final", "sigma_final", "u_final", "bending_energy", "inclination_angle",
                 "inclination_angle_unwrapped", "phi"):
        np.testing.assert_array_equal(resumed[name].values, reference[name].values, err_msg=name)


def test_checkpoint_with_other_parameters_is_not_resumed(tmp_path):
    params = SimulationParameters(**{**TINY, "reduced_volume": 0.95, "end_time": 0.03})
    target = tmp_path / "run.nc"
    simulation = Simulation(params, target)
    _interrupt_after(simulation, 5)
    with pytest.raises(RunInterrupted):
        simulation.run()
    other = params.replace(reduced_volume=0.97)
    fresh = Simulation(other, target)
    result = fresh.run()
    assert result.status == "completed"
    assert result.steps_taken == fresh.total_steps
    assert float(open_run_file(target)["reduced_volume"]) == 0.97


def test_shear_run_seeded_from_an_equilibrium_run(tmp_path):
    _r, equilibrium = _run(tmp_path, "eq.nc", reduced_volume=0.95, end_time=0.02)
    params = SimulationParameters(**{**TINY, "reduced_volume": 0.95, "capillary_number": 0.5,
                                     "end_time": 0.02, "seed_run": str(tmp_path / "eq.nc"),
                                     "grid_points": None})
    simulation = Simulation(params, tmp_path / "shear.nc")
    np.testing.assert_array_equal(simulation.phi, equilibrium["phi_final"].values)
    assert simulation.grid.points == equilibrium.attrs["grid_points"]
    assert simulation.run().status == "completed"
    shear = open_run_file(tmp_path / "shear.nc")
    assert shear["bending_energy"][0] == pytest.approx(float(equilibrium["bending_energy"][-1]),
                                                       rel=1e-6)


def test_seed_with_another_interface_width_is_refused(tmp_path):
    _run(tmp_path, "eq.nc", reduced_volume=0.95, end_time=0.01)
    params = SimulationParameters(reduced_volume=0.95, interface_width=0.2,
                                  seed_run=str(tmp_path / "eq.nc"))
    with pytest.raises(ValueError, match=r"seed_run = .*eq\.nc.*interface_width = 0\.25 differs"):
        Simulation(params)


def test_run_stops_when_its_regime_has_settled(tmp_path):
    """With stop_when_settled the run ends once θ has varied less than settle_tolerance over the
    last settle_window (after at least two windows), and records when."""
    result, ds = _run(tmp_path, reduced_volume=0.95, capillary_number=0.5, end_time=1.0,
                      stop_when_settled=True, settle_window=0.03, settle_tolerance=0.05)
    assert result.status == "completed"
    assert 0.06 - 1e-9 <= result.time < 1.0
    assert ds.attrs["settled_time"] == pytest.approx(result.time)
    late = ds["inclination_angle_unwrapped"].where(ds["time"] >= result.time - 0.03, drop=True)
    assert float(late.max() - late.min()) < 0.05
    strict, _ = _run(tmp_path, "strict.nc", reduced_volume=0.95, capillary_number=0.5,
                     end_time=0.1, stop_when_settled=True, settle_window=0.03,
                     settle_tolerance=1e-9)
    assert strict.time == pytest.approx(0.1)  # never settled to 1e-9 rad: runs to the end


def test_volume_correction_conserves_the_diffuse_volume(tmp_path):
    """Under shear on a coarse grid the diffuse volume drifts; with conserve_volume it does not."""
    drifts = {}
    for flag in (False, True):
        _result, ds = _run(tmp_path, f"v{flag}.nc", reduced_volume=0.9, capillary_number=0.5,
                           initial_inclination=0.4, end_time=0.3, output_interval=0.05,
                           snapshot_interval=0.3, conserve_volume=flag)
        volume = ds["diffuse_volume"].values
        drifts[flag] = abs(volume[-1] / volume[0] - 1)
    assert drifts[False] > 1e-3
    assert drifts[True] < 1e-9


def test_failure_hint_names_the_tension_diffusion_only_after_a_stretch_runaway():
    # the history of the C_κ = 2, τ_σ = 400 failure (docs/physics.md): 0.3–1.3, then 6–69
    runaway = [1.17, 0.30, 0.53, 0.85, 1.33, 3.19, 6.2, 34.1, 10.0, 33.4, 68.9]
    hint = tension_instability_hint(runaway, 400.0)
    assert "tension_diffusion_time (now 400" in hint
    assert "tension_grid_damping (now 0" in hint
    assert "from 0.85" in hint and "to 68.9" in hint
    # a stable run (the τ_σ = 1 history) and a short history give no hint
    assert tension_instability_hint([1.17, 0.64, 0.78, 0.83, 0.87, 0.90], 1.0) == ""
    assert tension_instability_hint([0.1, 50.0], 400.0) == ""
    # growth just below the threshold is not enough
    assert tension_instability_hint([1.0, 1.0, 1.0, 1.0, 9.0, 9.5], 400.0) == ""


def test_interface_tension_source_restores_the_area_the_relaxation_removes(tmp_path):
    """A prolate τ = 0.8 relaxing at ε = 0.25 loses area through the phase-field relaxation,
    which the paper's σ (source ∇_s·v) never sees; with the relaxation's areal strain in the σ
    source ("interface") the loss is less than half (measured: −4.6 % against −1.8 %) and τ stays
    nearer its target."""
    drifts, measured = {}, {}
    for source in ("flow", "interface"):
        _result, ds = _run(tmp_path, f"{source}.nc", reduced_volume=0.8, end_time=0.4,
                           interface_width=0.25, grid_points=28, output_interval=0.04,
                           snapshot_interval=0.4, rkc_max_time_step=0.02, tension_source=source)
        assert ds.attrs["status"] == "completed", source
        drifts[source] = float(ds["area"][-1] / ds["area"][0] - 1)
        measured[source] = float(ds["reduced_volume_measured"][-1])
    assert drifts["flow"] < -0.01  # the loss the option removes is there
    assert abs(drifts["interface"]) < 0.5 * abs(drifts["flow"]), drifts
    assert abs(measured["interface"] - 0.8) < abs(measured["flow"] - 0.8), measured


def test_area_constraint_returns_the_diffuse_area_to_that_of_the_initial_shape(tmp_path):
    """The same relaxation with the global area constraint (``area_relaxation_time``): the
    penalty σ alone keeps the area lost while σ builds up and by the phase-field relaxation;
    with the constraint the diffuse area ends within 0.3 % of its initial value, and the sharp
    area follows it."""
    drifts, sharp = {}, {}
    for relaxation_time in (None, 0.02):
        _result, ds = _run(tmp_path, f"area_{relaxation_time}.nc", reduced_volume=0.8,
                           end_time=0.4, interface_width=0.25, grid_points=28,
                           output_interval=0.04, snapshot_interval=0.4, rkc_max_time_step=0.02,
                           area_relaxation_time=relaxation_time)
        assert ds.attrs["status"] == "completed", relaxation_time
        drifts[relaxation_time] = float(ds["diffuse_area"][-1] / ds["diffuse_area"][0] - 1)
        sharp[relaxation_time] = float(ds["area"][-1] / ds["area"][0] - 1)
    assert drifts[None] < -0.01, drifts  # the loss the constraint removes is there
    assert abs(drifts[0.02]) < 3e-3, drifts
    assert abs(sharp[0.02]) < 0.5 * abs(sharp[None]), sharp


def test_level_set_constraints_hold_the_measured_area_and_volume(tmp_path):
    """With the area constraint and conserve_volume on the diffuse integrals, a coarse prolate
    relaxation (τ = 0.8, ε = 0.25) holds ½∫|∇φ| and ∫(1 − φ)/2 while the φ = 0 surface it
    measures gains 2 % of volume (its profile distorts as the shape changes); holding the φ = 0
    surface instead (``constraint_surface = "level_set"``) ends within 0.3 % of the initial area
    and volume and keeps τ_meas nearer its start over the whole run."""
    ends, deviations = {}, {}
    for surface in ("diffuse", "level_set"):
        _result, ds = _run(tmp_path, f"{surface}.nc", reduced_volume=0.8, end_time=0.4,
                           interface_width=0.25, grid_points=28, output_interval=0.04,
                           snapshot_interval=0.4, rkc_max_time_step=0.02,
                           tension_source_weight="profile", area_relaxation_time=0.02,
                           conserve_volume=True, constraint_surface=surface)
        assert ds.attrs["status"] == "completed", surface
        ends[surface] = {name: float(ds[name][-1] / ds[name][0] - 1) for name in ("area", "volume")}
        measured = ds["reduced_volume_measured"].values
        deviations[surface] = float(np.abs(measured - measured[0]).max())
    assert ends["diffuse"]["volume"] > 0.01, ends  # what the level-set targets remove is there
    assert abs(ends["level_set"]["area"]) < 3e-3 and abs(ends["level_set"]["volume"]) < 3e-3, ends
    assert deviations["level_set"] < 0.5 * deviations["diffuse"], deviations


def test_an_extra_observer_stops_the_run_with_its_reason(tmp_path):
    """An observer of the samples that returns a reason stops the run there (not only the settle
    test), and the reason is kept; the run is complete up to that sample."""
    from vesiclecore.observers import Observer

    class StopAtThirdSample(Observer):
        def __call__(self, simulation):
            return "three samples" if len(simulation.samples) == 3 else None

    params = SimulationParameters(**{**TINY, "reduced_volume": 0.95, "end_time": 0.1})
    simulation = Simulation(params, tmp_path / "run.nc")
    simulation.extra_observers.append(StopAtThirdSample())
    result = simulation.run()
    assert result.status == "completed"
    assert result.time == pytest.approx(2 * params.output_interval)
    assert simulation.stop_reason == "three samples"
    assert simulation.settled_at is None  # only the settle test settles a run
