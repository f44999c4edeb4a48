"""Case 1, the sphere at rest: E_b = 8πκ, mean curvature ĉ = −2/R, area and volume kept.

Measurement (:func:`sphere_results`), figure (:func:`plot_sphere`) and report section
(:func:`sphere_section`, prose in ``templates/sphere.md``). Units: lengths R, energies κ (shown
as E_b/(8πκ)), curvatures 1/R (shown as ĉR), times τ_κ.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from analysis.inclination import grid_spacing
from analysis.plotting import new_figure
from analysis.validation import text
from analysis.validation.numerics import extrapolate, finite, relative
from analysis.validation.prose import render
from analysis.validation.runs import planned_runs, run_path, run_record
from analysis.validation.section import Section, save_png

__all__ = ["REFERENCE_SOURCE_SPHERE", "mean_curvature", "sphere_results", "plot_sphere",
           "sphere_section"]

REFERENCE_SOURCE_SPHERE = "exact (E_b = 8πκ, ĉ = −2/R)"

_UNMEASURED = {"energy": math.nan, "curvature_radius": math.nan, "curvature_std": math.nan}


def mean_curvature(phi, spacing: float, band: float = 0.5) -> tuple[float, float]:
    """Return (mean, std) of ĉ = −∇·(∇φ/|∇φ|) over the cells with |φ| < ``band`` (1/R).

    φ = −1 inside, +1 outside, so ∇φ/|∇φ| is the outward normal and a sphere of radius R has
    ĉ = −2/R (literature notes §1). Periodic central differences, weighted by |∇φ|; ``spacing``
    is the grid spacing h (R).
    """
    phi = np.asarray(phi, dtype=float)

    def grad(f):
        return [(np.roll(f, -1, axis=a) - np.roll(f, 1, axis=a)) / (2.0 * spacing)
                for a in range(3)]

    g = grad(phi)
    norm = np.sqrt(g[0] ** 2 + g[1] ** 2 + g[2] ** 2) + 1e-12
    divergence = sum(grad(g[a] / norm)[a] for a in range(3))
    curvature = -divergence
    mask = np.abs(phi) < band
    if not mask.any():
        return math.nan, math.nan
    w = norm[mask]
    mean = float(np.sum(w * curvature[mask]) / np.sum(w))
    std = float(np.sqrt(np.sum(w * (curvature[mask] - mean) ** 2) / np.sum(w)))
    return mean, std


def _measure(run, record: dict) -> dict:
    """E_b/(8πκ) at the end, and ĉR with R the radius of the measured volume."""
    if record["status"] != "completed":
        return {}
    energy = finite(run["bending_energy"].values)
    volume = finite(run["volume"].values)
    radius = (3 * volume[-1] / (4 * math.pi)) ** (1 / 3) if volume.size else math.nan
    mean, std = mean_curvature(run["phi_final"].values, grid_spacing(run))
    return {"energy": float(energy[-1] / (8 * math.pi)) if energy.size else math.nan,
            "curvature_radius": mean * radius, "curvature_std": std * radius}


def sphere_results(plan: Mapping, runs_dir) -> dict:
    """Case 1: per width E_b/(8πκ), ĉR, area/volume drift; order of convergence of |E/8πκ − 1|.

    Returns ``rows`` (one record per run, widest ε first), ``order`` (the log–log slope of
    |E_b/(8πκ) − 1| against h) and ``energy_limit`` (the ε → 0 fit of E_b/(8πκ)).
    """
    rows = []
    for run_id, params in planned_runs(plan, "sphere"):
        record = {**_UNMEASURED, **run_record(run_path(runs_dir, run_id), params, _measure)}
        record["energy_error"] = relative(record["energy"], 1.0)
        record["curvature_error"] = relative(record["curvature_radius"], -2.0)
        rows.append(record)
    rows.sort(key=lambda r: -r["interface_width"])
    h = np.array([r["grid_spacing"] for r in rows])
    err = np.abs([r["energy_error"] for r in rows])
    ok = np.isfinite(h) & np.isfinite(err) & (err > 0)
    order = math.nan
    if ok.sum() >= 2:
        order = float(np.polyfit(np.log(h[ok]), np.log(err[ok]), 1)[0])
    extrapolated = extrapolate([r["interface_width"] for r in rows], [r["energy"] for r in rows])
    return {"rows": rows, "order": order, "energy_limit": extrapolated}


def plot_sphere(sphere: dict, figures_dir: Path) -> str | None:
    """Errors of E_b and ĉR against h, area and volume drift against ε; the PNG's file name."""
    rows = [r for r in sphere["rows"] if math.isfinite(r["energy_error"])]
    if not rows:
        return None
    fig, (ax, bx) = new_figure(1, 2)
    h = [r["grid_spacing"] for r in rows]
    ax.loglog(h, [abs(r["energy_error"]) for r in rows], "o-", label="|E_b/(8πκ) − 1|")
    ax.loglog(h, [abs(r["curvature_error"]) for r in rows], "s--", label="|ĉR/(−2) − 1|")
    ax.set_xlabel("grid spacing h (R)")
    ax.set_ylabel("relative error")
    ax.legend(fontsize=8)
    ax.set_title(f"sphere at rest, order p = {text.number(sphere['order'], 2)}", fontsize=9)
    eps = [r["interface_width"] for r in rows]
    bx.plot(eps, [100 * r["area_drift"] for r in rows], "o-", label="area")
    bx.plot(eps, [100 * r["volume_drift"] for r in rows], "s--", label="volume")
    bx.set_xlabel("interface width ε (R)")
    bx.set_ylabel("drift over the run (%)")
    bx.legend(fontsize=8)
    return save_png(fig, figures_dir, "sphere")


