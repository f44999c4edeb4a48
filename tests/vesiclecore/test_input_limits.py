"""Bad input is refused before any computation: unbounded grids and costs, silent surprises,
tracebacks instead of the exit-code contract (docs/interfaces.md, "Exit codes and limits").

Each row gives the options of ``vesicle run``, the expected exit status and a piece of the one
line it prints; nothing may be written at the output path.
"""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from vesiclecore.config import SimulationParameters
from vesiclecore.io import open_run_file
from vesiclecore.simulation import RunInterrupted, Simulation, checkpoint_path

TINY = ["--reduced-volume", "0.95", "--capillary-number", "0.5", "--interface-width", "0.25",
        "--grid-points", "24", "--width-to-spacing", "1.0", "--fftw-planning", "estimate",
        "--output-interval", "0.01", "--end-time", "0.02"]
TINY_PARAMETERS = dict(reduced_volume=0.95, capillary_number=0.5, interface_width=0.25,
                       grid_points=24, width_to_spacing=1.0, fftw_planning="estimate",
                       output_interval=0.01, snapshot_interval=0.02, rkc_max_time_step=0.005)


def _vesicle(*args, env=None):
    return subprocess.Popen([sys.executable, "-m", "vesiclecore.cli", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _refusal(tmp_path, options, expected_code, fragment, timeout=120):
    """Run the command line; check its status, its one error line and that nothing was written.

    The command gets an empty kernel cache of its own, so that a refusal that compiled kernels
    would show in its time whatever the session compiled before (tests/conftest.py)."""
    output = tmp_path / "run.nc"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "kernel-cache"))
    start = time.perf_counter()
    process = _vesicle("run", *options, "--output", str(output), env=env)
    _out, err = process.communicate(timeout=timeout)
    errors = [line for line in err.splitlines() if line.startswith("vesicle: error:")]
    assert process.returncode == expected_code, err
    assert "Traceback" not in err, err
    assert len(errors) == 1 and fragment in errors[0], err
    assert not output.exists() and not checkpoint_path(output).exists()
    return time.perf_counter() - start


# ---- unbounded grids, costs and hangs: refused at validation, in seconds, without allocating
@pytest.mark.parametrize(("options", "fragment"), [
    (["--interface-width", "0.001"], "grid_points = 4800 (derived from interface_width = 0.001"),
    (["--width-to-spacing", "100"], "width_to_spacing = 100.0: must be in [0.8, 10]"),
    (["--width-to-spacing", "10", "--interface-width", "0.05"], "grid_points = 864 (derived from"),
    (["--reduced-volume", "0.05", "--interface-width", "0.2"], "grid_points = 1080 (derived"),
    (["--box-length", "1e6"], "must be <= 512 per side"),
    (["--grid-points", "512", "--interface-width", "0.05", "--max-memory-gb", "8"],
     "max_memory_gb = 8: the run needs about"),
    (["--tension-stiffness", "1e300"], "tension_stiffness = 1e+300: RKC2 would need"),
    (["--phase-field-relaxation-time", "1e-300"], "phase_field_relaxation_time = 1e-300: RKC2"),
    (["--output-interval", "1e-9"], "output_interval = 1e-09: 1e+09 samples"),
    (["--time-integrator", "rk4", "--phase-field-relaxation-time", "1e-12", "--end-time", "10"],
     "steps to end_time = 10, more than the 2,000,000 allowed"),
])
def test_runs_beyond_the_limits_are_refused_before_computing(tmp_path, options, fragment):
    seconds = _refusal(tmp_path, options, 2, fragment)
    assert seconds < 30  # refused at validation: no grid allocated, no kernel compiled


def test_memory_estimate_grows_with_the_grid_the_snapshots_and_the_krylov_basis():
    base = SimulationParameters(interface_width=0.1, end_time=1.0)
    assert base.estimated_memory_bytes(96) > 7 * (base.estimated_memory_bytes(48) - 450e6)
    longer = base.replace(end_time=10.0)
    assert longer.estimated_memory_bytes() > base.estimated_memory_bytes()
    contrast = base.replace(viscosity_ratio=3.0)
    assert contrast.estimated_memory_bytes() > 3 * base.estimated_memory_bytes() - 3 * 450e6
    # the fields of the options: two Laplacians of the grid damping; ψ and ∇ψ of a sharpened
    # viscosity only where the contrast solve uses them
    n3 = base.resolved_grid_points ** 3
    damped = base.replace(tension_grid_damping=200.0)
    assert damped.estimated_memory_bytes() - base.estimated_memory_bytes() == 2 * 8 * n3
    sharpened = contrast.replace(viscosity_width_ratio=0.5)
    assert sharpened.estimated_memory_bytes() - contrast.estimated_memory_bytes() == 4 * 8 * n3
    assert base.replace(viscosity_width_ratio=0.5).option_field_count == 0
    # the exact stretch: velocity and strain (three components each) and their half spectra
    exact = base.replace(tension_stretch_gradient="spectral")
    assert exact.estimated_memory_bytes() - base.estimated_memory_bytes() == 12 * 8 * n3


