"""Where two branches of the equilibrium catalog exchange the ground state: the crossings of their
relaxed energies in the reduced volume.

The catalog (:mod:`analysis.catalog`) holds one row per relaxed run: its branch (the initial
shape, with the ``discocyte`` start on the oblate branch, :func:`analysis.reference.reference_branch`),
its measured reduced volume τ of the φ = 0 surface and its E_b/(8πκ). For each pair of adjacent
branches in :data:`BRANCH_PAIRS` and each interface width ε (and ε → 0 through the nominal τ of
each branch relaxed at two or more widths, :func:`analysis.extrapolation.fit_sharp_interface_limit`
on the energy and on τ_meas at each, :func:`analysis.catalog_limits.sharp_interface_limits`; a τ
relaxed at one width only is no point of the branch's ε → 0 curve), the energy difference

    ΔE(τ) = E_first(τ) − E_second(τ)

on the overlap of the two branches' τ ranges is interpolated from each branch's points and its
sign changes are the crossings τ*. The crossing is the root of the monotone cubic (PCHIP)
interpolants; its uncertainty is the larger of two estimates added in quadrature: the interpolation
error |τ*_PCHIP − τ*_linear| and the energies' errors, √(δE_first² + δE_second²)/|dΔE/dτ| (ε → 0
fits only; 0 at a single width). A limit through two widths has no error estimate: it adds
nothing to the second term, and ``unquantified_limits`` counts such limits among the points
that bracket the crossing on either branch. Seifert, Berndl & Lipowsky (Phys. Rev. A 44, 1182 (1991)) find
the prolate/oblate crossing at τ = 0.652 and the oblate/stomatocyte one at 0.591
(:data:`PUBLISHED_CROSSINGS`).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.interpolate import PchipInterpolator

from analysis.catalog_limits import relaxed_on_branch, sharp_interface_limits
from analysis.reference import reference_branch

__all__ = ["BRANCH_PAIRS", "PUBLISHED_CROSSINGS", "SHARP_LIMIT", "branch_energies",
           "find_crossings", "catalog_crossings", "unquantified_near"]

#: Pairs of branches whose energy crossings are sought (first, second).
BRANCH_PAIRS = (("prolate", "oblate"), ("oblate", "stomatocyte"))
#: τ of the published crossings (Seifert, Berndl & Lipowsky 1991), by pair.
PUBLISHED_CROSSINGS = {("prolate", "oblate"): 0.652, ("oblate", "stomatocyte"): 0.591}
#: The ``interface_width`` label of crossings from the ε → 0 energies.
SHARP_LIMIT = 0.0

_COLUMNS = ["first", "second", "interface_width", "reduced_volume", "uncertainty",
            "unquantified_limits", "published", "points_first", "points_second"]


def _branch_of(initial_shape: str) -> str:
    return reference_branch(initial_shape) or str(initial_shape)


def branch_energies(frame: pd.DataFrame) -> dict:
    """Return {(branch, ε): (τ, E, δE)} from a catalog frame (sorted by τ), for every width, and
    for ε = :data:`SHARP_LIMIT` the ε → 0 values of the nominal τ with ≥ 2 widths (where the
    branch has two such τ or more; δE NaN for a limit through two widths).

    Rows that hold no point of their branch (failed or pinched runs,
    :func:`analysis.catalog_limits.relaxed_on_branch`) are left out."""
    ok = relaxed_on_branch(frame).copy()
    ok["reference_branch"] = [_branch_of(b) for b in ok["branch"]]
    limits = sharp_interface_limits(ok)
    limits["reference_branch"] = [_branch_of(b) for b in limits["branch"]]
    out = {}
    for branch, group in ok.groupby("reference_branch"):
        for eps, same in group.groupby("interface_width"):
            order = np.argsort(same["final_reduced_volume"].to_numpy(dtype=float))
            out[(branch, float(eps))] = (
                same["final_reduced_volume"].to_numpy(dtype=float)[order],
                same["reduced_bending_energy"].to_numpy(dtype=float)[order],
                np.zeros(order.size))
        # one point per nominal τ: where two starts of a branch share a τ, the lower energy
        fits = (limits[limits["reference_branch"] == branch].sort_values("sharp_energy")
                .drop_duplicates("reduced_volume"))
        limit = [(volume, energy, error)
                 for volume, energy, error in zip(fits["sharp_reduced_volume"],
                                                  fits["sharp_energy"],
                                                  fits["sharp_energy_error"], strict=True)]
        if len(limit) >= 2 and all(math.isfinite(v) and math.isfinite(e) for v, e, _ in limit):
            tau, energy, error = (np.asarray(c, dtype=float) for c in zip(*sorted(limit),
                                                                          strict=True))
            out[(branch, SHARP_LIMIT)] = (tau, energy, error)
    return out


def _roots(x, y):
    """Roots of the piecewise-linear y(x) (sign changes between samples)."""
    roots = []
    for i in range(len(x) - 1):
        if y[i] == 0.0:
            roots.append(x[i])
        elif y[i] * y[i + 1] < 0.0:
            roots.append(x[i] - y[i] * (x[i + 1] - x[i]) / (y[i + 1] - y[i]))
    return roots


def _bracketing(tau: np.ndarray, root: float) -> slice:
    """The points of τ (increasing) on either side of ``root``."""
    right = int(np.searchsorted(tau, root))
    return slice(max(right - 1, 0), min(right + 1, tau.size))


def unquantified_near(first, second, root: float) -> int:
    """How many of the points that bracket ``root`` on the two branches (each (τ, E, δE)) have
    no error estimate (δE NaN: an ε → 0 limit through two widths)."""
    return sum(int(np.count_nonzero(~np.isfinite(branch[2][_bracketing(branch[0], root)])))
               for branch in (first, second))


def find_crossings(first, second) -> list[tuple[float, float]]:
    """Return [(τ*, uncertainty)] where the energies of two branches, each (τ, E, δE) with τ
    increasing (:func:`branch_energies`), cross on the overlap of their τ ranges; a NaN δE (no
    error estimate) adds nothing to the uncertainty (:func:`unquantified_near` counts them)."""
    (t1, e1, d1), (t2, e2, d2) = first, second
    d1, d2 = np.nan_to_num(d1, nan=0.0), np.nan_to_num(d2, nan=0.0)
    if t1.size < 2 or t2.size < 2:
        return []
    low, high = max(t1[0], t2[0]), min(t1[-1], t2[-1])
    if not high > low:
        return []
    nodes = np.unique(np.concatenate([t1, t2]))
    nodes = nodes[(nodes >= low) & (nodes <= high)]
    linear = np.interp(nodes, t1, e1) - np.interp(nodes, t2, e2)
    smooth1, smooth2 = PchipInterpolator(t1, e1), PchipInterpolator(t2, e2)
    fine = np.linspace(low, high, 4001)
    smooth = smooth1(fine) - smooth2(fine)
    linear_roots = _roots(nodes, linear)
    crossings = []
    for root in _roots(fine, smooth):
        interpolation = min((abs(root - r) for r in linear_roots), default=math.nan)
        slope = float(smooth1.derivative()(root) - smooth2.derivative()(root))
        energy_error = math.hypot(float(np.interp(root, t1, d1)), float(np.interp(root, t2, d2)))
        from_energy = energy_error / abs(slope) if slope != 0.0 else math.inf
        uncertainty = math.hypot(interpolation if math.isfinite(interpolation) else 0.0,
                                 from_energy)
        crossings.append((float(root), float(uncertainty)))
    return crossings


def catalog_crossings(frame: pd.DataFrame) -> pd.DataFrame:
    """Return the crossings of every pair of :data:`BRANCH_PAIRS` at every width the two branches
    share (and ε → 0, ``interface_width`` = 0), one row each (columns: first, second,
    interface_width, reduced_volume, uncertainty, unquantified_limits, published, points_first,
    points_second)."""
    energies = branch_energies(frame)
    rows = []
    for first, second in BRANCH_PAIRS:
        widths = sorted({eps for branch, eps in energies if branch == first}
                        & {eps for branch, eps in energies if branch == second})
        for eps in widths:
            a, b = energies[(first, eps)], energies[(second, eps)]
            for tau, uncertainty in find_crossings(a, b):
                rows.append({"first": first, "second": second, "interface_width": eps,
                             "reduced_volume": tau, "uncertainty": uncertainty,
                             "unquantified_limits": unquantified_near(a, b, tau),
                             "published": PUBLISHED_CROSSINGS[(first, second)],
                             "points_first": a[0].size, "points_second": b[0].size})
    return pd.DataFrame(rows, columns=_COLUMNS)
