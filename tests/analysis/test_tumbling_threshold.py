"""λ_c from settled tank-treading angles (analysis.threshold) and docs/threshold.md."""

import math

import numpy as np
import pandas as pd
import pytest

from analysis import theory
from analysis.threshold import sharp_interface_thresholds, threshold_from_angles, threshold_rows
from analysis.threshold_report import write_threshold_report
from analysis.variables import REGIME_CODES

TAU = 0.9
KS_THRESHOLD = theory.keller_skalak_prolate_critical_viscosity_ratio(TAU)  # 5.27


def _keller_skalak_angles(lam, threshold, r=0.59):
    """θ of the Keller–Skalak form with shape constant r and f2 set by λ_c = 1 + 1/(r f2)."""
    f2 = 1.0 / (r * (threshold - 1.0))
    b = theory.keller_skalak_b_of(r, f2, np.asarray(lam, dtype=float))
    return 0.5 * np.arccos(1.0 / b)


def test_keller_skalak_angles_give_keller_skalaks_threshold():
    lam = [3.0, 4.0, 5.0]
    theta = [theory.keller_skalak_prolate_angle(TAU, value) for value in lam]
    estimate = threshold_from_angles(lam, theta)
    assert estimate.reason == ""
    assert estimate.value == pytest.approx(KS_THRESHOLD, rel=1e-4)
    # θ² closes linearly near λ_c: the line from λ = 4 and 5 lands within 1 % of it, the
    # parabola (which carries the curvature) closer still; the uncertainty is the larger miss
    assert estimate.linear == pytest.approx(KS_THRESHOLD, rel=0.01)
    assert abs(estimate.parabola - KS_THRESHOLD) < abs(estimate.linear - KS_THRESHOLD)
    assert estimate.uncertainty == pytest.approx(abs(estimate.linear - estimate.value), rel=1e-3)


def test_runs_far_below_the_threshold_still_find_it_but_with_a_wide_error_bar():
    lam = [1.0, 2.0, 3.0]
    near = threshold_from_angles([3.0, 4.0, 5.0], [theory.keller_skalak_prolate_angle(TAU, v)
                                                   for v in (3.0, 4.0, 5.0)])
    far = threshold_from_angles(lam, [theory.keller_skalak_prolate_angle(TAU, v) for v in lam])
    assert far.value == pytest.approx(KS_THRESHOLD, rel=1e-3)  # the form holds at any λ
    # from λ ≤ 3 the parabola curves up before reaching θ = 0, and the line misses by 14 %
    assert math.isnan(far.parabola)
    assert far.uncertainty == pytest.approx(KS_THRESHOLD - far.linear, rel=1e-2)
    assert far.uncertainty > 10 * near.uncertainty


def test_the_spread_of_the_angles_widens_the_uncertainty():
    lam, theta = [3.0, 5.0, 7.0], np.radians([21.80, 16.97, 11.72])
    exact = threshold_from_angles(lam, theta)
    noisy = threshold_from_angles(lam, theta, angle_errors=np.radians([0.1, 0.1, 0.5]))
    # the ε = 0.15 runs of docs/threshold.md (inputs rounded to 0.01°)
    assert exact.linear == pytest.approx(8.83, abs=0.01)
    assert exact.parabola == pytest.approx(9.53, abs=0.03)
    assert exact.value == pytest.approx(9.41, abs=0.03)
    assert exact.linear < exact.value < exact.parabola
    assert noisy.value == exact.value and noisy.uncertainty > exact.uncertainty


def test_too_few_or_rising_angles_give_no_threshold_and_say_why():
    one = threshold_from_angles([3.0], [0.3])
    assert math.isnan(one.value) and "need 2" in one.reason
    rising = threshold_from_angles([3.0, 5.0], [0.2, 0.3])
    assert math.isnan(rising.value) and "does not fall" in rising.reason
    lam = [5.0, 3.0]  # any order; two runs fix the form's two constants, no parabola
    two = threshold_from_angles(lam, _keller_skalak_angles(lam, threshold=8.0))
    assert two.viscosity_ratios == (3.0, 5.0) and math.isnan(two.parabola)
    assert two.value == pytest.approx(8.0, rel=1e-3)
    assert two.uncertainty == pytest.approx(abs(two.linear - two.value))
    with pytest.raises(ValueError, match="at most once"):
        threshold_from_angles([3.0, 3.0], [0.3, 0.2])


def _table(thresholds: dict[float, float]) -> pd.DataFrame:
    """Runs at λ = 2, 4, 6 (tank-treading, Keller–Skalak angles of λ_c) and 12 (tumbling)."""
    rows = []
    for eps, lam_c in thresholds.items():
        for lam in (2.0, 4.0, 6.0, 12.0):
            treading = lam < lam_c
            rows.append({
                "reduced_volume": TAU, "capillary_number": 0.5, "viscosity_ratio": lam,
                "interface_width": eps,
                "regime": REGIME_CODES["tank_treading" if treading else "tumbling"],
                "inclination_angle": float(_keller_skalak_angles([lam], lam_c)[0]) if treading
                else math.nan,
                "inclination_angle_std": 1e-4, "settled_start_time": 5.0, "end_time": 10.0,
                "final_reduced_volume": TAU, "wall_time": 60.0, "run_id": f"r{eps}_{lam}",
            })
    return pd.DataFrame(rows)


