"""Run files: one CF-style netCDF file per simulation (docs/interfaces.md).

The only module that opens files. Every write goes to a temporary name in the target directory and
is renamed over the target (``os.replace``), so a kill at any moment leaves either the previous
complete file or the new complete file. Reading checks that the file is a run file of a compatible
version, verifies the checksum of every variable and names the file in every error. Before a run,
:func:`check_output_path` and :func:`check_existing_output` refuse an output that could not or
should not be written; :func:`write_or_keep` keeps the state elsewhere when the final write fails.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import fcntl
import functools
import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import tempfile
import uuid
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from vesiclecore import __version__
from vesiclecore.grid import Grid

__all__ = [
    "RUN_FILE_VERSION",
    "RunFileError",
    "RunFileBusy",
    "OutputRefused",
    "RunFileNotWritten",
    "estimated_run_file_bytes",
    "check_output_path",
    "check_existing_output",
    "remove_stale_temporaries",
    "fallback_paths",
    "write_or_keep",
    "describe_write_error",
    "mismatched_parameters",
    "run_file_lock",
    "wait_for_run_file",
    "SERIES_VARIABLES",
    "SCALES",
    "REFERENCES",
    "unit_attributes",
    "scale_attributes",
    "provenance_attributes",
    "config_hash",
    "write_run_file",
    "open_run_file",
    "index_snapshot_time",
    "load_state",
    "atomic_path",
    "atomic_write_dataset",
]

#: bumped when the layout changes incompatibly; readers refuse newer major versions
RUN_FILE_VERSION = 1
SWEEP_AXES = ("reduced_volume", "capillary_number", "viscosity_ratio", "interface_width")

# ------------------------------------------------------------------ units and provenance
#: The scales of the nondimensionalisation (docs/physics.md): global attribute → (symbol, what the
#: scale is). Every stored quantity is a number in a product of powers of these symbols.
SCALES = {
    "length_scale": ("R", "radius of the sphere of equal volume, (3 V / (4 pi))^(1/3)"),
    "energy_scale": ("kappa", "bending rigidity of the membrane"),
    "viscosity_scale": ("eta_out", "dynamic viscosity of the outer fluid"),
    "time_scale": ("tau_kappa", "bending time eta_out R^3 / kappa"),
}
#: The units convention of every file of the project (global attribute ``units_convention``).
UNITS_CONVENTION = (
    'nondimensional: every quantity has units "1" (angles "rad"); its attribute '
    "nondimensional_unit names the product of scales it is measured in (R^2, kappa/R^2, "
    "1/tau_kappa, ...), so that the dimensional value is the stored value times that product; "
    "the scales are the global attributes " + ", ".join(SCALES)
)
#: The paper whose model the solver implements (global attribute ``references``).
REFERENCES = (
    'T. Biben, K. Kassner and C. Misbah, "Phase-field approach to three-dimensional vesicle '
    'dynamics", Phys. Rev. E 71, 041921 (2005), doi:10.1103/PhysRevE.71.041921'
)
#: The program that writes run files (global attribute ``source``).
RUN_FILE_SOURCE = f"vesiclecore phase-field solver (vesicle run), vesicle-sweeps {__version__}"
_SCALE_SYMBOLS = sorted(symbol for symbol, _ in SCALES.values())
#: a product of powers of the scale symbols ("R^2", "kappa", "eta_out R"), optionally over one
#: such product ("kappa/R^2", "1/tau_kappa", "R/(eta_out tau_kappa)")
_FACTOR = rf"(?:{'|'.join(_SCALE_SYMBOLS)})(?:\^[0-9]+)?"
_PRODUCT = rf"{_FACTOR}(?: {_FACTOR})*"
_SCALE_UNIT = re.compile(rf"(?:1|{_PRODUCT})(?:/(?:{_FACTOR}|\({_PRODUCT}\)))?")


def unit_attributes(unit: str) -> dict[str, str]:
    """The unit attributes of a variable measured in ``unit``.

    ``unit`` is ``"1"`` (a pure number), ``"rad"`` (an angle; UDUNITS knows radians), or a product
    of powers of the scale symbols of :data:`SCALES` (``"R"``, ``"R^3"``, ``"kappa/R^2"``,
    ``"1/tau_kappa"``). A scale becomes ``units = "1"`` and ``nondimensional_unit = unit``, since
    no UDUNITS unit means R or τ_κ (it reads "R" as roentgen). An unknown symbol is a ValueError.
    """
    if unit in ("1", "rad"):
        return {"units": unit}
    if not _SCALE_UNIT.fullmatch(unit):
        raise ValueError(f"unit {unit!r}: not 1, rad or a product of the scales "
                         f"{', '.join(_SCALE_SYMBOLS)}")
    return {"units": "1", "nondimensional_unit": unit}


def scale_attributes() -> dict[str, str]:
    """The global attributes that state the units convention and the scales (:data:`SCALES`),
    e.g. ``length_scale = "R: radius of the sphere of equal volume, (3 V / (4 pi))^(1/3)"``."""
    attrs = {"units_convention": UNITS_CONVENTION}
    attrs.update({name: f"{symbol}: {meaning}" for name, (symbol, meaning) in SCALES.items()})
    return attrs


@functools.lru_cache(maxsize=1)
def _git_state() -> tuple[str, bool] | None:
    """(commit, tracked files modified) of the git checkout this package is imported from, or
    None: not a checkout (an installed copy), no git, or git failing in any way."""
    package = Path(__file__).resolve().parent
    environment = {key: value for key, value in os.environ.items() if not key.startswith("GIT_")}

    def git(*arguments: str) -> str:
        return subprocess.run(["git", "-C", str(package), *arguments], capture_output=True,
                              text=True, check=True, timeout=10, env=environment).stdout.strip()

    try:
        # the package's own files must be tracked: a copy installed into a virtual environment
        # that lies inside some other checkout is not that checkout's commit
        git("ls-files", "--error-unmatch", "__init__.py")
        commit = git("rev-parse", "HEAD")
        modified = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.SubprocessError):
        return None
    return (commit, modified) if re.fullmatch(r"[0-9a-f]{40,64}", commit) else None


def provenance_attributes(source: str) -> dict[str, object]:
    """The global attributes that say what made a file: ``source`` (the program, in words),
    ``references`` (:data:`REFERENCES`), ``software_version`` (of vesicle-sweeps) and, when the
    package is imported from a git checkout, ``git_commit`` (``git rev-parse HEAD``) and
    ``git_tree_modified`` (1 when tracked files differ from that commit, else 0). Never fails:
    without a checkout or git the two git attributes are left out."""
    attrs: dict[str, object] = {"source": source, "references": REFERENCES,
                                "software_version": __version__}
    state = _git_state()
    if state is not None:
        attrs["git_commit"], modified = state
        attrs["git_tree_modified"] = np.int8(modified)
    return attrs


def _plain_number(value):
    """A NumPy scalar as the Python number JSON can write (:func:`config_hash`)."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{value!r}: not a parameter value (number, string, boolean or list)")