def sphere_section(sphere: dict, figures_dir: Path) -> Section:
    """The report's section 1: the table per width, the order in h, summary rows, finding."""
    num, pct = text.number, text.percent
    rows = sphere["rows"]
    limit = sphere["energy_limit"]["value"]
    section = Section(body=[
        render("sphere", "intro", reference=REFERENCE_SOURCE_SPHERE), "",
        text.table(["ε", "h", "grid", "box L", "t_end (τ_κ)", "E_b/(8πκ)", "rel. error",
                    "ĉR (ref −2)", "rel. error", "area drift", "volume drift", "wall time",
                    "status"],
                   [[num(r["interface_width"]), num(r["grid_spacing"]), f"{num(r['grid_points'])}³",
                     num(r["box_length"]), num(r["final_time"]), num(r["energy"], 5),
                     pct(r["energy_error"]), num(r["curvature_radius"], 4),
                     pct(r["curvature_error"]), pct(r["area_drift"]), pct(r["volume_drift"]),
                     text.wall_time(r["wall_time_seconds"]), r["status"]] for r in rows]),
        "", render("sphere", "order", order=num(sphere["order"], 2), spacings=len(rows),
                   limit=num(limit, 5))])
    section.figure = plot_sphere(sphere, figures_dir)
    section.caption = "sphere: errors against h, drifts against ε"
    finest = rows[-1] if rows else None
    if finest:
        section.summary_rows += [
            ["1 sphere", "E_b/(8πκ), finest grid", num(finest["energy"], 5), "1", "exact",
             pct(finest["energy_error"])],
            ["1 sphere", "E_b/(8πκ), ε → 0", num(limit, 5), "1", "exact",
             pct(relative(limit, 1.0))],
            ["1 sphere", "ĉR, finest grid", num(finest["curvature_radius"]), "−2", "exact",
             pct(finest["curvature_error"])],
            ["1 sphere", "area drift over the run, finest", pct(finest["area_drift"]), "0",
             "exact", "—"],
            ["1 sphere", "order of convergence in h", num(sphere["order"], 2), "≥ 1",
             "model: O(ε) to O(ε²)", "—"],
        ]
        worst = max((abs(r["energy_error"]) for r in rows if math.isfinite(r["energy_error"])),
                    default=math.nan)
        section.findings.append(render(
            "sphere", "finding", worst=pct(worst).lstrip("+"), order=num(sphere["order"], 2),
            area_drift=pct(finest["area_drift"]), duration=num(finest["final_time"])))
    return section
