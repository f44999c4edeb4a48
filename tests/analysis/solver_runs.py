"""Tiny run files written by the solver itself (24³ grid, as tests/vesiclecore/test_simulation.py),
for the tests of what reads whole run files: the per-run view, the export, the run notebook."""

from __future__ import annotations

from pathlib import Path

#: The coarse, fast settings of the solver tests; a run to t = 0.1 takes about a second once the
#: kernels are compiled.
TINY = dict(interface_width=0.25, grid_points=24, width_to_spacing=1.0, fftw_planning="estimate",
            output_interval=0.01, snapshot_interval=0.02)


def write_shear_run(path, **changes) -> Path:
    """Run a prolate vesicle (τ = 0.9) in shear (C_κ = 2, λ = 1) to t = 0.1 τ_κ; return the run
    file (11 samples, 6 snapshots)."""
    from vesiclecore.config import SimulationParameters
    from vesiclecore.simulation import Simulation

    parameters = {**TINY, "reduced_volume": 0.9, "capillary_number": 2.0, "end_time": 0.1,
                  **changes}
    result = Simulation(SimulationParameters(**parameters), path).run()
    assert result.status == "completed", result.failure_reason
    return Path(path)
