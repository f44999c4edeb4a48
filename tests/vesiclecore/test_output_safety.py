"""Output files: checks before the first step, the overwrite rule, the fallback when the final
write fails, stale temporaries and the checksums verified on open (docs/interfaces.md, "Output
files: checks, overwrite and integrity")."""

import errno
import os
import re
import shutil
import signal
import subprocess
import sys
from collections import namedtuple
from pathlib import Path

import netCDF4
import numpy as np
import pytest

from vesiclecore import cli
from vesiclecore import simulation as simulation_module
from vesiclecore.config import SimulationParameters
from vesiclecore.grid import Grid
from vesiclecore.io import RunFileError, open_run_file, write_run_file
from vesiclecore.output_checks import (
    OutputRefused,
    RunFileNotWritten,
    check_output_path,
    estimated_run_file_bytes,
)
from vesiclecore.simulation import Simulation, checkpoint_path

RUN_OPTIONS = ["--reduced-volume", "0.95", "--capillary-number", "0.5", "--interface-width",
               "0.25", "--grid-points", "24", "--width-to-spacing", "1.0", "--fftw-planning",
               "estimate", "--output-interval", "0.01", "--end-time", "0.02",
               "--rkc-max-time-step", "0.005"]
#: the parameters of RUN_OPTIONS, for the Python API
PARAMETERS = dict(reduced_volume=0.95, capillary_number=0.5, interface_width=0.25, grid_points=24,
                  width_to_spacing=1.0, fftw_planning="estimate", output_interval=0.01,
                  end_time=0.02, rkc_max_time_step=0.005)


def _vesicle(*args):
    """Run ``vesicle`` in a child process; return (exit status, stderr)."""
    process = subprocess.run([sys.executable, "-m", "vesiclecore.cli", *args],
                             capture_output=True, text=True, timeout=600)
    return process.returncode, process.stderr


def _error_lines(err):
    return [line for line in err.splitlines() if line.startswith("vesicle: error:")]


def _contents(directory):
    """Name → bytes of every file in ``directory`` (what a refused run must leave untouched)."""
    return {p.name: p.read_bytes() for p in directory.rglob("*") if p.is_file()}


# The tests of finished_run form one xdist group: one worker runs them, so that the command-line
# run of the fixture is made once per session (pyproject.toml: --dist loadgroup).
ON_THE_FINISHED_RUN = pytest.mark.xdist_group("finished_run")


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """A completed run file of RUN_OPTIONS, written by the command line."""
    path = tmp_path_factory.mktemp("finished") / "run.nc"
    code, err = _vesicle("run", *RUN_OPTIONS, "--output", str(path))
    assert code == 0, err
    return path


@pytest.fixture
def in_process_cli(monkeypatch):
    """``vesicle`` in this process (for faults injected with monkeypatch); signal handlers are
    restored afterwards, since ``vesicle run`` installs its own."""
    previous = {sig: signal.getsignal(sig) for sig in (signal.SIGTERM, signal.SIGINT)}
    yield cli.main
    for sig, handler in previous.items():
        signal.signal(sig, handler)


# ------------------------------------------------------------------ 1a, 3: refused before the first step
def _text_file(directory):
    (directory / "notes.nc").write_text("my notes, not a run file\n")
    return directory / "notes.nc", []


def _run_file_of_other_parameters(directory, finished):
    shutil.copy(finished, directory / "other.nc")
    return directory / "other.nc", ["--reduced-volume", "0.97"]


def _foreign_netcdf(directory):
    import xarray as xr

    xr.Dataset({"t": ("x", np.arange(3.0))}).to_netcdf(directory / "foreign.nc")
    return directory / "foreign.nc", []


def _file_as_directory(directory):
    (directory / "plain").write_text("a file\n")
    return directory / "plain" / "run.nc", []


@pytest.mark.parametrize(("make_output", "message"), [
    (lambda d, f: ("", []), "output = '': empty path"),
    (lambda d, f: ("/", []), "output = /: is a directory"),
    (lambda d, f: (d, []), "output = {output}: is a directory"),
    (lambda d, f: _file_as_directory(d), "output = {output}: {directory}/plain is not a directory"),
    (lambda d, f: _text_file(d), "output = {output}: exists and is not a readable netCDF run file"),
    (lambda d, f: _foreign_netcdf(d),
     "output = {output}: exists and is a netCDF file but not a vesicle run file"),
    (lambda d, f: _run_file_of_other_parameters(d, f),
     "output = {output}: holds a run of other parameters (reduced_volume = 0.95 in the file, "
     "0.97 here)"),
], ids=["empty", "root", "directory", "file-as-directory", "text-file", "foreign-netcdf",
        "other-parameters"])
