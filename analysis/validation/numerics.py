"""Small numerical helpers shared by the validation cases: relative errors, ε → 0 fits, trends.

Units are those of the values passed in; the functions only add the conventions the report uses
(NaN for "not defined", None for "not decidable").
"""

from __future__ import annotations

import math

import numpy as np

from analysis.extrapolation import fit_sharp_interface_limit

__all__ = ["finite", "relative", "extrapolate", "total", "late_slope", "falls"]


def finite(values) -> np.ndarray:
    """Return the finite values of an array-like, flattened, as floats."""
    v = np.asarray(values, dtype=float).ravel()
    return v[np.isfinite(v)]


def relative(value: float, reference: float) -> float:
    """Return (value − reference) / reference; NaN when either is not finite or reference is 0."""
    if not (math.isfinite(value) and math.isfinite(reference)) or reference == 0:
        return math.nan
    return (value - reference) / reference


def extrapolate(eps, values) -> dict:
    """Return the ε → 0 limit of ``values`` measured at widths ``eps`` (R): a linear fit in ε.

    ``value`` and ``error`` (in the units of ``values``) and ``note`` (why not, or the fit's
    remark); NaN value with fewer than two distinct finite widths.
    """
    eps = np.asarray(eps, dtype=float)
    values = np.asarray(values, dtype=float)
    ok = np.isfinite(eps) & np.isfinite(values)
    if np.unique(eps[ok]).size < 2:
        return {"value": math.nan, "error": math.nan, "note": "one width: no ε → 0 limit"}
    fit = fit_sharp_interface_limit(eps[ok], values[ok], degree=1)
    return {"value": fit.value, "error": fit.error, "note": fit.reason}


def total(values) -> float:
    """Sum of the finite values (NaN when none)."""
    finite_values = [v for v in values if math.isfinite(v)]
    return float(sum(finite_values)) if finite_values else math.nan


def late_slope(time, values, split: float = 0.5) -> float:
    """Least-squares slope of ``values`` after ``split`` × the run's duration (units per τ_κ);
    NaN with fewer than three finite samples there."""
    time, values = np.asarray(time, dtype=float), np.asarray(values, dtype=float)
    good = np.isfinite(time) & np.isfinite(values)
    t, v = time[good], values[good]
    if t.size < 3:
        return math.nan
    late = t >= t[0] + split * (t[-1] - t[0])
    if late.sum() < 3:
        return math.nan
    return float(np.polyfit(t[late], v[late], 1)[0])


def falls(values) -> bool | None:
    """Whether values (ordered from the widest to the narrowest ε) fall; None if undecidable."""
    if len(values) < 2 or not all(math.isfinite(v) for v in values):
        return None
    return all(a > b for a, b in zip(values, values[1:], strict=False))
