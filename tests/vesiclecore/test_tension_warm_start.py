"""The tension's warm start: σ relaxed with φ fixed before t = 0 (tension_warm_start)."""

import numpy as np
import pytest

from vesiclecore.config import SimulationParameters
from vesiclecore.io import mismatched_parameters, open_run_file
from vesiclecore.simulation import Simulation

#: the disc at ε = 0.2 (27³): while σ builds up from zero it loses 0.3 % of its area in 0.02 τ_κ
SMALL = dict(reduced_volume=0.7, capillary_number=0.0, initial_shape="discocyte",
             interface_width=0.2, width_to_spacing=1.2, phase_field_relaxation_time=1.0,
             tension_source_weight="profile", area_relaxation_time=0.02, fftw_planning="estimate",
             output_interval=0.01, snapshot_interval=0.02, end_time=0.02)


def _area_series(tmp_path, name, **changes):
    params = SimulationParameters(**{**SMALL, **changes})
    simulation = Simulation(params, tmp_path / name)
    initial_phi = simulation.phi.copy()
    result = simulation.run()
    assert result.status == "completed"
    ds = open_run_file(tmp_path / name)
    return simulation, initial_phi, ds


def test_the_warm_start_builds_sigma_and_leaves_phi_and_the_clock_alone(tmp_path):
    simulation, initial_phi, ds = _area_series(tmp_path, "warm.nc", tension_warm_start=0.05)
    cold_sim, cold_phi, cold = _area_series(tmp_path, "cold.nc")
    np.testing.assert_array_equal(initial_phi, cold_phi)  # the same initial shape
    # the first sample is the initial shape at t = 0, whatever the warm start did to σ
    np.testing.assert_allclose(ds["time"].values, cold["time"].values, atol=1e-12)
    assert float(ds["area"][0]) == pytest.approx(float(cold["area"][0]), rel=1e-12)
    assert float(ds["tension_mean"][0]) != 0.0 and float(cold["tension_mean"][0]) == 0.0
    # the area lost while σ builds up from zero is what the warm start removes
    cold_dip = float(np.abs(cold["area"] / cold["area"][0] - 1.0).max())
    warm_dip = float(np.abs(ds["area"] / ds["area"][0] - 1.0).max())
    assert cold_dip > 2e-3 and warm_dip < 0.25 * cold_dip, (warm_dip, cold_dip)
    assert ds.attrs["tension_warm_start"] == pytest.approx(0.05)


def test_a_run_file_older_than_a_parameter_matches_it_at_its_default():
    params = SimulationParameters().to_dict()
    stored = {k: v for k, v in params.items() if v is not None and k != "tension_warm_start"}
    current = {k: v for k, v in params.items() if v is not None}
    defaults = SimulationParameters.defaults()
    assert mismatched_parameters(stored, current, defaults=defaults) == []
    assert mismatched_parameters(stored, current) == ["tension_warm_start"]  # without defaults
    changed = {**current, "tension_warm_start": 0.05}
    assert mismatched_parameters(stored, changed, defaults=defaults) == ["tension_warm_start"]


def test_a_negative_warm_start_is_refused_naming_the_parameter():
    with pytest.raises(ValueError, match="tension_warm_start"):
        SimulationParameters(tension_warm_start=-0.1)


def test_a_seeded_run_relaxes_its_seeds_tension_under_its_own_flow(tmp_path):
    _, _, _ = _area_series(tmp_path, "seed.nc")
    seeded = dict(SMALL, capillary_number=1.0, seed_run=str(tmp_path / "seed.nc"), end_time=0.01)
    seeded.pop("interface_width")  # the seed's
    runs = {}
    for name, warm in (("cold", 0.0), ("warm", 0.02)):
        params = SimulationParameters(**seeded, interface_width=SMALL["interface_width"],
                                      tension_warm_start=warm)
        simulation = Simulation(params, tmp_path / f"{name}.nc")
        phi = simulation.phi.copy()
        assert simulation.run().status == "completed"
        runs[name] = open_run_file(tmp_path / f"{name}.nc")
        if warm:
            np.testing.assert_array_equal(simulation.snapshots[0], phi.astype(np.float32))
    # both start from the seed's shape; the warm one with σ already answering the shear
    assert float(runs["warm"]["area"][0]) == pytest.approx(float(runs["cold"]["area"][0]),
                                                           rel=1e-12)
    assert float(runs["warm"]["tension_mean"][0]) != pytest.approx(
        float(runs["cold"]["tension_mean"][0]), rel=1e-3)
