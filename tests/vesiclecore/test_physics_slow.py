"""Long physics runs (``pytest -m slow``): relaxation to an equilibrium shape, tank-treading.

Measured figures from these runs are recorded in docs/validation.md.
"""

import numpy as np
import pytest

from vesiclecore.config import SimulationParameters
from vesiclecore.io import open_run_file
from vesiclecore.simulation import Simulation

pytestmark = pytest.mark.slow


def test_relaxation_lowers_the_energy_and_conserves_area_and_volume(tmp_path):
    """C_κ = 0, τ = 0.9 prolate start, ε = 0.1 on 48³ (h = 0.1): over 1 τ_κ the bending energy
    decreases monotonically, the area drifts < 1 % and the volume < 0.5 %."""
    params = SimulationParameters(reduced_volume=0.9, capillary_number=0.0, interface_width=0.1,
                                  grid_points=48, box_length=4.8, end_time=1.0,
                                  output_interval=0.02, snapshot_interval=0.5)
    result = Simulation(params, tmp_path / "relax.nc").run()
    assert result.status == "completed", result.failure_reason
    ds = open_run_file(tmp_path / "relax.nc")
    energy = ds["bending_energy"].values
    assert np.all(np.diff(energy) <= 1e-6 * energy[0]), np.diff(energy).max()
    assert energy[-1] < energy[0]
    assert np.abs(ds["area"] / ds["area"][0] - 1).max() < 0.01
    assert np.abs(ds["volume"] / ds["volume"][0] - 1).max() < 0.005


def test_shear_flow_gives_tank_treading_with_a_steady_angle(tmp_path):
    """τ = 0.9, C_κ = 0.5, λ = 1: θ settles inside (0, π/4) and the local stretch stays small."""
    params = SimulationParameters(reduced_volume=0.9, capillary_number=0.5, viscosity_ratio=1.0,
                                  interface_width=0.2, grid_points=32, initial_inclination=0.4,
                                  end_time=10.0, output_interval=0.05, snapshot_interval=2.5,
                                  max_area_drift=0.1)
    result = Simulation(params, tmp_path / "shear.nc").run()
    assert result.status == "completed", result.failure_reason
    ds = open_run_file(tmp_path / "shear.nc")
    theta = ds["inclination_angle_unwrapped"].values
    late = theta[len(theta) * 3 // 4:]
    assert 0.0 < late.mean() < np.pi / 4
    assert late.max() - late.min() < 0.05  # settled: no rotation, no swinging
    assert ds["max_local_stretch"][len(theta) // 2:].max() < 0.5


def test_strong_shear_needs_the_stronger_tension_diffusion(tmp_path):
    """τ = 0.9, λ = 1, C_κ = 2, ε = h = 0.2 (30³): with the paper's τ_σ = 400 the grid-scale
    tension mode runs away within 0.7 τ_κ and the failure reason names the remedy; with τ_σ = 1 the
    run is stable, the local stretch stays below γ/2 and the area within 2 % (docs/physics.md,
    "Tension regularisation at high C_κ")."""
    common = dict(reduced_volume=0.9, capillary_number=2.0, interface_width=0.2,
                  width_to_spacing=1.0, initial_inclination=0.4, end_time=0.7,
                  output_interval=0.01, snapshot_interval=1.0, max_area_drift=0.25,
                  max_volume_drift=0.25)
    weak = Simulation(SimulationParameters(**common), tmp_path / "weak.nc").run()
    assert weak.status == "failed"
    assert "tension_diffusion_time" in weak.failure_reason
    strong = Simulation(SimulationParameters(**common, tension_diffusion_time=1.0),
                        tmp_path / "strong.nc").run()
    assert strong.status == "completed", strong.failure_reason
    ds = open_run_file(tmp_path / "strong.nc")
    assert float(ds["max_local_stretch"][5:].max()) < 1.0
    assert np.abs(ds["area"] / ds["area"][0] - 1).max() < 0.02