@ON_THE_FINISHED_RUN
def test_command_line_refuses_an_output_before_the_first_step(tmp_path, finished_run,
                                                              make_output, message):
    output, options = make_output(tmp_path, finished_run)
    before = _contents(tmp_path)
    code, err = _vesicle("run", *RUN_OPTIONS, *options, "--output", str(output))
    lines = _error_lines(err)
    assert code == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    assert message.format(output=output, directory=tmp_path) in lines[0]
    if os.path.isfile(output):
        assert "pass --overwrite to replace it" in lines[0]
    assert _contents(tmp_path) == before  # nothing written, replaced or left behind
    assert "vesiclecore.simulation: run:" not in err  # refused before the time loop


@pytest.mark.parametrize(("fault", "message"), [
    ("read-only directory", "output = {output}: directory {directory} is not writable"),
    ("read-only parent", "output = {output}: directory {directory}/new cannot be created, "
                         "{directory} is not writable"),
    ("full disk", r"output = {output}: needs about \d+\.\d MB but only 0\.2 MB are free on /"),
], ids=["read-only-directory", "read-only-parent", "full-disk"])
def test_command_line_refuses_an_unwritable_output(tmp_path, monkeypatch, in_process_cli,
                                                   capsys, fault, message):
    """Faults this test cannot make for real (it may run as root, on one file system) are
    injected into the checks: the directory's access bits, the free space."""
    output = tmp_path / ("new/run.nc" if fault == "read-only parent" else "run.nc")
    if fault == "full disk":
        usage = namedtuple("usage", "total used free")
        monkeypatch.setattr(shutil, "disk_usage", lambda _path: usage(10**9, 10**9, 200_000))
    else:
        real_access = os.access

        def access(path, mode):  # tmp_path read-only, as a non-root chmod 555 would make it
            return False if os.fspath(path) == str(tmp_path) else real_access(path, mode)

        monkeypatch.setattr(os, "access", access)
    before = _contents(tmp_path)
    code = in_process_cli(["run", *RUN_OPTIONS, "--output", str(output)])
    err = capsys.readouterr().err
    lines = _error_lines(err)
    assert code == 2
    assert len(lines) == 1 and "Traceback" not in err, err
    assert re.search(message.format(output=re.escape(str(output)),
                                    directory=re.escape(str(tmp_path))), lines[0]), lines[0]
    assert _contents(tmp_path) == before


@ON_THE_FINISHED_RUN
def test_the_run_file_estimate_is_an_upper_bound(finished_run):
    """The written file is smaller than the estimate, which counts its fields as incompressible;
    a need beyond the free space is refused."""
    sizes = open_run_file(finished_run).sizes
    estimate = estimated_run_file_bytes(24, sizes["snapshot"], sizes["time"])
    assert finished_run.stat().st_size < estimate
    assert estimate == pytest.approx(24**3 * (4 * sizes["snapshot"] + 40) * 1.01 + 256 * 1024,
                                     rel=0.01)
    with pytest.raises(OutputRefused, match=r"output = .*run\.nc: needs about 1000000000\.0 MB"):
        check_output_path(finished_run.parent / "run.nc", 10**15)


@pytest.mark.parametrize(("existing", "options"), [
    ("same-parameters", []),
    ("text-file", ["--overwrite"]),
    ("other-parameters", ["--overwrite", "--reduced-volume", "0.97"]),
])
@ON_THE_FINISHED_RUN
def test_command_line_replaces_a_run_of_the_same_parameters_or_on_request(
        tmp_path, finished_run, existing, options):
    output = tmp_path / "run.nc"
    if existing == "text-file":
        output.write_text("notes\n")
    else:
        shutil.copy(finished_run, output)
    code, err = _vesicle("run", *RUN_OPTIONS, *options, "--output", str(output))
    assert code == 0, err
    result = open_run_file(output)
    assert result.attrs["status"] == "completed"
    assert float(result["reduced_volume"]) == (0.97 if existing == "other-parameters" else 0.95)
    if existing == "same-parameters":  # recomputed, not kept
        before = open_run_file(finished_run).attrs["wall_time_seconds"]
        assert result.attrs["wall_time_seconds"] != before
    assert not checkpoint_path(output).exists()


