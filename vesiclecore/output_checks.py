"""Output checks before a run and the fallback after a failed write: a run must find out before
its first step that it could not, or should not, write its file, and must never lose its state
when the final write fails anyway (docs/interfaces.md, "Output files: checks, overwrite and
integrity").
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import shutil
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from vesiclecore.io import SERIES_VARIABLES, mismatched_parameters

__all__ = ["OutputRefused", "RunFileNotWritten", "estimated_run_file_bytes", "check_output_path",
           "check_existing_output", "remove_stale_temporaries", "fallback_paths",
           "describe_write_error", "write_or_keep"]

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
                          ignored=(), defaults: Mapping[str, object] | None = None) -> str | None:
    """Refuse, with :class:`OutputRefused`, to replace an existing file at ``path`` unless it is a
    run file of the same ``parameters`` (compared with the file's global attributes as in
    :func:`mismatched_parameters`, ``ignored`` names left out, ``defaults`` for the parameters
    the file predates).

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
    mismatched = mismatched_parameters(attributes, parameters, ignored, defaults)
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
