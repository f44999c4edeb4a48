"""Open and validate a run file ``results/runs/<run_id>.nc`` (docs/interfaces.md).

Every failure to get a usable dataset out of a path — missing file, truncated or corrupt netCDF,
a netCDF file that is not a vesicle run (no ``status`` attribute), missing required variables, an
unknown status — raises :class:`RunFileError` with the file name in the message, so that callers
can turn it into a ``failed`` sweep point instead of crashing an aggregation.
"""

from __future__ import annotations

from pathlib import Path

import xarray as xr

from analysis.variables import SWEEP_AXES

__all__ = ["RunFileError", "open_run", "run_parameter", "REQUIRED_VARIABLES", "RUN_STATUSES"]

#: Time series a completed (or running) run file must hold.
REQUIRED_VARIABLES = (
    "bending_energy",
    "inclination_angle",
    "semi_axes",
    "reduced_volume_measured",
)

#: Values of the ``status`` global attribute.
RUN_STATUSES = ("completed", "failed", "running")

# Small variables loaded eagerly so that a truncated file is detected here, not later.
_EAGER = (*REQUIRED_VARIABLES, "time", "volume", "area", "inclination_angle_unwrapped")


class RunFileError(ValueError):
    """A run file is missing, unreadable, foreign or incompatible; the message names the file."""


def run_parameter(ds: xr.Dataset, name: str):
    """Return a parameter of a run: scalar coordinate first, else global attribute, else None."""
    if name in ds.coords and ds[name].ndim == 0:
        return ds[name].values.item()
    return ds.attrs.get(name)


def open_run(path) -> xr.Dataset:
    """Open a run file lazily (large fields stay on disk) after checking that it is usable.

    Parameters
    ----------
    path : path of the run file.

    Returns
    -------
    The dataset; the time series are loaded, ``phi`` snapshots and final fields are lazy.
    The caller closes it (``with open_run(p) as ds:``).

    Raises
    ------
    RunFileError
        The file does not exist, cannot be decoded (truncated, corrupt, not netCDF), has no
        ``status`` attribute (not a run file), has an unknown status, lacks one of the four sweep
        parameters, or (unless failed) lacks a required time series.
    """
    path = Path(path)
    if not path.exists():
        raise RunFileError(f"run file {path}: does not exist")
    if path.stat().st_size == 0:
        raise RunFileError(f"run file {path}: is empty (0 bytes)")
    try:
        ds = xr.open_dataset(path, engine="netcdf4")
    except Exception as error:  # netCDF4 raises OSError, RuntimeError, ValueError... alike
        raise RunFileError(
            f"run file {path}: cannot be read as netCDF (truncated or corrupt?): {error}"
        ) from error
    try:
        _validate(ds, path)
    except Exception:
        ds.close()
        raise
    return ds


def _validate(ds: xr.Dataset, path: Path) -> None:
    if "status" not in ds.attrs:
        raise RunFileError(
            f"run file {path}: no 'status' global attribute: not a vesicle run file"
        )
    status = str(ds.attrs["status"])
    if status not in RUN_STATUSES:
        raise RunFileError(
            f"run file {path}: status = {status!r}, expected one of {', '.join(RUN_STATUSES)}"
        )
    missing_axes = [name for name in SWEEP_AXES if run_parameter(ds, name) is None]
    if missing_axes:
        raise RunFileError(
            f"run file {path}: missing sweep parameter(s) {', '.join(missing_axes)} "
            "(neither scalar coordinate nor attribute)"
        )
    if status != "failed":
        missing = [name for name in REQUIRED_VARIABLES if name not in ds.variables]
        if missing:
            raise RunFileError(
                f"run file {path}: missing required variable(s) {', '.join(missing)} "
                "(incompatible or foreign file; see docs/interfaces.md)"
            )
        if "time" not in ds.dims:
            raise RunFileError(f"run file {path}: no 'time' dimension")
        if "semi_axes" in ds and set(ds["semi_axes"].dims) != {"time", "axis"}:
            raise RunFileError(
                f"run file {path}: semi_axes has dims {ds['semi_axes'].dims}, expected "
                "('time', 'axis')"
            )
    for name in _EAGER:
        if name in ds.variables:
            try:
                ds[name].load()
            except Exception as error:
                raise RunFileError(
                    f"run file {path}: variable {name!r} cannot be read (truncated file?): {error}"
                ) from error