# ------------------------------------------------------------------ 2: stale temporaries
def test_a_run_removes_the_stale_temporaries_of_its_output_only(tmp_path):
    output = tmp_path / "run.nc"
    stale = [".run.nc.4242.0123456789ab.tmp", ".run.nc.checkpoint.nc.4243.ba9876543210.tmp"]
    unrelated = [".other.nc.4242.0123456789ab.tmp",           # another output's temporary
                 ".run.nc.old.nc.4242.0123456789ab.tmp",      # a name that begins alike
                 ".other.nc.checkpoint.nc.1.0123456789ab.tmp",
                 "run.nc.unsaved-4242.nc", "notes.tmp", ".run.nc.tmp"]
    for name in stale + unrelated:
        (tmp_path / name).write_text(name)
    parameters = SimulationParameters(**{**PARAMETERS, "end_time": 0.005})
    assert Simulation(parameters, output).run().status == "completed"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(unrelated + ["run.nc",
                                                                            "run.nc.lock"])
    for name in unrelated:
        assert (tmp_path / name).read_text() == name


# ------------------------------------------------------------------ 1b: the final write fails
@pytest.fixture(scope="module")
def finished_simulation(tmp_path_factory):
    """A simulation that has run to its end (its run file written), to write again."""
    directory = tmp_path_factory.mktemp("written")
    simulation = Simulation(SimulationParameters(**{**PARAMETERS, "end_time": 0.005}),
                            directory / "run.nc")
    simulation.run()
    return simulation


def _failing_writes(monkeypatch, failing: dict):
    """Make the run-file writer raise ``failing[path]`` for the paths in ``failing``."""
    real = simulation_module.write_run_file

    def write(path, **kwargs):
        if Path(path) in failing:
            raise failing[Path(path)]
        return real(path, **kwargs)

    monkeypatch.setattr(simulation_module, "write_run_file", write)


FALLBACK_ORDER = ("output", "sibling", "checkpoint", "temporary directory")


@pytest.mark.parametrize(("failing", "error", "cause", "kept_in"), [
    (1, errno.ENOSPC, "no space left on device", "sibling"),
    (2, errno.EIO, "input/output error", "checkpoint"),
    (3, errno.EACCES, "permission denied", "temporary directory"),
    (1, "full disk", "no space left on device (0.0 MB free; NetCDF: HDF error)", "sibling"),
    (4, "full disk", "no space left on device", None),
], ids=["enospc", "eio", "eacces", "netcdf-hdf-error-full-disk", "nowhere"])
def test_a_failed_final_write_keeps_the_state_and_says_where(
        tmp_path, monkeypatch, finished_simulation, failing, error, cause, kept_in):
    """The first ``failing`` of the output and its fallbacks fail with ``error`` (an errno, or
    netCDF's RuntimeError on a full disk); the state is kept in the next one."""
    simulation = finished_simulation
    output = tmp_path / "out.nc"
    system_temporary = tmp_path / "system-tmp"
    system_temporary.mkdir()
    monkeypatch.setattr(simulation, "output_path", output)
    monkeypatch.setattr("tempfile.tempdir", str(system_temporary))
    unsaved = f"out.nc.unsaved-{os.getpid()}.nc"
    paths = {"output": output, "sibling": tmp_path / unsaved,
             "checkpoint": checkpoint_path(output), "temporary directory": system_temporary / unsaved}
    if error == "full disk":
        usage = namedtuple("usage", "total used free")
        monkeypatch.setattr(shutil, "disk_usage", lambda _path: usage(10**9, 10**9, 0))
        raised_by = lambda: RuntimeError("NetCDF: HDF error")  # noqa: E731
    else:
        raised_by = lambda: OSError(error, os.strerror(error))  # noqa: E731
    _failing_writes(monkeypatch, {paths[name]: raised_by() for name in FALLBACK_ORDER[:failing]})
    with pytest.raises(RunFileNotWritten) as raised:
        simulation._write_run_file("completed", None, 1.0)
    message = str(raised.value)
    assert "\n" not in message
    assert message.startswith(f"output = {output}: the run file could not be written ({cause}")
    assert not output.exists()
    if kept_in is None:
        assert raised.value.kept is None
        assert "nor the state kept elsewhere" in message
        assert not any(path.exists() for path in paths.values())
        return
    kept_path = paths[kept_in]
    assert raised.value.kept == kept_path
    assert message.endswith(f"the state was kept in {kept_path}")
    kept = open_run_file(kept_path)
    assert kept.attrs["status"] == "completed"
    assert int(kept.attrs["steps_taken"]) == simulation.step_index
    np.testing.assert_array_equal(kept["phi_final"].values, simulation.phi)
    np.testing.assert_array_equal(kept["sigma_final"].values, simulation.sigma)
    np.testing.assert_array_equal(kept["u_final"].values, simulation.model.velocity)