def config_hash(parameters: Mapping[str, object]) -> str:
    """The sha256 (64 hex digits) of the canonical text of a parameter mapping: JSON with the keys
    sorted, None values left out, tuples as lists and floats in their shortest round-trip form,
    so that the same parameters always give the same hash."""
    canonical = {key: list(value) if isinstance(value, tuple) else value
                 for key, value in parameters.items() if value is not None}
    text = json.dumps(canonical, sort_keys=True, separators=(",", ":"), allow_nan=True,
                      default=_plain_number)
    return hashlib.sha256(text.encode()).hexdigest()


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
    "max_local_stretch": ("largest |surface divergence of v| on the membrane", "1/tau_kappa"),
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


# ------------------------------------------------------------------ output checks and fallback
class OutputRefused(ValueError):
    """The output path cannot take this run's file; raised before the first step. The message
    names ``output``, the path and the cause in one line."""


class RunFileNotWritten(RuntimeError):
    """The final run file could not be written. ``path`` is the target, ``kept`` the file the
    state was written to instead (None when no fallback worked); the message names both and the
    cause in one line."""

    def __init__(self, message: str, path: Path, kept: Path | None):
        super().__init__(message)
        self.path, self.kept = path, kept


#: bytes of file structure besides the data (superblock, object headers, chunk indexes,
#: attributes); a 24³ run file holds about 40 kB of it, this leaves ample room
_RUN_FILE_STRUCTURE_BYTES = 256 * 1024
#: growth of incompressible data under zlib level 1 (5 bytes per stored block of at most 64 kB, 6
#: per chunk) and fletcher32 (4 bytes per chunk): far below 1 %
_COMPRESSION_MARGIN = 1.01
#: errno → cause in words, for the one-line report of a failed write
_WRITE_ERROR_CAUSES = {
    errno.ENOSPC: "no space left on device",
    errno.EDQUOT: "disk quota exceeded",
    errno.EACCES: "permission denied",
    errno.EPERM: "operation not permitted",
    errno.EROFS: "read-only file system",
    errno.EIO: "input/output error (failing disk or lost network file system?)",
}


