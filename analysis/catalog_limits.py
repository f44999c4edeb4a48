"""The sharp-interface limit of the equilibrium catalog: E_b/(8πκ) and τ_meas extrapolated to
ε → 0 for every branch start and nominal reduced volume that was relaxed at two or more widths.

For each (branch, τ) of a catalog frame (:mod:`analysis.catalog`; ``branch`` is the run's initial
shape, a ``discocyte`` start on the oblate branch) the energies at the widths ε are fitted by
:func:`analysis.extrapolation.fit_sharp_interface_limit` under two laws, E₀ + b ε² (the same fit
in the variable ε²) and E₀ + a ε (its degree chosen there). The limit is the ε² law's: the
energy of a symmetric (tanh) profile has no O(ε) term at c0 = 0, the grid spacing scales with ε
(ε/h fixed) and the stencils are of second order or higher (the sphere converges with order ≈ 3
in h, docs/validation.md); of the catalog's thirteen (branch, τ) with three or four widths in
the asymptotic range, the ε² limits all lie within 0.6 % of the exact energies, while the line's
intercepts fall 0.5–3.9 % below them (docs/catalog.md, "The asymptotic range").
``law_spread``, the difference between the two E₀, is what that choice is worth and is reported
as the systematic error of the limit. τ_meas of the φ = 0 surface is extrapolated linearly in ε.
Only the widths of the asymptotic range enter the fits, the finest ones over which E changes
with ε² at one rate (:func:`asymptotic_widths`); the coarser ones are listed in
``excluded_widths``.
The limit is compared with the exact axisymmetric energy of its reference branch
(:func:`analysis.reference.reference_reduced_energy`) twice: at the nominal τ and at the
extrapolated τ_meas, since a run whose φ = 0 surface drifted is a point at another τ of the same
curve. Energies are E_b/(8πκ), τ dimensionless; ``deviation_*`` are relative,
(ours − reference)/reference.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from analysis.extrapolation import fit_sharp_interface_limit
from analysis.reference import reference_branch, reference_reduced_energy

__all__ = ["FIT_LAWS", "LIMIT_COLUMNS", "RATE_AGREEMENT", "asymptotic_widths", "relaxed_on_branch",
           "sharp_interface_limits"]

#: The largest factor by which a coarser pair's rate ΔE/Δ(ε²) may differ from the finest pair's
#: inside the asymptotic range (:func:`asymptotic_widths`). In the range the next term of the
#: expansion, c ε⁴, changes the rate by c Δ(ε²), small beside b; a factor of 2 is a next term as
#: large as the leading one. Tested by prediction: from the widths 0.075–0.15 that the rule keeps,
#: the ε² law predicts E at ε = 0.05 within 0.007 (0.4 %) on every four-width series of the
#: prolate and convex oblate branches (docs/catalog.md, "The asymptotic range").
RATE_AGREEMENT = 2.0

#: The laws of :func:`sharp_interface_limits`.
FIT_LAWS = ("quadratic", "linear", "best")

#: Columns of :func:`sharp_interface_limits`, one row per (branch, reduced_volume).
LIMIT_COLUMNS = [
    "branch", "reference_branch", "reduced_volume", "widths", "excluded_widths", "energies",
    "measured_reduced_volumes",
    "sharp_energy", "sharp_energy_error", "fit_law", "law_spread", "sharp_energy_linear",
    "sharp_energy_quadratic", "sharp_reduced_volume",
    "reference_at_nominal", "deviation_at_nominal", "reference_at_measured",
    "deviation_at_measured", "fit_reason",
]


def relaxed_on_branch(frame: pd.DataFrame) -> pd.DataFrame:
    """The rows of a catalog frame that hold a point of their branch: a finite energy and τ_meas
    (not failed) and a closed vesicle (not ``pinched``, :mod:`analysis.shape_classes`: a
    stomatocyte whose neck closed holds the energy of two nested spheres, not of its branch)."""
    keep = (np.isfinite(frame["reduced_bending_energy"].to_numpy(dtype=float))
            & np.isfinite(frame["final_reduced_volume"].to_numpy(dtype=float)))
    if "shape_class" in frame:
        keep &= (frame["shape_class"].astype(str) != "pinched").to_numpy()
    return frame[keep]


def asymptotic_widths(widths, energies) -> int:
    """How many of the finest widths (``widths`` ascending, with their ``energies``) lie in the
    asymptotic range of the ε² law, the range over which E changes with ε² at one rate.

    The rate of each pair of neighbouring widths, s = ΔE/Δ(ε²), is compared with the finest
    pair's, s₁ (Roache's asymptotic-range check of a grid-convergence study, in the variable
    ε²: the ε² law holds where s is constant). Going to coarser widths, the range ends

    * at a pair whose rate has the other sign, an energy that turns back (the discocytes at
      ε = 0.15, whose thin centre is only 2–3 ε thick, lie below those at 0.1 and above the
      limit: docs/catalog.md); a fit through it extrapolates the wrong trend;
    * at a pair whose rate differs from s₁ by more than :data:`RATE_AGREEMENT`: the prolate
      dumbbells at τ ≤ 0.65 and the convex oblates at ε = 0.15, where the energy falls 2–12
      times more slowly than between the finer widths, and the discocytes at τ = 0.55 and 0.7,
      whose energy falls twice as fast between 0.075 and 0.05 as between 0.1 and 0.075.

    Returns at least two (all the widths, if fewer): with two the limit has no error estimate."""
    widths = np.asarray(widths, dtype=float)
    rates = np.diff(np.asarray(energies, dtype=float)) / np.diff(widths**2)
    kept = 2
    while kept < len(widths):
        ratio = rates[kept - 1] / rates[0] if rates[0] != 0.0 else -1.0
        if not 1.0 / RATE_AGREEMENT <= ratio <= RATE_AGREEMENT:  # a sign change included
            break
        kept += 1
    return min(kept, len(widths))


def _joined(values) -> str:
    return ", ".join(f"{float(v):.6g}" for v in values)


def _reference(tau: float, branch: str | None) -> float:
    if branch is None or not math.isfinite(tau):
        return math.nan
    value = float(reference_reduced_energy(tau, branch))
    return value if math.isfinite(value) else math.nan


def sharp_interface_limits(frame: pd.DataFrame, law: str = "quadratic") -> pd.DataFrame:
    """Return the ε → 0 limits of a catalog frame, one row per (branch, nominal τ) with at least
    two distinct widths whose run holds a point of its branch (:func:`relaxed_on_branch`;
    columns :data:`LIMIT_COLUMNS`; ``widths``, ``energies`` and ``measured_reduced_volumes``
    list the fitted points, finest width first; ``sharp_energy_error`` is the chosen law's 1-σ
    error, NaN without a degree of freedom; references outside the tabulated range of a branch
    are NaN).

    ``law`` (:data:`FIT_LAWS`): ``quadratic`` (the default) takes E₀ + bε², the law of a
    symmetric profile at c0 = 0 (module docstring), ``linear`` E₀ + aε, ``best`` the one with the
    smaller residual (a tie, as with two widths, goes to the line). ``law_spread`` is always the
    difference between the two.

    A (branch, τ) relaxed at several widths but failed at all but one gives no row: one width has
    no limit."""
    if law not in FIT_LAWS:
        raise ValueError(f"law = {law!r}: must be one of {', '.join(FIT_LAWS)}")
    needed = ("branch", "reduced_volume", "interface_width", "final_reduced_volume",
              "reduced_bending_energy")
    ok = relaxed_on_branch(frame)
    rows = []
    for (branch, tau), same in ok[list(needed)].groupby(["branch", "reduced_volume"]):
        if same["interface_width"].nunique() < 2:
            continue
        same = same.sort_values("interface_width")
        kept = asymptotic_widths(same["interface_width"].to_numpy(dtype=float),
                                 same["reduced_bending_energy"].to_numpy(dtype=float))
        excluded = same.iloc[kept:]
        same = same.iloc[:kept]
        widths = same["interface_width"].to_numpy(dtype=float)
        energies = same["reduced_bending_energy"].to_numpy(dtype=float)
        fits = {"linear": fit_sharp_interface_limit(widths, energies),
                "quadratic": fit_sharp_interface_limit(widths**2, energies, degree=1)}
        chosen = law
        if law == "best":
            tie = 1e-9 * float(np.max(np.abs(energies)))  # both exact, as with two widths
            chosen = ("quadratic" if fits["quadratic"].residual < fits["linear"].residual - tie
                      else "linear")
        energy = fits[chosen]
        measured = fit_sharp_interface_limit(same["interface_width"], same["final_reduced_volume"])
        reference = reference_branch(str(branch))
        at_nominal = _reference(float(tau), reference)
        at_measured = _reference(measured.value, reference)
        rows.append({
            "branch": str(branch), "reference_branch": reference or "",
            "reduced_volume": float(tau),
            "widths": _joined(same["interface_width"]),
            "excluded_widths": _joined(excluded["interface_width"]),
            "energies": _joined(same["reduced_bending_energy"]),
            "measured_reduced_volumes": _joined(same["final_reduced_volume"]),
            "sharp_energy": energy.value, "sharp_energy_error": energy.error,
            "fit_law": ("E0 + b eps^2" if chosen == "quadratic" else "E0 + a eps"
                        if energy.degree == 1 else f"degree {energy.degree} in eps"),
            "law_spread": abs(fits["linear"].value - fits["quadratic"].value),
            "sharp_energy_linear": fits["linear"].value,
            "sharp_energy_quadratic": fits["quadratic"].value,
            "sharp_reduced_volume": measured.value,
            "reference_at_nominal": at_nominal,
            "deviation_at_nominal": energy.value / at_nominal - 1.0,
            "reference_at_measured": at_measured,
            "deviation_at_measured": energy.value / at_measured - 1.0,
            "fit_reason": energy.reason,
        })
    return pd.DataFrame(rows, columns=LIMIT_COLUMNS)
