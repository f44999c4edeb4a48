"""The tumbling threshold λ_c from settled tank-treading angles, and its sharp-interface limit.

Near the threshold the steady inclination closes continuously. In Keller & Skalak's theory
(docs/references.md) cos 2θ = 1/B with B(λ) = r + (1 − r²)/(r[1 + f2(λ − 1)]), r and f2 the
shape constants, and λ_c = 1 + 1/(r f2) where B = 1; near λ_c, θ² ≈ (1 − 1/B)/2 ∝ (λ_c − λ).
The threshold of one width is therefore found from tank-treading runs below it, each with a
settled angle (a verdict, not a fit to an unsettled θ(t)), in three ways:

- ``keller_skalak_form``: B = 1/cos 2θ of every run fitted by B(λ) above (r and f2 free, as in
  :func:`analysis.validation.keller_skalak.fit_keller_skalak_threshold`), λ_c = 1 + 1/(r f2);
- ``linear``: the root of the line θ²(λ) through the two largest viscosity ratios;
- ``parabola``: the root beyond them of the parabola through the three largest, which carries the
  curvature of θ²(λ) (θ² is convex in λ for these shapes, so the line lies below the parabola).

The estimate is the Keller–Skalak form, exact for a vesicle that moves like a rigid ellipsoid of
fixed shape however far the runs are from λ_c; its uncertainty is the largest distance to the
other two roots (the near-threshold forms, which assume nothing about the shape), combined in
quadrature with the propagated spread of the settled angles.

The bounds that the runs prove without any extrapolation are reported beside it: the largest λ
that tank-treads at a positive angle (λ_c is above it) and the smallest λ that tumbles, swings or
settles at θ ≤ 0 (λ_c is at most it).

λ_c(ε) of three widths is then extrapolated to ε → 0 by :func:`analysis.extrapolation.
fit_sharp_interface_limit` (a line in ε), weighted by the per-width uncertainties. A second limit
takes the coupling g = 1/(λ_c − 1) = r f2 as the line in ε instead (``coupling_threshold``): the
width weakens the viscosity contrast's hold on the rotation, f2(ε) = f2(0)(1 − αε + …), so both
variables are linear in ε to first order and differ in the second. Where λ_c(ε) lies far from its
limit (at ε = 0.1 the threshold is still 40 % above Keller–Skalak's) the two limits differ by
more than either fit's error, and that difference is the extrapolation's systematic error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.extrapolation import ExtrapolationResult, fit_sharp_interface_limit
from analysis.validation.keller_skalak import fit_keller_skalak_threshold
from analysis.variables import REGIMES

__all__ = [
    "ThresholdEstimate",
    "threshold_from_angles",
    "threshold_rows",
    "sharp_interface_thresholds",
]

#: Regimes that place a run at or beyond the threshold.
_BEYOND = ("tumbling", "vacillating_breathing")


@dataclass(frozen=True)
class ThresholdEstimate:
    """λ_c of one (τ, C_κ, ε) from its tank-treading angles.

    Attributes
    ----------
    value : the estimate (the Keller–Skalak form), NaN when fewer than two usable runs.
    uncertainty : error of ``value``: the largest distance to the linear and parabolic roots ⊕
        the propagated θ spread (NaN when neither root exists).
    keller_skalak_form, linear, parabola : the three roots (NaN where undetermined).
    viscosity_ratios, angles : the runs used (λ ascending; θ in rad).
    reason : empty when ``value`` is finite, else why not.
    """

    value: float
    uncertainty: float
    keller_skalak_form: float
    linear: float
    parabola: float
    viscosity_ratios: tuple[float, ...]
    angles: tuple[float, ...]
    reason: str = ""


def _linear_root(lam, theta_sq) -> float:
    """Root of the line through the last two points of θ²(λ); NaN unless it falls with λ."""
    slope = (theta_sq[-1] - theta_sq[-2]) / (lam[-1] - lam[-2])
    if not slope < 0.0:
        return math.nan
    return float(lam[-1] - theta_sq[-1] / slope)


def _parabola_root(lam, theta_sq) -> float:
    """The smallest root above the largest λ of the parabola through the last three points."""
    coefficients = np.polyfit(lam[-3:], theta_sq[-3:], 2)
    roots = np.roots(coefficients)
    beyond = [float(r.real) for r in roots if abs(r.imag) < 1e-12 and r.real > lam[-1]]
    return min(beyond) if beyond else math.nan


def _keller_skalak_root(lam, theta) -> float:
    """λ_c of the Keller–Skalak form B(λ) fitted to B = 1/cos 2θ (module docstring)."""
    return float(fit_keller_skalak_threshold(lam, 1.0 / np.cos(2.0 * theta))["estimate"])


def threshold_from_angles(viscosity_ratios, angles, angle_errors=None) -> ThresholdEstimate:
    """Estimate λ_c from tank-treading angles below it (module docstring).

    Parameters
    ----------
    viscosity_ratios : λ of each tank-treading run (any order, distinct).
    angles : its settled inclination θ (rad), in (0, π/4).
    angle_errors : optional spread of each θ (rad), propagated into the uncertainty.

    Returns
    -------
    ThresholdEstimate; ``reason`` says why ``value`` is NaN (too few runs, θ not falling).
    """
    lam = np.asarray(viscosity_ratios, dtype=float)
    theta = np.asarray(angles, dtype=float)
    if lam.shape != theta.shape:
        raise ValueError(f"viscosity_ratios and angles: shapes differ ({lam.shape} vs {theta.shape})")
    spread = (np.zeros_like(theta) if angle_errors is None
              else np.nan_to_num(np.asarray(angle_errors, dtype=float)))
    order = np.argsort(lam)
    lam, theta, spread = lam[order], theta[order], spread[order]
    if np.unique(lam).size != lam.size:
        raise ValueError(f"viscosity_ratios = {lam.tolist()}: each λ at most once per width")
    used = (tuple(lam.tolist()), tuple(theta.tolist()))
    nothing = (math.nan,) * 5
    if lam.size < 2:
        return ThresholdEstimate(*nothing, *used,
                                 reason=f"{lam.size} tank-treading run(s) at θ > 0; need 2")
    linear = _linear_root(lam, theta**2)
    if not math.isfinite(linear):
        return ThresholdEstimate(*nothing, *used,
                                 reason="θ does not fall between the two largest λ")
    parabola = _parabola_root(lam, theta**2) if lam.size >= 3 else math.nan
    value = _keller_skalak_root(lam, theta)
    # Propagated spread of the angles: the estimate moved by each θ at its spread.
    propagated = 0.0
    for i in range(lam.size):
        shifted = theta.copy()
        shifted[i] += spread[i]
        moved = _keller_skalak_root(lam, shifted) if spread[i] > 0 else value
        if math.isfinite(moved):
            propagated += (moved - value) ** 2
    distances = [abs(root - value) for root in (linear, parabola) if math.isfinite(root)]
    uncertainty = math.hypot(max(distances), math.sqrt(propagated)) if distances else math.nan
    return ThresholdEstimate(value, uncertainty, value, linear, parabola, *used)


def threshold_rows(table) -> list[dict]:
    """λ_c of every (τ, C_κ, ε) of a summary table (:func:`analysis.summary_table.read_summaries`).

    Tank-treading runs at θ > 0 enter the estimate; the others set the bounds.

    Returns
    -------
    One dict per (reduced_volume, capillary_number, interface_width), sorted: the axes, the
    :class:`ThresholdEstimate` under ``estimate``, ``lower_bound`` (largest λ tank-treading at
    θ > 0), ``upper_bound`` (smallest λ tumbling, swinging or settled at θ ≤ 0; NaN if none),
    ``wall_time`` (s, all runs of the group) and ``runs`` (the group's rows).
    """
    rows = []
    keys = ["reduced_volume", "capillary_number", "interface_width"]
    for key, group in table.groupby(keys, sort=True):
        group = group.sort_values("viscosity_ratio")
        names = [REGIMES[int(code)] for code in group["regime"]]
        treading = [(name == "tank_treading" and float(theta) > 0.0)
                    for name, theta in zip(names, group["inclination_angle"], strict=True)]
        beyond = [(name in _BEYOND or (name == "tank_treading" and float(theta) <= 0.0))
                  for name, theta in zip(names, group["inclination_angle"], strict=True)]
        tt = group[treading]
        estimate = threshold_from_angles(tt["viscosity_ratio"], tt["inclination_angle"],
                                         tt["inclination_angle_std"])
        lam_beyond = group["viscosity_ratio"][beyond]
        rows.append({
            **dict(zip(keys, (float(k) for k in key), strict=True)),
            "estimate": estimate,
            "lower_bound": float(tt["viscosity_ratio"].max()) if len(tt) else math.nan,
            "upper_bound": float(lam_beyond.min()) if len(lam_beyond) else math.nan,
            "wall_time": float(np.nansum(group["wall_time"])),
            "runs": group.assign(regime_name=names),
        })
    return rows


def sharp_interface_thresholds(rows: list[dict]) -> list[dict]:
    """λ_c(ε → 0) of each (τ, C_κ) from the per-width estimates of :func:`threshold_rows`.

    The fit is a line in ε weighted by the per-width uncertainties; its error is the larger of the
    propagated one and the one from the residuals (the data may scatter more than the estimates'
    uncertainties say).

    Returns
    -------
    One dict per (reduced_volume, capillary_number): the axes, ``widths`` and ``thresholds`` (the
    finite per-width estimates), ``fit`` (:class:`~analysis.extrapolation.ExtrapolationResult`)
    and ``error`` (the error bar of λ_c(0) described above); ``coupling_threshold`` and
    ``coupling_error``, the limit with the coupling 1/(λ_c − 1) linear in ε instead (module
    docstring).
    """
    groups: dict[tuple[float, float], list[dict]] = {}
    for row in rows:
        groups.setdefault((row["reduced_volume"], row["capillary_number"]), []).append(row)
    limits = []
    for (tau, capillary), members in sorted(groups.items()):
        usable = [m for m in members if math.isfinite(m["estimate"].value)]
        widths = [m["interface_width"] for m in usable]
        values = [m["estimate"].value for m in usable]
        errors = [m["estimate"].uncertainty for m in usable]
        weighted = all(math.isfinite(e) and e > 0 for e in errors) and len(errors) > 0
        fit, error = _line_limit(widths, values, errors if weighted else None)
        coupling, coupling_error = _coupling_limit(widths, values, errors if weighted else None)
        limits.append({"reduced_volume": tau, "capillary_number": capillary,
                       "widths": widths, "thresholds": values, "fit": fit, "error": error,
                       "coupling_threshold": coupling, "coupling_error": coupling_error})
    return limits


def _line_limit(widths, values, errors=None) -> tuple[ExtrapolationResult, float]:
    """The line in ε through ``values`` (weighted by ``errors`` if given) and the error of its
    value at ε = 0: the larger of the propagated one and the one from the unweighted residuals."""
    fit = fit_sharp_interface_limit(widths, values, degree=1, errors=errors)
    unweighted = fit_sharp_interface_limit(widths, values, degree=1)
    finite = [e for e in (fit.error, unweighted.error) if math.isfinite(e)]
    return fit, (max(finite) if finite else math.nan)


def _coupling_limit(widths, thresholds, errors=None) -> tuple[float, float]:
    """λ_c(ε → 0) = 1 + 1/g(0) from the line g(ε) = 1/(λ_c(ε) − 1) (module docstring),
    weighted by δg = δλ_c/(λ_c − 1)² where ``errors`` are given, and its error propagated from
    g(0)'s (the larger of the weighted and the residual-based one). NaN with fewer than two widths
    or a λ_c ≤ 1."""
    thresholds = np.asarray(thresholds, dtype=float)
    if thresholds.size < 2 or np.any(thresholds <= 1.0):
        return math.nan, math.nan
    coupling = 1.0 / (thresholds - 1.0)
    coupling_errors = (None if errors is None
                       else np.asarray(errors, dtype=float) / (thresholds - 1.0) ** 2)
    fit, error = _line_limit(widths, coupling, coupling_errors)
    if not math.isfinite(fit.value) or fit.value <= 0.0:
        return math.nan, math.nan
    return 1.0 + 1.0 / fit.value, error / fit.value**2
