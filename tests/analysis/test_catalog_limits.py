"""The catalog's ε → 0 limits against the reference energies (analysis.catalog_limits)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.catalog_limits import (
    LIMIT_COLUMNS,
    asymptotic_widths,
    relaxed_on_branch,
    sharp_interface_limits,
)
from analysis.reference import reference_reduced_energy

WIDTHS = (0.15, 0.1, 0.075)


def _frame(rows):
    return pd.DataFrame(rows, columns=["branch", "reduced_volume", "interface_width",
                                       "final_reduced_volume", "reduced_bending_energy"])


def _relaxed(branch, reference, tau, slope, tau_shift=0.0, widths=WIDTHS, power=1):
    """Runs whose energy lies ``slope`` ε^power above the reference at the measured τ = τ + shift."""
    measured = tau + tau_shift
    exact = float(reference_reduced_energy(measured, reference))
    return [(branch, tau, eps, measured, exact * (1.0 + slope * eps**power)) for eps in widths]


def test_the_limit_recovers_the_reference_and_tells_the_nominal_from_the_measured_tau():
    """Energies ∝ ε² above the exact ones extrapolate back to them. A discocyte start whose
    φ = 0 surface sits 0.01 above its nominal τ matches the reference at the measured τ, and is
    off at the nominal one by the slope of the branch (E falls with τ)."""
    rows = (_relaxed("prolate", "prolate", 0.8, 3.0, power=2)
            + _relaxed("discocyte", "oblate", 0.7, 5.0, tau_shift=0.01, power=2)
            + _relaxed("prolate", "prolate", 0.9, 2.0, widths=(0.1,), power=2))  # one width
    limits = sharp_interface_limits(_frame(rows))
    assert list(limits.columns) == LIMIT_COLUMNS
    pairs = sorted(zip(limits["branch"], limits["reduced_volume"], strict=True))
    assert pairs == [("discocyte", 0.7), ("prolate", 0.8)]
    prolate = limits[limits["branch"] == "prolate"].iloc[0]
    assert prolate["deviation_at_nominal"] == pytest.approx(0.0, abs=1e-9)
    assert prolate["widths"] == "0.075, 0.1, 0.15"  # finest first
    disc = limits[limits["branch"] == "discocyte"].iloc[0]
    assert disc["reference_branch"] == "oblate"
    assert disc["sharp_reduced_volume"] == pytest.approx(0.71, abs=1e-9)
    assert disc["deviation_at_measured"] == pytest.approx(0.0, abs=1e-9)
    assert disc["deviation_at_nominal"] < -0.01  # the reference at 0.7 lies above that at 0.71


def test_failed_runs_are_left_out_and_a_single_surviving_width_gives_no_limit():
    rows = _relaxed("prolate", "prolate", 0.85, 0.3)
    rows[0] = (*rows[0][:3], math.nan, math.nan)  # the widest run failed
    limits = sharp_interface_limits(_frame(rows))
    assert len(limits) == 1 and limits.iloc[0]["widths"] == "0.075, 0.1"
    rows[1] = (*rows[1][:3], math.nan, math.nan)
    assert sharp_interface_limits(_frame(rows)).empty


def test_a_pinched_run_holds_no_point_of_its_branch():
    """A stomatocyte whose neck closed at the finest width is left out of the limit, which then
    rests on the two wider runs."""
    rows = _relaxed("stomatocyte", "stomatocyte", 0.6, 0.3)
    frame = _frame(rows).assign(shape_class=["stomatocyte", "stomatocyte", "pinched"])
    assert list(relaxed_on_branch(frame)["interface_width"]) == [0.15, 0.1]
    limits = sharp_interface_limits(frame)
    assert len(limits) == 1 and limits.iloc[0]["widths"] == "0.1, 0.15"
    assert sharp_interface_limits(frame.assign(shape_class="pinched")).empty


def test_a_coarse_width_whose_energy_turns_back_is_left_out_of_the_fit():
    """Energies ∝ ε² at 0.05–0.1 whose ε = 0.15 point lies below the ε = 0.1 one (as the
    catalog's discocytes): the fit uses the three finest widths and recovers the reference; the
    monotonic prolate series keeps all four."""
    widths = (0.15, 0.1, 0.075, 0.05)
    disc = _relaxed("discocyte", "oblate", 0.8, 3.0, widths=widths, power=2)
    disc[0] = (*disc[0][:4], disc[0][4] * 0.96)  # the widest width turned back
    rows = disc + _relaxed("prolate", "prolate", 0.8, 3.0, widths=widths, power=2)
    limits = sharp_interface_limits(_frame(rows)).set_index("branch")
    assert limits.loc["discocyte", "widths"] == "0.05, 0.075, 0.1"
    assert limits.loc["discocyte", "excluded_widths"] == "0.15"
    assert limits.loc["discocyte", "deviation_at_nominal"] == pytest.approx(0.0, abs=1e-9)
    assert limits.loc["prolate", "excluded_widths"] == ""
    assert asymptotic_widths([0.05, 0.1], [1.0, 1.0]) == 2


def test_a_coarse_width_off_the_fine_widths_rate_is_left_out_of_the_fit():
    """The prolate dumbbell at τ = 0.6: E ∝ ε² over 0.05–0.1 (rate ΔE/Δ(ε²) = 13.5), but from
    0.1 to 0.15 the energy rises at a third of that rate. The coarsest width is left out and the
    limit recovers the reference; through all four the ε² law would end 1.6 % above it. A
    series whose coarse rate differs by less than RATE_AGREEMENT keeps all its widths."""
    widths = [0.05, 0.075, 0.1, 0.15]
    exact = float(reference_reduced_energy(0.6, "prolate"))
    energies = [exact + 13.5 * e**2 for e in widths[:3]]
    energies.append(energies[-1] + 4.2 * (0.15**2 - 0.1**2))  # rate 4.2 = 13.5 / 3.2
    rows = [("prolate", 0.6, e, 0.6, E) for e, E in zip(widths, energies, strict=True)]
    limit = sharp_interface_limits(_frame(rows)).iloc[0]
    assert limit["widths"] == "0.05, 0.075, 0.1" and limit["excluded_widths"] == "0.15"
    assert limit["deviation_at_nominal"] == pytest.approx(0.0, abs=1e-9)
    all_four = np.polyfit(np.square(widths), energies, 1)[1]
    assert all_four / exact - 1.0 == pytest.approx(0.0164, abs=5e-4)  # what the rule avoids
    assert asymptotic_widths(widths, energies) == 3
    assert asymptotic_widths(widths[:2] + [0.1, 0.15], energies[:3] + [
        energies[2] + 0.6 * 13.5 * (0.15**2 - 0.1**2)]) == 4  # rate 0.6 s₁: inside the factor
    assert asymptotic_widths(widths[:2] + [0.1, 0.15], energies[:3] + [
        energies[2] + 2.5 * 13.5 * (0.15**2 - 0.1**2)]) == 3  # 2.5 s₁: outside


def test_the_limit_takes_the_eps_squared_law_and_reports_the_lines_as_its_spread():
    """By default the ε² law is the limit, whichever law the points follow; with ``best`` the
    law with the smaller residual is taken; an unknown law is refused by name."""
    quadratic = _relaxed("prolate", "prolate", 0.85, 2.0, power=2)
    linear = _relaxed("oblate", "oblate", 0.9, 0.3)
    limits = sharp_interface_limits(_frame(quadratic + linear)).set_index("branch")
    assert (limits["fit_law"] == "E0 + b eps^2").all()
    assert limits.loc["prolate", "deviation_at_nominal"] == pytest.approx(0.0, abs=1e-9)
    oblate = limits.loc["oblate"]
    assert oblate["deviation_at_nominal"] > 0.005  # a line's points, read by the ε² law
    assert oblate["sharp_energy"] - oblate["law_spread"] == pytest.approx(
        oblate["reference_at_nominal"], rel=1e-9)
    with pytest.raises(ValueError, match=r"law = 'cubic': must be one of quadratic, linear, best"):
        sharp_interface_limits(_frame(linear), law="cubic")


def test_the_law_that_fits_the_widths_is_the_limit_when_asked_for():
    """Energies quadratic in ε (the symmetric profile's law) are extrapolated by the ε² law,
    those linear in ε by the straight line; each recovers the reference, and the other law's
    limit, wrong by what the curvature of the data implies, is the spread."""
    quadratic = _relaxed("prolate", "prolate", 0.85, 2.0, power=2)
    linear = _relaxed("oblate", "oblate", 0.9, 0.3)
    limits = sharp_interface_limits(_frame(quadratic + linear), law="best").set_index("branch")
    assert limits.loc["prolate", "fit_law"] == "E0 + b eps^2"
    assert limits.loc["oblate", "fit_law"] == "E0 + a eps"
    for branch in ("prolate", "oblate"):
        assert limits.loc[branch, "deviation_at_nominal"] == pytest.approx(0.0, abs=1e-9)
    # a line through 2ε² at 0.075–0.15 has its intercept ≈ 2·0.075·0.15 below: −2.2 %
    assert limits.loc["prolate", "law_spread"] > 0.01 * limits.loc["prolate", "sharp_energy"]
