"""Case 2, equilibrium shapes at c0 = 0: E_b/(8πκ) against the reference branches after ε → 0.

Per (branch, initial shape, τ): the energy per width and its ε → 0 limit against
``analysis.reference`` (axisymmetric Helfrich minimisation), the error at the shape's own
measured τ, and the shape class of the finest grid (``analysis.catalog``). A ``discocyte`` start
belongs to the oblate branch and is reported on its own rows. Measurement
(:func:`equilibrium_results`), figure (:func:`plot_equilibrium`) and report section
(:func:`equilibrium_section`, prose in ``templates/equilibrium.md``). Energies in κ, shown as
E_b/(8πκ); lengths R; τ dimensionless.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from analysis.catalog import run_catalog_row, unreadable_row
from analysis.plotting import new_figure
from analysis.reference import reference_branch, reference_reduced_energy
from analysis.shape_classes import ShapeThresholds
from analysis.validation import text
from analysis.validation.numerics import extrapolate, relative, total
from analysis.validation.prose import render
from analysis.validation.runs import planned_runs, run_path, run_record
from analysis.validation.section import Section, save_png

__all__ = ["REFERENCE_SOURCE_SHAPES", "equilibrium_results", "expected_shape",
           "plot_equilibrium", "equilibrium_section"]

REFERENCE_SOURCE_SHAPES = ("axisymmetric Helfrich minimisation, c0 = 0 (analysis/data/"
                           "equilibrium_shapes_c0.csv; Seifert, Berndl & Lipowsky 1991)")


def expected_shape(branch: str, tau: float) -> str:
    """The shape class expected at reduced volume ``tau`` on ``branch`` (with its variant)."""
    if branch == "prolate":
        return "prolate"
    return "oblate (discocyte)" if tau < 0.88 else "oblate"


def _row(path: Path, params: Mapping) -> dict:
    """One run: its record, its catalog row (energy, τ_meas, shape) and the error at τ_meas."""
    record = run_record(path, params,
                        lambda run, _: {"catalog_row": run_catalog_row(run, path)[0]})
    if "catalog_row" in record:  # read while the file was open (None: a run with flow)
        row = record.pop("catalog_row") or {}
    elif path.exists():  # it cannot be opened: a failed run, as in the catalog
        row = unreadable_row(path, record["reason"])
    else:
        row = {}
    start = str(params.get("initial_shape", "prolate"))
    record.update(
        branch=reference_branch(start) or start, initial_shape=start,
        reduced_volume=float(params["reduced_volume"]),
        energy=float(row.get("reduced_bending_energy", math.nan)),
        measured_reduced_volume=float(row.get("final_reduced_volume", math.nan)),
        shape_class=str(row.get("shape_class", "")),
        shape_variant=str(row.get("shape_variant", "")),
        dimple=float(row.get("dimple", math.nan)),
        regime=str(row.get("regime", "")),
    )
    # the coarse widths lose area, so their shapes end at another τ than the nominal one:
    # the reference at the shape's own τ separates that from the energy error
    at_measured = (float(reference_reduced_energy(record["measured_reduced_volume"],
                                                  record["branch"]))
                   if math.isfinite(record["measured_reduced_volume"]) else math.nan)
    record["reference_at_measured"] = at_measured
    record["error_at_measured"] = relative(record["energy"], at_measured)
    return record


def _summary(branch: str, start: str, tau: float, items: list[dict], tolerance: float) -> dict:
    """One (branch, start, τ) group of runs: ε → 0 limits, reference, shape verdicts."""
    items.sort(key=lambda r: -r["interface_width"])
    eps = [r["interface_width"] for r in items]
    energy = extrapolate(eps, [r["energy"] for r in items])
    tau_limit = extrapolate(eps, [r["measured_reduced_volume"] for r in items])
    measured_error = extrapolate(eps, [r["error_at_measured"] for r in items])
    reference = float(reference_reduced_energy(tau, branch))
    done = [r for r in items if math.isfinite(r["energy"])]
    finest = done[-1] if done else items[-1]
    extrapolated = math.isfinite(energy["value"])
    value = energy["value"] if extrapolated else finest["energy"]
    expected = expected_shape(branch, tau)
    return {
        "branch": branch, "initial_shape": start, "reduced_volume": tau, "widths": eps,
        "label": branch if start == branch else f"{branch}, from {start}",
        "energies": [r["energy"] for r in items],
        "measured_reduced_volumes": [r["measured_reduced_volume"] for r in items],
        "energy_limit": energy["value"], "energy_limit_error": energy["error"],
        "reduced_volume_limit": tau_limit["value"], "reference": reference,
        "reference_at_measured": float(reference_reduced_energy(
            finest["measured_reduced_volume"], branch)) if math.isfinite(
                finest["measured_reduced_volume"]) else math.nan,
        "relative_error": relative(value, reference),
        "errors_at_measured": [r["error_at_measured"] for r in items],
        "error_at_measured_limit": measured_error["value"],
        "finest_relative_error": relative(finest["energy"], reference),
        "shape_class": finest["shape_class"], "shape_variant": finest["shape_variant"],
        "dimple": finest["dimple"],
        "expected_shape": expected,
        "shape_ok": (None if not finest["shape_class"]
                     else finest["shape_class"] == expected.split(" ")[0]),
        # the discocyte expected below τ ≈ 0.88 on the oblate branch is a variant of the
        # oblate class: checked on its own, so a convex oblate shape shows as unrelaxed
        "variant_ok": (None if "discocyte" not in expected or not finest["shape_class"]
                       else finest["shape_variant"] == "discocyte"),
        "within_tolerance": (branch == "prolate" and 0.7 <= tau <= 0.95
                             and abs(relative(value, reference)) <= tolerance),
        "in_tolerance_range": branch == "prolate" and 0.7 - 1e-9 <= tau <= 0.95 + 1e-9,
        "value": value, "finest_energy": finest["energy"],
        "basis": "ε → 0" if extrapolated else f"ε = {finest['interface_width']:g} only",
        "wall_time_seconds": total(r["wall_time_seconds"] for r in items),
        "grids": [r["grid_points"] for r in items], "boxes": [r["box_length"] for r in items],
        "regimes": [r["regime"] or r["status"] for r in items],
    }


def equilibrium_results(plan: Mapping, runs_dir, tolerance: float = 0.03) -> dict:
    """Case 2: per (branch, initial shape, τ) E_b/(8πκ) per width, the ε → 0 limit and the
    reference (a ``discocyte`` start belongs to the oblate branch, reported on its own).

    ``tolerance``: the largest relative error after ε → 0 that passes on the prolate branch for
    τ from 0.95 to 0.7. Returns ``rows`` (one record per run), ``summary`` (one per group: by
    branch, the start of the branch's own name first, τ descending) and ``tolerance``.
    """
    rows = [_row(run_path(runs_dir, run_id), params)
            for role in ("main", "branch_scan")
            for run_id, params in planned_runs(plan, "equilibrium", role)]
    groups = {}
    for r in rows:
        groups.setdefault((r["branch"], r["initial_shape"], r["reduced_volume"]), []).append(r)
    summary = [_summary(branch, start, tau, items, tolerance) for (branch, start, tau), items
               in sorted(groups.items(),
                         key=lambda kv: (kv[0][0], kv[0][0] != kv[0][1], kv[0][1], -kv[0][2]))]
    return {"rows": rows, "summary": summary, "tolerance": tolerance}


def plot_equilibrium(equilibrium: dict, figures_dir: Path) -> str | None:
    """E_b/(8πκ) against τ per width and after ε → 0, with the reference branches."""
    if not equilibrium["summary"]:
        return None
    fig, (ax,) = new_figure(1, 1, width_per_panel=5.5, height_per_panel=4.0)
    v = np.linspace(0.6, 0.999, 200)
    for branch, color in (("prolate", "C0"), ("oblate", "C3")):
        ax.plot(v, reference_reduced_energy(v, branch), "-", color=color, lw=1,
                label=f"reference, {branch}")
    starts = dict.fromkeys((s["branch"], s["initial_shape"], s["label"])
                           for s in equilibrium["summary"])
    colors = {("prolate", "prolate"): "C0", ("oblate", "oblate"): "C3"}
    spare = iter(("C2", "C1", "C4", "C5"))
    for branch, start, label in starts:
        color = colors.get((branch, start)) or next(spare, "C7")
        items = [s for s in equilibrium["summary"]
                 if s["branch"] == branch and s["initial_shape"] == start]
        for s in items:
            ax.plot([s["reduced_volume"]] * len(s["energies"]), s["energies"], "x", color=color,
                    ms=5, alpha=0.6)
            ax.plot(s["measured_reduced_volumes"], s["energies"], ".", color=color, alpha=0.4)
        limits = [(s["reduced_volume"], s["energy_limit"]) for s in items
                  if math.isfinite(s["energy_limit"])]
        if limits:
            ax.plot(*zip(*limits, strict=True), "o", color=color, mfc="none", ms=8,
                    label=f"ε → 0, {label}")
    ax.set_xlabel("reduced volume τ")
    ax.set_ylabel("E_b / (8πκ)")
    ax.set_title("× nominal τ, · measured τ, per interface width", fontsize=9)
    ax.legend(fontsize=7)
    return save_png(fig, figures_dir, "equilibrium_energy")


def _table(summary: list[dict]) -> str:
    num, pct, listed = text.number, text.percent, text.listed
    return text.table(
        ["branch", "τ", "ε", "grid", "box L", "E_b/(8πκ) per ε", "τ_meas per ε", "ε → 0",
         "reference", "rel. error", "basis", "rel. error, finest ε", "error at τ_meas per ε",
         "error at τ_meas, ε → 0", "within tol.", "shape (expected)", "dimple", "regime",
         "wall time"],
        [[s["label"], num(s["reduced_volume"]), listed(s["widths"]), listed(s["grids"]),
          listed(s["boxes"]), listed(s["energies"]), listed(s["measured_reduced_volumes"]),
          num(s["energy_limit"]) + (f" ± {num(s['energy_limit_error'], 2)}"
                                  if math.isfinite(s["energy_limit_error"]) else ""),
          num(s["reference"]), pct(s["relative_error"]), s["basis"],
          pct(s["finest_relative_error"]), listed(s["errors_at_measured"], pct),
          pct(s["error_at_measured_limit"]),
          ("yes" if s["within_tolerance"] else "**no**") if s["in_tolerance_range"] else "n/a",
          f"{s['shape_class'] or '—'} {s['shape_variant']} ({s['expected_shape']})"
          + (" **wrong**" if s["shape_ok"] is False else "")
          + (" **no discocyte**" if s["shape_ok"] and s["variant_ok"] is False else ""),
          num(s["dimple"], 2) if s["branch"] == "oblate" else "",
          ", ".join(s["regimes"]), text.wall_time(s["wall_time_seconds"])]
         for s in summary])


def _finding(equilibrium: dict) -> str:
    summary = equilibrium["summary"]
    tested = [s for s in summary if s["in_tolerance_range"]]
    passed = [s for s in tested if s["within_tolerance"]]
    wrong = [s for s in summary if s["shape_ok"] is False]
    drift_tau = [s["measured_reduced_volumes"][-1] - s["reduced_volume"]
                 for s in summary if s["measured_reduced_volumes"]
                 and math.isfinite(s["measured_reduced_volumes"][-1])]
    wrong_text = ", ".join(f"{s['label']} τ = {s['reduced_volume']:g}" for s in wrong)
    missing, formed = [], []
    for start in dict.fromkeys(s["initial_shape"] for s in summary):
        of_start = [s for s in summary if s["initial_shape"] == start]
        flat = [s["reduced_volume"] for s in of_start
                if s["shape_ok"] and s["variant_ok"] is False]
        dimpled = [s["reduced_volume"] for s in of_start if s["variant_ok"]]
        if flat:
            missing.append(f"at τ = {text.listed(flat)} from the {start} start")
        if dimpled:
            formed.append(f"at τ = {text.listed(dimpled)} from the {start} start")
    discocytes = ""
    if missing:
        discocytes += render("equilibrium", "discocyte_missing", where=" and ".join(missing))
    if formed:
        discocytes += render("equilibrium", "discocyte_formed", where=" and ".join(formed))
    drift = (render("equilibrium", "reduced_volume_drift", low=text.number(min(drift_tau), 2),
                    high=text.number(max(drift_tau), 2)) if drift_tau else "")
    return render("equilibrium", "finding", passed=len(passed), tested=len(tested),
                  tolerance=f"{equilibrium['tolerance']:.0%}",
                  shapes="all as expected" if not wrong else "wrong for " + wrong_text,
                  discocytes=discocytes, drift=drift)


def equilibrium_section(equilibrium: dict, figures_dir: Path) -> Section:
    """The report's section 2: the table per group, summary rows, finding."""
    num, pct = text.number, text.percent
    section = Section(
        body=["", render("equilibrium", "intro", reference=REFERENCE_SOURCE_SHAPES,
                         tolerance=f"{equilibrium['tolerance']:.0%}",
                         dimple_threshold=f"{ShapeThresholds().dimple_threshold:g}"), "",
              _table(equilibrium["summary"])],
        figure=plot_equilibrium(equilibrium, figures_dir),
        caption="equilibrium energies against the reference branches")
    for s in equilibrium["summary"]:
        case = f"2 equilibrium, {s['label']}"
        section.summary_rows += [
            [case, f"E_b/(8πκ) at τ = {s['reduced_volume']:g}, {s['basis']}", num(s["value"]),
             num(s["reference"]), "reference table", pct(s["relative_error"])],
            [case, f"E_b/(8πκ) at τ = {s['reduced_volume']:g}, finest ε", num(s["finest_energy"]),
             num(s["reference"]), "reference table", pct(s["finest_relative_error"])],
        ]
    section.findings.append(_finding(equilibrium))
    return section
