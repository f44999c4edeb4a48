"""Per-run summaries → the sweep dataset ``results/sweep.nc``, and its view on a grid.

Layout (``sweep_format_version`` 2, docs/analysis.md "Sweep dataset variables"): one entry per
run along the dimension ``run``, and nothing else: a run nobody asked for is not in the file.
``run_id`` and the four sweep axes are coordinates along ``run``, and every summary variable is a
variable along ``run``. Runs are ordered by the sweep axes (in the order of
analysis.variables.SWEEP_AXES), then by ``run_id``. To pick runs by id, index it:
``sweep.set_xindex("run_id").sel(run_id=...)``, or ``sweep.swap_dims(run="run_id")`` (also the
way to a table indexed by run, ``.to_dataframe()``).

:func:`gridded` pivots the runs onto the outer product of the sweep axes for the figures that
need a grid (phase diagrams, ε → 0 fits): cells without a run are NaN, or "" in string variables.

Aggregation goes through a table (analysis.summary_table): every summary file is read into one
row, and :func:`sweep_from_table` builds the dataset from the rows. The reads never run in dask's
threaded scheduler, because the netCDF-C library is not thread-safe (netCDF4 ≥ 1.6 crashes
intermittently, pydata/xarray#7079): they run in this process one after the other, or in the
worker processes of a dask.distributed cluster (``combine_summaries(paths, client=...)``).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from analysis import files
from analysis.summary_table import read_summaries
from analysis.variables import (
    REGIMES,
    STRING_VARIABLES,
    SUMMARY_VARIABLES,
    SWEEP_AXES,
    attributes,
    coordinate_encoding,
    regime_attributes,
    sweep_global_attributes,
)

__all__ = [
    "RUN_DIM",
    "SWEEP_FORMAT_VERSION",
    "combine_summaries",
    "sweep_from_table",
    "write_sweep",
    "open_sweep",
    "gridded",
    "regime_names",
    "sweep_axes",
]

log = logging.getLogger(__name__)

#: The dimension of the sweep dataset: one entry per run.
RUN_DIM = "run"

#: Version of the layout of ``results/sweep.nc`` (global attribute ``sweep_format_version``):
#: 2 = one entry per run along ``run``; files without the attribute are of layout 1, the outer
#: product of the sweep axes padded with cells that were not run.
SWEEP_FORMAT_VERSION = 2

_REQUIRED_COLUMNS = ("run_id", *SWEEP_AXES, "regime")


def _strings(column: pd.Series) -> np.ndarray:
    return np.array(["" if pd.isna(v) else str(v) for v in column], dtype=object)


def sweep_from_table(table: pd.DataFrame) -> xr.Dataset:
    """Build the sweep dataset from a table with one row per run (analysis.summary_table).

    Parameters
    ----------
    table : columns ``run_id``, the four sweep axes and ``regime`` (int code), and any of
        ``SUMMARY_VARIABLES`` (floats) and ``STRING_VARIABLES``; other columns are ignored.

    Returns
    -------
    The sweep dataset along ``run`` (module docstring), in memory, with the CF attributes of
    analysis.variables.

    Raises
    ------
    ValueError
        A required column is missing, a ``run_id`` repeats, or a regime code is unknown.
    """
    missing = [name for name in _REQUIRED_COLUMNS if name not in table.columns]
    if missing:
        raise ValueError(f"summary table: missing column(s) {', '.join(missing)}")
    table = table.sort_values([*SWEEP_AXES, "run_id"], kind="stable").reset_index(drop=True)
    repeated = table["run_id"][table["run_id"].duplicated()].unique()
    if repeated.size:
        raise ValueError(f"summary table: run_id repeated: {', '.join(map(str, repeated[:10]))}")
    codes = table["regime"].to_numpy(dtype=float)
    unknown = ~np.isin(codes, np.arange(len(REGIMES)))
    if unknown.any():
        raise ValueError(
            f"summary table: unknown regime code(s) {sorted(set(codes[unknown].tolist()))} "
            f"(codes are 0..{len(REGIMES) - 1}: {', '.join(REGIMES)})"
        )
    coords = {"run_id": (RUN_DIM, _strings(table["run_id"]), attributes("run_id"))}
    for name in SWEEP_AXES:
        coords[name] = (RUN_DIM, table[name].to_numpy(dtype=float), attributes(name))
    data = {"regime": (RUN_DIM, codes.astype(np.int8), regime_attributes())}
    for name in SUMMARY_VARIABLES:
        if name in table.columns:
            data[name] = (RUN_DIM, table[name].to_numpy(dtype=float), attributes(name))
    for name in STRING_VARIABLES:
        if name in table.columns and name != "run_id":
            data[name] = (RUN_DIM, _strings(table[name]), attributes(name))
    ds = xr.Dataset(data, coords=coords)
    file_attributes = sweep_global_attributes()  # the rest is added when the file is written
    ds.attrs.update(
        {
            "title": file_attributes["title"],
            "Conventions": file_attributes["Conventions"],
            "sweep_format_version": np.int32(SWEEP_FORMAT_VERSION),
            "number_of_runs": np.int32(ds.sizes[RUN_DIM]),
        }
    )
    return ds


def combine_summaries(paths, client=None) -> xr.Dataset:
    """Combine per-run summary files (analysis.summary) into the sweep dataset along ``run``.

    Parameters
    ----------
    paths : summary file paths (or one glob pattern).
    client : None to read the files here; a ``dask.distributed.Client`` or a scheduler address to
        read them in the cluster's worker processes (analysis.summary_table.read_summaries).

    Returns
    -------
    Dataset with exactly one entry per file along ``run``, in memory.
    """
    ds = sweep_from_table(read_summaries(paths, client=client))
    log.info("combined %d summaries into the sweep dataset", ds.sizes[RUN_DIM])
    return ds


def write_sweep(ds: xr.Dataset, path, snakemake_version: str | None = None,
                config=None) -> Path:
    """Write the sweep dataset atomically; strings survive the netCDF round trip, coordinates
    have no ``_FillValue`` (CF).

    Global attributes: the provenance, scales and history of
    :func:`analysis.variables.sweep_global_attributes` (with the Snakemake version and the hash
    of the workflow ``config`` when the workflow gives them), then the dataset's own (layout
    version, number of runs, and any a caller set), which win where both have a key.
    """
    ds = ds.load().copy()
    ds.attrs = {**sweep_global_attributes(snakemake_version, config), **ds.attrs}
    encoding = {**files.netcdf_encoding(ds), **coordinate_encoding(ds), "run_id": {"dtype": str}}
    return files.write_netcdf(ds, path, encoding=encoding)


def open_sweep(path) -> xr.Dataset:
    """Open a sweep file written by :func:`write_sweep`, lazily (dask chunks).

    Raises
    ------
    ValueError
        The file has the old layout (sweep axes as dimensions): rebuild it with the workflow
        (``snakemake --forcerun aggregate``).
    """
    ds = xr.open_dataset(path, engine="netcdf4", chunks={})
    if RUN_DIM not in ds.dims:
        ds.close()
        raise ValueError(
            f"sweep file {path}: layout 1 (the sweep axes as dimensions, padded with cells that "
            f"were not run); this version reads layout {SWEEP_FORMAT_VERSION} (one entry per run "
            "along 'run'): rebuild it with `snakemake --forcerun aggregate`"
        )
    return ds


def sweep_axes(ds: xr.Dataset) -> list[str]:
    """Return the sweep axes of a dataset (coordinates along ``run``, or dimensions of a grid)."""
    return [name for name in SWEEP_AXES if name in ds.coords]


def _duplicated_cells(ds: xr.Dataset, axes) -> list[str]:
    """Describe the grid cells that hold more than one run (at most 5)."""
    keys = pd.DataFrame({name: ds[name].values for name in axes})
    keys["run_id"] = ds["run_id"].values
    repeated = keys[keys.duplicated(list(axes), keep=False)]
    cells = []
    for values, group in repeated.groupby(list(axes), sort=True):
        values = values if isinstance(values, tuple) else (values,)
        point = ", ".join(f"{a} = {v:g}" for a, v in zip(axes, values, strict=True))
        cells.append(f"({point}): {', '.join(group['run_id'])}")
    return cells[:5]


def gridded(sweep: xr.Dataset, axes=None) -> xr.Dataset:
    """Return the sweep on the grid of its sweep axes: one cell per combination of axis values.

    Parameters
    ----------
    sweep : the sweep dataset along ``run``; a dataset that is already a grid (the axes are its
        dimensions, e.g. analysis.extrapolation.extrapolate_sweep) is returned unchanged.
    axes : the sweep axes that become dimensions, default every sweep axis of ``sweep`` in the
        order of SWEEP_AXES. Other axes stay coordinates on the grid, and must not put two runs in
        one cell (select the runs first, e.g. ``sweep.isel(run=sweep.reduced_volume == 0.9)``).

    Returns
    -------
    Dataset with dims ``axes`` (sorted values, those of the runs), every variable on them; a cell
    without a run is NaN (``regime`` becomes float), or "" in string variables and ``run_id``.

    Raises
    ------
    ValueError
        An axis is not a sweep axis of the dataset, or two runs fall into one cell.
    """
    axes = list(axes) if axes is not None else sweep_axes(sweep)
    unknown = [name for name in axes if name not in SWEEP_AXES or name not in sweep.coords]
    if unknown:
        raise ValueError(
            f"axes: {', '.join(unknown)} not sweep axes of the dataset "
            f"(axes: {', '.join(sweep_axes(sweep))})"
        )
    if RUN_DIM not in sweep.dims:
        not_dims = [name for name in axes if name not in sweep.dims]
        if not_dims:
            raise ValueError(f"dataset has no '{RUN_DIM}' dimension, and {not_dims} are not dims")
        return sweep
    duplicated = _duplicated_cells(sweep, axes)
    if duplicated:
        raise ValueError(
            "gridded: more than one run in a cell of the axes "
            f"{', '.join(axes)}: {'; '.join(duplicated)}"
        )
    fill = {name: "" for name in (*STRING_VARIABLES, "run_id") if name in sweep.variables}
    grid = (
        sweep.drop_indexes("run_id", errors="ignore")
        .set_index({RUN_DIM: axes})
        .unstack(RUN_DIM, fill_value=fill)
    )
    for name in axes:  # the index coordinates lose their attributes when they are stacked
        grid[name].attrs = dict(sweep[name].attrs)
    return grid


def regime_names(ds: xr.Dataset) -> xr.DataArray:
    """Return the regime of every run (or grid cell) by name: "tank_treading", ...

    Works on the sweep along ``run`` and on its grid (:func:`gridded`), where a cell without a run
    is "". The coordinates of ``regime`` are kept.
    """
    codes = np.asarray(ds["regime"].values, dtype=float)
    names = np.full(codes.shape, "", dtype=object)
    for code, name in enumerate(REGIMES):
        names[codes == code] = name
    return xr.DataArray(names, coords=ds["regime"].coords, dims=ds["regime"].dims,
                        name="regime_name", attrs={"long_name": "dynamical regime"})
