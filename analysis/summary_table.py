"""Per-run summary files (analysis.summary) → a table with one row per run.

The table is the way from thousands of one-point summaries to the sweep dataset
(:func:`analysis.sweep.sweep_from_table`): each file is opened once with netCDF4, its values are
read into one row, and the rows become a :class:`pandas.DataFrame`. Columns (:data:`COLUMNS`):
``run_id``, the four sweep axes, ``regime`` (int8 code, analysis.variables.REGIMES), the float
variables ``SUMMARY_VARIABLES`` and the string variables ``STRING_VARIABLES``. A variable missing
from a file (a summary written before it existed) reads as NaN or "".

Three ways to read, one result:

* :func:`read_summaries` with no client: a plain loop in this process (the choice on a laptop or
  a small machine: a file costs 10–20 ms, half of it opening the HDF5 file; docs/performance.md).
* :func:`read_summaries` with a ``dask.distributed`` client (or a scheduler address): the files
  are split into partitions, each read by a worker process, and the rows gathered here.
* :func:`summary_frame`: the lazy :mod:`dask.dataframe` itself, one delayed read per partition of
  files, for an analysis that stays on a cluster.

Thread safety: the netCDF-C library is not thread-safe, and netCDF4 calls made from several
threads of one process crash the interpreter intermittently (netCDF4 ≥ 1.6, pydata/xarray#7079).
The reads here therefore never run in dask's threaded scheduler: locally they run synchronously,
and with dask.distributed in worker *processes* (``LocalCluster(processes=True)``, one thread per
worker is enough: the reads are serialised by a process-wide lock, so further threads add nothing).
The lock only orders the reads of this module; other netCDF users in the same process (xarray's
lazy reads) do not take it, which is why threads are avoided altogether.
"""

from __future__ import annotations

import contextlib
import glob
import math
import threading
from pathlib import Path

import netCDF4
import numpy as np
import pandas as pd

from analysis.variables import STRING_VARIABLES, SUMMARY_VARIABLES, SWEEP_AXES

__all__ = [
    "COLUMNS",
    "FILES_PER_PARTITION",
    "read_summary",
    "read_summaries",
    "summary_frame",
    "summary_paths",
    "table_from_rows",
]

#: Columns of the summary table, in order.
COLUMNS = (
    "run_id",
    *SWEEP_AXES,
    "regime",
    *SUMMARY_VARIABLES,
    *(name for name in STRING_VARIABLES if name != "run_id"),
)
_FLOAT_COLUMNS = (*SWEEP_AXES, *SUMMARY_VARIABLES)
_STRING_COLUMNS = tuple(name for name in COLUMNS if name in STRING_VARIABLES)

#: Files per partition of :func:`summary_frame`: enough work per task (≈ 1 s) to hide the
#: scheduler's overhead, few enough that 10⁴ runs still spread over many workers.
FILES_PER_PARTITION = 100

#: Serialises this module's netCDF-C calls within a process (see the module docstring).
_NETCDF_LOCK = threading.Lock()


def _first(variable) -> object:
    """The single value of a length-1 (or scalar) netCDF variable, as stored (no masking)."""
    values = variable[...]
    return np.ravel(values)[0] if np.size(values) else None


def read_summary(path) -> dict:
    """Read one summary file into a row {column: value} (see :data:`COLUMNS`).

    Parameters
    ----------
    path : a summary file written by :func:`analysis.summary.write_summary`.

    Returns
    -------
    dict with floats (axes in their units, NaN where undefined), ``regime`` as an int code and
    strings ("" where not set); ``run_id`` falls back to the file name without ``.nc``.

    Raises
    ------
    ValueError
        The file cannot be opened, or lacks a sweep axis or the regime (it cannot be placed).
    """
    path = Path(path)
    row = {}
    with _NETCDF_LOCK:
        try:
            nc = netCDF4.Dataset(path, "r")
        except OSError as error:
            raise ValueError(f"summary file {path}: cannot be read ({error})") from error
        with nc:
            nc.set_auto_mask(False)  # floats are stored with NaN as fill value: nothing to mask
            variables = nc.variables
            for name in ("regime", *_FLOAT_COLUMNS):
                value = _first(variables[name]) if name in variables else None
                row[name] = math.nan if value is None else float(value)
            for name in _STRING_COLUMNS:
                value = _first(variables[name]) if name in variables else None
                row[name] = "" if value is None else str(value)
    for name in ("regime", *SWEEP_AXES):
        if not math.isfinite(row[name]):
            raise ValueError(f"summary file {path}: no value of {name!r}, the run cannot be placed")
    row["regime"] = int(row["regime"])
    row["run_id"] = row["run_id"] or path.stem
    return row


