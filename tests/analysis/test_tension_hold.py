"""Whether the membrane's tension holds in a shear run: area drift, stretch, τ_meas
(analysis.tension_hold)."""

import numpy as np
import pytest
from synthetic_runs import make_run_dataset

from analysis.runfile import open_run
from analysis.tension_hold import tension_hold_row, write_tension_report

CAPILLARY = 2.0


def _shear_run(drift_per_strain, late_stretch, start_up_stretch=0.5):
    """A C_κ = 2 run to t = 10 (strain 20): the area jumps by −0.5 % in the start-up, then
    drifts linearly in the strain; the stretch on φ = 0 is ``start_up_stretch`` γ in the first
    half and ``late_stretch`` γ in the second."""
    time = np.arange(0.0, 10.0 + 1e-9, 0.05)
    ds = make_run_dataset(capillary_number=CAPILLARY, time=time)
    strain = CAPILLARY * time
    area_0 = float(ds["area"][0])
    area = area_0 * (1.0 - 0.005 * (time > 0.5) + drift_per_strain * np.maximum(strain - 1.0, 0.0))
    area[0] = area_0
    ds["area"] = ("time", area)
    stretch = np.where(time < 5.0, start_up_stretch, late_stretch) * CAPILLARY
    ds["membrane_stretch"] = ("time", stretch)
    tau = np.full(time.size, 0.9)
    tau[3] = 0.905
    ds["reduced_volume_measured"] = ("time", tau)
    return ds


def test_the_late_drift_and_stretch_are_read_from_the_second_half():
    row = tension_hold_row(_shear_run(-2e-3, 0.005))
    assert row["area_drift_per_strain"] == pytest.approx(-2e-3, rel=1e-6)
    assert row["stretch_max"] == pytest.approx(0.005)  # the start-up's 0.5 γ is left out
    assert row["strain"] == pytest.approx(20.0)
    assert row["reduced_volume_range"] == (pytest.approx(0.9), pytest.approx(0.905))
    assert row["holds"] is False  # the drift is twice the target


def test_a_run_within_both_targets_holds_and_one_over_the_stretch_target_does_not():
    assert tension_hold_row(_shear_run(1e-5, 0.005))["holds"] is True
    assert tension_hold_row(_shear_run(1e-5, 0.02))["holds"] is False


def test_a_failed_run_is_a_row_that_does_not_hold():
    ds = _shear_run(1e-5, 0.005)
    ds.attrs["status"] = "failed"
    row = tension_hold_row(ds)
    assert row["status"] == "failed" and row["holds"] is False


def test_a_run_without_shear_is_refused_by_name():
    with pytest.raises(ValueError, match="capillary_number = 0.0"):
        tension_hold_row(make_run_dataset(capillary_number=0.0))


def test_the_report_lists_the_finished_runs_and_the_missing_ones(tmp_path):
    path = tmp_path / "run.nc"
    _shear_run(1e-5, 0.005).to_netcdf(path, engine="netcdf4")
    with open_run(path) as ds:
        assert ds.attrs["status"] == "completed"
    coords = {"reduced_volume": 0.9, "interface_width": 0.2}
    report = write_tension_report(
        {str(path): dict(coords, capillary_number=2.0, viscosity_ratio=1.0),
         str(tmp_path / "absent.nc"): dict(coords, capillary_number=10.0, viscosity_ratio=5.0)},
        tmp_path / "report.md", title="Tension")
    text = report.read_text()
    assert "| 2 | 1 | – | stencil | 20.0 | completed | +1.0e-05 |" in text
    assert "| 0.0050 (0.0050) | – |" in text  # no final state in the file: no exact stretch
    assert "| yes |" in text
    assert "Not yet run: C_κ = 10, λ = 5 (`absent`)." in text  # several are joined by "; "


def test_the_flows_exact_stretch_at_the_end_is_held_against_the_target_too():
    """A run whose stretch as the source reads it meets the target does not hold if the flow's
    exact stretch at its final state does not (docs/physics.md, "The stretch that the stencil
    does not see"); an unknown exact stretch is not held against it."""
    ds = _shear_run(1e-5, 0.005)
    assert tension_hold_row(ds)["holds"]
    assert tension_hold_row(ds, (0.008, 0.002))["holds"]
    row = tension_hold_row(ds, (0.05, 0.01))
    assert not row["holds"] and row["exact_stretch_max"] == 0.05
    assert row["stretch_gradient"] == "stencil"  # a run file without the parameter: the default
