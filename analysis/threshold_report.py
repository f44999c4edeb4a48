"""docs/threshold.md: the tumbling threshold λ_c per interface width and its limit ε → 0.

:func:`write_threshold_report` reads the shear summaries that exist (a threshold study of many
runs is computed over several sessions: the report shows what ran and lists what is left),
estimates λ_c of each (τ, C_κ, ε) from its settled tank-treading angles
(:func:`analysis.threshold.threshold_rows`), extrapolates each (τ, C_κ) to ε → 0
(:func:`analysis.threshold.sharp_interface_thresholds`) and writes the tables and one figure per
C_κ: θ² against λ with the two extrapolations, and λ_c against ε with the fit and the theories.
The workflow's ``threshold_report`` rule calls it (docs/workflow.md).
"""

from __future__ import annotations

import logging
import math
import os
from pathlib import Path

import numpy as np

from analysis import theory
from analysis.summary_table import read_summaries
from analysis.threshold import sharp_interface_thresholds, threshold_rows
from analysis.validation.keller_skalak import fit_keller_skalak_threshold

__all__ = ["write_threshold_report", "plot_threshold"]

log = logging.getLogger(__name__)


def _number(value, digits: int = 2) -> str:
    return "–" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def _bound(value) -> str:
    return "–" if not math.isfinite(value) else f"{value:g}"


def plot_threshold(rows: list[dict], limit: dict, path_stem: Path) -> list[Path]:
    """Draw θ²(λ) per width with both extrapolations, and λ_c(ε) with the ε → 0 line.

    Parameters
    ----------
    rows : the :func:`analysis.threshold.threshold_rows` of one (τ, C_κ), any widths.
    limit : its :func:`analysis.threshold.sharp_interface_thresholds` entry.
    path_stem : output path without suffix; PNG and SVG are written.
    """
    import matplotlib.pyplot as plt

    tau, capillary = limit["reduced_volume"], limit["capillary_number"]
    fig, (ax_theta, ax_eps) = plt.subplots(1, 2, figsize=(9.0, 3.6), constrained_layout=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, max(len(rows), 1)))
    for colour, row in zip(colours, rows, strict=False):
        est = row["estimate"]
        lam = np.asarray(est.viscosity_ratios)
        theta_sq = np.degrees(np.asarray(est.angles)) ** 2
        label = f"ε = {row['interface_width']:g}"
        ax_theta.plot(lam, theta_sq, "o", color=colour, label=label)
        if math.isfinite(est.linear):
            ax_theta.plot([lam[-2], est.linear], [theta_sq[-2], 0.0], "-", color=colour, lw=1)
        if math.isfinite(est.parabola):
            fit = np.polyfit(lam[-3:], theta_sq[-3:], 2)
            x = np.linspace(lam[-3], est.parabola, 60)
            ax_theta.plot(x, np.polyval(fit, x), ":", color=colour, lw=1)
        if math.isfinite(est.keller_skalak_form):
            x = np.linspace(lam[0], est.keller_skalak_form, 80)
            fit = fit_keller_skalak_threshold(lam, 1.0 / np.cos(2.0 * np.asarray(est.angles)))
            b = theory.keller_skalak_b_of(fit["r"], fit["f2"], x)
            ax_theta.plot(x, np.degrees(0.5 * np.arccos(np.clip(1.0 / b, -1.0, 1.0))) ** 2, "--",
                          color=colour, lw=1)
        if math.isfinite(row["upper_bound"]):
            ax_theta.axvline(row["upper_bound"], color=colour, ls="--", lw=0.8)
    ks = theory.keller_skalak_prolate_critical_viscosity_ratio(tau)
    small = theory.small_deformation_critical_viscosity_ratio(tau)
    ax_theta.axvline(ks, color="k", lw=0.8)
    ax_theta.set_xlabel("viscosity ratio λ")
    ax_theta.set_ylabel("θ² (deg²)")
    ax_theta.set_ylim(bottom=0.0)
    ax_theta.set_title("tank-treading angles to θ = 0: Keller–Skalak form (- -), line (—), "
                       "parabola (⋯)", fontsize=8)
    ax_theta.legend(fontsize=8)

    widths = np.asarray(limit["widths"], dtype=float)
    values = np.asarray(limit["thresholds"], dtype=float)
    errors = [row["estimate"].uncertainty for row in rows
              if math.isfinite(row["estimate"].value)]
    ax_eps.errorbar(widths, values, yerr=np.nan_to_num(errors), fmt="o", color="C0",
                    capsize=3, label="λ_c at each width")
    fit = limit["fit"]
    if math.isfinite(fit.value):
        x = np.linspace(0.0, widths.max() * 1.05, 50)
        ax_eps.plot(x, fit.evaluate(x), "-", color="C0", lw=1)
        ax_eps.errorbar([0.0], [fit.value], yerr=[np.nan_to_num(limit["error"])], fmt="s",
                        color="C3", capsize=3, label=f"ε → 0: {fit.value:.2f}")
    ax_eps.axhline(ks, color="k", lw=0.8, label=f"Keller–Skalak {ks:.2f}")
    if math.isfinite(small):
        ax_eps.axhline(small, color="0.5", ls="--", lw=0.8, label=f"small deformation {small:.2f}")
    ax_eps.set_xlim(left=-0.005)
    ax_eps.set_xlabel("interface width ε (R)")
    ax_eps.set_ylabel(r"$\lambda_c$")
    ax_eps.set_title(f"τ = {tau:g}, C_κ = {capillary:g}", fontsize=9)
    ax_eps.legend(fontsize=8)
    paths = []
    for suffix in (".png", ".svg"):
        path = path_stem.parent / (path_stem.name + suffix)  # the stem holds dots (τ = 0.9)
        fig.savefig(path, dpi=110)
        paths.append(path)
    plt.close(fig)
    return paths


