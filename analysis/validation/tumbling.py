"""Case 4, the tumbling threshold: the bisection in λ and its ε → 0 limit against the theories.

Per search (a bisection record of ``workflow/scripts/validation_bisect.py``): the steps with
their verdicts (:func:`analysis.validation.keller_skalak.tumbling_verdict`), the final bracket
and the Keller–Skalak fit of B(λ) (:func:`tumbling_results`); per (τ, C_κ) searched at two or
more widths, the ε → 0 limit of λ_c (:func:`threshold_width_limit`). Figure
(:func:`plot_tumbling`) and report section (:func:`tumbling_section`, prose in
``templates/tumbling.md``). λ dimensionless, angles rad (shown in degrees), times τ_κ, widths R.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from analysis import theory
from analysis.inclination import inclination_series
from analysis.plotting import new_figure
from analysis.validation import text
from analysis.validation.keller_skalak import fit_keller_skalak_threshold
from analysis.validation.numerics import extrapolate, relative
from analysis.validation.prose import render
from analysis.validation.runs import parameter, run_record
from analysis.validation.section import Section, save_png

__all__ = ["tumbling_results", "threshold_width_limit", "plot_tumbling", "tumbling_section"]


def _trace(run, record: dict) -> dict:
    """θ(t) (τ_κ, rad) and the run's own shear rate γ = C_κ, for the figure."""
    theta = inclination_series(run)
    return {"theta_trace": (np.asarray(theta["time"].values), np.asarray(theta.values)),
            "shear_rate": float(parameter(run, "capillary_number"))}


def tumbling_results(bisections) -> list[dict]:
    """Case 4: per bisection the steps, the final bracket and λ_c against the theories.

    Each step is its run's record (with θ(t) in ``theta_trace``, None when the file could not be
    read) overlaid by the bisection's step record. Sorted by τ and then ε, both descending.
    """
    out = []
    for spec in bisections:
        tau = float(spec["parameters"]["reduced_volume"])
        low, high = spec["final_bracket"]
        steps = [{"theta_trace": None, **run_record(step["run_file"], measure=_trace), **step}
                 for step in spec["steps"]]
        out.append({
            "name": spec.get("name", ""), "parameters": spec["parameters"],
            "bracket": spec["bracket"], "final_bracket": [low, high],
            "estimate": 0.5 * (low + high), "half_width": 0.5 * (high - low),
            "keller_skalak": theory.keller_skalak_prolate_critical_viscosity_ratio(tau),
            "small_deformation": theory.small_deformation_critical_viscosity_ratio(tau),
            "provisional": any(s.get("provisional", True) for s in spec["steps"]),
            "bracketed": bool(spec.get("bracketed", True)),
            "keller_skalak_fit": fit_keller_skalak_threshold(
                [s["viscosity_ratio"] for s in steps],
                [s.get("fitted_b", math.nan) for s in steps]),
            "bracket_checked": bool(spec.get("check_bracket")), "steps": steps,
        })
    out.sort(key=lambda item: (-float(item["parameters"]["reduced_volume"]),
                               -float(item["parameters"].get("interface_width", 0.0))))
    return out


