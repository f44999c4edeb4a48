"""Does the membrane's tension hold? Area drift, local stretch and reduced volume of shear runs.

The penalty tension σ = T ξ holds the membrane's area only as well as the model's tension
equation lets it (docs/physics.md, "Tension regularisation at high C_κ"). For each shear run
this module reads, from the run file's time series:

- the area drift per unit strain over the second half of the run: the slope of A(t)/A(0) − 1
  against the strain γt, fitted by least squares (:func:`analysis.timeseries.linear_drift`);
- the area change over the whole run, A(end)/A(0) − 1;
- the largest stretch |∇_s·v| on φ = 0 (``membrane_stretch``) over the second half, over γ,
  and its median;
- the range of the measured reduced volume τ_meas over the whole run;
- at the final state, the largest stretch on φ = 0 with the exact gradient of the flow
  (:func:`vesiclecore.diagnostics.membrane_stretches`), over γ, and its median: the stencil of
  Appendix C, which ``membrane_stretch`` uses unless the run's source reads the exact one
  (``tension_stretch_gradient``), hardly sees the flow's grid-scale part (docs/physics.md, "The
  stretch that the stencil does not see").

The second half leaves out the start-up, while σ builds up from the seed's rest state. The
targets are those of the shear-regimes issue: a drift below :data:`AREA_DRIFT_TARGET` per unit
strain and a stretch below :data:`STRETCH_TARGET` of γ, in both readings where both are known.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from analysis.runfile import RUN_STATUSES, open_run, run_parameter
from analysis.timeseries import linear_drift
from vesiclecore.diagnostics import membrane_stretches
from vesiclecore.io import RunFileError, load_state, parameters_from_attributes
from vesiclecore.model import VesicleModel

__all__ = ["AREA_DRIFT_TARGET", "STRETCH_TARGET", "tension_hold_row", "tension_hold_markdown",
           "final_exact_stretch", "write_tension_report"]

#: largest steady area drift per unit strain (relative) for the tension to "hold"
AREA_DRIFT_TARGET = 1e-3
#: largest local stretch |∇_s·v| on φ = 0 over the shear rate γ
STRETCH_TARGET = 0.01
#: run-file statuses of a finished run (every status but the running one's)
FINISHED_STATUSES = tuple(status for status in RUN_STATUSES if status != "running")


def final_exact_stretch(path) -> tuple[float, float]:
    """(largest, median) |∇_s·v| on φ = 0 over γ at a run's final state, with the exact gradient
    of the flow; NaNs where the file holds no usable final state."""
    try:
        dataset, phi, sigma, _u = load_state(path)
        parameters = parameters_from_attributes(dataset.attrs).replace(fftw_planning="estimate")
    except (OSError, KeyError, RunFileError, ValueError):
        return math.nan, math.nan
    if not (phi.min() < 0.0 < phi.max()) or parameters.shear_rate <= 0.0:
        return math.nan, math.nan
    exact = np.abs(membrane_stretches(phi, sigma, VesicleModel(parameters, parameters.grid()))
                   ["spectral"]) / parameters.shear_rate
    return float(exact.max()), float(np.median(exact))


def tension_hold_row(ds: xr.Dataset, exact_stretch: tuple[float, float] = (math.nan, math.nan)
                     ) -> dict:
    """The figures of one shear run (a dataset of :func:`analysis.runfile.open_run`), with the
    final state's exact stretch (:func:`final_exact_stretch`) where it is known."""
    shear_rate = float(run_parameter(ds, "capillary_number"))
    if shear_rate <= 0.0:
        raise ValueError(f"{ds.attrs.get('run_id', 'run')}: capillary_number = {shear_rate!r}: "
                         "the tension's hold is measured under shear only (C_κ > 0)")
    time = np.asarray(ds["time"].values, dtype=float)
    area = np.asarray(ds["area"].values, dtype=float)
    stretch = np.asarray(ds["membrane_stretch"].values, dtype=float) / shear_rate
    tau = np.asarray(ds["reduced_volume_measured"].values, dtype=float)
    late = time >= 0.5 * time[-1]
    relative_area = area / area[0] - 1.0
    _change, _error, drift = linear_drift(shear_rate * time[late], relative_area[late])
    stretch_max = float(np.nanmax(stretch[late]))
    return {
        "run_id": str(ds.attrs.get("run_id", "")),
        "capillary_number": shear_rate,
        "viscosity_ratio": float(run_parameter(ds, "viscosity_ratio")),
        "interface_width": float(run_parameter(ds, "interface_width")),
        "status": str(ds.attrs.get("status", "")),
        "extension_strain": run_parameter(ds, "tension_extension_strain"),
        "stretch_gradient": str(run_parameter(ds, "tension_stretch_gradient") or "stencil"),
        "strain": shear_rate * float(time[-1]),
        "area_drift_per_strain": float(drift),
        "area_change": float(relative_area[-1]),
        "stretch_max": stretch_max,
        "stretch_median": float(np.nanmedian(stretch[late])),
        "reduced_volume_range": (float(np.nanmin(tau)), float(np.nanmax(tau))),
        "wall_seconds": float(ds.attrs.get("wall_time_seconds", np.nan)),
        "exact_stretch_max": exact_stretch[0],
        "exact_stretch_median": exact_stretch[1],
        "holds": bool(ds.attrs.get("status") == "completed" and abs(drift) < AREA_DRIFT_TARGET
                      and stretch_max < STRETCH_TARGET
                      and not exact_stretch[0] >= STRETCH_TARGET),  # NaN: not known, not held against
    }