def test_thresholds_of_three_widths_extrapolate_to_the_sharp_limit():
    # λ_c(ε) = 5 + 20 ε: the line in ε returns 5 at ε = 0
    widths = (0.2, 0.15, 0.1)
    rows = threshold_rows(_table({eps: 5.0 + 20.0 * eps for eps in widths}))
    assert [row["interface_width"] for row in rows] == sorted(widths)
    for row in rows:
        assert row["estimate"].value == pytest.approx(5.0 + 20.0 * row["interface_width"],
                                                      rel=1e-4)
        assert row["lower_bound"] == 6.0 and row["upper_bound"] == 12.0
        assert row["wall_time"] == 240.0
    (limit,) = sharp_interface_thresholds(rows)
    assert limit["fit"].value == pytest.approx(5.0, abs=1e-3)
    assert limit["widths"] == sorted(widths)
    # the coupling 1/(λ_c − 1) is not linear in ε here: its line ends above 5
    assert limit["coupling_threshold"] > 5.3


def test_the_coupling_law_recovers_a_threshold_whose_coupling_is_linear_in_eps():
    """λ_c(ε) = 1 + 1/(0.25 − 0.75 ε) (the coupling r f2 weakened linearly by the width; 11, 8.3
    and 6.7 at ε = 0.2, 0.15, 0.1): the coupling law returns λ_c(0) = 5, the line in λ_c falls
    short of it, as at τ = 0.9 (3.9 against 5.8 from the same three widths)."""
    widths = (0.2, 0.15, 0.1)
    rows = threshold_rows(_table({eps: 1.0 + 1.0 / (0.25 - 0.75 * eps) for eps in widths}))
    (limit,) = sharp_interface_thresholds(rows)
    assert limit["coupling_threshold"] == pytest.approx(5.0, rel=1e-3)
    assert math.isfinite(limit["coupling_error"]) and limit["coupling_error"] >= 0.0
    assert limit["fit"].value < 4.5


def test_a_run_settled_at_a_negative_angle_bounds_the_threshold_from_above():
    table = _table({0.15: 8.0})
    beyond = table["viscosity_ratio"] == 12.0
    table.loc[beyond, ["regime", "inclination_angle"]] = [REGIME_CODES["tank_treading"], -0.03]
    (row,) = threshold_rows(table)
    assert row["upper_bound"] == 12.0 and row["estimate"].viscosity_ratios == (2.0, 4.0, 6.0)


def test_report_has_the_tables_the_figure_and_what_is_left(tmp_path):
    from synthetic_runs import write_summary_files

    directory = write_summary_files(tmp_path / "summaries", reduced_volume=(TAU,),
                                    capillary_number=(0.5,), viscosity_ratio=(2.0, 3.0, 4.0, 8.0),
                                    interface_width=(0.1, 0.15, 0.2))
    summaries = {str(path): {"capillary_number": 0.5, "interface_width": 0.1,
                             "viscosity_ratio": 0.0} for path in sorted(directory.glob("*.nc"))}
    summaries[str(tmp_path / "later.nc")] = {"capillary_number": 2.0, "interface_width": 0.1,
                                             "viscosity_ratio": 7.0}
    report = write_threshold_report(summaries, tmp_path / "docs" / "threshold.md",
                                    tmp_path / "docs" / "threshold", title="Threshold",
                                    preamble="Synthetic.")
    text = report.read_text()
    assert text.startswith("# Threshold\n") and "Synthetic." in text
    assert "](threshold/threshold_tau0.9_Ck0.5.png)" in text
    assert (tmp_path / "docs" / "threshold" / "threshold_tau0.9_Ck0.5.png").stat().st_size > 1000
    width_rows = [line for line in text.split("## The sharp")[0].splitlines()
                  if line.startswith("| 0.9 ")]
    assert len(width_rows) == 3
    assert "(2, 0.1, 7)." in text
    limit_table = text.split("## The sharp")[1].split("\n\n")[1].splitlines()
    assert "λ_c(ε → 0), 1/(λ_c − 1) linear in ε" in limit_table[0]
    (limit_row,) = [line for line in limit_table if line.startswith("| 0.9 ")]
    assert limit_row.count("|") == limit_table[0].count("|")
    # θ = θ_KS + 0.3 ε: wider interfaces tank-tread at larger angles, so λ_c grows with ε
    rows = threshold_rows(_synthetic(directory))
    values = [row["estimate"].value for row in rows]
    assert values == sorted(values)


def _synthetic(directory) -> pd.DataFrame:
    from analysis.summary_table import read_summaries

    return read_summaries(sorted(directory.glob("*.nc")))
