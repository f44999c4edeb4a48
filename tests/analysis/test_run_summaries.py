"""Run files → summaries → sweep: failures become failed points, strings and gaps survive netCDF."""

import math

import numpy as np
import pytest
import xarray as xr
from synthetic_runs import keller_skalak_tumbling, make_run_dataset, tank_treading_series, write_run

from analysis.runfile import RunFileError, open_run
from analysis.summary import summarize_run, write_summary
from analysis.sweep import combine_summaries, gridded, open_sweep, regime_names, write_sweep
from analysis.variables import REGIMES, SWEEP_AXES

T = np.arange(0.0, 12.0, 0.02)


def params(run_id="r", **values):
    base = dict(reduced_volume=0.9, capillary_number=1.0, viscosity_ratio=1.0,
                interface_width=0.2)
    base.update(values)
    return {**base, "run_id": run_id}


def test_summary_of_a_tank_treading_run(tmp_path):
    path = write_run(tmp_path / "tt.nc", time=T, theta=tank_treading_series(T, noise=1e-3))
    summary = summarize_run(path, params("tt"))
    assert tuple(summary.dims) == SWEEP_AXES
    assert all(summary.sizes[a] == 1 for a in SWEEP_AXES)
    assert summary["regime"].dtype == np.int8
    assert summary["regime"].attrs["flag_meanings"] == " ".join(REGIMES)
    assert list(summary["regime"].attrs["flag_values"]) == list(range(6))
    point = summary.squeeze()
    assert REGIMES[int(point["regime"])] == "tank_treading"
    assert math.degrees(float(point["inclination_angle"])) == pytest.approx(25.0, abs=0.05)
    assert point["status"].item() == "completed"
    assert point["run_id"].item() == "tt"
    assert point["shape_class"].item() == "prolate"
    assert float(point["final_reduced_volume"]) == pytest.approx(0.9)
    assert float(point["final_bending_energy"]) == pytest.approx(1.19 * 8 * np.pi)
    assert summary["inclination_angle"].attrs["units"] == "rad"
    assert summary.attrs["status"] == "completed"


def test_the_reduced_volume_deviation_is_the_largest_excursion_over_the_run(tmp_path):
    """A start-up dip of τ_meas that the run recovers from shows in the deviation, not in the
    final value."""
    ds = make_run_dataset(time=T, theta=tank_treading_series(T))
    measured = 0.9 + 0.0005 * np.ones_like(T)
    measured[10:40] = 0.9 - 0.006 * np.sin(np.linspace(0.0, np.pi, 30))
    measured[5] = np.nan  # a sample whose surface could not be measured is skipped
    ds["reduced_volume_measured"].values[:] = measured
    path = tmp_path / "dip.nc"
    ds.to_netcdf(path, engine="netcdf4")
    point = summarize_run(path, params("dip")).squeeze()
    assert float(point["final_reduced_volume"]) == pytest.approx(0.9005)
    assert float(point["reduced_volume_deviation"]) == pytest.approx(0.006, rel=0.01)
    assert "long_name" in point["reduced_volume_deviation"].attrs


def test_failed_status_gives_failed_point_with_reason(tmp_path):
    path = write_run(tmp_path / "f.nc", time=T[:50], status="failed",
                     failure_reason="NaN in phi at step 812")
    summary = summarize_run(path, params("f"))
    point = summary.squeeze()
    assert REGIMES[int(point["regime"])] == "failed"
    assert point["status"].item() == "failed"
    assert "NaN in phi at step 812" in point["regime_reason"].item()
    assert summary.attrs["failure_reason"] == "NaN in phi at step 812"


@pytest.mark.parametrize("damage", ["truncated", "garbage", "empty", "missing", "foreign",
                                    "incomplete"])
