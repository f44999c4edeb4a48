"""Per-run summaries → the sweep dataset ``results/sweep.nc`` (DATA_MODEL.md).

The summaries are opened lazily with dask (``xarray.open_mfdataset(..., combine="by_coords",
parallel=True)``) and combined on their sweep coordinates with an outer join: grid points that were
not run are missing — NaN in numeric variables (``regime`` included, it reads back as float),
empty strings in string variables once written.

Thread safety: the netCDF-C library is not thread-safe, and opening files from dask's threaded
scheduler (what ``parallel=True`` does by default) crashes the interpreter intermittently with
netCDF4 ≥ 1.6 (pydata/xarray#7079). The delayed opens are therefore executed with dask's
synchronous scheduler; the data stay lazy dask arrays, and reading them later is serialised by
xarray's own netCDF lock.
"""

from __future__ import annotations

import logging
from pathlib import Path

import dask
import numpy as np
import xarray as xr

from analysis import io
from analysis.variables import REGIMES, STRING_VARIABLES, SWEEP_AXES

__all__ = ["combine_summaries", "write_sweep", "open_sweep", "regime_names"]

log = logging.getLogger(__name__)


def combine_summaries(paths) -> xr.Dataset:
    """Combine per-run summary files (analysis.summary) into one lazy sweep dataset.

    Parameters
    ----------
    paths : summary file paths (or one glob string).

    Returns
    -------
    Dataset over the sweep axes present, dask-backed; missing grid points are NaN.
    """
    if isinstance(paths, str | Path):
        paths = [paths]
    paths = [str(p) for p in paths]
    if not paths:
        raise ValueError("paths: no summary files to combine")
    with dask.config.set(scheduler="synchronous"):
        ds = xr.open_mfdataset(
            paths,
            combine="by_coords",
            parallel=True,
            engine="netcdf4",
            join="outer",
            data_vars="all",
            coords="minimal",
            compat="override",
            combine_attrs="drop_conflicts",
        )
    for key in ("status", "regime", "failure_reason", "source_file", "initial_shape"):
        ds.attrs.pop(key, None)
    ds.attrs["title"] = "vesicle-sweeps: sweep dataset"
    ds.attrs["Conventions"] = "CF-1.10"
    ds.attrs["number_of_runs"] = len(paths)
    log.info("combined %d summaries into sweep dims %s", len(paths), dict(ds.sizes))
    return ds


def _fill_strings(ds: xr.Dataset) -> xr.Dataset:
    out = ds.copy()
    for name in STRING_VARIABLES:
        if name in out:
            values = np.asarray(out[name].values, dtype=object)
            missing = np.array([not isinstance(v, str) for v in values.ravel()]).reshape(
                values.shape
            )
            values[missing] = ""
            out[name] = out[name].copy(data=values)
    return out


def write_sweep(ds: xr.Dataset, path) -> Path:
    """Write the sweep dataset atomically; strings survive the netCDF round trip.

    Missing grid points get empty strings and ``regime`` _FillValue −1 (NaN on reading).
    """
    ds = _fill_strings(ds.load())
    return io.write_netcdf(ds, path, encoding=io.netcdf_encoding(ds))


def open_sweep(path) -> xr.Dataset:
    """Open a sweep file written by :func:`write_sweep`, lazily (dask chunks)."""
    return xr.open_dataset(path, engine="netcdf4", chunks={})


def regime_names(ds: xr.Dataset) -> xr.DataArray:
    """Return the regime of every grid point as a string array ("" where not run)."""
    codes = np.asarray(ds["regime"].values, dtype=float)
    names = np.full(codes.shape, "", dtype=object)
    for code, name in enumerate(REGIMES):
        names[codes == code] = name
    dims = [d for d in ds["regime"].dims]
    return xr.DataArray(names, dims=dims, coords={d: ds[d] for d in dims if d in ds.coords},
                        name="regime_name")


def sweep_axes(ds: xr.Dataset) -> list[str]:
    """Return the sweep axes that are dimensions of the dataset, in the standard order."""
    return [name for name in SWEEP_AXES if name in ds.dims]
