"""The validation report's equilibrium case read from the shape catalog, on a synthetic catalog."""

import math

import pandas as pd
import pytest

from analysis import files
from analysis.catalog import (
    _FLOAT_COLUMNS,
    _STRING_COLUMNS,
    NOT_RUN_COLUMNS,
    NOT_RUN_FILE,
    read_catalog,
)
from analysis.reference import reference_reduced_energy
from analysis.validation import build_report
from analysis.validation.equilibrium_catalog import (
    catalog_equilibrium_results,
    catalog_equilibrium_section,
)

WIDTHS = (0.15, 0.1, 0.075)


def _row(branch, tau, eps, energy, *, shape_class="", variant="", regime="equilibrium",
         measured=None):
    reference = {"discocyte": "oblate"}.get(branch, branch)
    measured = tau if measured is None else measured
    row = {name: math.nan for name in _FLOAT_COLUMNS}
    row.update({name: "" for name in _STRING_COLUMNS})
    row.update(run_id=f"eq-{branch}-{tau:g}-{eps:g}", branch=branch, status="completed",
               regime=regime, shape_class=shape_class, shape_variant=variant,
               reduced_volume=tau, interface_width=eps, final_reduced_volume=measured,
               reduced_bending_energy=energy, grid_points=round(6.0 / (eps / 1.2)),
               wall_time=100.0,
               reference_reduced_bending_energy=float(reference_reduced_energy(measured,
                                                                              reference)))
    return row


def _ladder(branch, tau, offset, shape_class, variant=""):
    """Runs whose energies follow E0 (1 + offset) + 3 ε², E0 the exact energy at ``tau``."""
    reference = {"discocyte": "oblate"}.get(branch, branch)
    exact = float(reference_reduced_energy(tau, reference))
    return [_row(branch, tau, eps, exact * (1 + offset) + 3.0 * eps**2, shape_class=shape_class,
                 variant=variant) for eps in WIDTHS]


@pytest.fixture
def catalog_dir(tmp_path):
    rows = (_ladder("prolate", 0.9, 0.0, "prolate", "convex")
            + _ladder("prolate", 0.95, 0.0, "prolate", "convex")[1:]  # two widths
            + _ladder("discocyte", 0.8, 0.03, "oblate", "discocyte")
            + [_row("stomatocyte", 0.6, 0.1, 2.0, shape_class="pinched",
                    variant="enclosed pocket"),
               _row("stomatocyte", 0.6, 0.05, 2.06, shape_class="stomatocyte", variant="cup"),
               # a point whose only run pinched (two nested spheres, near the reference by chance)
               _row("stomatocyte", 0.5, 0.075, 1.993, shape_class="pinched",
                    variant="enclosed pocket")])
    files.write_csv(pd.DataFrame(rows), tmp_path / "catalog.csv")
    files.write_csv(pd.DataFrame([["eq-x", "prolate", 0.6, 0.05]], columns=list(NOT_RUN_COLUMNS)),
                    tmp_path / NOT_RUN_FILE)
    return tmp_path


def test_read_catalog_gives_back_strings_and_floats(catalog_dir):
    frame = read_catalog(catalog_dir / "catalog.csv")
    assert frame["shape_variant"].tolist()[:3] == ["convex"] * 3
    assert frame.loc[frame["branch"] == "stomatocyte", "shape_class"].tolist() == [
        "pinched", "stomatocyte", "pinched"]
    assert frame["source_file"].tolist() == [""] * len(frame)  # empty text, not NaN
    assert frame["dimple"].isna().all()


def test_read_catalog_refuses_a_missing_file_and_a_foreign_one(tmp_path):
    with pytest.raises(FileNotFoundError, match="no shape catalog"):
        read_catalog(tmp_path / "catalog.csv")
    (tmp_path / "catalog.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="columns missing: run_id"):
        read_catalog(tmp_path / "catalog.csv")


def test_the_catalog_case_takes_the_eps2_limit_and_judges_each_branch(catalog_dir):
    results = catalog_equilibrium_results(catalog_dir, tolerance=0.01)
    by_point = {(s["branch"], s["reduced_volume"]): s for s in results["summary"]}
    assert [s["branch"] for s in results["summary"]] == ["prolate", "prolate", "discocyte",
                                                        "stomatocyte", "stomatocyte"]
    prolate = by_point[("prolate", 0.9)]
    exact = float(reference_reduced_energy(0.9, "prolate"))
    assert prolate["value"] == pytest.approx(exact, rel=1e-9)  # the ε² law recovers E0
    assert prolate["law_spread"] > 0.01  # the line through the same points misses it
    assert prolate["within_tolerance"] and prolate["shape_ok"]
    two_widths = by_point[("prolate", 0.95)]
    assert two_widths["within_tolerance"] and math.isnan(two_widths["error"])
    disc = by_point[("discocyte", 0.8)]
    assert disc["deviation"] == pytest.approx(0.03, abs=1e-9)
    assert disc["in_tolerance_range"] and not disc["within_tolerance"]
    assert disc["expected_shape"] == "oblate (discocyte)" and disc["shape_ok"]
    # the pinched run holds no point of its branch: one width left, no limit, no verdict
    stoma = by_point[("stomatocyte", 0.6)]
    assert not stoma["has_limit"] and stoma["basis"] == "ε = 0.05 only"
    assert stoma["energy_cells"] == ["2.06", "2 (pinched)"]
    assert not stoma["in_tolerance_range"]
    # with no run relaxed on its branch a point has no energy and no deviation to show
    pinched = by_point[("stomatocyte", 0.5)]
    assert not pinched["relaxed"] and math.isnan(pinched["value"])
    assert math.isnan(pinched["deviation"]) and pinched["basis"] == "no run relaxed on the branch"
    assert results["not_run"]["run_id"].tolist() == ["eq-x"]


def test_the_catalog_section_states_the_verdicts_and_what_is_left(catalog_dir, tmp_path):
    results = catalog_equilibrium_results(catalog_dir, tolerance=0.01)
    section = catalog_equilibrium_section(results, tmp_path / "figures")
    body = "\n".join(section.body)
    assert (tmp_path / "figures" / section.figure).is_file()
    assert "| prolate | 0.9 |" in body and "| yes |" in body and "| **no** |" in body
    assert "| yes (two widths: no error bar) |" in body  # τ = 0.95: a limit without a residual
    assert "Not yet run: 1 runs" in body and "prolate at (τ, ε) (0.6, 0.05)" in body
    (finding,) = section.findings
    assert "2 of 3 points" in finding and "discocyte τ = 0.8 (+3.0 %)" in finding
    quantities = [row[1] for row in section.summary_rows]
    assert "E_b/(8πκ) at τ = 0.9, ε → 0" in quantities
    assert "E_b/(8πκ) at τ = 0.6, ε = 0.05 only" in quantities
    assert not any("τ = 0.5," in quantity for quantity in quantities)


def test_a_report_with_only_the_catalog_case_needs_no_runs(catalog_dir, tmp_path):
    config = {"name": "eq", "title": "Equilibrium", "report": str(tmp_path / "eq.md"),
              "figures": str(tmp_path / "eq"),
              "cases": {"equilibrium": {"catalog": str(catalog_dir), "tolerance": 0.01}}}
    path = build_report(config, {"runs": {}, "bisections": {}}, tmp_path / "no-runs", [],
                        config["report"], config["figures"])
    text = path.read_text()
    assert "## 2. Equilibrium shapes, c0 = 0 (from the shape catalog)" in text
    assert "takes the ε² law" in text
