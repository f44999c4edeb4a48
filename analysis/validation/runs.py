"""The validation runs of a plan, and the one read of each run file into a record.

A run file is opened once (:func:`run_record`): the fields every table reports are read, and the
case's own ``measure(run, record)`` adds what that case needs while the file is open (its
energies, angles or time series), so no case opens a file a second time.

Units as in the run files: lengths R, times τ_κ, wall time s; drifts are relative.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
import xarray as xr

from analysis.runfile import RunFileError, open_run
from analysis.validation.numerics import finite

__all__ = ["planned_runs", "run_path", "parameter", "run_record"]

#: ``measure(run, record)``: the case's fields, read from the open run file.
Measure = Callable[[xr.Dataset, dict], Mapping]


def planned_runs(plan: Mapping, case: str, role: str = "main") -> list[tuple[str, dict]]:
    """Return (run id, parameters) of the plan's runs used by ``case`` in ``role``, by run id."""
    return [(run_id, entry["parameters"]) for run_id, entry in sorted(plan["runs"].items())
            if [case, role] in [list(u) for u in entry["uses"]]]


def run_path(runs_dir, run_id) -> Path:
    """Return the run file ``<runs_dir>/runs/<run_id>.nc``."""
    return Path(runs_dir) / "runs" / f"{run_id}.nc"


def parameter(run: xr.Dataset, name: str):
    """Return a parameter of a run: its scalar coordinate, else its global attribute."""
    if name in run.coords:
        return run[name].values.item()
    return run.attrs[name]


def run_record(path, parameters: Mapping | None = None, measure: Measure | None = None) -> dict:
    """Return what every table reports about one run: status, grid, ε, box, wall time, drifts.

    ``parameters`` (the run's planned parameters) fill ε and the box for a missing run file.
    ``measure(run, record)``, when given, is called with the open run file and the record so far,
    and its fields are added to the record; it is not called for a missing or unreadable file.
    Fields: ``grid_points``, ``box_length`` (R), ``grid_spacing`` (R), ``interface_width`` (R),
    ``wall_time_seconds`` (s), ``final_time`` (τ_κ), ``area_drift`` and ``volume_drift``
    (relative change over the run), ``max_local_stretch`` and ``mean_local_stretch`` (1/τ_κ).
    """
    path = Path(path)
    parameters = parameters or {}
    record = {"run_file": str(path), "run_id": path.stem, "status": "missing",
              "reason": "", "grid_points": math.nan, "box_length": math.nan,
              "grid_spacing": math.nan,
              "interface_width": float(parameters.get("interface_width", math.nan)),
              "wall_time_seconds": math.nan, "final_time": math.nan,
              "area_drift": math.nan, "volume_drift": math.nan,
              "max_local_stretch": math.nan, "mean_local_stretch": math.nan}
    try:
        run = open_run(path)
    except RunFileError as error:
        record["reason"] = str(error)
        return record
    with run:
        attrs = run.attrs
        record.update(
            status=str(attrs.get("status")), reason=str(attrs.get("failure_reason", "")),
            grid_points=int(attrs.get("grid_points", 0)) or math.nan,
            box_length=float(attrs.get("box_length", math.nan)),
            grid_spacing=float(attrs.get("grid_spacing", math.nan)),
            interface_width=float(parameter(run, "interface_width")),
            wall_time_seconds=float(attrs.get("wall_time_seconds", math.nan)),
            final_time=float(run["time"].values[-1]) if run.sizes.get("time") else math.nan,
        )
        for name, key in (("area", "area_drift"), ("volume", "volume_drift")):
            v = finite(run[name].values) if name in run else np.array([])
            if v.size >= 2:
                record[key] = float((v[-1] - v[0]) / v[0])
        if "max_local_stretch" in run:
            s = finite(run["max_local_stretch"].values[1:])  # sample 0: the initial shape
            if s.size:
                record["max_local_stretch"] = float(s.max())
                record["mean_local_stretch"] = float(s.mean())
        if measure is not None:
            record.update(measure(run, record))
    return record
