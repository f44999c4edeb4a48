"""Injected faults: SIGKILL at random moments, determinism, the command line's answers."""

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from vesiclecore.io import open_run_file
from vesiclecore.simulation import checkpoint_path

RUN_OPTIONS = ["--reduced-volume", "0.95", "--capillary-number", "0.5", "--interface-width",
               "0.25", "--grid-points", "24", "--width-to-spacing", "1.0", "--fftw-planning",
               "estimate", "--output-interval", "0.01", "--snapshot-interval", "0.02"]


def _vesicle(*args, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "vesiclecore.cli", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def _run_to_completion(output, end_time, extra=()):
    process = _vesicle("run", *RUN_OPTIONS, "--end-time", str(end_time), *extra,
                       "--output", str(output))
    _out, err = process.communicate(timeout=600)
    return process.returncode, err


def test_sigkill_at_random_moments_never_loses_the_state(tmp_path):
    """Kill -9 a run with frequent checkpoints at random moments, rerun it each time: every
    checkpoint left behind is a readable run file, the finished run equals an uninterrupted one
    bit for bit (λ = 1, one thread), and no temporary of the killed writes is left."""
    end_time = "0.4"  # 80 steps of RKC2, a checkpoint after each
    code, err = _run_to_completion(tmp_path / "reference.nc", end_time)
    assert code == 0, err
    reference = open_run_file(tmp_path / "reference.nc")
    target = tmp_path / "killed.nc"
    rng = np.random.default_rng(7)
    kills = 0
    for _attempt in range(3):
        process = _vesicle("run", *RUN_OPTIONS, "--end-time", end_time,
                           "--checkpoint-interval", "0.005", "--output", str(target))
        for line in process.stderr:  # kill inside the time loop, at a random moment
            if "vesiclecore.simulation: run:" in line:
                break
        time.sleep(float(rng.uniform(0.2, 2.5)))
        if process.poll() is not None:
            break
        process.send_signal(signal.SIGKILL)
        process.communicate()
        if target.exists():  # it finished just before the kill landed
            break
        kills += 1
        if checkpoint_path(target).exists():
            state = open_run_file(checkpoint_path(target))  # never truncated
            assert state.attrs["status"] == "running"
            assert np.isfinite(state["phi_final"]).all()
        # a kill during a write leaves a temporary: the next run on this output removes it
    code, err = _run_to_completion(target, end_time, ["--checkpoint-interval", "0.005"])
    assert code == 0, err
    assert kills >= 1
    assert [p.name for p in tmp_path.iterdir()
            if p.name.startswith(f".{target.name}.") and p.name.endswith(".tmp")] == []
    result = open_run_file(target)
    np.testing.assert_array_equal(result["time"], reference["time"])
    for name in ("phi_final", "sigma_final", "u_final", "bending_energy", "area", "phi"):
        np.testing.assert_array_equal(result[name].values, reference[name].values, err_msg=name)


def test_same_inputs_give_identical_outputs(tmp_path):
    from vesiclecore.config import SimulationParameters
    from vesiclecore.simulation import Simulation

    params = SimulationParameters(reduced_volume=0.95, capillary_number=0.5, viscosity_ratio=2.0,
                                  interface_width=0.25, grid_points=24, width_to_spacing=1.0,
                                  fftw_planning="estimate", end_time=0.02)
    for name in ("a.nc", "b.nc"):
        Simulation(params, tmp_path / name).run()
    a, b = open_run_file(tmp_path / "a.nc"), open_run_file(tmp_path / "b.nc")
    for name in ("phi_final", "sigma_final", "u_final", "inclination_angle"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
    for key in ("software_version", "threads", "fftw_planning", "viscosity_ratio", "time_step"):
        assert key in a.attrs


@pytest.mark.parametrize(("options", "message"), [
    (["--reduced-volume", "1.3"], "reduced_volume = 1.3: must be in (0, 1]"),
    (["--viscosity-ratio", "-2"], "viscosity_ratio = -2.0: must be > 0"),
    (["--reduced-volme", "0.9"], "unrecognized arguments: --reduced-volme"),
])
def test_command_line_refuses_bad_input_with_one_line(tmp_path, options, message):
    process = _vesicle("run", *options, "--output", str(tmp_path / "x.nc"))
    _out, err = process.communicate(timeout=120)
    assert process.returncode == 2
    assert message in err
    assert not (tmp_path / "x.nc").exists()


def test_command_line_reports_a_typo_in_the_yaml_file(tmp_path):
    config = tmp_path / "run.yaml"
    config.write_text("reduced_volume: 0.9\ncapilary_number: 0.5\n")
    process = _vesicle("run", "--config", str(config), "--output", str(tmp_path / "x.nc"))
    _out, err = process.communicate(timeout=120)
    assert process.returncode == 2
    lines = [line for line in err.splitlines() if line.startswith("vesicle: error:")]
    assert len(lines) == 1
    assert "capilary_number: unknown parameter; did you mean 'capillary_number'?" in lines[0]


def test_command_line_exit_status_of_a_failed_run(tmp_path):
    code, err = _run_to_completion(tmp_path / "bad.nc", "1.0",
                                   ["--time-step", "0.05", "--no-check-time-step",
                                    "--time-integrator", "rk4"])
    assert code == 1
    assert "run failed:" in err.splitlines()[-1]
    assert open_run_file(tmp_path / "bad.nc").attrs["status"] == "failed"


def test_sigterm_to_the_command_writes_a_checkpoint_and_exits_3(tmp_path):
    target = tmp_path / "run.nc"
    process = _vesicle("run", *RUN_OPTIONS, "--end-time", "5", "--output", str(target))
    lines = []
    for line in process.stderr:  # the time loop has started once the run logs its set-up
        lines.append(line)
        if "vesiclecore.simulation: run:" in line:
            break
    time.sleep(1.0)
    process.send_signal(signal.SIGTERM)
    _out, err = process.communicate(timeout=120)
    assert process.returncode == 3, "".join(lines) + err
    assert checkpoint_path(target).exists()
    assert open_run_file(checkpoint_path(target)).attrs["status"] == "running"
    assert "resume by running the same command" in err
