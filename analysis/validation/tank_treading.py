"""Case 3, tank-treading at λ = 1: θ(τ) against Keller–Skalak and small-deformation theory.

Per τ: θ per width and its ε → 0 limit (:func:`tank_treading_results`), the figure of θ(τ) and of
θ against the strain of every run (:func:`plot_tank_treading`), and the report section
(:func:`tank_treading_section`, prose in ``templates/tank_treading.md``), with the box-size and
C_κ scans: θ per box after ε → 0, and its L → ∞ limit (:func:`box_size_limit`). Angles in rad
(shown in degrees), lengths R, times τ_κ; in code units the shear rate is γ = C_κ, so the strain
is γt = C_κ t.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from analysis import theory
from analysis.inclination import inclination_series
from analysis.plotting import new_figure
from analysis.regimes import classify
from analysis.validation import text
from analysis.validation.numerics import extrapolate, late_slope, relative, total
from analysis.validation.prose import render
from analysis.validation.runs import planned_runs, run_path, run_record
from analysis.validation.section import Section, save_png

__all__ = ["REFERENCE_SOURCE_KS", "REFERENCE_SOURCE_SD", "tank_treading_results",
           "tank_treading_angle", "box_size_limit", "plot_tank_treading",
           "tank_treading_section"]

REFERENCE_SOURCE_KS = "Keller & Skalak 1982, prolate spheroid of the same τ (analysis.theory)"
REFERENCE_SOURCE_SD = "small-deformation theory, Misbah 2006 / Vlahovska & Gracia 2007"

_UNMEASURED = {"theta": math.nan, "theta_last": math.nan, "theta_drift": math.nan, "regime": "",
               "regime_reason": "", "strain": math.nan, "theta_trace": None}


def tank_treading_angle(record: Mapping) -> float:
    """θ of a run (rad): the settled mean where the classifier found one, else the late mean."""
    return record["theta"] if math.isfinite(record["theta"]) else record["theta_last"]


def _measure(run, record: dict, capillary_number: float) -> dict:
    """θ(t) for the figure; regime, settled θ, late mean and slope of θ, strain γt."""
    series = inclination_series(run)
    out = {"theta_trace": (np.asarray(series["time"].values), np.asarray(series.values))}
    if record["status"] in {"completed", "failed"}:
        result = classify(run)
        theta = series.values
        out.update(regime=result.regime, regime_reason=result.reason,
                   theta=result.inclination_angle,
                   theta_last=float(np.nanmean(theta[len(theta) // 2:])),
                   theta_drift=late_slope(series["time"].values, theta),
                   strain=record["final_time"] * capillary_number)
    return out


def _row(runs_dir, run_id: str, params: Mapping, role: str) -> dict:
    capillary = float(params["capillary_number"])
    record = run_record(run_path(runs_dir, run_id), params,
                        lambda run, rec: _measure(run, rec, capillary))
    return {**_UNMEASURED, "role": role, "reduced_volume": float(params["reduced_volume"]),
            "capillary_number": capillary, **record}


def _summary(tau: float, items: list[dict]) -> dict:
    """One τ: θ after ε → 0 (else on the finest usable width) against the theories."""
    items.sort(key=lambda r: -r["interface_width"])
    # The settled mean where the classifier found one, else the mean of the last half;
    # failed runs (drift or blow-up) stay in the table but not in the ε → 0 fit.
    values = [tank_treading_angle(r) for r in items]
    usable = [(r["interface_width"], v) for r, v in zip(items, values, strict=True)
              if r["status"] == "completed" and math.isfinite(v)]
    limit = extrapolate([e for e, _ in usable], [v for _, v in usable])
    finest = usable[-1][1] if usable else (values[-1] if values else math.nan)
    finest_width = usable[-1][0] if usable else math.nan
    extrapolated = math.isfinite(limit["value"])
    value = limit["value"] if extrapolated else finest
    ks = theory.keller_skalak_prolate_angle(tau, 1.0)
    sd = (theory.small_deformation_angle(tau, 1.0) if theory.small_deformation_valid(tau)
          else math.nan)
    return {"reduced_volume": tau, "theta": value, "theta_error": limit["error"],
            "theta_finest": finest,
            "basis": ("ε → 0" if extrapolated else
                      f"ε = {finest_width:g} only" if usable else
                      "failed runs only"),
            "settled": all(r["regime"] == "tank_treading" for r in items),
            "regimes": [r["regime"] or r["status"] for r in items],
            "keller_skalak": ks,
            "small_deformation": sd, "relative_error_ks": relative(value, ks),
            "relative_error_sd": relative(value, sd),
            "finest_relative_error_ks": relative(finest, ks), "items": items}


def _checks(thetas) -> tuple[bool | None, bool]:
    """(θ falls as τ falls, every θ inside (0, 45°)); monotone None: a value is missing."""
    monotone = (all(a > b for a, b in zip(thetas, thetas[1:], strict=False))
                if all(math.isfinite(t) for t in thetas) and len(thetas) >= 2 else None)
    return monotone, all(0.0 < t < math.pi / 4 for t in thetas if math.isfinite(t))


def tank_treading_results(plan: Mapping, runs_dir) -> dict:
    """Case 3: θ per (τ, width) and its ε → 0 limit; box and C_κ scans; theory at λ = 1.

    Returns ``rows`` (main runs) and ``scans`` (box and C_κ scans), one record per run with its
    θ(t) in ``theta_trace`` (time in τ_κ, θ in rad; None when not read); ``summary`` (one per τ,
    τ descending) and the checks ``monotone``/``inside`` (ε → 0) and ``monotone_finest``/
    ``inside_finest`` (finest width).
    """
    rows = [_row(runs_dir, i, p, "main") for i, p in planned_runs(plan, "tank_treading")]
    scans = [_row(runs_dir, i, p, role) for role in ("box_scan", "capillary_scan")
             for i, p in planned_runs(plan, "tank_treading", role)]
    groups = {}
    for r in rows:
        groups.setdefault(r["reduced_volume"], []).append(r)
    summary = [_summary(tau, items) for tau, items in sorted(groups.items(), reverse=True)]
    monotone, inside = _checks([s["theta"] for s in summary])
    monotone_finest, inside_finest = _checks([s["theta_finest"] for s in summary])
    return {"rows": rows, "scans": scans, "summary": summary, "monotone": monotone,
            "inside": inside, "monotone_finest": monotone_finest,
            "inside_finest": inside_finest}


def box_size_limit(box_lengths, values) -> dict:
    """L → ∞ of a quantity measured in periodic boxes of side L: value(L) = value_∞ + c/L³.

    A tank-treading vesicle is force-free, so its periodic images act on it through their
    stresslets, whose lattice sum is proportional to the volume fraction V/L³ (Hasimoto's
    periodic Stokeslet corrections at the stresslet order): the image correction of θ falls as
    L⁻³. Least squares in x = L⁻³ over two or more box sizes (L in R); returns ``value`` (the
    L → ∞ limit), ``slope`` (c, in the units of ``values`` times R³) and ``points`` (NaN where
    fewer than two distinct L are finite).
    """
    box = np.asarray(box_lengths, dtype=float)
    y = np.asarray(values, dtype=float)
    good = np.isfinite(box) & np.isfinite(y) & (box > 0)
    out = {"value": math.nan, "slope": math.nan, "points": int(good.sum())}
    if np.unique(box[good]).size < 2:
        return out
    slope, intercept = np.polyfit(box[good] ** -3.0, y[good], 1)
    out.update(value=float(intercept), slope=float(slope))
    return out


def plot_tank_treading(tank: dict, figures_dir: Path) -> str | None:
    """θ against τ with the theories; θ against the strain γt of every run read."""
    if not tank["summary"]:
        return None
    fig, (ax, bx) = new_figure(1, 2)
    v = np.linspace(0.7, 0.99, 60)
    ax.plot(v, [math.degrees(theory.keller_skalak_prolate_angle(x, 1.0)) for x in v], "-",
            label="Keller–Skalak")
    vs = v[v > 0.802]
    ax.plot(vs, [math.degrees(theory.small_deformation_angle(x, 1.0)) for x in vs], "--",
            label="small deformation")
    for s in tank["summary"]:
        for r in s["items"]:
            ax.plot(s["reduced_volume"], math.degrees(tank_treading_angle(r)),
                    "x" if r["status"] == "failed" else "+", color="0.4", ms=6)
    ax.plot([s["reduced_volume"] for s in tank["summary"]],
            [math.degrees(s["theta"]) for s in tank["summary"]], "ko", mfc="none",
            label="this solver (ε → 0 where possible)")
    ax.plot([], [], "+", color="0.4", label="per width (× failed run)")
    ax.set_xlabel("reduced volume τ")
    ax.set_ylabel("θ (deg)")
    ax.legend(fontsize=8)
    for r in tank["rows"] + tank["scans"]:
        if r["theta_trace"] is None:
            continue
        time, theta = r["theta_trace"]
        label = (f"τ={r['reduced_volume']:g} ε={r['interface_width']:g} "
                 f"L={r['box_length']:g} C={r['capillary_number']:g}")
        bx.plot(time * r["capillary_number"], np.degrees(theta), lw=1, label=label)
    bx.set_xlabel("strain γt")
    bx.set_ylabel("θ (deg)")
    if bx.lines:
        bx.legend(fontsize=6)
    return save_png(fig, figures_dir, "tank_treading")


def _table(summary: list[dict]) -> str:
    listed, deg = text.listed, text.degrees
    return text.table(
        ["τ", "C_κ", "ε", "grid", "box L", "strain γt", "θ per ε", "dθ/dt per ε (°/τ_κ)",
         "θ (ε → 0)", "basis", "Keller–Skalak", "small def.", "rel. error (KS)",
         "rel. error (KS), finest ε", "regime", "wall time"],
        [[text.number(s["reduced_volume"]), listed([r["capillary_number"] for r in s["items"]]),
          listed([r["interface_width"] for r in s["items"]]),
          listed([r["grid_points"] for r in s["items"]]),
          listed([r["box_length"] for r in s["items"]]),
          listed([r["strain"] for r in s["items"]], lambda v: text.number(v, 3)),
          listed([tank_treading_angle(r) for r in s["items"]], deg),
          listed([math.degrees(r["theta_drift"]) for r in s["items"]], text.rate),
          deg(s["theta"]), s["basis"], deg(s["keller_skalak"]), deg(s["small_deformation"]),
          text.percent(s["relative_error_ks"]), text.percent(s["finest_relative_error_ks"]),
          ", ".join(s["regimes"]),
          text.wall_time(total(r["wall_time_seconds"] for r in s["items"]))]
         for s in summary])


def tank_treading_section(tank: dict, figures_dir: Path) -> Section:
    """The report's section 3: the table per τ, the checks, the scans, summary rows, finding."""
    deg, pct = text.degrees, text.percent
    section = Section(body=[
        "", render("tank_treading", "intro", keller_skalak=REFERENCE_SOURCE_KS,
                   small_deformation=REFERENCE_SOURCE_SD), "",
        _table(tank["summary"]), "",
        render("tank_treading", "checks", monotone=text.yes_no(tank["monotone"]),
               monotone_finest=text.yes_no(tank["monotone_finest"]),
               inside="yes" if tank["inside"] else "no",
               inside_finest="yes" if tank["inside_finest"] else "no")])
    if tank["scans"]:
        _add_scans(tank, section)
    section.figure = plot_tank_treading(tank, figures_dir)
    section.caption = "tank-treading angle against τ and θ(t) of every run"
    for s in tank["summary"]:
        reference = f"{deg(s['keller_skalak'])} (KS), {deg(s['small_deformation'])} (SD)"
        label = f"θ at τ = {s['reduced_volume']:g}, C_κ = {s['items'][0]['capillary_number']:g}"
        section.summary_rows += [
            ["3 tank-treading", f"{label}, {s['basis']}", deg(s["theta"]), reference,
             "Keller–Skalak / small deformation", pct(s["relative_error_ks"]) + " (KS)"],
            ["3 tank-treading", f"{label}, finest ε", deg(s["theta_finest"]), reference,
             "Keller–Skalak / small deformation", pct(s["finest_relative_error_ks"]) + " (KS)"],
        ]
    unsettled = [s for s in tank["summary"] if not s["settled"]]
    section.findings.append(render(
        "tank_treading", "finding",
        monotone=text.verb(tank["monotone"], "falls", "does not fall monotonically"),
        inside="lies" if tank["inside"] else "does not lie",
        monotone_finest=text.verb(tank["monotone_finest"], "falls", "does not fall"),
        inside_finest="lies" if tank["inside_finest"] else "does not lie",
        unsettled=render("tank_treading", "unsettled", count=len(unsettled),
                         total=len(tank["summary"])) if unsettled else ""))
    return section


