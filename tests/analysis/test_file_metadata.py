"""Summary and sweep files in units and with provenance that tools understand, and the IOOS
compliance checker's CF-1.10 test of both (written through the public functions)."""

import netCDF4
import numpy as np
import xarray as xr
from synthetic_runs import tank_treading_series, write_run

from analysis.summary import summarize_run, write_summary
from analysis.sweep import combine_summaries, write_sweep
from analysis.variables import attributes, sweep_global_attributes
from tests.cf_compliance import cf_check
from vesiclecore.provenance import REFERENCES, SCALES

T = np.arange(0.0, 6.0, 0.02)


def _summaries(directory):
    paths = []
    for lam in (1.0, 3.0):
        run = write_run(directory / f"run-lam{lam}.nc", time=T, viscosity_ratio=lam,
                        theta=tank_treading_series(T, noise=1e-3))
        parameters = dict(reduced_volume=0.9, capillary_number=1.0, viscosity_ratio=lam,
                          interface_width=0.2, run_id=run.stem)
        paths.append(write_summary(summarize_run(run, parameters),
                                   directory / f"{run.stem}.summary.nc"))
    return paths


def test_variables_are_nondimensional_and_name_their_scale():
    assert attributes("interface_width")["units"] == "1"
    assert attributes("interface_width")["nondimensional_unit"] == "R"
    assert attributes("tumbling_period")["nondimensional_unit"] == "tau_kappa"
    assert attributes("final_bending_energy")["nondimensional_unit"] == "kappa"
    assert attributes("inclination_angle") == {"long_name": "steady inclination angle",
                                               "units": "rad", "symbol": r"\theta"}
    assert "units" not in attributes("run_id")


def test_sweep_attributes_state_scales_provenance_and_snakemake():
    attrs = sweep_global_attributes("9.1.0", config={"sweeps": {"a": {"reduced_volume": 0.9}}})
    assert attrs["snakemake_version"] == "9.1.0" and "Snakemake 9.1.0" in attrs["history"]
    assert len(attrs["config_hash"]) == 64 and attrs["references"] == REFERENCES
    assert all(name in attrs for name in SCALES)
    plain = sweep_global_attributes()
    assert "snakemake_version" not in plain and "config_hash" not in plain


def test_summary_file_has_provenance_and_passes_the_cf_checker(tmp_path):
    path = _summaries(tmp_path)[0]
    with xr.open_dataset(path) as summary:
        assert summary.attrs["run_id"] == "run-lam1.0"
        assert summary.attrs["references"] == REFERENCES
        assert summary.attrs["history"] and summary.attrs["software_version"]
        coordinates = list(summary.coords)
    with netCDF4.Dataset(path) as stored:  # CF: coordinate variables have no missing values
        for name in coordinates:
            assert "_FillValue" not in stored[name].ncattrs(), name
    report = cf_check(path)
    print(f"CF-1.10 score of a summary file: {report.score}")
    assert not report.errors, report.errors
    assert not report.high_failures, report.high_failures


def test_sweep_file_passes_the_cf_checker(tmp_path):
    path = write_sweep(combine_summaries(_summaries(tmp_path)), tmp_path / "sweep.nc")
    report = cf_check(path)
    print(f"CF-1.10 score of a sweep file: {report.score}")
    assert not report.errors, report.errors
    assert not report.high_failures, report.high_failures
