"""Crossings of the catalog's branches (analysis.branch_crossings)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.branch_crossings import PUBLISHED_CROSSINGS, catalog_crossings, find_crossings
from analysis.reference import reference_reduced_energy


def _frame(rows):
    return pd.DataFrame(rows, columns=["branch", "reduced_volume", "interface_width",
                                       "final_reduced_volume", "reduced_bending_energy"])


def _branch_rows(branch, taus, eps, energy, shift=0.0):
    return [(branch, t, eps, t + shift, float(energy(t + shift))) for t in taus]


def test_the_reference_curves_cross_where_the_literature_says():
    """Relaxed energies on the exact prolate and oblate curves, sampled every 0.05 in τ (the
    oblate ones from discocyte starts), cross at τ = 0.652 (Seifert, Berndl & Lipowsky 1991)."""
    taus = [0.6, 0.65, 0.7, 0.75, 0.8]
    rows = (_branch_rows("prolate", taus, 0.1, lambda t: reference_reduced_energy(t, "prolate"))
            + _branch_rows("discocyte", taus, 0.1,
                           lambda t: reference_reduced_energy(t, "oblate")))
    found = catalog_crossings(_frame(rows))
    assert len(found) == 1
    row = found.iloc[0]
    assert (row["first"], row["second"]) == ("prolate", "oblate")
    assert row["reduced_volume"] == pytest.approx(PUBLISHED_CROSSINGS[("prolate", "oblate")],
                                                  abs=0.003)
    assert 0.0 < row["uncertainty"] < 0.01


def test_a_crossing_is_found_at_every_width_and_in_the_sharp_limit():
    """Two straight branches crossing at τ = 0.6 in the sharp limit, their energies shifted
    by 2 ε² and 4 ε²: the crossing moves with ε, and the ε → 0 fit of each point (the ε² law,
    analysis.catalog_limits) puts it back at 0.6."""
    def oblate(t, eps):
        return 2.0 - 1.0 * (t - 0.6) + 2.0 * eps**2

    def stomatocyte(t, eps):
        return 2.0 - 2.0 * (t - 0.6) + 4.0 * eps**2

    taus = [0.5, 0.55, 0.6, 0.65]
    rows = []
    for eps in (0.1, 0.05):
        rows += _branch_rows("oblate", taus, eps, lambda t, e=eps: oblate(t, e))
        rows += _branch_rows("stomatocyte", taus, eps, lambda t, e=eps: stomatocyte(t, e))
    found = catalog_crossings(_frame(rows)).set_index("interface_width")
    assert set(found.index) == {0.0, 0.05, 0.1}
    # ΔE = (t − 0.6) − 2 ε² vanishes at t = 0.6 + 2 ε²
    assert found.loc[0.1, "reduced_volume"] == pytest.approx(0.62, abs=1e-6)
    assert found.loc[0.05, "reduced_volume"] == pytest.approx(0.605, abs=1e-6)
    assert found.loc[0.0, "reduced_volume"] == pytest.approx(0.6, abs=1e-3)
    assert (found["published"] == 0.591).all()
    # two widths: the limits have no error estimate, and the crossing says how many are beside it
    assert found.loc[0.0, "unquantified_limits"] == 4
    assert (found.loc[[0.05, 0.1], "unquantified_limits"] == 0).all()


def test_a_reduced_volume_relaxed_at_one_width_leaves_the_sharp_limit_to_the_others():
    """A stomatocyte at τ = 0.45 relaxed at ε = 0.05 only (its wider run pinched, say) is no
    point of the ε → 0 branch, which the other τ still make: the crossing at 0.6 stays."""
    rows = []
    for eps in (0.15, 0.1, 0.05):
        rows += _branch_rows("oblate", [0.5, 0.55, 0.6, 0.65], eps,
                             lambda t, e=eps: 2.0 - (t - 0.6) + 2.0 * e**2)
        rows += _branch_rows("stomatocyte", [0.5, 0.55, 0.6, 0.65], eps,
                             lambda t, e=eps: 2.0 - 2.0 * (t - 0.6) + 4.0 * e**2)
    rows += _branch_rows("stomatocyte", [0.45], 0.05, lambda t: 2.3)
    found = catalog_crossings(_frame(rows)).set_index("interface_width")
    assert found.loc[0.0, "reduced_volume"] == pytest.approx(0.6, abs=1e-3)
    assert found.loc[0.0, "points_second"] == 4  # τ = 0.45 left out of the limit
    assert found.loc[0.0, "unquantified_limits"] == 0  # three widths: every limit has its error


def test_no_crossing_without_overlap_or_sign_change():
    t = np.array([0.6, 0.7, 0.8])
    assert find_crossings((t, t, 0 * t), (t + 0.3, t, 0 * t)) == []  # disjoint τ ranges
    assert find_crossings((t, t + 1.0, 0 * t), (t, t, 0 * t)) == []  # one always above
    rows = _branch_rows("prolate", [0.8, 0.9], 0.1, lambda t: 1.2)  # one branch only
    assert catalog_crossings(_frame(rows)).empty