def _add_scans(tank: dict, section: Section) -> None:
    """The scans' table, θ per box after ε → 0 and its L → ∞ limit, with their summary rows."""
    deg, num, pct = text.degrees, text.number, text.percent
    angle = tank_treading_angle
    base = {(r["reduced_volume"], r["interface_width"]): r for r in tank["rows"]}
    scanned = {(s["reduced_volume"], s["interface_width"]) for s in tank["scans"]}
    section.body += [
        "", render("tank_treading", "scans"), "",
        text.table(["scan", "τ", "ε", "C_κ", "box L", "grid", "strain γt", "θ",
                    "Δθ vs main run", "dθ/dt (°/τ_κ)", "regime", "wall time"],
                   [[r["role"], num(r["reduced_volume"]), num(r["interface_width"]),
                     num(r["capillary_number"]), num(r["box_length"]), num(r["grid_points"]),
                     num(r["strain"], 3), deg(angle(r)),
                     deg(angle(r) - angle(base[(r["reduced_volume"], r["interface_width"])]))
                     if (r["reduced_volume"], r["interface_width"]) in base else "—",
                     text.rate(math.degrees(r["theta_drift"])), r["regime"],
                     text.wall_time(r["wall_time_seconds"])]
                    for r in [base[k] for k in base if k in scanned] + tank["scans"]])]
    by_box = {}
    for r in tank["scans"]:
        if r["role"] == "box_scan" and r["status"] == "completed":
            by_box.setdefault((r["reduced_volume"], r["box_length"]), []).append(r)
    # ε → 0 angle per (τ, box): the box scans, and the main runs where they share a box
    limits_by_box: dict[float, dict[float, float]] = {}
    for s in tank["summary"]:
        boxes = {r["box_length"] for r in s["items"]}
        if s["basis"] == "ε → 0" and len(boxes) == 1 and all(math.isfinite(b) for b in boxes):
            limits_by_box.setdefault(s["reduced_volume"], {})[boxes.pop()] = s["theta"]
    for (tau, box), items in sorted(by_box.items()):
        limit = extrapolate([r["interface_width"] for r in items], [angle(r) for r in items])
        if math.isfinite(limit["value"]):
            limits_by_box.setdefault(tau, {})[box] = limit["value"]
            ks = theory.keller_skalak_prolate_angle(tau, 1.0)
            section.body += ["", render(
                "tank_treading", "box", box=f"{box:g}", tau=f"{tau:g}",
                angles=text.listed([angle(r) for r in items], deg),
                widths=text.listed([r["interface_width"] for r in items]),
                limit=deg(limit["value"]), keller_skalak=deg(ks),
                error=pct(relative(limit["value"], ks)))]
    for tau, per_box in sorted(limits_by_box.items()):
        if tau not in {t for t, _ in by_box}:
            continue
        boxes = sorted(per_box)
        fit = box_size_limit(boxes, [per_box[b] for b in boxes])
        if not math.isfinite(fit["value"]):
            continue
        ks = theory.keller_skalak_prolate_angle(tau, 1.0)
        section.body += ["", render(
            "tank_treading", "box_limit", tau=f"{tau:g}",
            angles=text.listed([per_box[b] for b in boxes], deg), boxes=text.listed(boxes),
            limit=deg(fit["value"]), slope=num(math.degrees(fit["slope"]), 3),
            keller_skalak=deg(ks), error=pct(relative(fit["value"], ks)))]
        section.summary_rows.append(["3 tank-treading", f"θ at τ = {tau:g}, ε → 0 and L → ∞",
                                     deg(fit["value"]), f"{deg(ks)} (KS)", "Keller–Skalak",
                                     pct(relative(fit["value"], ks)) + " (KS)"])
