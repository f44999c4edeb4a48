"""Case 2 read from the shape catalog: E_b/(8πκ) of every branch after ε → 0, the crossings.

A validation config whose ``equilibrium`` case names a ``catalog`` (the directory that
``snakemake --configfile config/catalog.yaml results/catalog`` writes) runs nothing for the case:
the catalog is the equilibrium study, with more branches (prolate, convex oblate, discocyte,
stomatocyte), widths (ε down to 0.05) and τ (0.5–0.95) than a validation run could afford. This
module reads its ``catalog.csv`` (:func:`analysis.catalog.read_catalog`) and takes the ε → 0
limits (:func:`analysis.catalog_limits.sharp_interface_limits`, the ε² law, with the line's
intercept as the law spread) and the branch crossings (:func:`analysis.branch_crossings.
catalog_crossings`) from the same functions as the catalog, so the report and the catalog cannot
disagree. Measurement (:func:`catalog_equilibrium_results`), figure (the catalog's energy figure,
:func:`analysis.catalog.plot_energy`) and section (:func:`catalog_equilibrium_section`, prose in
``templates/equilibrium_catalog.md``). Energies E_b/(8πκ), τ dimensionless, deviations relative.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.branch_crossings import catalog_crossings
from analysis.catalog import CATALOG_TABLE, plot_energy, read_catalog, read_not_run
from analysis.catalog_limits import RATE_AGREEMENT, relaxed_on_branch, sharp_interface_limits
from analysis.reference import reference_branch, reference_reduced_energy
from analysis.validation import text
from analysis.validation.equilibrium import REFERENCE_SOURCE_SHAPES, expected_shape
from analysis.validation.prose import render
from analysis.validation.section import Section

__all__ = ["TOLERANCE_RANGE", "BRANCH_ORDER", "catalog_equilibrium_results",
           "catalog_equilibrium_section"]

#: The reduced volumes over which the prolate and oblate branches must meet the tolerance.
TOLERANCE_RANGE = (0.6, 0.95)
#: Order of the branches (initial shapes) in the tables.
BRANCH_ORDER = ("prolate", "oblate", "discocyte", "stomatocyte")


def _expected(branch: str, tau: float) -> str:
    """The shape class expected at ``tau`` for a run started as ``branch`` (with its variant)."""
    reference = reference_branch(branch) or branch
    if reference == "stomatocyte":
        return "stomatocyte"
    return expected_shape(reference, tau)


def _listed_floats(cell) -> list[float]:
    """The numbers of a ", "-joined cell of the limits table ([] for an empty one)."""
    if not isinstance(cell, str) or not cell.strip():
        return []
    return [float(v) for v in cell.split(",")]


def _run_cell(run: pd.Series) -> str:
    """One run's energy for the table: the value, or why there is none on its branch."""
    energy = float(run["reduced_bending_energy"])
    if run["shape_class"] == "pinched":
        return f"{text.number(energy)} (pinched)"
    if not math.isfinite(energy):
        return "failed"
    return text.number(energy) + ("" if run["regime"] == "equilibrium" else " (unsettled)")


def _group(branch: str, tau: float, runs: pd.DataFrame, limit: pd.Series | None,
           tolerance: float) -> dict:
    """One (branch, τ): its runs finest width first, the ε → 0 limit and the verdicts."""
    runs = runs.sort_values("interface_width")
    reference = reference_branch(branch)
    on_branch = relaxed_on_branch(runs)
    finest = on_branch.iloc[0] if not on_branch.empty else runs.iloc[0]
    has_limit = limit is not None and math.isfinite(float(limit["sharp_energy"]))
    # a point whose runs all pinched or failed has no energy of its branch to compare
    relaxed = has_limit or not on_branch.empty
    at_nominal = (float(reference_reduced_energy(tau, reference)) if reference else math.nan)
    value = (float(limit["sharp_energy"]) if has_limit else
             float(finest["reduced_bending_energy"]) if relaxed else math.nan)
    deviation = value / at_nominal - 1.0 if math.isfinite(at_nominal) else math.nan
    deviation_measured = float(limit["deviation_at_measured"]) if has_limit else (
        float(finest["reduced_bending_energy"]) / float(finest["reference_reduced_bending_energy"])
        - 1.0 if relaxed else math.nan)
    expected = _expected(branch, tau)
    in_range = (reference in ("prolate", "oblate")
                and TOLERANCE_RANGE[0] - 1e-9 <= tau <= TOLERANCE_RANGE[1] + 1e-9)
    within = (has_limit and abs(deviation) <= tolerance and abs(deviation_measured) <= tolerance)
    shape_class = str(finest["shape_class"])
    return {
        "branch": branch, "reduced_volume": tau, "reference_branch": reference or "",
        "widths": runs["interface_width"].tolist(),
        "excluded_widths": _listed_floats(limit["excluded_widths"]) if has_limit else [],
        "grids": runs["grid_points"].tolist(), "energy_cells": [_run_cell(r) for _, r in
                                                                 runs.iterrows()],
        "measured_reduced_volumes": runs["final_reduced_volume"].tolist(),
        "has_limit": has_limit, "relaxed": relaxed, "value": value,
        "basis": ("ε → 0" if has_limit else f"ε = {float(finest['interface_width']):g} only"
                  if relaxed else "no run relaxed on the branch"),
        "error": float(limit["sharp_energy_error"]) if has_limit else math.nan,
        "law_spread": float(limit["law_spread"]) if has_limit else math.nan,
        "reference": at_nominal, "deviation": deviation,
        "deviation_at_measured": deviation_measured,
        "shape_class": shape_class, "shape_variant": str(finest["shape_variant"]),
        "expected_shape": expected,
        "shape_ok": (None if not shape_class else shape_class == expected.split(" ")[0]
                     and ("discocyte" not in expected
                          or str(finest["shape_variant"]) == "discocyte")),
        "in_tolerance_range": in_range, "within_tolerance": bool(in_range and within),
        "wall_time": float(np.nansum(runs["wall_time"].to_numpy(dtype=float))),
    }