def threshold_width_limit(tumbling: list[dict]) -> list[dict]:
    """ε → 0 of the tumbling threshold, per (τ, C_κ) searched at two or more widths.

    Keller–Skalak's B(λ) = 1 gives λ_c = 1 + 1/(r f2): the threshold is set by the coupling
    r·f2 between the internal flow and the rotation of the shape, and that coupling, not λ_c,
    is what the diffuse interface weakens smoothly (λ_c − 1 diverges as the coupling vanishes).
    So the coupling 1/(λ_c − 1) is extrapolated linearly in ε, for the bisection's estimate and
    for the λ_c of the fitted Keller–Skalak form, and turned back into λ_c(ε → 0). Returns one
    dict per group: τ, C_κ, widths, the per-width λ_c and their limits (NaN where not defined).
    """
    groups: dict[tuple[float, float], list[dict]] = {}
    for item in tumbling:
        p = item["parameters"]
        key = (float(p["reduced_volume"]), float(p["capillary_number"]))
        groups.setdefault(key, []).append(item)

    def limit(widths, thresholds):
        coupling = [1.0 / (t - 1.0) if math.isfinite(t) and t > 1.0 else math.nan
                    for t in thresholds]
        fit = extrapolate(widths, coupling)
        value = fit["value"]
        return 1.0 + 1.0 / value if math.isfinite(value) and value > 0 else math.nan

    out = []
    for (tau, capillary), items in sorted(groups.items()):
        items = sorted(items, key=lambda i: -float(i["parameters"]["interface_width"]))
        widths = [float(i["parameters"]["interface_width"]) for i in items]
        if len(set(widths)) < 2:
            continue
        bisection = [i["estimate"] if i["bracketed"] else math.nan for i in items]
        fitted = [i["keller_skalak_fit"]["estimate"] for i in items]
        out.append({"reduced_volume": tau, "capillary_number": capillary,
                    "interface_width": widths, "estimate": bisection,
                    "keller_skalak_fit": fitted,
                    "limit": limit(widths, bisection),
                    "keller_skalak_fit_limit": limit(widths, fitted),
                    "keller_skalak": items[0]["keller_skalak"],
                    "small_deformation": items[0]["small_deformation"],
                    "provisional": any(i["provisional"] for i in items)})
    return out


def plot_tumbling(tumbling: list[dict], figures_dir: Path) -> str | None:
    """θ against the strain γt of every step, one panel per search; B(λ) with its fit."""
    if not tumbling:
        return None
    fig, axes = new_figure(1, len(tumbling) + 1)
    for ax, item in zip(axes, tumbling, strict=False):
        for step in item["steps"]:
            if step["theta_trace"] is None:
                continue
            time, theta = step["theta_trace"]
            ax.plot(time * step["shear_rate"], np.degrees(theta),
                    label=f"λ = {step['viscosity_ratio']:g}: {step['side']}")
        ax.axhline(0.0, color="0.5", lw=0.5)
        ax.set_xlabel("strain γt")
        ax.set_ylabel("θ (deg)")
        ax.set_title(f"bisection {item['name']}", fontsize=9)
        ax.legend(fontsize=7)
    # Last panel: the Keller–Skalak B of every step against λ, with the fitted B(λ) per width
    ax = axes[-1]
    for item in tumbling:
        lam = np.array([s["viscosity_ratio"] for s in item["steps"]], dtype=float)
        b = np.array([s.get("fitted_b", math.nan) for s in item["steps"]], dtype=float)
        label = f"ε = {float(item['parameters']['interface_width']):g}"
        (points,) = ax.plot(lam, b, "o", label=label)
        fit = item["keller_skalak_fit"]
        if math.isfinite(fit["estimate"]):
            grid = np.linspace(1.0, max(float(np.nanmax(lam)), fit["estimate"]) * 1.1, 200)
            r, f2 = fit["r"], fit["f2"]
            ax.plot(grid, theory.keller_skalak_b_of(r, f2, grid), "-",
                    color=points.get_color(), lw=0.8)
    ax.axhline(1.0, color="0.5", lw=0.5)
    ax.axvline(tumbling[0]["keller_skalak"], color="0.3", ls=":", lw=0.8,
               label="Keller–Skalak λ_c")
    ax.set_xlabel("viscosity ratio λ")
    ax.set_ylabel("fitted Keller–Skalak B")
    ax.set_title("B(λ) and its Keller–Skalak fit (B = 1: threshold)", fontsize=9)
    ax.legend(fontsize=7)
    return save_png(fig, figures_dir, "tumbling_bisection")


