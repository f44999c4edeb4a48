"""Run files in units and with provenance that tools understand: nondimensional units with their
scales named, no geographic or calendar axes, snapshots selectable by time, the run's id, config
hash, software and paper, and the IOOS compliance checker's CF-1.10 test."""

import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.cf_compliance import cf_check
from vesiclecore import provenance
from vesiclecore.config import SimulationParameters
from vesiclecore.grid import Grid
from vesiclecore.io import open_run_file, write_run_file
from vesiclecore.provenance import SCALES, config_hash, provenance_attributes, unit_attributes
from vesiclecore.simulation import Simulation

#: a run of a few steps on the smallest grid the solver takes
TINY = dict(reduced_volume=0.9, capillary_number=0.5, interface_width=0.25, grid_points=24,
            width_to_spacing=1.0, fftw_planning="estimate", output_interval=0.01,
            snapshot_interval=0.01, end_time=0.02)


def _write(path):
    grid = Grid(8, 4.0)
    rng = np.random.default_rng(5)
    return write_run_file(
        path, parameters={"reduced_volume": 0.9, "capillary_number": 0.5, "viscosity_ratio": 1.0,
                          "interface_width": 0.2},
        grid=grid, series={"volume": rng.random(3)}, times=[0.0, 0.1, 0.2],
        semi_axes=rng.random((3, 3)), snapshot_times=[0.0, 0.25],
        snapshots=[rng.random(grid.shape), rng.random(grid.shape)],
        phi_final=rng.random(grid.shape), sigma_final=rng.random(grid.shape),
        u_final=rng.random((3,) + grid.shape), attributes={"status": "completed"})


def test_scales_become_units_one_with_the_scale_named():
    assert unit_attributes("R^3") == {"units": "1", "nondimensional_unit": "R^3"}
    assert unit_attributes("kappa/R^2") == {"units": "1", "nondimensional_unit": "kappa/R^2"}
    assert unit_attributes("1/tau_kappa") == {"units": "1", "nondimensional_unit": "1/tau_kappa"}
    assert unit_attributes("1") == {"units": "1"}
    assert unit_attributes("rad") == {"units": "rad"}
    for wrong in ("R3", "m", "kappa/R2", ""):
        with pytest.raises(ValueError, match="not 1, rad or a product of the scales"):
            unit_attributes(wrong)


def test_run_file_variables_are_nondimensional_and_name_their_scale(tmp_path):
    dataset = open_run_file(_write(tmp_path / "run.nc"))
    scale_symbols = {symbol for symbol, _ in SCALES.values()}
    for name, variable in dataset.variables.items():
        assert "axis" not in variable.attrs, name  # no longitude/latitude/height/calendar guesses
        if "units" in variable.attrs:
            assert variable.attrs["units"] in ("1", "rad"), name
    expected = {"volume": "R^3", "area": "R^2", "bending_energy": "kappa", "time": "tau_kappa",
                "snapshot_time": "tau_kappa", "x": "R", "interface_width": "R",
                "sigma_final": "kappa/R^2", "u_final": "R/tau_kappa",
                "max_local_stretch": "1/tau_kappa", "membrane_stretch": "1/tau_kappa", "semi_axes": "R"}
    for name, unit in expected.items():
        assert dataset[name].attrs["nondimensional_unit"] == unit, name
    assert "nondimensional_unit" not in dataset["reduced_volume_measured"].attrs
    assert dataset["inclination_angle"].attrs["units"] == "rad"
    for name, (symbol, _meaning) in SCALES.items():
        assert dataset.attrs[name].startswith(f"{symbol}: ")
    assert set(scale_symbols) == {"R", "kappa", "eta_out", "tau_kappa"}
    assert "eta_out R^3 / kappa" in dataset.attrs["time_scale"]
    assert "doi:10.1103/PhysRevE.71.041921" in dataset.attrs["references"]
    assert dataset.attrs["source"].startswith("vesiclecore")


def test_snapshots_are_selected_by_time(tmp_path):
    dataset = open_run_file(_write(tmp_path / "run.nc"))
    picked = dataset["phi"].sel(snapshot_time=0.25)
    np.testing.assert_array_equal(picked.values, dataset["phi"].isel(snapshot=1).values)
    assert float(dataset.sel(snapshot_time=0.2, method="nearest")["snapshot_time"]) == 0.25
    assert dataset["phi"].dims == ("snapshot", "z", "y", "x")  # the version-1 layout


def test_config_hash_is_canonical():
    base = {"reduced_volume": 0.9, "initial_axis_ratios": (0.8, 0.6), "seed_run": None}
    same = {"initial_axis_ratios": [0.8, 0.6], "reduced_volume": np.float64(0.9)}
    assert config_hash(base) == config_hash(same)
    assert len(config_hash(base)) == 64
    assert config_hash(base) != config_hash({**base, "reduced_volume": 0.9000000001})


def test_git_commit_when_a_checkout_and_nothing_otherwise(monkeypatch):
    provenance._git_state.cache_clear()
    try:
        package = Path(provenance.__file__).parent
        head = subprocess.run(["git", "-C", str(package), "rev-parse", "HEAD"],
                              capture_output=True, text=True)
        attrs = provenance_attributes("test")
        if head.returncode == 0:
            assert attrs["git_commit"] == head.stdout.strip()
            assert int(attrs["git_tree_modified"]) in (0, 1)
        monkeypatch.setenv("PATH", "")  # no git to be found: the attributes are left out
        provenance._git_state.cache_clear()
        attrs = provenance_attributes("test")
        assert "git_commit" not in attrs and "git_tree_modified" not in attrs
        assert attrs["software_version"] and attrs["source"] == "test"
    finally:
        provenance._git_state.cache_clear()


def test_solver_run_file_has_its_provenance_and_passes_the_cf_checker(tmp_path):
    parameters = SimulationParameters(**TINY)
    path = tmp_path / "shear-demo.nc"
    assert Simulation(parameters, path).run().status == "completed"
    dataset = open_run_file(path)
    assert dataset.attrs["run_id"] == "shear-demo"
    assert dataset.attrs["config_hash"] == config_hash(
        {k: v for k, v in parameters.to_dict().items() if k != "threads"})
    assert dataset.attrs["history"] and dataset.attrs["software_version"]
    # the checker's monotonicity check fails on the string labels of ``component`` (it takes
    # differences of strings); the numeric coordinates are checked here instead
    report = cf_check(path, skip_checks=["check_coordinate_variables_strict_monotonicity"])
    for name in ("time", "snapshot_time", "x", "y", "z"):
        assert np.all(np.diff(dataset[name].values) > 0), name
    print(f"CF-1.10 score of a run file: {report.score}")
    assert not report.errors, report.errors
    assert not report.high_failures, report.high_failures
