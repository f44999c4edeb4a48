"""Open and validate a run file ``results/runs/<run_id>.nc`` (docs/interfaces.md) for analysis.

The solver's reader, :func:`vesiclecore.io.open_run_file`, loads every variable (the 3D fields
too) so that each chunk's fletcher32 checksum is verified before a run is resumed or seeded. The
analysis opens run files by the hundred and mostly needs their time series, so :func:`open_run`
opens lazily: the time series are loaded (and so checksum-verified) here, the ``phi`` snapshots
and the final fields stay on disk until a caller reads them. The checks are the solver's where
the two readers ask the same question: the same :class:`~vesiclecore.io.RunFileError`, the
``run_file_version``/``status`` check against :data:`vesiclecore.io.RUN_FILE_VERSION`, the
``snapshot_time`` index of :func:`vesiclecore.io.index_snapshot_time`; then the analysis's own
needs (a known status, the four sweep parameters, the time series of :data:`REQUIRED_VARIABLES`).

Every failure to get a usable dataset out of a path raises :class:`RunFileError` (a
``ValueError``) with the file name at the head of the message, so that callers can turn it into
a ``failed`` sweep point instead of crashing an aggregation.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from vesiclecore.io import (
    SWEEP_AXES,
    RunFileError,
    check_run_file_attributes,
    index_snapshot_time,
)

__all__ = ["RunFileError", "open_run", "run_parameter", "reduced_volume_deviation",
           "REQUIRED_VARIABLES", "RUN_STATUSES"]

#: Time series a completed (or running) run file must hold.
REQUIRED_VARIABLES = (
    "bending_energy",
    "inclination_angle",
    "semi_axes",
    "reduced_volume_measured",
)

#: Values of the ``status`` global attribute.
RUN_STATUSES = ("completed", "failed", "running")

# Small variables loaded eagerly, so that a truncated or damaged file is detected here, not later.
_EAGER = (*REQUIRED_VARIABLES, "time", "volume", "area", "inclination_angle_unwrapped")


def run_parameter(ds: xr.Dataset, name: str):
    """Return a parameter of a run: scalar coordinate first, else global attribute, else None."""
    if name in ds.coords and ds[name].ndim == 0:
        return ds[name].values.item()
    return ds.attrs.get(name)


def reduced_volume_deviation(ds: xr.Dataset) -> float:
    """Return the largest |τ_meas(t) − τ| over the run's samples: how far the measured reduced
    volume of the φ = 0 surface strayed from the nominal τ the run was asked for, at any time
    (NaN when no sample is finite)."""
    measured = np.asarray(ds["reduced_volume_measured"].values, dtype=float)
    measured = measured[np.isfinite(measured)]
    if not measured.size:
        return float("nan")
    nominal = float(run_parameter(ds, "reduced_volume"))
    return float(np.max(np.abs(measured - nominal)))


def open_run(path) -> xr.Dataset:
    """Open a run file lazily (large fields stay on disk) after checking that it is usable.

    Parameters
    ----------
    path : path of the run file.

    Returns
    -------
    The dataset; the time series are loaded, ``phi`` snapshots and final fields are lazy, and
    ``snapshot_time`` is indexed (``run.sel(snapshot_time=0.25, method="nearest")``). The caller
    closes it (``with open_run(p) as ds:``).

    Raises
    ------
    RunFileError
        The file does not exist, is empty, cannot be decoded (truncated, corrupt, not netCDF),
        has no ``run_file_version`` or ``status`` attribute (not a run file), is of a newer
        ``run_file_version`` than this software reads, has an unknown status, lacks one of the
        four sweep parameters, or (unless failed) lacks a required time series or one of them
        cannot be read.
    """
    path = Path(path)
    if not path.exists():
        raise RunFileError(f"{path}: run file does not exist")
    if path.stat().st_size == 0:
        raise RunFileError(f"{path}: run file is empty (0 bytes)")
    try:
        ds = xr.open_dataset(path, engine="netcdf4")
    except Exception as error:  # netCDF4 raises OSError, RuntimeError, ValueError... alike
        raise RunFileError(
            f"{path}: not a readable netCDF run file (truncated or corrupt?): {error}"
        ) from error
    try:
        check_run_file_attributes(ds.attrs, path)
        _validate(ds, path)
        indexed = index_snapshot_time(ds)
    except Exception:
        ds.close()
        raise
    if indexed is not ds:  # a new Dataset object: closing it must close the file
        indexed.set_close(ds.close)
    return indexed


def _validate(ds: xr.Dataset, path: Path) -> None:
    """The analysis's own requirements: a known status, the sweep parameters and, unless the run
    failed, the time series; the time series are loaded here."""
    status = str(ds.attrs["status"])
    if status not in RUN_STATUSES:
        raise RunFileError(
            f"{path}: status = {status!r}, expected one of {', '.join(RUN_STATUSES)}"
        )
    missing_axes = [name for name in SWEEP_AXES if run_parameter(ds, name) is None]
    if missing_axes:
        raise RunFileError(
            f"{path}: missing sweep parameter(s) {', '.join(missing_axes)} "
            "(neither scalar coordinate nor attribute)"
        )
    if status != "failed":
        missing = [name for name in REQUIRED_VARIABLES if name not in ds.variables]
        if missing:
            raise RunFileError(
                f"{path}: missing required variable(s) {', '.join(missing)} "
                "(incompatible or foreign file; see docs/interfaces.md)"
            )
        if "time" not in ds.dims:
            raise RunFileError(f"{path}: no 'time' dimension")
        if "semi_axes" in ds and set(ds["semi_axes"].dims) != {"time", "axis"}:
            raise RunFileError(
                f"{path}: semi_axes has dims {ds['semi_axes'].dims}, expected ('time', 'axis')"
            )
    for name in _EAGER:
        if name in ds.variables:
            try:  # HDF5 verifies the fletcher32 checksum of each chunk it reads
                ds[name].load()
            except Exception as error:
                raise RunFileError(
                    f"{path}: not a readable netCDF run file (corrupt: variable {name!r} cannot "
                    f"be read: it fails its checksum or cannot be decoded: {error})"
                ) from error
