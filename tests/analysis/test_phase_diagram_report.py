"""The regime table and docs/phase_diagram.md from summaries (synthetic, Keller–Skalak based)."""

import math

import numpy as np
import pytest
from synthetic_runs import write_summary_files

from analysis import theory
from analysis.phase_diagram_report import write_phase_diagram_report
from analysis.regime_table import regime_table, regime_table_markdown
from analysis.sweep import combine_summaries

AXES = dict(reduced_volume=(0.9,), capillary_number=(0.5, 2.0), viscosity_ratio=(1.0, 3.0, 8.0),
            interface_width=(0.15,))


@pytest.fixture(scope="module")
def summary_directory(tmp_path_factory):
    return write_summary_files(tmp_path_factory.mktemp("summaries"), **AXES)


def test_regime_table_has_one_row_per_run_with_the_theory_beside_it(summary_directory):
    table = regime_table(combine_summaries(sorted(summary_directory.glob("*.nc"))))
    assert len(table) == 6
    assert list(table["capillary_number"]) == [0.5] * 3 + [2.0] * 3  # sorted by C_κ, then λ
    assert list(table["viscosity_ratio"]) == [1.0, 3.0, 8.0] * 2
    treading = table[table["regime"] == "tank_treading"]
    tumbling = table[table["regime"] == "tumbling"]
    assert len(treading) and len(tumbling)
    # a tank-treading row has θ and no period, a tumbling one the reverse
    assert treading["theta_degrees"].notna().all() and treading["strain_period"].isna().all()
    assert tumbling["strain_period"].notna().all() and tumbling["theta_degrees"].isna().all()
    for _, row in tumbling.iterrows():
        expected = theory.keller_skalak_prolate_tumbling_period(0.9, row["viscosity_ratio"])
        assert row["keller_skalak_strain_period"] == pytest.approx(expected)
    ks_angle = math.degrees(theory.keller_skalak_prolate_angle(0.9, 1.0))
    assert table.loc[0, "keller_skalak_theta_degrees"] == pytest.approx(ks_angle)
    text = regime_table_markdown(table)
    assert text.count("\n") == 2 + len(table)
    assert "tank-treading" in text and "| – |" in text


def test_report_lists_the_finished_runs_and_what_is_left(summary_directory, tmp_path):
    paths = sorted(summary_directory.glob("*.nc"))
    summaries = {str(path): {"viscosity_ratio": 0.0, "capillary_number": 0.0} for path in paths}
    summaries[str(tmp_path / "not_yet.nc")] = {"viscosity_ratio": 15.0, "capillary_number": 5.0}
    report = write_phase_diagram_report(summaries, tmp_path / "docs" / "phase_diagram.md",
                                        tmp_path / "docs" / "phase_diagram", title="Regimes",
                                        preamble="From synthetic runs.")
    text = report.read_text()
    assert text.startswith("# Regimes\n") and "From synthetic runs." in text
    assert "](phase_diagram/regime_map.png)" in text
    assert (tmp_path / "docs" / "phase_diagram" / "regime_map.png").stat().st_size > 1000
    rows = [line for line in text.splitlines() if line.startswith("| ") and "regime" not in line]
    assert len(rows) == 6
    assert "1 run(s) of the config have not finished yet (λ, C_κ):\n(15, 5)." in text
    assert np.isfinite(regime_table(combine_summaries(paths))["keller_skalak_strain_period"]).any()


def test_report_without_finished_runs_says_so(tmp_path):
    report = write_phase_diagram_report({str(tmp_path / "a.nc"): {"viscosity_ratio": 1.0,
                                                                   "capillary_number": 1.0}},
                                        tmp_path / "pd.md", tmp_path / "pd", title="Regimes")
    text = report.read_text()
    assert "No run of the config has finished yet." in text and "(1, 1)." in text


def test_a_swinging_run_shows_its_swing_and_breathing_not_an_angle(summary_directory):
    from analysis.variables import REGIME_CODES

    sweep = combine_summaries(sorted(summary_directory.glob("*.nc")))
    index = int(np.flatnonzero(sweep["viscosity_ratio"].values == 8.0)[0])
    capillary = float(sweep["capillary_number"].values[index])
    for name, value in (("regime", REGIME_CODES["vacillating_breathing"]),
                        ("oscillation_amplitude", math.radians(7.0)), ("oscillation_period", 4.0),
                        ("shape_oscillation_amplitude", 0.065)):
        values = sweep[name].values.copy()
        values[index] = value
        sweep[name] = (sweep[name].dims, values)
    table = regime_table(sweep)
    row = table[table["regime"] == "vacillating_breathing"].iloc[0]
    assert row["oscillation_amplitude_degrees"] == pytest.approx(7.0)
    assert row["oscillation_strain_period"] == pytest.approx(4.0 * capillary)
    assert row["shape_oscillation_amplitude"] == pytest.approx(0.065)
    assert math.isnan(row["theta_degrees"]) and math.isnan(row["strain_period"])
    others = table[table["regime"] != "vacillating_breathing"]
    assert others["oscillation_amplitude_degrees"].isna().all()
    assert "swing γT_θ" in regime_table_markdown(table)