def table_from_rows(rows) -> pd.DataFrame:
    """Return the summary table of a list of rows, with the dtypes of every table of this module.

    Floats as float64, ``regime`` as int8, strings as Python ``str`` objects. An empty list gives
    the empty table (the ``meta`` of :func:`summary_frame`).
    """
    return _typed(pd.DataFrame.from_records(list(rows), columns=list(COLUMNS)))


def _typed(frame: pd.DataFrame) -> pd.DataFrame:
    """The table with this module's dtypes (dask may hand strings back as pyarrow strings)."""
    dtypes = {name: "float64" for name in _FLOAT_COLUMNS}
    dtypes.update({name: object for name in _STRING_COLUMNS})
    dtypes["regime"] = "int8"
    return frame.astype(dtypes).reset_index(drop=True)


def _read_partition(paths) -> pd.DataFrame:
    return table_from_rows(read_summary(path) for path in paths)


def summary_paths(paths) -> list[str]:
    """Return the summary paths as a list of strings; one string or path may be a glob pattern."""
    if isinstance(paths, str | Path):
        pattern = str(paths)
        paths = sorted(glob.glob(pattern)) if glob.has_magic(pattern) else [pattern]
    paths = [str(path) for path in paths]
    if not paths:
        raise ValueError("paths: no summary files to combine")
    return paths


def summary_frame(paths, files_per_partition: int = FILES_PER_PARTITION):
    """Return the summary table as a lazy dask DataFrame, one delayed read per partition of files.

    Compute it in processes, never in dask's threads (module docstring): with a dask.distributed
    client (``client.compute(frame)``, ``frame.compute(scheduler=client)``, ``client.persist``)
    or ``frame.compute(scheduler="processes")``.

    Parameters
    ----------
    paths : summary file paths (or one glob pattern).
    files_per_partition : files read by one task.
    """
    import dask

    try:
        import dask.dataframe as dd
    except ImportError as error:  # dask[dataframe] (and pyarrow) come with the distributed extra
        raise ImportError(f"summary_frame needs dask.dataframe ({error}): pip install "
                          "'vesicle-sweeps[distributed]'") from None

    paths = summary_paths(paths)
    if files_per_partition < 1:
        raise ValueError(f"files_per_partition = {files_per_partition}: must be >= 1")
    parts = [
        dask.delayed(_read_partition)(paths[start:start + files_per_partition])
        for start in range(0, len(paths), files_per_partition)
    ]
    return dd.from_delayed(parts, meta=table_from_rows([]), verify_meta=False)


@contextlib.contextmanager
def _connected(client):
    """Yield a dask.distributed Client: the one given, or one connected to an address (closed after)."""
    try:
        import distributed
    except ImportError as error:  # an optional dependency (extra "distributed")
        raise ImportError(
            "reading summaries on a dask cluster needs dask.distributed: "
            "pip install 'vesicle-sweeps[distributed]'"
        ) from error
    if isinstance(client, distributed.Client):
        yield client
        return
    with distributed.Client(str(client)) as connected:
        yield connected


def read_summaries(paths, client=None, files_per_partition: int = FILES_PER_PARTITION) -> pd.DataFrame:
    """Read summary files into the summary table, one row per file, in the order given.

    Parameters
    ----------
    paths : summary file paths (or one glob pattern).
    client : None to read here, one file after the other; or a ``dask.distributed.Client``, or the
        address of a scheduler (``"tcp://host:8786"``), to read partitions of
        ``files_per_partition`` files in the cluster's worker processes.
    files_per_partition : files read by one task on the cluster.

    Raises
    ------
    ValueError
        No paths, or a file that cannot be read (the message names it).
    """
    paths = summary_paths(paths)
    if client is None:
        return _read_partition(paths)
    with _connected(client) as connected:
        frame = summary_frame(paths, files_per_partition)
        table = connected.compute(frame, sync=True)
    return _typed(table)