def estimated_run_file_bytes(points: int, snapshots: int, samples: int) -> int:
    """Upper bound (bytes) of the size of a run file of an N³ grid (``points`` = N) with
    ``snapshots`` float32 phase-field snapshots and ``samples`` time-series samples.

    The fields take N³ × (4 × snapshots + 40) bytes (float32 snapshots; float64 phi_final,
    sigma_final and three components of u_final), the series 8 bytes per value (12 series and
    three semi-axes per sample, the time coordinate). Taken as incompressible, since zlib level 1
    may not shrink them, plus the growth of stored zlib blocks and the file structure.
    """
    fields = points ** 3 * (4 * snapshots + 8 * 5)
    series = 8 * samples * (len(SERIES_VARIABLES) + 3 + 1)
    coordinates = 8 * (3 * points + snapshots + 3)
    return int(_COMPRESSION_MARGIN * (fields + series + coordinates)) + _RUN_FILE_STRUCTURE_BYTES


def _megabytes(size: float) -> str:
    return f"{size / 1e6:.1f} MB"


def _existing_ancestor(path: Path) -> Path:
    """The nearest existing ancestor of ``path``: its directory, or where that would be made."""
    ancestor = Path(os.path.abspath(path)).parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    return ancestor


def _mount_point(path: Path) -> Path:
    path = path.resolve()
    while not os.path.ismount(path):
        path = path.parent
    return path


def check_output_path(path: str | os.PathLike, needed_bytes: int = 0) -> None:
    """Refuse, with :class:`OutputRefused`, an output path that the run could not write its file
    to, so that this is found before the first step instead of after the whole computation.

    ``path`` must name a file: not empty, not ``/``, not a directory, not a device, pipe or
    socket. Its directory must exist, or be creatable, and be writable by this process, on a file
    system with at least ``needed_bytes`` (bytes) free. An existing file at ``path`` passes here;
    whether it may be replaced is :func:`check_existing_output`'s question.
    """
    text = os.fspath(path)
    if not text:
        raise OutputRefused("output = '': empty path; give the run file to write, e.g. run.nc")
    path = Path(text)
    if path.name in ("", ".", "..") or path.is_dir():
        raise OutputRefused(f"output = {text}: is a directory; give a run file in it, e.g. "
                            f"{path / 'run.nc'}")
    if path.exists() and not path.is_file():
        raise OutputRefused(f"output = {text}: is not a regular file (a device, pipe or socket); "
                            "give the run file to write, e.g. run.nc")
    ancestor = _existing_ancestor(path)
    parent = Path(os.path.abspath(path)).parent
    if not ancestor.is_dir():
        raise OutputRefused(f"output = {text}: {ancestor} is not a directory")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        if ancestor == parent:
            raise OutputRefused(f"output = {text}: directory {ancestor} is not writable")
        raise OutputRefused(f"output = {text}: directory {parent} cannot be created, "
                            f"{ancestor} is not writable")
    if needed_bytes > 0:
        free = shutil.disk_usage(ancestor).free
        if free < needed_bytes:
            raise OutputRefused(
                f"output = {text}: needs about {_megabytes(needed_bytes)} but only "
                f"{_megabytes(free)} are free on {_mount_point(ancestor)}"
            )


