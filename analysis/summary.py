"""One run file → one point of the sweep dataset (docs/analysis.md, "Sweep dataset variables").

:func:`summarize_run` returns a dataset whose four sweep axes are length-1 dimensions, so that
``xarray.combine_by_coords`` (analysis.sweep) assembles any set of points into a sweep. A run that
failed, or whose file is missing, truncated, foreign or inconsistent with the requested parameters,
becomes a ``failed`` point at the requested coordinates with the reason in ``regime_reason``:
an aggregation is never stopped by one bad run.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
import xarray as xr

from analysis import files
from analysis.regimes import ClassifierSettings, RegimeResult, classify
from analysis.runfile import RunFileError, open_run, reduced_volume_deviation, run_parameter
from analysis.shape_classes import describe_shape
from analysis.variables import (
    REGIMES,
    STRING_VARIABLES,
    SUMMARY_VARIABLES,
    SWEEP_AXES,
    attributes,
    coordinate_encoding,
    regime_attributes,
    summary_global_attributes,
)

__all__ = ["summarize_run", "write_summary", "SUMMARY_VARIABLES", "STRING_VARIABLES"]

log = logging.getLogger(__name__)

_PARAMETER_RTOL = 1e-9


def _point(coords: dict, regime: str, values: dict, strings: dict, attrs: dict) -> xr.Dataset:
    """Assemble the one-point dataset (all variables on the four length-1 sweep dimensions);
    ``attrs`` are its global attributes (:func:`_run_attributes`) besides status and regime."""
    dims = SWEEP_AXES
    shape = (1,) * len(dims)
    coordinates = {
        name: xr.DataArray([float(coords[name])], dims=name, attrs=attributes(name))
        for name in dims
    }
    data = {
        "regime": xr.DataArray(
            np.full(shape, REGIMES.index(regime), dtype=np.int8), dims=dims,
            attrs=regime_attributes()
        )
    }
    for name in SUMMARY_VARIABLES:
        data[name] = xr.DataArray(
            np.full(shape, float(values.get(name, math.nan))), dims=dims, attrs=attributes(name)
        )
    for name in STRING_VARIABLES:
        data[name] = xr.DataArray(
            np.full(shape, str(strings.get(name, "")), dtype=object), dims=dims,
            attrs=attributes(name)
        )
    ds = xr.Dataset(data, coords=coordinates)
    ds.attrs.update({**attrs, "status": str(strings.get("status", "")), "regime": regime})
    return ds


def _run_attributes(run_attributes: dict, path: Path) -> dict:
    """The summary's global attributes (analysis.variables.summary_global_attributes) and the
    run's ``initial_shape``, from the run file's global attributes (empty when unreadable)."""
    attrs = summary_global_attributes(run_attributes, path)
    if "initial_shape" in run_attributes:
        attrs["initial_shape"] = str(run_attributes["initial_shape"])
    return attrs


def _coordinates_from(parameters: dict | None, path: Path) -> dict:
    if parameters is None:
        raise ValueError(f"run file {path}: parameters needed to place a failed point")
    missing = [name for name in SWEEP_AXES if name not in parameters]
    if missing:
        raise ValueError(f"parameters: missing sweep axis value(s) {', '.join(missing)} for {path}")
    return {name: float(parameters[name]) for name in SWEEP_AXES}


def _failed_point(path: Path, parameters: dict | None, reason: str, status: str = "failed",
                  run_attributes: dict | None = None) -> xr.Dataset:
    """The failed point of a run at the coordinates of ``parameters``; ``run_attributes`` are the
    run file's global attributes when it could be read."""
    coords = _coordinates_from(parameters, path)
    run_attributes = run_attributes or {}
    run_id = str(parameters.get("run_id", run_attributes.get("run_id", path.stem)))
    log.warning("run %s: failed point (%s)", run_id, reason)
    attrs = {**_run_attributes(run_attributes, path), "run_id": run_id, "failure_reason": reason}
    return _point(coords, "failed", {}, {"status": status, "regime_reason": reason,
                                         "run_id": run_id, "shape_class": "",
                                         "config_hash": str(run_attributes.get("config_hash", ""))},
                  attrs)


def _last_finite(ds: xr.Dataset, name: str) -> float:
    if name not in ds:
        return math.nan
    values = np.asarray(ds[name].values, dtype=float).ravel()
    finite = values[np.isfinite(values)]
    return float(finite[-1]) if finite.size else math.nan


def _final_phase_field(ds: xr.Dataset):
    if "phi_final" in ds:
        return np.asarray(ds["phi_final"].values, dtype=float)
    if "phi" in ds and ds.sizes.get("snapshot", 0) > 0:
        return np.asarray(ds["phi"].isel(snapshot=-1).values, dtype=float)
    return None


def _shape(ds: xr.Dataset):
    """Return (ShapeDescription or None, note) of the final state."""
    from analysis.inclination import grid_spacing

    phi = _final_phase_field(ds)
    if phi is None:
        return None, "no final phase field to classify the shape"
    try:
        return describe_shape(phi, grid_spacing(ds)), ""
    except ValueError as error:
        return None, f"shape not classified: {error}"


