"""Run files: one CF-style netCDF file per simulation (docs/interfaces.md).

The only module that opens files. Every write goes to a temporary name in the target directory and
is renamed over the target (``os.replace``), so a kill at any moment leaves either the previous
complete file or the new complete file. Reading checks that the file is a run file of a compatible
version, verifies the checksum of every variable and names the file in every error. The checks
of an output before a run and the fallback after a failed write are
:mod:`vesiclecore.output_checks`; the units and provenance attributes :mod:`vesiclecore.provenance`.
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

from vesiclecore import __version__
from vesiclecore.grid import Grid
from vesiclecore.provenance import provenance_attributes, scale_attributes, unit_attributes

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
    "check_run_file_attributes",
    "index_snapshot_time",
    "load_state",
    "atomic_path",
    "atomic_write_dataset",
]

#: bumped when the layout changes incompatibly; readers refuse newer major versions
RUN_FILE_VERSION = 1
RUN_FILE_SOURCE = f"vesiclecore phase-field solver (vesicle run), vesicle-sweeps {__version__}"
SWEEP_AXES = ("reduced_volume", "capillary_number", "viscosity_ratio", "interface_width")

#: name → (long_name, unit as for :func:`unit_attributes`) of the time series (dim ``time``)
SERIES_VARIABLES = {
    "volume": ("volume enclosed by the phi = 0 surface", "R^3"),
    "area": ("area of the phi = 0 surface", "R^2"),
    "reduced_volume_measured": ("reduced volume of the phi = 0 surface", "1"),
    "diffuse_volume": ("diffuse volume integral of (1 - phi)/2", "R^3"),
    "diffuse_area": ("diffuse area integral of |grad phi|/2", "R^2"),
    "bending_energy": ("Helfrich bending energy", "kappa"),
    "inclination_angle": ("inclination angle of the long axis in the flow-gradient plane", "rad"),
    "inclination_angle_unwrapped": ("inclination angle unwrapped in time", "rad"),
    "max_local_stretch": ("largest |surface divergence of v| where |phi| < 0.5", "1/tau_kappa"),
    "membrane_stretch": ("largest |surface divergence of v| on the phi = 0 surface",
                         "1/tau_kappa"),
    "tension_mean": ("membrane-averaged tension sigma", "kappa/R^2"),
    "velocity_max": ("largest disturbance velocity |u|", "R/tau_kappa"),
}
#: name → (long_name, unit) of the sweep axes (scalar coordinates of a run file)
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


def parameters_from_attributes(attributes: Mapping[str, object]):
    """Return the :class:`SimulationParameters` that a run file's global attributes record (as
    :func:`write_run_file` stores them: bools as int8, pairs as arrays, None omitted).

    A parameter without an attribute takes its default: it was None, or the file was written
    before the parameter existed, which is added with a default that keeps the behaviour from
    before it (docs/contributing.md). The run's thread count is not taken over (1).
    """
    from vesiclecore.config import SimulationParameters

    defaults = SimulationParameters.defaults()
    values = {}
    for name, default in defaults.items():
        if name not in attributes or name == "threads":
            continue
        stored = attributes[name]
        if isinstance(default, bool):
            values[name] = bool(int(stored))
        elif isinstance(stored, np.ndarray):
            values[name] = [float(v) for v in stored]
        elif isinstance(stored, np.generic):
            values[name] = stored.item()
        else:
            values[name] = stored
        if isinstance(default, float) and isinstance(values[name], int):
            values[name] = float(values[name])
    return SimulationParameters.from_mapping(values)


def mismatched_parameters(attributes: Mapping[str, object], parameters: Mapping[str, object],
                          ignored=(), defaults: Mapping[str, object] | None = None) -> list[str]:
    """Names of ``parameters`` whose value differs from the run file's global attribute of that
    name (as :func:`write_run_file` stores it), ``ignored`` names left out.

    With ``defaults``, a parameter the file has no attribute for matches while it is at its
    default: the file was written before the parameter existed, and a parameter is added with a
    default that keeps the behaviour from before it (docs/contributing.md).
    """
    def matches(key, value) -> bool:
        if key not in attributes and defaults is not None and key in defaults and value is not None:
            return _same_attribute(defaults[key], value)
        return _same_attribute(attributes.get(key), value)

    return [key for key, value in parameters.items() if key not in ignored and not matches(key, value)]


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
    """Write one run file atomically; see docs/interfaces.md for the layout.

    Every variable carries ``long_name`` and the unit attributes of :func:`unit_attributes`; the
    global attributes are ``Conventions``, ``title``, ``run_file_version``, the units convention
    and the scales (:func:`scale_attributes`), the provenance of :func:`provenance_attributes`
    (``source`` the solver), then ``parameters`` and ``attributes`` (None values left out), which
    may override any of them.
    """
    coords = grid.coordinates

    def described(long_name: str, unit: str) -> dict[str, str]:
        return {"long_name": long_name, **unit_attributes(unit)}

    data_vars = {}
    for name, (long_name, unit) in SERIES_VARIABLES.items():
        if name in series:
            values = np.asarray(series[name], dtype=np.float64)
        else:  # a quantity not measured in this run
            values = np.full(len(times), np.nan)
        data_vars[name] = ("time", values, described(long_name, unit))
    data_vars["semi_axes"] = (
        ("time", "axis"),
        np.asarray(semi_axes, dtype=np.float64).reshape(len(times), 3),
        described("principal semi-axes of the gyration ellipsoid, descending", "R"),
    )
    stacked = (
        np.stack([np.asarray(s, dtype=np.float32) for s in snapshots])
        if len(snapshots)
        else np.zeros((0,) + grid.shape, dtype=np.float32)
    )
    data_vars["phi"] = (("snapshot", "z", "y", "x"), stacked,
                        described("phase field (-1 inside, +1 outside)", "1"))
    data_vars["phi_final"] = (("z", "y", "x"), np.asarray(phi_final, dtype=np.float64),
                              described("phase field of the final state", "1"))
    data_vars["sigma_final"] = (("z", "y", "x"), np.asarray(sigma_final, dtype=np.float64),
                                described("membrane tension field of the final state", "kappa/R^2"))
    data_vars["u_final"] = (
        ("component", "z", "y", "x"),
        np.asarray(u_final, dtype=np.float64),
        described("periodic disturbance velocity of the final state", "R/tau_kappa"),
    )
    # No ``axis`` attributes: X/Y/Z/T tell CF tools that x, y are longitude, latitude, z a height
    # and time a calendar time, none of which they are; ``long_name`` says what each axis is.
    coordinates = {
        "time": ("time", np.asarray(times, dtype=np.float64), described("time", "tau_kappa")),
        "axis": ("axis", np.arange(3), {"long_name": "principal axis index (descending semi-axis)"}),
        "snapshot_time": ("snapshot", np.asarray(snapshot_times, dtype=np.float64),
                          described("time of the phase-field snapshot", "tau_kappa")),
        "component": ("component", np.array(["x", "y", "z"]),
                      {"long_name": "velocity component"}),
        "x": ("x", coords, described("flow direction", "R")),
        "y": ("y", coords, described("shear-gradient direction", "R")),
        "z": ("z", coords, described("vorticity direction", "R")),
    }
    for name in SWEEP_AXES:
        long_name, unit = SWEEP_AXIS_ATTRS[name]
        coordinates[name] = ((), float(parameters[name]), described(long_name, unit))
    attrs = {"Conventions": "CF-1.10", "title": "vesicle phase-field run",
             "run_file_version": RUN_FILE_VERSION, **scale_attributes(),
             **provenance_attributes(RUN_FILE_SOURCE)}
    for source in (parameters, attributes):
        for key, value in source.items():
            if value is not None:
                attrs[key] = _attribute_value(value)
    dataset = xr.Dataset(data_vars, coords=coordinates, attrs=attrs)
    # fletcher32: an HDF5 checksum per chunk, verified on every read (open_run_file reads all), so
    # that damaged bytes raise instead of giving garbage; the filter makes netCDF store the
    # variable in chunks. Scalars (the sweep axes) cannot be chunked, and the three-letter
    # ``component`` labels are variable-length strings, on which netCDF does not filter.
    checked = {"_FillValue": None, "fletcher32": True}
    encoding = {name: dict(checked) for name in list(SERIES_VARIABLES) + ["semi_axes"]}
    encoding.update({name: {**checked, "zlib": True, "complevel": 1} for name in
                     ("phi", "phi_final", "sigma_final", "u_final")})
    for name in ("time", "axis", "snapshot_time", "x", "y", "z"):
        encoding[name] = dict(checked)
    for name in SWEEP_AXES:
        encoding[name] = {"_FillValue": None}
    return atomic_write_dataset(dataset, path, encoding=encoding)


def index_snapshot_time(dataset: xr.Dataset) -> xr.Dataset:
    """``dataset`` with an index on its ``snapshot_time`` coordinate (dim ``snapshot``), so that
    ``dataset.sel(snapshot_time=0.25)`` picks a snapshot by time (``method="nearest"`` for a time
    that is not stored exactly); unchanged when it has no such coordinate or already an index."""
    if "snapshot_time" not in dataset.coords or "snapshot_time" in dataset.indexes:
        return dataset
    return dataset.set_xindex("snapshot_time")


def check_run_file_attributes(attributes: Mapping[str, object], path: str | os.PathLike) -> None:
    """Refuse (:class:`RunFileError`, naming ``path``) a file whose global attributes are not
    those of a run file, or of a newer layout than this software reads; shared by every reader
    of run files (this module's and the analysis library's lazy one)."""
    version = attributes.get("run_file_version")
    if version is None or "status" not in attributes:
        raise RunFileError(f"{path}: not a vesicle run file (no run_file_version/status attributes)")
    if int(version) > RUN_FILE_VERSION:
        raise RunFileError(
            f"{path}: run_file_version = {int(version)} is newer than this software "
            f"understands ({RUN_FILE_VERSION}); upgrade vesicle-sweeps"
        )


def open_run_file(path: str | os.PathLike) -> xr.Dataset:
    """Open a run file (loaded into memory) after checking that it is one, naming it in errors.

    Every variable is read here, so that a damaged chunk (its fletcher32 checksum, written by
    :func:`write_run_file`, or its zlib stream does not verify) raises :class:`RunFileError`
    "corrupt" naming the variable, instead of handing out garbage later. ``snapshot_time`` is
    indexed (:func:`index_snapshot_time`), so that snapshots can be selected by time.
    """
    path = Path(path)
    if not path.exists():
        raise RunFileError(f"{path}: run file does not exist")
    try:
        dataset = xr.open_dataset(path, engine="netcdf4")
    except Exception as error:
        raise RunFileError(
            f"{path}: not a readable netCDF run file (truncated or corrupt?): {error}"
        ) from error
    with dataset:
        # every variable read here, inside the file's context: HDF5 verifies the fletcher32
        # checksum (and zlib its own) of each chunk it reads, and a failure names the variable
        for name, variable in dataset.variables.items():
            try:
                variable.load()
            except Exception as error:
                raise RunFileError(
                    f"{path}: not a readable netCDF run file (corrupt: variable {name!r} fails "
                    f"its checksum or cannot be decoded: {error})"
                ) from error
    check_run_file_attributes(dataset.attrs, path)
    missing = [name for name in ("phi_final", "sigma_final", "u_final") if name not in dataset]
    if missing:
        raise RunFileError(f"{path}: run file lacks {', '.join(missing)}")
    return index_snapshot_time(dataset)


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
