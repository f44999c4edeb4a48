"""The sweep dataset along ``run``: exactly the runs given, their grid, and reading on a cluster."""

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from synthetic_runs import synthetic_grid, synthetic_sweep, write_summary_files

from analysis.summary_table import COLUMNS, read_summaries, read_summary, summary_frame
from analysis.sweep import (
    combine_summaries,
    gridded,
    open_sweep,
    regime_names,
    sweep_from_table,
    write_sweep,
)
from analysis.variables import REGIME_CODES, SWEEP_AXES

#: write_summary_files' default grid (τ = 0.9, C_κ = 1, λ ∈ {1, 3, 8}, ε ∈ {0.1, 0.2}) without the
#: run at λ = 3, ε = 0.1: five runs.
MISSING = [(0, 0, 1, 0)]


@pytest.fixture(scope="module")
def summaries(tmp_path_factory):
    directory = write_summary_files(tmp_path_factory.mktemp("summaries"), missing=MISSING)
    return sorted(directory.glob("*.nc"))


def test_the_sweep_holds_exactly_the_runs_given(summaries):
    sweep = combine_summaries(summaries)
    assert dict(sweep.sizes) == {"run": 5}
    assert sorted(sweep["run_id"].values) == sorted(p.stem for p in summaries)
    assert set(SWEEP_AXES) | {"run_id"} == set(sweep.coords)
    assert all(sweep[name].dims == ("run",) for name in sweep.variables)
    order = sweep[list(SWEEP_AXES)].to_dataframe()
    assert order.equals(order.sort_values(list(SWEEP_AXES)))  # runs ordered by the sweep axes
    assert sweep.attrs["number_of_runs"] == 5
    # any order of the files, or a glob, gives the same dataset
    xr.testing.assert_identical(combine_summaries(summaries[::-1]), sweep)
    xr.testing.assert_identical(combine_summaries(str(summaries[0].parent / "*.nc")), sweep)


def test_regime_names_decode(summaries):
    sweep = combine_summaries(summaries)
    names = regime_names(sweep)
    assert names.dims == ("run",) and names["run_id"].values.tolist() == sweep["run_id"].values.tolist()
    codes = sweep["regime"].values
    assert names.values.tolist() == [
        {code: name for name, code in REGIME_CODES.items()}[int(c)] for c in codes]
    assert sorted(set(names.values)) == ["tank_treading", "tumbling"]


def test_gridded_puts_each_run_in_its_cell_and_nan_elsewhere():
    grid_in = synthetic_grid(missing=[(0, 0, 0, 0), (1, 1, 2, 1)], failed=[(0, 1, 1, 1)])
    sweep = synthetic_sweep(missing=[(0, 0, 0, 0), (1, 1, 2, 1)], failed=[(0, 1, 1, 1)])
    assert sweep.sizes["run"] == grid_in["regime"].size - 2
    grid = gridded(sweep)
    assert grid["regime"].dims == SWEEP_AXES
    assert {a: grid.sizes[a] for a in SWEEP_AXES} == {a: grid_in.sizes[a] for a in SWEEP_AXES}
    assert grid["viscosity_ratio"].attrs == sweep["viscosity_ratio"].attrs
    for run in range(sweep.sizes["run"]):
        one = sweep.isel(run=run)
        cell = grid.sel({a: float(one[a]) for a in SWEEP_AXES})
        assert cell["run_id"].item() == one["run_id"].item()
        assert int(cell["regime"]) == int(one["regime"])
        assert cell["final_bending_energy"].item() == pytest.approx(
            one["final_bending_energy"].item(), nan_ok=True)
    empty = grid.isel(reduced_volume=0, capillary_number=0, viscosity_ratio=0, interface_width=0)
    assert np.isnan(float(empty["regime"])) and empty["status"].item() == ""
    assert int(np.isnan(grid["regime"].values).sum()) == 2
    assert (regime_names(grid) == "").sum() == 2
    xr.testing.assert_identical(gridded(grid), grid)  # a grid is already a grid


def test_gridded_over_some_axes_and_its_refusals():
    sweep = synthetic_sweep(reduced_volume=(0.9,), capillary_number=(1.0, 2.0),
                            viscosity_ratio=(1.0, 8.0), interface_width=(0.2,))
    grid = gridded(sweep, axes=["viscosity_ratio", "capillary_number"])
    assert grid["regime"].dims == ("viscosity_ratio", "capillary_number")
    with pytest.raises(ValueError, match="more than one run in a cell"):
        gridded(sweep, axes=["viscosity_ratio"])
    with pytest.raises(ValueError, match="shear_rate"):
        gridded(sweep, axes=["shear_rate"])


def test_two_runs_at_one_point_are_kept_but_not_gridded():
    table = synthetic_sweep(reduced_volume=(0.9,), capillary_number=(1.0,),
                            viscosity_ratio=(1.0,), interface_width=(0.2,))
    row = table.to_dataframe().reset_index(drop=True)
    both = pd.concat([row, row.assign(run_id="oblate-start")], ignore_index=True)
    sweep = sweep_from_table(both)
    assert sweep.sizes["run"] == 2
    with pytest.raises(ValueError, match="oblate-start"):
        gridded(sweep)
    with pytest.raises(ValueError, match="run_id repeated"):
        sweep_from_table(pd.concat([row, row]))
    with pytest.raises(ValueError, match="unknown regime"):
        sweep_from_table(row.assign(regime=17))


def test_summary_table_columns_and_bad_files(summaries, tmp_path):
    table = read_summaries(summaries)
    assert list(table.columns) == list(COLUMNS) and len(table) == 5
    assert table["regime"].dtype == np.int8 and table["reduced_volume"].dtype == np.float64
    assert read_summary(summaries[0])["run_id"] == summaries[0].stem
    broken = tmp_path / "broken.nc"
    broken.write_bytes(b"not netCDF")
    with pytest.raises(ValueError, match="broken.nc"):
        read_summaries([*summaries, broken])
    with pytest.raises(ValueError, match="no summary files"):
        read_summaries([])


def test_an_old_gridded_sweep_file_is_refused_with_the_fix(tmp_path):
    synthetic_grid().to_netcdf(tmp_path / "old.nc")
    with pytest.raises(ValueError, match="forcerun aggregate"):
        open_sweep(tmp_path / "old.nc")


def test_summary_frame_is_lazy_one_task_per_partition(summaries):
    frame = summary_frame(summaries, files_per_partition=2)
    assert frame.npartitions == 3
    table = frame.compute(scheduler="synchronous")
    pd.testing.assert_frame_equal(table.reset_index(drop=True).astype(read_summaries(summaries).dtypes),
                                  read_summaries(summaries))


def test_a_local_cluster_gives_the_same_dataset_as_the_serial_read(summaries, tmp_path):
    distributed = pytest.importorskip(
        "distributed", reason="dask.distributed not installed (extra 'distributed' of pyproject.toml)")
    serial = combine_summaries(summaries)
    with (distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                   dashboard_address=None) as cluster,
          distributed.Client(cluster) as client):
        on_workers = combine_summaries(summaries, client=client)
        by_address = read_summaries(summaries, client=cluster.scheduler_address,
                                    files_per_partition=2)
    xr.testing.assert_identical(on_workers, serial)
    pd.testing.assert_frame_equal(by_address, read_summaries(summaries))
    back = open_sweep(write_sweep(on_workers, tmp_path / "sweep.nc")).load()
    xr.testing.assert_equal(back, serial)
    assert back.attrs["sweep_format_version"] == 2 and back.attrs["history"]
