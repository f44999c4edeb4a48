"""The scheduler's requests of a simulation: memory (MB) and wall time (minutes).

Memory is the solver's own estimate of the run's peak memory on its grid, with the config's
margin; the wall time follows a measured cost per grid point and simulated time (the config's
``resource_model``). A run whose memory exceeds the limits of the invocation is refused before
anything runs (:func:`check_memory_limits`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

from .plans import RunPlan, run_plan
from .runids import RunTableError

#: Grid spacing (R) at which ``seconds_per_point_per_time`` is measured (ε = 0.2, ε/h = 1.2).
REFERENCE_SPACING = 1.0 / 6.0


def estimate_resources(plan: RunPlan, threads: int, model: Mapping[str, float]) -> dict[str, int]:
    """Estimate ``mem_mb`` and ``runtime`` (minutes) of one simulation for the scheduler.

    Memory: the solver's estimate of the run's peak memory on its grid (``RunPlan.memory_bytes``,
    the model the solver refuses a run above ``max_memory_gb`` with) times the config's
    ``memory_safety_factor``, in MB (10⁶ bytes, Snakemake's unit). Time: a start-up plus the
    simulated time times the cost of one τ_κ per grid point, measured at the spacing
    REFERENCE_SPACING and scaled like 1/h (the solver's time step falls like h), times a factor
    for the iterative Stokes solver that a viscosity contrast needs, divided by the threads, times
    a safety factor; N and h = L/N are the solver's. The time constants are the config's
    ``resource_model``; they describe the solver as measured, not its algorithm, so a sweep far
    from the calibration should set its own ``resources``.
    """
    points = plan.grid_points**3
    mem_mb = plan.memory_bytes * model["memory_safety_factor"] / 1e6
    cost = model["seconds_per_point_per_time"] * REFERENCE_SPACING / (plan.box_length / plan.grid_points)
    if not plan.parameters.uses_direct_stokes:
        cost *= model["iterative_stokes_factor"]
    seconds = model["startup_seconds"] + plan.parameters.end_time * points * cost / threads
    minutes = seconds * model["runtime_safety_factor"] / 60
    return {"mem_mb": int(math.ceil(mem_mb)), "runtime": max(1, int(math.ceil(minutes)))}


def check_memory_limits(
    rows: Mapping[str, dict], model: Mapping[str, float], limits: Iterable[tuple[float, str]]
) -> None:
    """Refuse the runs whose ``mem_mb`` exceeds any of ``limits``, each (MB, where it is set).

    ``rows`` are the run table's rows by run id (``to_dict("index")``). A run's ``mem_mb`` is its
    sweep's ``resources.mem_mb`` if set, else the estimate of :func:`estimate_resources`. Raises
    one RunTableError with a line per run: the sweep, the run, its N, the solver's memory
    estimate and the limits exceeded.
    """
    limits = sorted(limits)
    lines = []
    for run_id in sorted(rows):
        row = rows[run_id]
        plan = run_plan(rows, run_id)
        sweep = row["sweeps"][0]
        if row["mem_mb"] is not None:
            mem_mb, source = int(row["mem_mb"]), f"sweeps.{sweep}.resources.mem_mb"
        else:
            mem_mb = estimate_resources(plan, 1, model)["mem_mb"]
            source = f"with resource_model.memory_safety_factor = {model['memory_safety_factor']:g}"
        exceeded = [f"{where} = {limit:g}" for limit, where in limits if mem_mb > limit]
        if exceeded:
            lines.append(
                f"sweeps.{sweep}: run {run_id}: N = {plan.grid_points} per side, estimated peak "
                f"memory {plan.memory_bytes / 1e9:.3g} GB: mem_mb = {mem_mb} ({source}) exceeds "
                f"{' and '.join(exceeded)}; coarsen the grid (interface_width, width_to_spacing, "
                "grid_points) or raise the limit"
            )
    if lines:
        raise RunTableError(
            f"{len(lines)} of {len(rows)} runs do not fit the memory limit:\n  " + "\n  ".join(lines)
        )