def test_bad_files_give_clear_error_and_failed_point(tmp_path, damage):
    path = tmp_path / f"{damage}.nc"
    good = write_run(tmp_path / "good.nc", time=T)
    if damage == "truncated":
        data = good.read_bytes()
        path.write_bytes(data[: len(data) // 2])
    elif damage == "garbage":
        path.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\x00" * 64)
    elif damage == "empty":
        path.write_bytes(b"")
    elif damage == "foreign":
        xr.Dataset({"temperature": ("t", np.arange(3.0))}).to_netcdf(path)
    elif damage == "incomplete":
        ds = xr.open_dataset(good).load()
        ds.drop_vars(["semi_axes", "bending_energy"]).to_netcdf(path)
    with pytest.raises(RunFileError, match=str(path.name)) as info:
        open_run(path)
    assert isinstance(info.value, ValueError)
    expected = {"missing": "does not exist", "foreign": "not a vesicle run file",
                "incomplete": "missing required variable", "empty": "empty"}
    if damage in expected:
        assert expected[damage] in str(info.value)
    summary = summarize_run(path, params(damage, viscosity_ratio=2.0))
    point = summary.squeeze()
    assert REGIMES[int(point["regime"])] == "failed"
    assert path.name in point["regime_reason"].item()
    assert float(point["viscosity_ratio"]) == 2.0
    assert point["run_id"].item() == damage


def test_without_parameters_a_bad_file_raises(tmp_path):
    with pytest.raises(RunFileError, match="does not exist"):
        summarize_run(tmp_path / "nothing.nc")


def test_file_that_contradicts_its_parameters_is_failed(tmp_path):
    path = write_run(tmp_path / "x.nc", time=T, viscosity_ratio=3.0)
    point = summarize_run(path, params("x", viscosity_ratio=1.0)).squeeze()
    assert REGIMES[int(point["regime"])] == "failed"
    assert "viscosity_ratio" in point["regime_reason"].item()


def test_equal_values_in_different_spelling_line_up(tmp_path):
    path = write_run(tmp_path / "y.nc", time=T, interface_width=0.1 + 1e-13)
    summary = summarize_run(path, params("y", interface_width=0.1))
    assert float(summary["interface_width"].item()) == 0.1


@pytest.fixture(scope="module")
def summary_files(tmp_path_factory):
    """Summaries of five runs and a corrupt file, filling a 2×3 (λ, C_κ) grid."""
    tmp_path = tmp_path_factory.mktemp("sweep")
    runs = {
        (1.0, 1.0): dict(theta=tank_treading_series(T, noise=1e-3)),
        (1.0, 2.0): dict(theta=tank_treading_series(T, theta_inf=0.35, noise=1e-3)),
        (10.0, 1.0): dict(theta=keller_skalak_tumbling(T, b=0.4, gamma=1.0)),
        (10.0, 2.0): dict(theta=keller_skalak_tumbling(T, b=0.4, gamma=2.0)),
        (1.0, 0.0): dict(theta=np.zeros(T.size)),
    }
    paths = []
    for (lam, cap), kwargs in runs.items():
        run = write_run(tmp_path / f"run_{lam}_{cap}.nc", time=T, viscosity_ratio=lam,
                        capillary_number=cap, **kwargs)
        summary = summarize_run(run, params(f"l{lam}c{cap}", viscosity_ratio=lam,
                                            capillary_number=cap))
        paths.append(write_summary(summary, tmp_path / f"summary_{lam}_{cap}.nc"))
    corrupt = tmp_path / "corrupt.nc"
    corrupt.write_bytes(b"not netCDF")
    summary = summarize_run(corrupt, params("corrupt", viscosity_ratio=10.0,
                                            capillary_number=0.0))
    paths.append(write_summary(summary, tmp_path / "summary_corrupt.nc"))
    return paths


def _by_id(sweep):
    """The sweep (or one of its variables) indexed by run_id."""
    return sweep.swap_dims(run="run_id")


def test_combine_and_write_sweep_round_trip(summary_files, tmp_path):
    sweep = combine_summaries(summary_files)
    assert dict(sweep.sizes) == {"run": 6}  # one entry per summary, nothing padded
    assert sorted(sweep["run_id"].values) == sorted(
        ["l1.0c1.0", "l1.0c2.0", "l10.0c1.0", "l10.0c2.0", "l1.0c0.0", "corrupt"])
    for name in SWEEP_AXES:
        assert sweep[name].dims == ("run",) and name in sweep.coords
    names = _by_id(regime_names(sweep))
    assert names.sel(run_id="l1.0c1.0").item() == "tank_treading"
    assert names.sel(run_id="l10.0c2.0").item() == "tumbling"
    assert names.sel(run_id="corrupt").item() == "failed"
    assert names.sel(run_id="l1.0c0.0").item() == "equilibrium"
    assert _by_id(sweep)["tumbling_period"].sel(run_id="l10.0c2.0").item() == pytest.approx(
        2 * math.pi / (2.0 * math.sqrt(1 - 0.16)), rel=0.02)

    out = write_sweep(sweep, tmp_path / "sweep.nc")
    assert [p.name for p in tmp_path.iterdir()] == ["sweep.nc"]  # no temporary left behind
    back = open_sweep(out).load()
    assert back.attrs["sweep_format_version"] == 2
    point = _by_id(back).sel(run_id="corrupt")
    assert point["status"].item() == "failed"
    assert "corrupt.nc" in point["regime_reason"].item()
    assert float(point["viscosity_ratio"]) == 10.0 and float(point["capillary_number"]) == 0.0
    assert back["regime"].dtype == np.int8  # every run has a regime: no fill value, no floats
    assert back["regime"].attrs["flag_meanings"].split() == list(REGIMES)
    xr.testing.assert_equal(back["inclination_angle"], sweep["inclination_angle"])
    for name in ("shape_class", "status", "regime_reason", "run_id"):
        assert all(isinstance(v, str) for v in back[name].values.ravel())
        assert back[name].values.tolist() == sweep[name].values.tolist()


def test_a_run_not_given_is_absent_and_nan_on_the_grid(summary_files, tmp_path):
    # drop the (λ = 10, C_κ = 1) summary: that grid point was never run
    paths = [p for p in summary_files if p.name != "summary_10.0_1.0.nc"]
    sweep = combine_summaries(paths)
    assert sweep.sizes["run"] == 5 and "l10.0c1.0" not in sweep["run_id"].values
    write_sweep(sweep, tmp_path / "sweep.nc")
    grid = gridded(open_sweep(tmp_path / "sweep.nc").load()).squeeze()
    assert dict(grid.sizes) == {"capillary_number": 3, "viscosity_ratio": 2}
    cell = grid.sel(viscosity_ratio=10.0, capillary_number=1.0)
    assert np.isnan(float(cell["regime"])) and np.isnan(float(cell["inclination_angle"]))
    assert cell["status"].item() == "" and cell["run_id"].item() == ""
    for run in range(sweep.sizes["run"]):  # every run in its own cell
        one = sweep.isel(run=run)
        here = grid.sel(viscosity_ratio=float(one["viscosity_ratio"]),
                        capillary_number=float(one["capillary_number"]))
        assert here["run_id"].item() == one["run_id"].item()
        assert int(here["regime"]) == int(one["regime"])


def test_combine_needs_files():
    with pytest.raises(ValueError, match="no summary files"):
        combine_summaries([])


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    from analysis import files

    target = tmp_path / "out.nc"
    with pytest.raises(RuntimeError), files.atomic_path(target) as tmp:
        tmp.write_text("partial")
        raise RuntimeError("writer died")
    assert list(tmp_path.iterdir()) == []
