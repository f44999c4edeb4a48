"""Run files: one CF-style netCDF file per simulation (DATA_MODEL.md, docs/interfaces.md).

The only module that opens files. Every write goes to a temporary name in the target directory and
is renamed over the target (``os.replace``), so a kill at any moment leaves either the previous
complete file or the new complete file. Reading checks that the file is a run file of a compatible
version and names the file in every error.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import fcntl
import math
import os
import uuid
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from vesiclecore.grid import Grid

__all__ = [
    "RUN_FILE_VERSION",
    "RunFileError",
    "RunFileBusy",
    "mismatched_parameters",
    "run_file_lock",
    "wait_for_run_file",
    "SERIES_VARIABLES",
    "write_run_file",
    "open_run_file",
    "load_state",
    "atomic_path",
    "atomic_write_dataset",
]

#: bumped when the layout changes incompatibly; readers refuse newer major versions
RUN_FILE_VERSION = 1
SWEEP_AXES = ("reduced_volume", "capillary_number", "viscosity_ratio", "interface_width")

#: name → (long_name, units) of the time series (dim ``time``)
SERIES_VARIABLES = {
    "volume": ("volume enclosed by the phi = 0 surface", "R3"),
    "area": ("area of the phi = 0 surface", "R2"),
    "reduced_volume_measured": ("reduced volume of the phi = 0 surface", "1"),
    "diffuse_volume": ("diffuse volume integral of (1 - phi)/2", "R3"),
    "diffuse_area": ("diffuse area integral of |grad phi|/2", "R2"),
    "bending_energy": ("Helfrich bending energy", "kappa"),
    "inclination_angle": ("inclination angle of the long axis in the flow-gradient plane", "rad"),
    "inclination_angle_unwrapped": ("inclination angle unwrapped in time", "rad"),
    "max_local_stretch": ("largest |surface divergence of v| on the membrane", "1/tau_kappa"),
    "tension_mean": ("membrane-averaged tension sigma", "kappa/R2"),
    "velocity_max": ("largest disturbance velocity |u|", "R/tau_kappa"),
}
SWEEP_AXIS_ATTRS = {
    "reduced_volume": ("reduced volume tau", "1"),
    "capillary_number": ("capillary number C_kappa", "1"),
    "viscosity_ratio": ("viscosity ratio lambda = eta_in/eta_out", "1"),
    "interface_width": ("interface width epsilon", "R"),
}


class RunFileBusy(RuntimeError):
    """Another process is writing this run file (it holds the run's lock)."""


def _lock_path(path: str | os.PathLike) -> Path:
    path = Path(path)
    return path.with_name(path.name + ".lock")


@contextlib.contextmanager
def run_file_lock(path: str | os.PathLike):
    """Hold the exclusive lock of the run file ``path`` (``<path>.lock``, flock) for a run.

    Two processes computing the same run would overwrite each other's checkpoint and run file;
    the second one is refused at once with :class:`RunFileBusy`, naming the holder's pid. The
    lock dies with its process (no stale locks after a kill); the lock file is left in place,
    since removing it could let a third process lock a file the second one no longer sees.
    """
    lock = _lock_path(path)
    lock.parent.mkdir(parents=True, exist_ok=True)
    with open(lock, "a+") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "unknown"
            raise RunFileBusy(
                f"output = {path}: another process (pid {holder}) is computing this run; wait "
                "for it to finish or choose another output"
            ) from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"{os.getpid()}\n")
        handle.flush()
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def wait_for_run_file(path: str | os.PathLike) -> bool:
    """Block until no process holds the lock of the run file ``path``; True if one did."""
    lock = _lock_path(path)
    if not lock.exists():
        return False
    with open(lock, "a+") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            waited = False
        except BlockingIOError:
            fcntl.flock(handle, fcntl.LOCK_EX)
            waited = True
        fcntl.flock(handle, fcntl.LOCK_UN)
    return waited


class RunFileError(ValueError):
    """A file that is missing, truncated, foreign or of an incompatible version."""