def catalog_equilibrium_results(catalog_dir, tolerance: float = 0.01) -> dict:
    """Case 2 from the catalog in ``catalog_dir``: one record per (branch, τ) (``summary``, by
    :data:`BRANCH_ORDER`, τ descending), the crossings (``crossings``, the frame of
    :func:`~analysis.branch_crossings.catalog_crossings`), the frames (``frame``, ``limits``),
    the runs of the catalog's config not yet run (``not_run``,
    :func:`~analysis.catalog.read_not_run`) and ``tolerance``: the largest |deviation| after
    ε → 0, at the nominal τ and at τ_meas, that passes on the prolate and oblate branches over
    :data:`TOLERANCE_RANGE`."""
    frame = read_catalog(Path(catalog_dir) / CATALOG_TABLE)
    limits = sharp_interface_limits(frame)
    by_point = {(row.branch, float(row.reduced_volume)): row for row in limits.itertuples()}
    summary = []
    rank = {name: k for k, name in enumerate(BRANCH_ORDER)}
    groups = sorted(frame.groupby(["branch", "reduced_volume"]),
                    key=lambda kv: (rank.get(kv[0][0], len(rank)), kv[0][0], -kv[0][1]))
    for (branch, tau), runs in groups:
        limit = by_point.get((branch, float(tau)))
        summary.append(_group(str(branch), float(tau), runs,
                              pd.Series(limit._asdict()) if limit is not None else None,
                              tolerance))
    return {"summary": summary, "crossings": catalog_crossings(frame), "frame": frame,
            "limits": limits, "not_run": read_not_run(catalog_dir), "tolerance": tolerance,
            "catalog_dir": str(catalog_dir)}


def _energy_table(summary: list[dict]) -> str:
    num, pct = text.number, text.percent

    def widths(s):
        cell = text.listed(s["widths"])
        if s["excluded_widths"]:
            cell += f" ({text.listed(s['excluded_widths'])} left out)"
        return cell

    def limit(s):
        if not s["has_limit"]:
            return "—"
        error = f" ± {num(s['error'], 2)}" if math.isfinite(s["error"]) else ""
        return f"{num(s['value'])}{error}"

    def verdict(s):
        if not s["in_tolerance_range"]:
            return "n/a"
        if not s["has_limit"]:
            return "**no limit** (one width)"
        if not s["within_tolerance"]:
            return "**no**"
        return "yes" if math.isfinite(s["error"]) else "yes (two widths: no error bar)"

    def shape(s):
        found = f"{s['shape_class'] or '—'} {s['shape_variant']}".strip()
        return f"{found} ({s['expected_shape']})" + (" **wrong**" if s["shape_ok"] is False
                                                      else "")

    return text.table(
        ["branch", "τ", "ε", "grid", "E_b/(8πκ) per ε", "τ_meas per ε", "ε → 0 (ε² law)",
         "law spread", "reference at τ", "deviation at τ", "deviation at τ_meas",
         f"within tol. (τ {TOLERANCE_RANGE[0]:g}–{TOLERANCE_RANGE[1]:g})",
         "shape at finest ε (expected)", "wall time"],
        [[s["branch"], num(s["reduced_volume"]), widths(s), text.listed(s["grids"]),
          ", ".join(s["energy_cells"]), text.listed(s["measured_reduced_volumes"]), limit(s),
          f"{100 * s['law_spread'] / s['value']:.1f} %" if s["has_limit"] else "—",
          num(s["reference"]),
          pct(s["deviation"]) + ("" if s["has_limit"] else f" ({s['basis']})"),
          pct(s["deviation_at_measured"]), verdict(s), shape(s),
          text.wall_time(s["wall_time"])]
         for s in summary])


