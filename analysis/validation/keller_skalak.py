"""The Keller–Skalak model of a run's angle, and the tumbling verdict built on it.

dθ/dt = (γ/2)(−1 + B cos 2θ) (literature notes §3.2) is used as a local model of the measured
θ(t): :func:`fit_keller_skalak_b` fits B to one run, :func:`tumbling_verdict` decides on which side
of the tumbling threshold a run lies (the bisection of ``workflow/scripts/validation_bisect.py``
and case 4 of the report), and :func:`fit_keller_skalak_threshold` fits the Keller–Skalak B(λ) to
the steps of a search. Angles in rad, times τ_κ, shear rate γ = C_κ in code units.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from analysis import theory
from analysis.inclination import inclination_series
from analysis.regimes import classify
from analysis.validation.runs import parameter

__all__ = ["fit_keller_skalak_b", "tumbling_verdict", "fit_keller_skalak_threshold"]


def fit_keller_skalak_b(time, theta, shear_rate: float) -> tuple[float, float]:
    """Fit dθ/dt = (γ/2)(−1 + B cos 2θ) to θ(t) and return (B, rms residual of dθ/dt in rad/τ_κ).

    The Keller–Skalak equation (literature notes §3.2) used as a local model of the measured angle:
    B ≥ 1 means a fixed point (tank-treading at cos 2θ = 1/B), B < 1 none (tumbling). Least
    squares on the central differences of θ; NaN when fewer than 3 finite samples.
    """
    t = np.asarray(time, dtype=float)
    y = np.asarray(theta, dtype=float)
    ok = np.isfinite(t) & np.isfinite(y)
    t, y = t[ok], y[ok]
    if t.size < 3 or shear_rate <= 0:
        return math.nan, math.nan
    rate = np.gradient(y, t)
    lhs = 2.0 * rate / shear_rate + 1.0
    c = np.cos(2.0 * y)
    denominator = float(np.dot(c, c))
    if denominator == 0.0:
        return math.nan, math.nan
    b = float(np.dot(c, lhs) / denominator)
    residual = rate - 0.5 * shear_rate * (-1.0 + b * c)
    return b, float(np.sqrt(np.mean(residual**2)))


def tumbling_verdict(run, decision_fraction: float = 0.5) -> dict:
    """Decide whether a shear run is below the tumbling threshold (tank-treading) or beyond it.

    Order: a failed run is ``failed``; regime ``tumbling`` or ``vacillating_breathing``
    (``analysis.regimes.classify``) or a long axis that crossed the flow direction (θ < 0) is
    ``beyond``; a settled tank-treading run with θ > 0 is ``tank_treading``. A run that has not
    settled is decided provisionally by the Keller–Skalak B fitted to the last
    ``decision_fraction`` of θ(t) (:func:`fit_keller_skalak_b`): B ≥ 1 tank-treading, else beyond.

    Returns a dict: ``side``, ``provisional`` (bool), ``reason``, ``regime``,
    ``inclination_angle`` (rad, settled mean or last value), ``fitted_b``.
    """
    result = classify(run)
    out = {"regime": result.regime, "fitted_b": math.nan, "inclination_angle": math.nan}
    if result.regime == "failed":
        return {**out, "side": "failed", "provisional": True, "reason": result.reason}
    theta = inclination_series(run)
    t = np.asarray(theta["time"].values, dtype=float)
    y = np.asarray(theta.values, dtype=float)
    shear_rate = float(parameter(run, "capillary_number"))
    out["inclination_angle"] = float(y[-1]) if y.size else math.nan
    if result.regime in {"tumbling", "vacillating_breathing"}:
        return {**out, "side": "beyond", "provisional": False,
                "reason": f"regime {result.regime}: {result.reason}"}
    if y.size and np.nanmin(y) < 0.0:
        return {**out, "side": "beyond", "provisional": False,
                "reason": f"the long axis crossed the flow direction (θ = "
                          f"{math.degrees(np.nanmin(y)):.1f}° at its lowest)"}
    if result.regime == "tank_treading" and result.inclination_angle > 0.0:
        out["inclination_angle"] = result.inclination_angle
        return {**out, "side": "tank_treading", "provisional": False,
                "reason": f"settled tank-treading at θ = {math.degrees(result.inclination_angle):.1f}°"}
    start = int(round((1.0 - decision_fraction) * t.size))
    b, residual = fit_keller_skalak_b(t[start:], y[start:], shear_rate)
    out["fitted_b"] = b
    if not math.isfinite(b):
        return {**out, "side": "undetermined", "provisional": True,
                "reason": f"not settled ({result.reason}) and too few samples to fit B"}
    side = "tank_treading" if b >= 1.0 else "beyond"
    return {**out, "side": side, "provisional": True,
            "reason": f"not settled; Keller–Skalak B fitted to the last {decision_fraction:.0%} "
                      f"of θ(t) is {b:.3f} ({'≥' if b >= 1 else '<'} 1)"}


def fit_keller_skalak_threshold(viscosity_ratios, fitted_b) -> dict:
    """Fit the Keller–Skalak dependence B(λ) = r + (1 − r²)/(r[1 + f2(λ − 1)]) to measured B.

    ``fitted_b`` are the B of :func:`fit_keller_skalak_b` for runs at ``viscosity_ratios``; the
    two shape constants r ∈ (0, 1) and f2 > 0 (literature notes §3.2) are fitted by least squares,
    and the threshold is where B = 1: λ_c = 1 + 1/(r f2). A secondary estimate beside the
    bisection bracket: it assumes the vesicle's shape does not change with λ. Returns
    ``estimate``, ``r``, ``f2`` and ``points`` (NaN where fewer than two finite B).
    """
    lam = np.asarray(viscosity_ratios, dtype=float)
    b = np.asarray(fitted_b, dtype=float)
    good = np.isfinite(lam) & np.isfinite(b)
    out = {"estimate": math.nan, "r": math.nan, "f2": math.nan, "points": int(good.sum())}
    if good.sum() < 2:
        return out
    lam, b = lam[good], b[good]

    def residual(x):
        r, f2 = x
        return theory.keller_skalak_b_of(r, f2, lam) - b

    fit = least_squares(residual, x0=[0.5, 0.4], bounds=([1e-3, 1e-6], [0.999, 100.0]))
    r, f2 = (float(v) for v in fit.x)
    out.update(r=r, f2=f2, estimate=1.0 + 1.0 / (r * f2))
    return out
