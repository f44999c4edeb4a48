"""What one run may cost, checked before any computation: grid size, memory, time steps, samples
and RKC2 stages per step (docs/interfaces.md, "Exit codes and limits"), and the memory model
behind the memory check (docs/performance.md, "Memory"). Free of Numba, like the parameters that
call it (:meth:`vesiclecore.config.SimulationParameters.check_cost`).
"""

from __future__ import annotations

from vesiclecore.stability import rkc2_stages_for

__all__ = ["MAX_GRID_POINTS", "MAX_RKC_STAGES", "MAX_TIME_STEPS", "MAX_SAMPLES", "GMRES_RESTART",
           "STOKES_HISTORY",
           "estimated_memory_bytes", "check_cost"]

#: largest N per side, given or derived (512³ needs ≈ 150 GB with every buffer, see below)
MAX_GRID_POINTS = 512
#: most RKC2 stages per step: a normal run needs 3–10; hundreds mean a stiffness far beyond it
MAX_RKC_STAGES = 200
#: most time steps of one run (a fine-grid shear run to a strain of 30 needs ≈ 4·10⁵)
MAX_TIME_STEPS = 2_000_000
#: most time-series samples (each one meshes the φ = 0 surface)
MAX_SAMPLES = 1_000_000
#: memory model of one run, measured as peak RSS (docs/performance.md, "Memory"): interpreter,
#: Numba and FFTW; the fields, geometry, rate and Stokes buffers per grid point; the Krylov basis
#: of the GMRES solve when λ ≠ 1; each φ snapshot is held as float32 and stacked once more when a
#: run file or checkpoint is written
BASE_MEMORY_BYTES = 450e6
FIELD_BYTES_PER_POINT = 300
#: Krylov vectors the GMRES solve of λ ≠ 1 keeps between restarts (vesiclecore.stokes)
GMRES_RESTART = 40
#: earlier solutions (and their sources) the GMRES initial guess is combined from (vesiclecore.stokes)
STOKES_HISTORY = 6
#: the basis (restart + 1 vectors), the GMRES solve's right-hand side, guess and solution, and the
#: history of solutions and sources
KRYLOV_BYTES_PER_POINT = (GMRES_RESTART + 4 + 2 * STOKES_HISTORY) * 3 * 8
SNAPSHOT_BYTES_PER_POINT = 2 * 4
#: one float64 scalar field that an option of the model adds (vesiclecore.model: ψ and ∇ψ of a
#: sharpened viscosity profile, the two Laplacians of the grid damping of σ)
OPTION_FIELD_BYTES_PER_POINT = 8


def estimated_memory_bytes(grid_points: int, snapshots: int, direct_stokes: bool,
                           option_fields: int = 0) -> float:
    """Peak memory (bytes) of a run on an N³ grid holding ``snapshots`` φ snapshots, with the
    GMRES basis unless the Stokes solve is direct (λ = 1) and ``option_fields`` scalar fields of
    the model's options, from the measured model above."""
    per_point = (FIELD_BYTES_PER_POINT + snapshots * SNAPSHOT_BYTES_PER_POINT
                 + option_fields * OPTION_FIELD_BYTES_PER_POINT)
    if not direct_stokes:
        per_point += KRYLOV_BYTES_PER_POINT
    return BASE_MEMORY_BYTES + float(grid_points) ** 3 * per_point


def check_cost(parameters, grid_points: int, box_length: float) -> None:
    """Refuse (ValueError) a run of these SimulationParameters on an N³ grid of side
    ``box_length`` (R) beyond the limits above; each message names the parameters that set the
    cost and how to lower it."""
    p = parameters
    if grid_points > MAX_GRID_POINTS:
        raise ValueError(f"grid_points = {grid_points}: must be <= {MAX_GRID_POINTS} per side")
    need_gb = p.estimated_memory_bytes(grid_points) / 1e9
    if need_gb > p.max_memory_gb:
        basis = "" if p.uses_direct_stokes else ", the GMRES basis of viscosity_ratio != 1"
        raise ValueError(
            f"max_memory_gb = {p.max_memory_gb:g}: the run needs about {need_gb:.3g} GB "
            f"(N = {grid_points} per side, {p.snapshot_count} phi snapshots{basis}); coarsen the "
            "grid, raise snapshot_interval, or raise max_memory_gb if the machine has the memory"
        )
    samples = p.end_time / p.output_interval
    if samples > MAX_SAMPLES:
        raise ValueError(
            f"output_interval = {p.output_interval:g}: {samples:.3g} samples to end_time = "
            f"{p.end_time:g}, more than the {MAX_SAMPLES:,} allowed; raise output_interval"
        )
    spacing = box_length / grid_points
    dt = p.resolved_time_step(spacing, box_length)
    if p.end_time < dt * (1.0 - 1e-9):
        raise ValueError(
            f"end_time = {p.end_time:g}: must be at least one time step (dt = {dt:.3g}; a run "
            "ends at the whole step nearest end_time)"
        )
    steps = p.end_time / dt
    if steps > MAX_TIME_STEPS:
        setter = "time_step" if p.time_step is not None else _step_setter(p, spacing, box_length)
        raise ValueError(
            f"time_step = {dt:.3g}: {steps:.3g} steps to end_time = {p.end_time:g}, more than "
            f"the {MAX_TIME_STEPS:,} allowed; the step is set by {setter} and rounded down to "
            "fit output_interval"
        )
    if p.time_integrator == "rkc2":
        limits = p.time_step_limits(spacing, box_length)
        stages = rkc2_stages_for(dt, limits.stiff_spectral_radius)
        if stages > MAX_RKC_STAGES:
            process = min(("tension", "bending", "phase_field"),
                          key=lambda name: getattr(limits, name))
            setter = {"tension": f"tension_stiffness = {p.resolved_tension_stiffness:g}",
                      "bending": "bending on this grid",
                      "phase_field": f"phase_field_relaxation_time = "
                                     f"{p.phase_field_relaxation_time:g}"}[process]
            raise ValueError(
                f"{setter}: RKC2 would need {stages:.3g} stages per step (dt = {dt:.3g}), more "
                f"than the {MAX_RKC_STAGES} allowed; the {process.replace('_', '-')} relaxation "
                "is far stiffer than a membrane needs"
            )


def _step_setter(parameters, spacing: float, box_length: float) -> str:
    """Name what sets the automatic time step, for the step-count message."""
    if parameters.time_integrator == "rk4":
        limits = parameters.time_step_limits(spacing, box_length)
        return f"the {limits.limiting_process} limit of RK4"
    return "advection (capillary_number and the grid spacing) and rkc_max_time_step"
