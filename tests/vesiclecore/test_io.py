"""Run files: round trip, atomic replacement, clear errors for bad files, one writer per run."""

import numpy as np
import pytest
import xarray as xr

from vesiclecore.grid import Grid
from vesiclecore.io import RunFileError, load_state, open_run_file, write_run_file


def _write(path, grid, status="completed"):
    n_t = 4
    rng = np.random.default_rng(3)
    series = {"volume": rng.random(n_t), "inclination_angle": rng.random(n_t)}
    return write_run_file(
        path,
        parameters={"reduced_volume": 0.9, "capillary_number": 0.5, "viscosity_ratio": 1.0,
                    "interface_width": 0.2, "grid_points": grid.points, "check_time_step": True,
                    "seed_run": None, "initial_axis_ratios": (0.8, 0.6)},
        grid=grid, series=series, times=np.arange(n_t) * 0.1,
        semi_axes=rng.random((n_t, 3)), snapshot_times=[0.0, 0.3],
        snapshots=[rng.random(grid.shape), rng.random(grid.shape)],
        phi_final=rng.random(grid.shape), sigma_final=rng.random(grid.shape),
        u_final=rng.random((3,) + grid.shape), attributes={"status": status},
    )


def test_round_trip_keeps_full_precision_state_and_metadata(tmp_path):
    grid = Grid(8, 4.0)
    path = _write(tmp_path / "run.nc", grid)
    dataset, phi, sigma, u = load_state(path)
    rng = np.random.default_rng(3)
    rng.random(4), rng.random(4), rng.random((4, 3))
    snapshots = [rng.random(grid.shape), rng.random(grid.shape)]
    np.testing.assert_array_equal(dataset["phi"].values[1], snapshots[1].astype(np.float32))
    assert phi.dtype == np.float64 and u.shape == (3,) + grid.shape
    assert dataset.attrs["Conventions"] == "CF-1.10"
    assert dataset.attrs["check_time_step"] == 1
    assert "seed_run" not in dataset.attrs
    assert float(dataset["reduced_volume"]) == 0.9
    for name in ("volume", "area", "semi_axes", "phi", "u_final"):
        assert "units" in dataset[name].attrs and "long_name" in dataset[name].attrs
    # the sweep axes are scalar coordinates so that sweeps combine by coordinates
    combined = xr.combine_by_coords([dataset[["volume"]].expand_dims(
        [n for n in ("reduced_volume", "capillary_number", "viscosity_ratio", "interface_width")])])
    assert combined["volume"].dims[:4] == ("reduced_volume", "capillary_number",
                                           "viscosity_ratio", "interface_width")


def test_rewrite_replaces_atomically_and_leaves_no_temporary(tmp_path):
    grid = Grid(8, 4.0)
    path = _write(tmp_path / "run.nc", grid, status="running")
    _write(path, grid, status="completed")
    assert open_run_file(path).attrs["status"] == "completed"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]


def test_truncated_file_gives_a_clear_error(tmp_path):
    path = _write(tmp_path / "run.nc", Grid(8, 4.0))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(RunFileError, match=r"run\.nc: not a readable netCDF run file"):
        open_run_file(path)


def test_foreign_and_missing_files_give_clear_errors(tmp_path):
    foreign = tmp_path / "other.nc"
    xr.Dataset({"t": ("x", np.arange(3.0))}).to_netcdf(foreign)
    with pytest.raises(RunFileError, match=r"other\.nc: not a vesicle run file"):
        open_run_file(foreign)
    with pytest.raises(RunFileError, match=r"absent\.nc: run file does not exist"):
        open_run_file(tmp_path / "absent.nc")
    text = tmp_path / "notes.nc"
    text.write_text("hello")
    with pytest.raises(RunFileError, match=r"notes\.nc: not a readable netCDF"):
        open_run_file(text)


def test_newer_version_is_refused(tmp_path):
    path = _write(tmp_path / "run.nc", Grid(8, 4.0))
    dataset = xr.open_dataset(path).load()
    dataset.attrs["run_file_version"] = 99
    newer = tmp_path / "newer.nc"
    dataset.to_netcdf(newer)
    with pytest.raises(RunFileError, match=r"newer\.nc: run_file_version = 99 is newer"):
        open_run_file(newer)


def test_run_file_lock_refuses_a_second_writer_and_dies_with_its_process(tmp_path):
    import os
    import subprocess
    import sys
    import time

    from vesiclecore.io import RunFileBusy, run_file_lock, wait_for_run_file

    run = tmp_path / "runs" / "a.nc"
    assert not wait_for_run_file(run)                 # never locked: nothing to wait for
    with run_file_lock(run):
        with pytest.raises(RunFileBusy, match=rf"output = .*a.nc: another process \(pid "
                                              rf"{os.getpid()}\) is computing this run"):
            with run_file_lock(run):
                pass
    with run_file_lock(run):                          # released: free again
        pass
    # a holder in another process: the waiter blocks until it exits, then the lock is free
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time; from vesiclecore.io import run_file_lock\n"
        f"with run_file_lock({str(run)!r}):\n"
        "    print('held', flush=True); time.sleep(1.0)\n")], stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    start = time.perf_counter()
    assert wait_for_run_file(run)
    assert time.perf_counter() - start > 0.5
    holder.wait(timeout=30)
    assert not wait_for_run_file(run)


def test_simulation_refuses_an_output_another_run_is_writing(tmp_path):
    from vesiclecore.config import SimulationParameters
    from vesiclecore.io import RunFileBusy, run_file_lock
    from vesiclecore.simulation import Simulation

    output = tmp_path / "run.nc"
    params = SimulationParameters(reduced_volume=1.0, initial_shape="sphere", grid_points=24,
                                  interface_width=0.2, box_length=4.8, capillary_number=0.0,
                                  end_time=0.01)
    with run_file_lock(output):
        with pytest.raises(RunFileBusy):
            Simulation(params, output).run()
    assert not output.exists()