def _extension_strain(row: dict) -> float:
    """γ τ_e of a row's run; inf for a run without the extension (sorted after the others)."""
    value = row.get("extension_strain")
    return math.inf if value is None or not np.isfinite(float(value)) else float(value)


def tension_hold_markdown(rows: list[dict]) -> str:
    """The table of :func:`tension_hold_row` rows, ordered by C_κ and λ."""
    lines = ["| C_κ | λ | γ τ_e | source's gradient | strain | status | area drift per unit strain, "
             "2nd half | area change, whole run | stretch on φ = 0 / γ as the source reads it, 2nd "
             "half: max (median) | the flow's exact stretch on φ = 0 / γ at the end: max (median) "
             "| τ_meas over the run | both targets | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in sorted(rows, key=lambda r: (r["capillary_number"], r["viscosity_ratio"],
                                           _extension_strain(r), r.get("stretch_gradient", ""))):
        low, high = row["reduced_volume_range"]
        strain = _extension_strain(row)
        exact = ("–" if not np.isfinite(row.get("exact_stretch_max", math.nan)) else
                 f"{row['exact_stretch_max']:.4f} ({row['exact_stretch_median']:.4f})")
        lines.append(
            f"| {row['capillary_number']:g} | {row['viscosity_ratio']:g} | "
            f"{'–' if math.isinf(strain) else f'{strain:g}'} | "
            f"{row.get('stretch_gradient', 'stencil')} | {row['strain']:.1f} | "
            f"{row['status']} | {row['area_drift_per_strain']:+.1e} | "
            f"{100 * row['area_change']:+.3f} % | {row['stretch_max']:.4f} "
            f"({row['stretch_median']:.4f}) | {exact} | {low:.4f}–{high:.4f} | "
            f"{'yes' if row['holds'] else 'no'} | {row['wall_seconds']:.0f} |")
    return "\n".join(lines) + "\n"


def write_tension_report(run_paths: dict[str, dict], report_path, title: str,
                         preamble: str = "") -> Path:
    """Write the report for the runs of ``run_paths`` (run file → sweep coordinates) that have
    finished, completed or failed (a failed run's row shows how far its tension held); the
    others are listed as not yet run."""
    report_path = Path(report_path)
    rows, missing = [], []
    for path, coords in run_paths.items():
        if not Path(path).exists():
            missing.append((path, coords))
            continue
        with open_run(path) as ds:
            if ds.attrs.get("status") in FINISHED_STATUSES:
                rows.append(tension_hold_row(ds, final_exact_stretch(path)))
            else:  # still running
                missing.append((path, coords))
    sections = [f"# {title}\n", preamble.strip() + "\n" if preamble else ""]
    sections += [f"Targets: drift below {AREA_DRIFT_TARGET:g} per unit strain, stretch below "
                 f"{STRETCH_TARGET:g} γ.\n", tension_hold_markdown(rows) if rows else "No run "
                 "has finished yet.\n"]
    if missing:
        sections.append("Not yet run: " + "; ".join(
            f"C_κ = {c['capillary_number']:g}, λ = {c['viscosity_ratio']:g} (`{Path(path).stem}`)"
            for path, c in sorted(missing, key=lambda item: (item[1]["capillary_number"],
                                                             item[1]["viscosity_ratio"],
                                                             item[0]))) + ".\n")
    report_path.parent.mkdir(parents=True, exist_ok=True)
    report_path.write_text("\n".join(section for section in sections if section))
    return report_path