def _width_table(rows: list[dict]) -> str:
    lines = ["| τ | C_κ | ε | tank-treading runs: λ (θ°) | λ_c Keller–Skalak form | λ_c line | "
             "λ_c parabola | λ_c | bounds from verdicts | wall time (min) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        est = row["estimate"]
        runs = ", ".join(f"{lam:g} ({math.degrees(theta):.2f})"
                         for lam, theta in zip(est.viscosity_ratios, est.angles, strict=True)) or "–"
        value = (f"{est.value:.2f} ± {_number(est.uncertainty)}" if math.isfinite(est.value)
                 else est.reason)
        lines.append(
            f"| {row['reduced_volume']:g} | {row['capillary_number']:g} | "
            f"{row['interface_width']:g} | {runs} | {_number(est.keller_skalak_form)} | "
            f"{_number(est.linear)} | "
            f"{_number(est.parabola)} | {value} | ({_bound(row['lower_bound'])}, "
            f"{_bound(row['upper_bound'])}] | {row['wall_time'] / 60.0:.0f} |")
    return "\n".join(lines) + "\n"


def _limit_table(limits: list[dict]) -> str:
    lines = ["| τ | C_κ | widths | λ_c(ε → 0) | Keller–Skalak | ratio | "
             "λ_c(ε → 0), 1/(λ_c − 1) linear in ε | ratio | small deformation |",
             "|---|---|---|---|---|---|---|---|---|"]
    for limit in limits:
        tau, fit = limit["reduced_volume"], limit["fit"]
        ks = theory.keller_skalak_prolate_critical_viscosity_ratio(tau)
        value = (f"{fit.value:.2f} ± {_number(limit['error'])}" if math.isfinite(fit.value)
                 else fit.reason)
        ratio = _number(fit.value / ks) if math.isfinite(fit.value) else "–"
        coupling = limit["coupling_threshold"]
        coupling_value = (f"{coupling:.2f} ± {_number(limit['coupling_error'])}"
                          if math.isfinite(coupling) else "–")
        coupling_ratio = _number(coupling / ks) if math.isfinite(coupling) else "–"
        lines.append(
            f"| {tau:g} | {limit['capillary_number']:g} | "
            f"{', '.join(f'{w:g}' for w in limit['widths']) or '–'} | {value} | {ks:.2f} | "
            f"{ratio} | {coupling_value} | {coupling_ratio} | "
            f"{_number(theory.small_deformation_critical_viscosity_ratio(tau))} |")
    return "\n".join(lines) + "\n"


def _runs_table(rows: list[dict]) -> str:
    lines = ["| τ | C_κ | ε | λ | regime | θ (deg) | settled from (τ_κ) | end (τ_κ) | τ measured | "
             "largest \\|τ_meas − τ\\| | wall time (min) | run |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        for _, run in row["runs"].iterrows():
            lines.append(
                f"| {row['reduced_volume']:g} | {row['capillary_number']:g} | "
                f"{row['interface_width']:g} | {run['viscosity_ratio']:g} | "
                f"{run['regime_name'].replace('_', '-')} | "
                f"{_number(math.degrees(run['inclination_angle']))} | "
                f"{_number(run['settled_start_time'], 1)} | {_number(run['end_time'], 1)} | "
                f"{_number(run['final_reduced_volume'], 4)} | "
                f"{_number(run['reduced_volume_deviation'], 4)} | "
                f"{_number(run['wall_time'] / 60.0, 1)} | `{run['run_id']}` |")
    return "\n".join(lines) + "\n"


def write_threshold_report(summaries: dict[str, dict], report_path, figure_directory,
                           title: str, preamble: str = "") -> Path:
    """Write the threshold report for the runs of ``summaries`` whose summary file exists.

    Parameters
    ----------
    summaries : summary path → the run's sweep coordinates, for every shear run of the config.
    report_path : the Markdown file to write (docs/threshold.md).
    figure_directory : where the figures go (one per C_κ, PNG and SVG), linked relative to the
        report.
    title, preamble : the report's heading and the text under it.
    """
    report_path = Path(report_path)
    figure_directory = Path(figure_directory)
    figure_directory.mkdir(parents=True, exist_ok=True)
    present = [path for path in summaries if Path(path).exists()]
    missing = sorted((coords for path, coords in summaries.items() if not Path(path).exists()),
                     key=lambda run: (run["capillary_number"], run["interface_width"],
                                      run["viscosity_ratio"]))
    sections = [f"# {title}\n", preamble.strip() + "\n" if preamble else ""]
    if present:
        rows = threshold_rows(read_summaries(present))
        limits = sharp_interface_thresholds(rows)
        sections += ["## λ_c at each width\n", _width_table(rows),
                     "## The sharp-interface limit\n", _limit_table(limits)]
        for limit in limits:
            members = [row for row in rows
                       if (row["reduced_volume"], row["capillary_number"])
                       == (limit["reduced_volume"], limit["capillary_number"])]
            stem = figure_directory / (f"threshold_tau{limit['reduced_volume']:g}"
                                       f"_Ck{limit['capillary_number']:g}")
            png = plot_threshold(members, limit, stem)[0]
            image = Path(os.path.relpath(png, report_path.parent)).as_posix()
            sections.append(f"![λ_c at τ = {limit['reduced_volume']:g}, C_κ = "
                            f"{limit['capillary_number']:g}]({image})\n")
        sections += ["## Runs\n", _runs_table(rows)]
    else:
        sections.append("No run of the config has finished yet.\n")
    if missing:
        sections += ["## Not yet run\n",
                     f"{len(missing)} run(s) of the config have not finished yet (C_κ, ε, λ): "
                     + ", ".join(f"({run['capillary_number']:g}, {run['interface_width']:g}, "
                                 f"{run['viscosity_ratio']:g})" for run in missing) + ".\n"]
    else:
        sections += ["## Not yet run\n", "Every run of the config has finished.\n"]
    report_path.parent.mkdir(parents=True, exist_ok=True)
    report_path.write_text("\n".join(section for section in sections if section))
    log.info("wrote %s (%d of %d runs)", report_path, len(present), len(summaries))
    return report_path
