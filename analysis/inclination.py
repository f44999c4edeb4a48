"""Inclination angle θ(t) of a vesicle in shear, unwrapped in time, and its steady value.

Convention (docs/analysis.md, "Conventions"): θ is the angle in the flow–gradient
(x–y) plane between the flow direction x̂ and the long principal axis of the gyration tensor of the
interior (weight (1 − φ)/2), measured from +x towards +y, θ ∈ (−π/2, π/2]. The long axis is a
director (head and tail are equivalent), so θ is defined modulo π and is unwrapped by removing
jumps of π; a tumbling vesicle then has an unbounded, decreasing θ(t).

The per-snapshot measurement uses :mod:`vesiclecore.shape_measures` (gyration tensor, in-plane
angle θ = ½ atan2(2G_xy, G_xx − G_yy)); this module adds the time dimension.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from analysis.timeseries import find_settled_window, unwrap_angle
from vesiclecore import shape_measures

__all__ = [
    "DEFAULT_DRIFT_TOLERANCE",
    "grid_spacing",
    "inclination_from_phi",
    "snapshot_inclinations",
    "inclination_series",
    "steady_value",
    "wrap_angle",
]

#: Largest drift of θ across the settled window still called steady: 0.5° in rad.
DEFAULT_DRIFT_TOLERANCE = math.radians(0.5)


def wrap_angle(theta):
    """Return θ mapped into (−π/2, π/2] (director angle modulo π)."""
    theta = np.asarray(theta, dtype=float)
    wrapped = np.pi / 2 - np.mod(np.pi / 2 - theta, np.pi)
    return wrapped if wrapped.ndim else float(wrapped)


def grid_spacing(run: xr.Dataset) -> float:
    """Return the grid spacing h (R) of a run file: ``grid_spacing`` attribute, else from ``x``."""
    if "grid_spacing" in run.attrs:
        return float(run.attrs["grid_spacing"])
    if "x" in run.coords and run.sizes.get("x", 0) > 1:
        return float(run["x"].values[1] - run["x"].values[0])
    raise ValueError("run file: neither a 'grid_spacing' attribute nor an 'x' coordinate")


def inclination_from_phi(phi, spacing: float) -> float:
    """Return θ (rad, (−π/2, π/2]) of one phase field φ(z, y, x) with grid spacing h (R)."""
    gyration = shape_measures.gyration_tensor(np.asarray(phi), spacing)
    return shape_measures.inclination_angle(gyration)


def snapshot_inclinations(phi_snapshots, spacing: float) -> np.ndarray:
    """Return the unwrapped θ (rad) of a sequence of phase fields φ(snapshot, z, y, x).

    Unwrapping assumes that the vesicle turns by less than π/2 between snapshots.
    """
    thetas = [inclination_from_phi(phi, spacing) for phi in phi_snapshots]
    return unwrap_angle(np.asarray(thetas, dtype=float))


def inclination_series(run: xr.Dataset, source: str = "auto") -> xr.DataArray:
    """Return the unwrapped inclination angle θ(t) (rad) of a run as a DataArray on its time axis.

    Parameters
    ----------
    run : a run file opened with :func:`analysis.runfile.open_run`.
    source : ``"time_series"`` unwraps the recorded ``inclination_angle`` (the solver's
        ``inclination_angle_unwrapped`` is used as a cross-check only: unwrapping here keeps one
        convention); ``"snapshots"`` measures θ on every φ snapshot (on ``snapshot_time``);
        ``"auto"`` takes the time series when present, else the snapshots.
    """
    if source not in {"auto", "time_series", "snapshots"}:
        raise ValueError(f"source = {source!r}: must be 'auto', 'time_series' or 'snapshots'")
    has_series = "inclination_angle" in run and run["inclination_angle"].size > 0
    if source == "time_series" or (source == "auto" and has_series):
        if not has_series:
            raise ValueError("run file: no 'inclination_angle' time series")
        raw = np.asarray(run["inclination_angle"].values, dtype=float)
        values = unwrap_angle(raw)
        time = run["inclination_angle"]["time"]
    else:
        if "phi" not in run:
            raise ValueError("run file: no 'phi' snapshots to measure the inclination angle on")
        values = snapshot_inclinations(run["phi"].values, grid_spacing(run))
        time = xr.DataArray(run["snapshot_time"].values, dims="time")
        time = time.assign_attrs(run["snapshot_time"].attrs)
    return xr.DataArray(
        values,
        dims="time",
        coords={"time": np.asarray(time.values, dtype=float)},
        name="inclination_angle_unwrapped",
        attrs={"long_name": "inclination angle, unwrapped in time", "units": "rad"},
    )


def steady_value(
    time,
    theta,
    drift_tolerance: float = DEFAULT_DRIFT_TOLERANCE,
    fraction: float = 0.5,
) -> tuple[float, float, float]:
    """Return (mean, standard deviation, settled_start_time) of θ over its settled window.

    The settled window is found by :func:`analysis.timeseries.find_settled_window` (last half of
    the run, an MSER-5 cut of any remaining transient, a drift check against ``drift_tolerance``,
    rad). The standard deviation (rad) is that of the samples in the window: the scatter of θ,
    an upper bound of the uncertainty of a settled mean. The mean is wrapped into (−π/2, π/2].
    Returns (nan, nan, nan) when θ has not settled.
    """
    t = np.asarray(time, dtype=float)
    y = unwrap_angle(np.asarray(theta, dtype=float))
    window = find_settled_window(t, y, drift_tolerance=drift_tolerance, fraction=fraction)
    if not window.settled:
        return math.nan, math.nan, math.nan
    sample = y[window.start_index:]
    sample = sample[np.isfinite(sample)]
    return float(wrap_angle(sample.mean())), float(sample.std(ddof=1)), window.start_time