def _plain(value):
    """A stored attribute as the Python value it was written from (for messages)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value.item() if isinstance(value, np.generic) else value


def check_existing_output(path: str | os.PathLike, parameters: Mapping[str, object],
                          ignored=()) -> str | None:
    """Refuse, with :class:`OutputRefused`, to replace an existing file at ``path`` unless it is a
    run file of the same ``parameters`` (compared with the file's global attributes as in
    :func:`mismatched_parameters`, ``ignored`` names left out).

    A run file of the same parameters is recomputed over (a workflow reruns its jobs); any other
    file (a run of other parameters, a text file, a damaged file) is only replaced on request:
    the caller skips this check for ``--overwrite``. Returns the status of the run file that will
    be recomputed, or None when ``path`` does not exist. Only attributes are read.
    """
    path = Path(path)
    if not path.exists():
        return None
    hint = "pass --overwrite to replace it"
    try:
        with xr.open_dataset(path, engine="netcdf4") as dataset:
            attributes = dict(dataset.attrs)
    except Exception as error:
        cause = " ".join(str(error).split())
        raise OutputRefused(f"output = {path}: exists and is not a readable netCDF run file "
                            f"({cause}); {hint}") from None
    if "run_file_version" not in attributes or "status" not in attributes:
        raise OutputRefused(f"output = {path}: exists and is a netCDF file but not a vesicle run "
                            f"file; {hint}")
    mismatched = mismatched_parameters(attributes, parameters, ignored)
    if mismatched:
        shown = ", ".join(f"{name} = {_plain(attributes.get(name))!r} in the file, "
                          f"{parameters[name]!r} here" for name in mismatched[:3])
        more = f" and {len(mismatched) - 3} more" if len(mismatched) > 3 else ""
        raise OutputRefused(f"output = {path}: holds a run of other parameters ({shown}{more}); "
                            f"{hint}")
    return str(attributes["status"])


def remove_stale_temporaries(*paths: str | os.PathLike) -> int:
    """Remove the temporaries (``.<name>.<pid>.<uuid>.tmp``, :func:`atomic_path`) that writers
    of the files ``paths`` left behind when killed mid-write; return how many were removed.

    Call it only while holding the run's lock (:func:`run_file_lock`) and with the files that
    only the lock holder writes (a run file and its checkpoint): every such temporary present
    then belongs to a writer that is gone, so all of them are removed, without a look at the pid
    in the name (a pid may since have been given to an unrelated live process). Temporaries of
    other files, even ones whose names begin alike (``run.nc.old.nc``), are left alone.
    """
    removed = 0
    for path in map(Path, paths):
        pattern = re.compile(rf"\.{re.escape(path.name)}\.\d+\.[0-9a-f]{{12}}\.tmp")
        try:
            entries = list(path.parent.iterdir())
        except FileNotFoundError:
            continue
        for entry in entries:
            if pattern.fullmatch(entry.name):
                with contextlib.suppress(FileNotFoundError):
                    entry.unlink()
                    removed += 1
    return removed


def fallback_paths(path: str | os.PathLike, checkpoint: str | os.PathLike) -> list[Path]:
    """Where to keep a run's final state when its run file cannot be written to ``path``, in
    order: ``<path>.unsaved-<pid>.nc`` beside it (enough when only the target itself was the
    trouble), the run's ``checkpoint`` (a name the run could write before), and the same name in
    the system's temporary directory (most often another file system)."""
    path = Path(path)
    name = f"{path.name}.unsaved-{os.getpid()}.nc"
    return [path.with_name(name), Path(checkpoint), Path(tempfile.gettempdir()) / name]


def describe_write_error(error: BaseException, path: str | os.PathLike,
                         needed_bytes: int = 0) -> str:
    """The cause of a failed write of ``path`` in a few words, on one line.

    An OSError's errno in words (ENOSPC → "no space left on device"); otherwise, e.g. for the
    netCDF library's RuntimeError "NetCDF: HDF error" (which is what a full disk gives), its text,
    prefixed with "no space left on device" when the file system has fewer than ``needed_bytes``
    (at least 1 MiB) free.
    """
    if isinstance(error, OSError) and error.errno in _WRITE_ERROR_CAUSES:
        return _WRITE_ERROR_CAUSES[error.errno]
    text = " ".join(str(getattr(error, "strerror", None) or error).split()) or type(error).__name__
    try:
        free = shutil.disk_usage(_existing_ancestor(Path(path))).free
    except OSError:
        return text
    if free < max(needed_bytes, 1 << 20):
        return f"no space left on device ({_megabytes(free)} free; {text})"
    return text


def write_or_keep(write: Callable[[Path], Path], path: str | os.PathLike,
                  fallbacks: Sequence[str | os.PathLike], needed_bytes: int = 0) -> Path:
    """Write a run file with ``write(path)`` and return its path; never lose the state.

    When ``write`` fails with an OSError (ENOSPC, EIO, permission) or the netCDF library's
    RuntimeError, the same ``write`` is tried on each of ``fallbacks`` in turn
    (:func:`fallback_paths`), and :class:`RunFileNotWritten` is raised naming ``path``, the cause
    (:func:`describe_write_error`, ``needed_bytes`` the file's estimated size) and the file that
    kept the state, or every fallback's own cause when none worked.
    """
    path = Path(path)
    try:
        return write(path)
    except (OSError, RuntimeError) as error:
        cause = describe_write_error(error, path, needed_bytes)
    failures = []
    for fallback in map(Path, fallbacks):
        try:
            kept = write(fallback)
        except (OSError, RuntimeError) as error:
            failures.append(f"{fallback}: {describe_write_error(error, fallback, needed_bytes)}")
            continue
        raise RunFileNotWritten(f"output = {path}: the run file could not be written ({cause}); "
                                f"the state was kept in {kept}", path, kept)
    raise RunFileNotWritten(f"output = {path}: the run file could not be written ({cause}), nor "
                            f"the state kept elsewhere ({'; '.join(failures)})", path, None)


def utc_now() -> str:
    """Return the current UTC time in ISO 8601."""
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
