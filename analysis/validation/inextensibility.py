"""Case 5, local inextensibility: local stretch and area drift under shear against ε.

A shear run starts with σ = 0, so the membrane stretches or shrinks while the tension builds up
(docs/physics.md, "Area conservation"); the scheme's inextensibility is judged on the steady part
of the run (:func:`steady_inextensibility`). Measurement (:func:`inextensibility_results`),
figure (:func:`plot_inextensibility`, with the drift of the runs at rest of cases 1 and 2) and
report section (:func:`inextensibility_section`, prose in ``templates/inextensibility.md``).
Stretch |∇_s·v| in 1/τ_κ, area drift relative (per τ_κ for rates), widths R.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from analysis.plotting import new_figure
from analysis.validation import text
from analysis.validation.numerics import falls, late_slope
from analysis.validation.prose import render
from analysis.validation.runs import planned_runs, run_path, run_record
from analysis.validation.section import Section, save_png

__all__ = ["NO_STEADY_INEXTENSIBILITY", "steady_inextensibility", "inextensibility_results",
           "runs_at_rest", "plot_inextensibility", "inextensibility_section"]

#: What :func:`steady_inextensibility` returns for a run without a usable time series.
NO_STEADY_INEXTENSIBILITY = {"startup_area_change": math.nan, "steady_area_drift_rate": math.nan,
                             "steady_max_stretch": math.nan}


def steady_inextensibility(time, area, stretch, split: float = 0.5) -> dict:
    """Split a shear run's area and local stretch into its start-up and its steady part.

    A run starts with σ = 0, so the tension first has to build up: the membrane stretches or
    shrinks by ≈ Δσ/T while it does (docs/physics.md, "Area conservation"), a property of the
    initial condition. What measures the inextensibility of the scheme is the later, steady part:
    the time after ``split`` × the run's duration.

    Returns ``startup_area_change`` (relative area change up to the split),
    ``steady_area_drift_rate`` (least-squares slope of A(t)/A(0) after the split, 1/τ_κ) and
    ``steady_max_stretch`` (largest |∇_s·v| after the split, 1/τ_κ); NaN where fewer than three
    samples lie after the split.
    """
    time, area, stretch = (np.asarray(x, dtype=float) for x in (time, area, stretch))
    out = dict(NO_STEADY_INEXTENSIBILITY)
    good = np.isfinite(time) & np.isfinite(area)
    if good.sum() < 4:
        return out
    time, area, stretch = time[good], area[good], stretch[good]
    late = time >= time[0] + split * (time[-1] - time[0])
    if late.sum() < 3:
        return out
    relative = area / area[0]
    out["startup_area_change"] = float(relative[~late][-1] - 1.0) if (~late).any() else 0.0
    out["steady_area_drift_rate"] = late_slope(time, relative, split)
    late_stretch = stretch[late][np.isfinite(stretch[late])]
    if late_stretch.size:
        out["steady_max_stretch"] = float(late_stretch.max())
    return out


def _measure(run, record: dict) -> dict:
    if record["status"] != "completed":
        return {}
    return steady_inextensibility(run["time"].values, run["area"].values,
                                  run["max_local_stretch"].values)


def inextensibility_results(plan: Mapping, runs_dir) -> dict:
    """Case 5: local stretch and area drift per width under shear, whole run and steady part.

    The verdicts ("falls as ε falls") are taken on the steady part (:func:`steady_inextensibility`);
    the whole-run values, which include the tension's start-up, are reported beside them.
    """
    rows = []
    for run_id, params in planned_runs(plan, "inextensibility"):
        record = {**NO_STEADY_INEXTENSIBILITY,
                  **run_record(run_path(runs_dir, run_id), params, _measure)}
        record["capillary_number"] = float(params["capillary_number"])
        duration = record["final_time"]
        record["area_drift_rate"] = (record["area_drift"] / duration
                                     if duration and math.isfinite(duration) else math.nan)
        rows.append(record)
    rows.sort(key=lambda r: -r["interface_width"])
    stretch = [r["steady_max_stretch"] for r in rows]
    drift = [abs(r["steady_area_drift_rate"]) for r in rows]
    return {"rows": rows, "stretch_falls": falls(stretch), "drift_falls": falls(drift),
            "whole_run_stretch_falls": falls([r["max_local_stretch"] for r in rows]),
            "whole_run_drift_falls": falls([abs(r["area_drift_rate"]) for r in rows])}


def runs_at_rest(sphere: dict | None, equilibrium: dict | None) -> list[dict]:
    """The completed runs of cases 1 and 2 with a measured area drift: the drift without flow."""
    return [r for r in (sphere["rows"] if sphere else []) +
            (equilibrium["rows"] if equilibrium else [])
            if r["status"] == "completed" and math.isfinite(r["area_drift"])]


def plot_inextensibility(inext: dict, rest: list[dict], figures_dir: Path) -> str | None:
    """Local stretch and |area drift| per τ_κ against ε, under shear and (``rest``) at rest."""
    rows = inext["rows"]
    if not rows and not rest:
        return None
    fig, (ax, bx) = new_figure(1, 2)
    if rows:
        eps = [r["interface_width"] for r in rows]
        ax.plot(eps, [r["steady_max_stretch"] for r in rows], "o-", label="steady max")
        ax.plot(eps, [r["max_local_stretch"] for r in rows], "s--", label="whole-run max")
        ax.plot(eps, [r["mean_local_stretch"] for r in rows], "^:", label="whole-run mean")
        ax.set_yscale("log")
        bx.plot(eps, [100 * abs(r["steady_area_drift_rate"]) for r in rows], "o-",
                label=f"shear, C_κ = {rows[0]['capillary_number']:g}, steady")
        bx.plot(eps, [100 * abs(r["area_drift_rate"]) for r in rows], "s--",
                label="shear, whole run")
    ax.set_xlabel("interface width ε (R)")
    ax.set_ylabel("max local stretch |∇_s·v| (1/τ_κ)")
    ax.legend(fontsize=8)
    if rest:
        bx.plot([r["interface_width"] for r in rest],
                [100 * abs(r["area_drift"]) / r["final_time"] for r in rest], "x",
                label="at rest (sphere, equilibrium runs)")
    bx.set_xlabel("interface width ε (R)")
    bx.set_ylabel("|area drift| per τ_κ (%)")
    bx.legend(fontsize=8)
    return save_png(fig, figures_dir, "inextensibility")


def inextensibility_section(inext: dict, rest: list[dict], figures_dir: Path) -> Section:
    """The report's section 5: the table per width, the verdicts, summary rows, finding."""
    num, pct2, yes = text.number, text.percent2, text.yes_no
    rows = inext["rows"]
    section = Section(body=[
        "", render("inextensibility", "intro"), "",
        text.table(["ε", "h", "grid", "box L", "C_κ", "t_end (τ_κ)", "steady max stretch",
                    "steady area drift per τ_κ", "start-up area change", "whole-run max stretch",
                    "whole-run mean stretch", "whole-run area drift per τ_κ", "volume drift",
                    "wall time"],
                   [[num(r["interface_width"]), num(r["grid_spacing"]), num(r["grid_points"]),
                     num(r["box_length"]), num(r["capillary_number"]), num(r["final_time"]),
                     num(r["steady_max_stretch"], 3), pct2(r["steady_area_drift_rate"]),
                     pct2(r["startup_area_change"]), num(r["max_local_stretch"], 3),
                     num(r["mean_local_stretch"], 3), pct2(r["area_drift_rate"]),
                     pct2(r["volume_drift"]), text.wall_time(r["wall_time_seconds"])]
                    for r in rows]), "",
        render("inextensibility", "verdicts", stretch=yes(inext["stretch_falls"]),
               drift=yes(inext["drift_falls"]),
               whole_run_stretch=yes(inext["whole_run_stretch_falls"]),
               whole_run_drift=yes(inext["whole_run_drift_falls"]))])
    section.figure = plot_inextensibility(inext, rest, figures_dir)
    section.caption = "local stretch and area drift against ε"
    for r in rows:
        width = f"{r['interface_width']:g}"
        section.summary_rows += [
            ["5 inextensibility", f"steady area drift per τ_κ, ε = {width}",
             pct2(r["steady_area_drift_rate"]), "0", "exact", "—"],
            ["5 inextensibility", f"steady max local stretch, ε = {width}",
             num(r["steady_max_stretch"], 3), "0", "exact", "—"],
        ]
    values = (" " + render("inextensibility", "finding_values",
                           stretch=text.listed([r["steady_max_stretch"] for r in rows]),
                           drift=text.listed([r["steady_area_drift_rate"] for r in rows], pct2),
                           widths=text.listed([r["interface_width"] for r in rows]),
                           startup=text.listed([r["startup_area_change"] for r in rows], pct2))
              if rows else "")
    section.findings.append(render(
        "inextensibility", "finding",
        stretch=text.verb(inext["stretch_falls"], "falls", "does not fall"),
        drift=text.verb(inext["drift_falls"], "falls", "does not fall"), values=values))
    return section