# ---- silent surprises and tracebacks: each now one line with exit 2
@pytest.mark.parametrize(("options", "fragment"), [
    (["--end-time", "null"], "end_time = None: must be a finite number"),
    (["--end-time", ""], "end_time = None: must be a finite number"),
    (["--end-time", "1e-6"], "end_time = 1e-06: must be at least one time step"),
    (["--spontaneous-curvature", "true"], "spontaneous_curvature = True: must be a finite number"),
    (["--reduced-volum", "0.9"], "unrecognized arguments: --reduced-volum"),
    (["--initial-shape", "ellipsoid", "--initial-axis-ratios", "0.5"],
     "initial_axis_ratios = 0.5: must be a pair of numbers"),
    (["--initial-shape", "ellipsoid", "--initial-axis-ratios", "[[1], 2]"],
     "initial_axis_ratios = [[1], 2]: must be a pair of numbers"),
    (["--initial-shape", "ellipsoid", "--initial-axis-ratios", "ab"],
     "initial_axis_ratios = 'ab': must be a pair of numbers"),
])
def test_surprising_values_are_refused_with_one_line(tmp_path, options, fragment):
    _refusal(tmp_path, TINY + options, 2, fragment)


def test_a_binary_config_file_is_refused_naming_the_option(tmp_path):
    config = tmp_path / "run.yaml"
    config.write_bytes(bytes(range(128, 256)) * 4)
    _refusal(tmp_path, ["--config", str(config)], 2, f"--config {config}: not a YAML text file")


def test_sigterm_during_start_up_exits_3(tmp_path):
    """A signal before the time loop (planning FFTs here) ends the command with status 3."""
    env = dict(os.environ, VESICLE_CACHE_DIR=str(tmp_path / "cache"))  # no wisdom: slow plans
    process = _vesicle("run", *TINY[:-6], "--grid-points", "96", "--interface-width", "0.1",
                       "--fftw-planning", "patient", "--output", str(tmp_path / "run.nc"), env=env)
    for line in process.stderr:
        if "setting up" in line:
            break
    process.send_signal(signal.SIGTERM)
    _out, err = process.communicate(timeout=120)
    assert process.returncode == 3, err
    assert "interrupted during start-up" in err and "Traceback" not in err
    assert not (tmp_path / "run.nc").exists()


# ---- signals inside a long step, and resuming
def test_an_interrupt_inside_an_rkc2_step_restores_the_step_start():
    parameters = SimulationParameters(**TINY_PARAMETERS, end_time=0.02, tension_stiffness=5e4)
    simulation = Simulation(parameters)
    stepper = simulation.stepper
    assert stepper.stages_for(simulation.time_step) > 10
    phi0, sigma0 = simulation.phi.copy(), simulation.sigma.copy()
    calls = {"n": 0}

    class Stop(Exception):
        pass

    def interrupt_after_five_stages():
        calls["n"] += 1
        if calls["n"] == 5:
            raise Stop

    stepper.interrupt_check = interrupt_after_five_stages
    with pytest.raises(Stop):
        stepper.step(simulation.phi, simulation.sigma, simulation.time_step)
    np.testing.assert_array_equal(simulation.phi, phi0)
    np.testing.assert_array_equal(simulation.sigma, sigma0)


def test_sigterm_within_a_step_checkpoints_the_step_start(tmp_path):
    parameters = SimulationParameters(**TINY_PARAMETERS, end_time=0.04, tension_stiffness=5e4)
    target = tmp_path / "run.nc"
    simulation = Simulation(parameters, target)
    calls = {"n": 0}
    check = simulation.stepper.interrupt_check

    def signal_on_the_seventh_stage():
        calls["n"] += 1
        if calls["n"] == 7:
            os.kill(os.getpid(), signal.SIGTERM)
        check()

    simulation.stepper.interrupt_check = signal_on_the_seventh_stage
    with pytest.raises(RunInterrupted, match="within the step"):
        simulation.run()
    state = open_run_file(checkpoint_path(target))
    assert state.attrs["steps_taken"] == 0
    np.testing.assert_array_equal(state["phi_final"].values, simulation.phi)
    assert np.isfinite(state.attrs["wall_time_seconds"])
    result = Simulation(parameters, target).run()  # resumes and completes
    assert result.status == "completed" and result.steps_taken == 8


def test_resume_with_an_earlier_end_time_is_refused_and_wall_time_accumulates(tmp_path):
    parameters = SimulationParameters(**TINY_PARAMETERS, end_time=0.06)
    target = tmp_path / "run.nc"
    simulation = Simulation(parameters, target)
    original = simulation.stepper.step

    def step_then_signal(*args):
        original(*args)
        if simulation.step_index == 7:  # the loop increments after the step: this is step 8
            os.kill(os.getpid(), signal.SIGTERM)

    simulation.stepper.step = step_then_signal
    with pytest.raises(RunInterrupted):
        simulation.run()
    first_wall = float(open_run_file(checkpoint_path(target)).attrs["wall_time_seconds"])
    assert first_wall > 0
    with pytest.raises(ValueError, match="end_time = 0.02: the checkpoint .* is already at"):
        Simulation(parameters.replace(end_time=0.02), target).run()
    assert checkpoint_path(target).exists()  # refused, nothing lost
    Simulation(parameters, target).run()
    assert float(open_run_file(target).attrs["wall_time_seconds"]) > first_wall


def test_warmup_refuses_a_thread_count_below_one(capsys):
    from vesiclecore import cli

    assert cli.main(["warmup", "--threads", "0"]) == 2
    assert "--threads = 0: must be an integer >= 1" in capsys.readouterr().err