def _search(item: dict, section: Section) -> None:
    """One search: its steps, bracket, Keller–Skalak fit, summary row and finding."""
    num = text.number
    p = item["parameters"]
    low, high = item["final_bracket"]
    theories = {"keller_skalak": num(item["keller_skalak"]),
                "small_deformation": num(item["small_deformation"])}
    section.body += [
        render("tumbling", "search", name=item["name"], tau=f"{p['reduced_volume']:g}",
               capillary=f"{p['capillary_number']:g}", width=f"{p['interface_width']:g}",
               bracket=str(item["bracket"]),
               checked="simulated" if item["bracket_checked"]
               else "assumed from theory, not simulated"), "",
        text.table(["step", "λ", "verdict", "provisional", "why", "θ at the end", "fitted B",
                    "grid", "box L", "t_end (τ_κ)", "wall time"],
                   [[s.get("role", ""), num(s["viscosity_ratio"]), s["side"],
                     "yes" if s.get("provisional") else "no", s["reason"],
                     text.degrees(s.get("inclination_angle", math.nan)),
                     num(s.get("fitted_b", math.nan), 3), num(s["grid_points"]), num(s["box_length"]),
                     num(s["final_time"]), text.wall_time(s["wall_time_seconds"])]
                    for s in item["steps"]]), "",
        render("tumbling", "bracket", low=num(low), high=num(high), estimate=num(item["estimate"]),
               half_width=num(item["half_width"]),
               provisional=" (provisional)" if item["provisional"] else "", **theories), ""]
    if not item["bracketed"]:
        section.body += [render("tumbling", "not_bracketed"), ""]
    ks_fit = item["keller_skalak_fit"]
    if math.isfinite(ks_fit["estimate"]):
        section.body += [render("tumbling", "keller_skalak_fit", points=ks_fit["points"],
                                r=num(ks_fit["r"], 3), f2=num(ks_fit["f2"], 3),
                                estimate=num(ks_fit["estimate"], 3)), ""]
    section.summary_rows.append([
        "4 tumbling", f"λ_c at τ = {p['reduced_volume']:g}, ε = {p['interface_width']:g}",
        f"{num(item['estimate'])} ± {num(item['half_width'])}",
        f"{num(item['keller_skalak'])} (KS), {num(item['small_deformation'])} (SD)",
        "Keller–Skalak / small deformation",
        text.percent(relative(item["estimate"], item["keller_skalak"])) + " (KS)"])
    between = (low <= item["keller_skalak"] <= high or low <= item["small_deformation"] <= high)
    section.findings.append(render(
        "tumbling", "search_finding", tau=f"{p['reduced_volume']:g}",
        width=f"{p['interface_width']:g}", low=num(low), high=num(high),
        provisional=" (provisional verdicts)" if item["provisional"] else "",
        contains="contains a" if between else "contains neither", **theories))


def _width_limit(group: dict, section: Section) -> None:
    """One (τ, C_κ) searched at several widths: λ_c after ε → 0, summary row and finding."""
    num = text.number
    ks = group["keller_skalak"]
    section.body += [render(
        "tumbling", "width_limit", tau=f"{group['reduced_volume']:g}",
        capillary=f"{group['capillary_number']:g}", estimates=text.listed(group["estimate"]),
        fitted=text.listed(group["keller_skalak_fit"], lambda v: num(v, 3)),
        widths=text.listed(group["interface_width"]), limit=num(group["limit"], 3),
        fit_limit=num(group["keller_skalak_fit_limit"], 3), keller_skalak=num(ks),
        small_deformation=num(group["small_deformation"]),
        provisional=" (provisional verdicts)" if group["provisional"] else ""), ""]
    section.summary_rows.append([
        "4 tumbling", f"λ_c at τ = {group['reduced_volume']:g}, ε → 0", num(group["limit"], 3),
        f"{num(ks)} (KS), {num(group['small_deformation'])} (SD)",
        "Keller–Skalak / small deformation",
        text.percent(relative(group["limit"], ks)) + " (KS)"])
    section.findings.append(render(
        "tumbling", "width_limit_finding", widths=len(group["interface_width"]),
        limit=num(group["limit"], 3), fit_limit=num(group["keller_skalak_fit_limit"], 3),
        keller_skalak=num(ks)))


def tumbling_section(tumbling: list[dict], figures_dir: Path) -> Section:
    """The report's section 4: every search, the ε → 0 limits, summary rows, findings."""
    section = Section(body=["", render("tumbling", "intro"), ""])
    for item in tumbling:
        _search(item, section)
    for group in threshold_width_limit(tumbling):
        _width_limit(group, section)
    section.figure = plot_tumbling(tumbling, figures_dir)
    section.caption = "θ(t) of the bisection steps; B(λ) of every step with its Keller–Skalak fit"
    return section