def test_command_line_reports_a_failed_final_write_in_one_line(tmp_path, monkeypatch,
                                                               in_process_cli, capsys):
    """The whole run through ``vesicle run``: exit status 1, one line naming the output, the
    cause and the file that kept the state; the checkpoint, if any, stays."""
    output = tmp_path / "run.nc"
    _failing_writes(monkeypatch, {output: OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))})
    code = in_process_cli(["run", *RUN_OPTIONS, "--end-time", "0.005", "--output", str(output)])
    err = capsys.readouterr().err
    kept = tmp_path / f"run.nc.unsaved-{os.getpid()}.nc"
    assert code == 1
    assert "Traceback" not in err
    assert _error_lines(err) == [f"vesicle: error: output = {output}: the run file could not be "
                                 f"written (no space left on device); the state was kept in {kept}"]
    assert open_run_file(kept).attrs["status"] == "completed"
    assert not output.exists()


# ------------------------------------------------------------------ 4: checksums
def _distinctive_run_file(path):
    """A run file whose sigma_final bytes, after HDF5's byte shuffle, are random (so zlib stores
    them verbatim and they can be found in the file) and whose bending energy is a constant."""
    grid = Grid(8, 4.0)
    n = grid.points ** 3
    stream = np.random.default_rng(11).integers(0, 256, 8 * n, dtype=np.uint8)
    sigma = stream.reshape(8, n).T.copy().view(np.float64).reshape(grid.shape)  # unshuffled
    n_t = 20
    write_run_file(
        path, parameters={"reduced_volume": 0.95, "capillary_number": 0.5, "viscosity_ratio": 1.0,
                          "interface_width": 0.25, "grid_points": grid.points,
                          "box_length": grid.box_length},
        grid=grid, series={"bending_energy": np.full(n_t, 1234.5678), "volume": np.ones(n_t)},
        times=np.arange(n_t) * 0.01, semi_axes=np.ones((n_t, 3)), snapshot_times=[0.0],
        snapshots=[np.ones(grid.shape)], phi_final=np.ones(grid.shape), sigma_final=sigma,
        u_final=np.zeros((3,) + grid.shape), attributes={"status": "completed"})
    return {"sigma_final": stream[4 * n:4 * n + 32].tobytes(),
            "bending_energy": np.full(4, 1234.5678).tobytes()}


def test_every_array_of_a_run_file_carries_a_checksum(finished_run):
    with netCDF4.Dataset(finished_run) as dataset:
        unchecked = [name for name, variable in dataset.variables.items()
                     if variable.ndim > 0 and variable.dtype is not str
                     and not variable.filters()["fletcher32"]]
        assert dataset["sigma_final"].filters()["zlib"]
    assert unchecked == []


@pytest.mark.parametrize("variable", ["sigma_final", "bending_energy"])
def test_damaged_bytes_are_refused_as_corrupt(tmp_path, variable):
    path = tmp_path / "run.nc"
    patterns = _distinctive_run_file(path)
    assert open_run_file(path)["sigma_final"].shape == (8, 8, 8)
    data = bytearray(path.read_bytes())
    offset = data.find(patterns[variable])
    assert offset > 0
    data[offset + 8:offset + 16] = b"\xa5" * 8  # garbage in the middle of the variable's data
    path.write_bytes(bytes(data))
    with pytest.raises(RunFileError, match=rf"run\.nc: not a readable netCDF run file \(corrupt: "
                                           rf"variable '{variable}' fails its checksum"):
        open_run_file(path)
    if variable == "bending_energy":  # the analysis reader refuses it too, naming the variable
        from analysis.runfile import RunFileError as AnalysisRunFileError
        from analysis.runfile import open_run

        with pytest.raises(AnalysisRunFileError, match="variable 'bending_energy' cannot be read"):
            open_run(path)
        return
    code, err = _vesicle("run", *RUN_OPTIONS, "--seed-run", str(path), "--output",
                         str(tmp_path / "seeded.nc"))
    lines = _error_lines(err)
    assert code == 2, err
    assert len(lines) == 1 and "corrupt: variable 'sigma_final'" in lines[0]
    assert lines[0].startswith(f"vesicle: error: seed_run = '{path}'")
    assert not (tmp_path / "seeded.nc").exists()