def _check_parameters(ds: xr.Dataset, parameters: dict | None, path: Path) -> dict:
    """Return the run's sweep coordinates; raise RunFileError if they contradict ``parameters``."""
    coords = {name: float(run_parameter(ds, name)) for name in SWEEP_AXES}
    if parameters:
        for name in SWEEP_AXES:
            if name in parameters:
                wanted = float(parameters[name])
                if not math.isclose(coords[name], wanted, rel_tol=_PARAMETER_RTOL, abs_tol=1e-12):
                    raise RunFileError(
                        f"run file {path}: {name} = {coords[name]!r} in the file, but the run was "
                        f"requested with {name} = {wanted!r} (wrong or stale file)"
                    )
                coords[name] = wanted  # the grid value, so that points line up exactly
    return coords


def summarize_run(path, parameters: dict | None = None,
                  settings: ClassifierSettings | None = None) -> xr.Dataset:
    """Return the one-point sweep dataset of a run file.

    Parameters
    ----------
    path : run file (``results/runs/<run_id>.nc``).
    parameters : the run's parameters (at least the four sweep axes and ``run_id``). When given,
        a missing, unreadable or inconsistent file yields a ``failed`` point at these coordinates
        and this function does not raise; the file's sweep values must match them.
    settings : thresholds of the regime classification.

    Returns
    -------
    Dataset with dims (reduced_volume, capillary_number, viscosity_ratio, interface_width), each of
    length 1, and the variables of the sweep dataset (docs/analysis.md) plus ``regime_reason``,
    ``run_id``, ``config_hash`` and a few diagnostics (analysis.variables.METADATA). Global
    attributes: ``status``, ``regime``, ``run_id``, for failed points ``failure_reason``, and the
    units convention, scales and provenance of analysis.variables.summary_global_attributes.

    Raises
    ------
    RunFileError
        Only when ``parameters`` is None and the file is unusable.
    """
    path = Path(path)
    try:
        ds = open_run(path)
    except RunFileError as error:
        if parameters is None:
            raise
        return _failed_point(path, parameters, str(error))
    try:
        with ds:
            return _summarize_open(ds, path, parameters, settings)
    except Exception as error:
        if parameters is None:
            raise
        if not isinstance(error, RunFileError):
            log.exception("run file %s: analysis failed", path)
            error = f"run file {path}: analysis failed: {type(error).__name__}: {error}"
        return _failed_point(path, parameters, str(error))


def _summarize_open(ds, path, parameters, settings) -> xr.Dataset:
    coords = _check_parameters(ds, parameters, path)
    run_id = str((parameters or {}).get("run_id") or ds.attrs.get("run_id") or path.stem)
    status = str(ds.attrs["status"])
    if status == "failed":
        reason = str(ds.attrs.get("failure_reason") or "run status is 'failed' (no reason given)")
        return _failed_point(path, parameters or {**coords, "run_id": run_id}, reason,
                             run_attributes=dict(ds.attrs))
    attrs = {**_run_attributes(dict(ds.attrs), path), "run_id": run_id}

    result: RegimeResult = classify(ds, settings)
    shape, note = _shape(ds)
    reason = result.reason if not note else f"{result.reason}; {note}"
    values = {
        "inclination_angle": result.inclination_angle,
        "inclination_angle_std": result.inclination_angle_std,
        "tumbling_period": result.tumbling_period,
        "oscillation_amplitude": result.oscillation_amplitude,
        "oscillation_period": result.oscillation_period,
        "shape_oscillation_amplitude": result.shape_oscillation_amplitude,
        "shape_oscillation_period": result.shape_oscillation_period,
        "settled_start_time": result.settled_start_time,
        "end_time": _last_finite(ds, "time"),
        "wall_time": float(ds.attrs.get("wall_time_seconds", math.nan)),
        "final_bending_energy": _last_finite(ds, "bending_energy"),
        "final_reduced_volume": _last_finite(ds, "reduced_volume_measured"),
        "reduced_volume_deviation": reduced_volume_deviation(ds),
        "asphericity": shape.asphericity if shape else math.nan,
    }
    if not np.isfinite(values["final_reduced_volume"]) and shape is not None:
        values["final_reduced_volume"] = shape.reduced_volume
    strings = {
        "shape_class": shape.shape_class if shape else "",
        "status": status,
        "regime_reason": reason,
        "run_id": run_id,
        "config_hash": str(ds.attrs.get("config_hash", "")),
    }
    if result.regime == "failed":
        attrs["failure_reason"] = result.reason
    return _point(coords, result.regime, values, strings, attrs)


def write_summary(ds: xr.Dataset, path) -> Path:
    """Write a summary point atomically (temporary name in the same directory, then os.replace);
    its coordinates without ``_FillValue`` (CF)."""
    return files.write_netcdf(ds, path, encoding={**files.netcdf_encoding(ds), **coordinate_encoding(ds)})