def _crossing_table(crossings: pd.DataFrame) -> str:
    rows = []
    for _, c in crossings.sort_values(["first", "second", "interface_width"]).iterrows():
        width = "ε → 0" if c["interface_width"] == 0.0 else f"{c['interface_width']:g}"
        unquantified = int(c["unquantified_limits"])
        note = (f" (without the error of {unquantified} two-width limit"
                f"{'s' if unquantified > 1 else ''} beside it)" if unquantified else "")
        rows.append([f"{c['first']}/{c['second']}", width,
                     f"{c['reduced_volume']:.3f} ± {c['uncertainty']:.3f}{note}",
                     f"{c['published']:g}", text.percent(c["reduced_volume"] / c["published"]
                                                         - 1.0)])
    return text.table(["crossing", "ε", "τ (interpolated)", "published", "rel. difference"],
                      rows)


def _not_run_text(not_run: pd.DataFrame) -> str:
    """The runs still missing, by branch: "prolate at (τ, ε) (0.6, 0.05), ..." ("" if none)."""
    if not_run.empty:
        return ""
    parts = []
    for branch, runs in not_run.sort_values(["reduced_volume", "interface_width"],
                                            ascending=[False, False]).groupby("branch", sort=False):
        points = ", ".join(f"({r.reduced_volume:g}, {r.interface_width:g})"
                           for r in runs.itertuples())
        parts.append(f"{branch} at (τ, ε) {points}")
    return render("equilibrium_catalog", "not_run", count=len(not_run), runs="; ".join(parts))


def _finding(results: dict) -> str:
    summary = results["summary"]
    tested = [s for s in summary if s["in_tolerance_range"]]
    passed = [s for s in tested if s["within_tolerance"]]
    failed = [f"{s['branch']} τ = {s['reduced_volume']:g} ("
              + (text.percent(s["deviation"]) if s["has_limit"] else "one width") + ")"
              for s in tested if not s["within_tolerance"]]
    wrong = [f"{s['branch']} τ = {s['reduced_volume']:g}" for s in summary
             if s["shape_ok"] is False]
    crossings = results["crossings"]
    limits = crossings[crossings["interface_width"] == 0.0] if not crossings.empty else crossings
    crossing_text = "; ".join(
        f"{c['first']}/{c['second']} at {c['reduced_volume']:.3f} ± {c['uncertainty']:.3f} "
        f"(published {c['published']:g})" for _, c in limits.iterrows()) or "none after ε → 0"
    return render("equilibrium_catalog", "finding", passed=len(passed), tested=len(tested),
                  tolerance=f"{results['tolerance']:.0%}",
                  low=f"{TOLERANCE_RANGE[0]:g}", high=f"{TOLERANCE_RANGE[1]:g}",
                  failed="; outside it: " + ", ".join(failed) if failed else "",
                  shapes="as expected" if not wrong else "wrong for " + ", ".join(wrong),
                  crossings=crossing_text)


def catalog_equilibrium_section(results: dict, figures_dir: Path) -> Section:
    """The report's section 2 from the catalog: the energy table, the crossings, the figure,
    summary rows and the finding."""
    figures_dir = Path(figures_dir)
    plot_energy(results["frame"], figures_dir / "equilibrium_energy", results["crossings"],
                results["limits"], formats=("png",))
    section = Section(
        body=["", render("equilibrium_catalog", "intro", reference=REFERENCE_SOURCE_SHAPES,
                         catalog=results["catalog_dir"], tolerance=f"{results['tolerance']:.0%}",
                         low=f"{TOLERANCE_RANGE[0]:g}", high=f"{TOLERANCE_RANGE[1]:g}",
                         rate_agreement=f"{RATE_AGREEMENT:g}"), "",
              _energy_table(results["summary"]), "",
              render("equilibrium_catalog", "crossings"), "",
              _crossing_table(results["crossings"]), "", _not_run_text(results["not_run"])],
        figure="equilibrium_energy.png",
        caption="equilibrium energies of every branch against the reference curves")
    num, pct = text.number, text.percent
    for s in results["summary"]:
        if not s["reference_branch"] or not s["relaxed"]:
            continue
        section.summary_rows.append(
            [f"2 equilibrium, {s['branch']}", f"E_b/(8πκ) at τ = {s['reduced_volume']:g}, "
             f"{s['basis']}", num(s["value"]), num(s["reference"]), "reference table",
             pct(s["deviation"])])
    for _, c in results["crossings"].iterrows():
        if c["interface_width"] == 0.0:
            section.summary_rows.append(
                [f"2 equilibrium, {c['first']}/{c['second']} crossing", "τ, ε → 0",
                 f"{c['reduced_volume']:.3f} ± {c['uncertainty']:.3f}", f"{c['published']:g}",
                 "Seifert, Berndl & Lipowsky (1991)",
                 pct(c["reduced_volume"] / c["published"] - 1.0)])
    section.findings.append(_finding(results))
    return section