def _attribute_value(value):
    """Return a netCDF-storable attribute value (None → omitted by the caller)."""
    if isinstance(value, bool):
        return np.int8(value)
    if isinstance(value, list | tuple):
        return np.asarray(value, dtype=float)
    return value


def _same_attribute(stored, value) -> bool:
    """Compare a parameter with its netCDF attribute (bools stored as int8, tuples as arrays)."""
    if value is None:
        return stored is None
    if stored is None:
        return False
    if isinstance(value, bool):
        return int(stored) == int(value)
    if isinstance(value, list | tuple):
        return np.allclose(np.asarray(stored, dtype=float), np.asarray(value, dtype=float))
    if isinstance(value, float | int):
        try:
            return math.isclose(float(stored), float(value), rel_tol=1e-12, abs_tol=0.0)
        except (TypeError, ValueError):
            return False
    return str(stored) == str(value)


def mismatched_parameters(attributes: Mapping[str, object], parameters: Mapping[str, object],
                          ignored=()) -> list[str]:
    """Names of ``parameters`` whose value differs from the run file's global attribute of that
    name (as :func:`write_run_file` stores it), ``ignored`` names left out."""
    return [key for key, value in parameters.items()
            if key not in ignored and not _same_attribute(attributes.get(key), value)]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path next to ``path``; on success flush it to disk and rename it over
    ``path``, on any error (or interruption) delete it. Readers see the old or the new file only."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # unique per writer, so that concurrent jobs writing the same target never share a temporary
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:12]}.tmp")
    try:
        yield tmp
        with open(tmp, "rb+") as handle:  # the rename must not overtake the data on disk
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def atomic_write_dataset(dataset: xr.Dataset, path: str | os.PathLike, encoding=None) -> Path:
    """Write ``dataset`` to netCDF-4 at ``path`` atomically (see :func:`atomic_path`)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        dataset.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
    return path


def write_run_file(
    path: str | os.PathLike,
    *,
    parameters: Mapping[str, object],
    grid: Grid,
    series: Mapping[str, Sequence[float]],
    times: Sequence[float],
    semi_axes: np.ndarray,
    snapshot_times: Sequence[float],
    snapshots: Sequence[np.ndarray],
    phi_final: np.ndarray,
    sigma_final: np.ndarray,
    u_final: np.ndarray,
    attributes: Mapping[str, object],
) -> Path:
    """Write one run file atomically; see docs/interfaces.md for the layout."""
    coords = grid.coordinates
    data_vars = {}
    for name, (long_name, units) in SERIES_VARIABLES.items():
        if name in series:
            values = np.asarray(series[name], dtype=np.float64)
        else:  # a quantity not measured in this run
            values = np.full(len(times), np.nan)
        data_vars[name] = ("time", values, {"long_name": long_name, "units": units})
    data_vars["semi_axes"] = (
        ("time", "axis"),
        np.asarray(semi_axes, dtype=np.float64).reshape(len(times), 3),
        {"long_name": "principal semi-axes of the gyration ellipsoid, descending", "units": "R"},
    )
    stacked = (
        np.stack([np.asarray(s, dtype=np.float32) for s in snapshots])
        if len(snapshots)
        else np.zeros((0,) + grid.shape, dtype=np.float32)
    )
    data_vars["phi"] = (
        ("snapshot", "z", "y", "x"),
        stacked,
        {"long_name": "phase field (-1 inside, +1 outside)", "units": "1"},
    )
    data_vars["phi_final"] = (
        ("z", "y", "x"),
        np.asarray(phi_final, dtype=np.float64),
        {"long_name": "phase field of the final state", "units": "1"},
    )
    data_vars["sigma_final"] = (
        ("z", "y", "x"),
        np.asarray(sigma_final, dtype=np.float64),
        {"long_name": "membrane tension field of the final state", "units": "kappa/R2"},
    )
    data_vars["u_final"] = (
        ("component", "z", "y", "x"),
        np.asarray(u_final, dtype=np.float64),
        {"long_name": "periodic disturbance velocity of the final state", "units": "R/tau_kappa"},
    )
    coordinates = {
        "time": ("time", np.asarray(times, dtype=np.float64),
                 {"long_name": "time", "units": "tau_kappa", "axis": "T"}),
        "axis": ("axis", np.arange(3), {"long_name": "principal axis index (descending semi-axis)"}),
        "snapshot_time": ("snapshot", np.asarray(snapshot_times, dtype=np.float64),
                          {"long_name": "time of the phase-field snapshot", "units": "tau_kappa"}),
        "component": ("component", np.array(["x", "y", "z"]),
                      {"long_name": "velocity component"}),
        "x": ("x", coords, {"long_name": "flow direction", "units": "R", "axis": "X"}),
        "y": ("y", coords, {"long_name": "shear-gradient direction", "units": "R", "axis": "Y"}),
        "z": ("z", coords, {"long_name": "vorticity direction", "units": "R", "axis": "Z"}),
    }
    for name in SWEEP_AXES:
        long_name, units = SWEEP_AXIS_ATTRS[name]
        coordinates[name] = ((), float(parameters[name]), {"long_name": long_name, "units": units})
    attrs = {"Conventions": "CF-1.10", "title": "vesicle phase-field run",
             "run_file_version": RUN_FILE_VERSION}
    for source in (parameters, attributes):
        for key, value in source.items():
            if value is not None:
                attrs[key] = _attribute_value(value)
    dataset = xr.Dataset(data_vars, coords=coordinates, attrs=attrs)
    grid_encoding = {"zlib": True, "complevel": 1}
    encoding = {name: {"_FillValue": None} for name in list(SERIES_VARIABLES) + ["semi_axes"]}
    encoding.update({name: dict(grid_encoding) for name in
                     ("phi", "phi_final", "sigma_final", "u_final")})
    for name in ("time", "snapshot_time", "x", "y", "z") + SWEEP_AXES:
        encoding[name] = {"_FillValue": None}
    return atomic_write_dataset(dataset, path, encoding=encoding)


def open_run_file(path: str | os.PathLike) -> xr.Dataset:
    """Open a run file (loaded into memory) after checking that it is one, naming it in errors."""
    path = Path(path)
    if not path.exists():
        raise RunFileError(f"{path}: run file does not exist")
    try:
        with xr.open_dataset(path, engine="netcdf4") as dataset:
            dataset = dataset.load()
    except Exception as error:
        raise RunFileError(
            f"{path}: not a readable netCDF run file (truncated or corrupt?): {error}"
        ) from error
    version = dataset.attrs.get("run_file_version")
    if version is None or "status" not in dataset.attrs:
        raise RunFileError(f"{path}: not a vesicle run file (no run_file_version/status attributes)")
    if int(version) > RUN_FILE_VERSION:
        raise RunFileError(
            f"{path}: run_file_version = {int(version)} is newer than this software "
            f"understands ({RUN_FILE_VERSION}); upgrade vesicle-sweeps"
        )
    missing = [name for name in ("phi_final", "sigma_final", "u_final") if name not in dataset]
    if missing:
        raise RunFileError(f"{path}: run file lacks {', '.join(missing)}")
    return dataset


def load_state(path: str | os.PathLike):
    """Return (dataset, φ, σ, u) of the final (or last checkpointed) state of a run file."""
    dataset = open_run_file(path)
    phi = np.ascontiguousarray(dataset["phi_final"].values, dtype=np.float64)
    sigma = np.ascontiguousarray(dataset["sigma_final"].values, dtype=np.float64)
    u = np.ascontiguousarray(dataset["u_final"].values, dtype=np.float64)
    if not (np.isfinite(phi).all() and np.isfinite(sigma).all() and np.isfinite(u).all()):
        raise RunFileError(f"{path}: the stored state holds NaN or Inf")
    return dataset, phi, sigma, u


def utc_now() -> str:
    """Return the current UTC time in ISO 8601."""
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
