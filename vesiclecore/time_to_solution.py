"""Wall time to a converged tank-treading angle: the paper's fixed-step RK4 run against RKC2.

The paper integrates with classical RK4 at a fixed time step for a fixed simulated time. The
default here is RKC2 (a stabilised second-order Runge–Kutta–Chebyshev method whose stage count
absorbs the stiff tension/bending eigenvalues, ``vesiclecore.integrator``) with
``stop_when_settled``. This module measures what the combination buys for the quantity a
tank-treading study wants, the steady inclination angle θ:

1. the **reference**: RK4 at its stable time step for ``reference_end_time`` τ_κ; θ_ref is the
   mean of its unwrapped angle over the last ``settle_window``;
2. the RK4 **time to accuracy**: the first simulated time after which the RK4 angle stays within
   ``accuracy`` of θ_ref, converted to wall time at the run's own (constant) cost per simulated
   time — the fixed-step run a user would need had they known when to stop;
3. the RKC2 run with ``stop_when_settled`` (window ``settle_window``, tolerance
   ``settle_tolerance``): its wall time, where it stopped, and its final angle's error against
   θ_ref, which must be within ``accuracy`` for the comparison to count.

Both runs use the same grid, physics, initial state and thread count, in one process, one after
the other. The ratios (``speedup_*``) are the figures to quote; absolute seconds depend on the
machine's load.

:func:`measure_tumbling_time_to_solution` does the same for the quantity a tumbling study wants,
the period: both schemes run until the angle has passed −90° ``periods + 1`` times
(:class:`vesiclecore.observers.PassageStop`), and the period is the mean time between those
passages (:func:`vesiclecore.observers.passage_times`). RK4's period is the reference. That
reference run is an hour of a core and depends only on the case (and the solver's code), so a
stored report of an earlier measurement of the same case can stand in for it
(``stored_reference``; the case is checked, the code version is not); RKC2 may be run with a
Stokes tolerance of its own (``stokes_tolerance``), the RK4 reference keeping the solver's.
"""

from __future__ import annotations

import math
import time

import numpy as np

from vesiclecore.config import SimulationParameters
from vesiclecore.observers import PassageStop, passage_times
from vesiclecore.simulation import Simulation

__all__ = ["measure_time_to_solution", "measure_tumbling_time_to_solution", "time_to_accuracy",
           "TUMBLING_MEMBRANE"]

#: the membrane of the regime map's runs (config/phase_diagram.yaml, docs/physics.md): the
#: tension source weighted like the force, the area constraint, the grid damping of σ and the
#: volume multiplier; the tumbling case measures the cost of exactly those runs
TUMBLING_MEMBRANE = {
    "tension_source_weight": "profile",
    "area_relaxation_time": 0.02,
    "tension_grid_damping": 200.0,
    "conserve_volume": True,
}


def time_to_accuracy(times, angles, reference: float, accuracy: float) -> float:
    """First time after which ``|angles - reference| <= accuracy`` holds to the end (τ_κ).

    ``nan`` when the series never settles inside the band (its last value is outside).
    """
    times = np.asarray(times, dtype=float)
    outside = np.abs(np.asarray(angles, dtype=float) - reference) > accuracy
    if outside[-1]:
        return math.nan
    if not outside.any():
        return float(times[0])
    return float(times[np.flatnonzero(outside)[-1] + 1])


def _run(parameters: SimulationParameters, progress: bool, observers=()) -> dict:
    simulation = Simulation(parameters)
    simulation.extra_observers.extend(observers)
    start = time.perf_counter()
    result = simulation.run()
    wall = time.perf_counter() - start
    if result.status != "completed":
        raise RuntimeError(f"{parameters.time_integrator} run failed: {result.failure_reason}")
    times = np.array([s.time for s in simulation.samples])
    angles = np.array(simulation.unwrapped)
    if progress:
        print(f"  {parameters.time_integrator}: t = {result.time:.4g} τ_κ, {result.steps_taken} "
              f"steps of dt = {simulation.time_step:.3g}, {wall:.1f} s wall, "
              f"θ = {math.degrees(angles[-1]):.3f}°", flush=True)
    return {
        "time_step": simulation.time_step,
        "steps": result.steps_taken,
        "simulated_time": result.time,
        "wall_seconds": wall,
        "wall_seconds_per_unit_time": wall / result.time,
        "settled_time": simulation.settled_at,
        "stop_reason": simulation.stop_reason,
        "times": times,
        "angles": angles,
        "rate_evaluations": simulation.model.evaluations,
        "stokes_tolerance": parameters.stokes_tolerance,
        # GMRES iterations of all the run's λ ≠ 1 solves (0 for the direct solve of λ = 1)
        "stokes_iterations": simulation.model.stokes.total_iterations,
        "stages_per_step": simulation.stepper.stages_for(simulation.time_step)
        if parameters.time_integrator == "rkc2" else 4,
        "time_step_control": parameters.time_step_control,
        "output_interval": parameters.output_interval,
        **({"time_step_tolerance": parameters.time_step_tolerance,
            "time_step_range": simulation.adaptive_step.time_step_range,
            "stages_range": simulation.adaptive_step.stages_range,
            "rejected_steps": simulation.adaptive_step.rejected_steps}
           if simulation.adaptive else {}),
        "area_drift": float(simulation.samples[-1].area / simulation.samples[0].area - 1.0),
        "volume_drift": float(simulation.samples[-1].volume / simulation.samples[0].volume - 1.0),
    }


def measure_time_to_solution(
    points: int = 48,
    interface_width: float = 0.1,
    box_length: float = 4.8,
    reduced_volume: float = 0.9,
    capillary_number: float = 0.5,
    initial_inclination: float = 0.4,
    reference_end_time: float = 3.0,
    accuracy_degrees: float = 0.2,
    settle_window: float = 0.5,
    settle_tolerance: float = 5.0e-4,
    threads: int = 1,
    progress: bool = True,
    rkc2_options: dict | None = None,
) -> dict:
    """Run the RK4 reference and the settled RKC2 run; return the comparison as a dict.

    Defaults are the tank-treading case of docs/performance.md (τ = 0.9, λ = 1, C_κ = 0.5);
    ``accuracy_degrees`` is the band around θ_ref both integrators must reach; ``settle_window``
    (τ_κ) and ``settle_tolerance`` (rad) configure RKC2's stopping rule. ``rkc2_options``:
    parameters of the RKC2 run alone (e.g. ``time_step_control``, ``time_step_tolerance``,
    ``output_interval``), checked before the reference runs.
    """
    for name, value in (("accuracy_degrees", accuracy_degrees),
                        ("reference_end_time", reference_end_time)):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r}: must be a finite number > 0")
    if reference_end_time < 2.0 * settle_window:
        raise ValueError(
            f"reference_end_time = {reference_end_time!r}: must be at least twice "
            f"settle_window = {settle_window!r} (the settle rule needs two windows)")
    common = dict(
        reduced_volume=reduced_volume, capillary_number=capillary_number, viscosity_ratio=1.0,
        interface_width=interface_width, grid_points=points, box_length=box_length,
        initial_inclination=initial_inclination, threads=threads, snapshot_interval=1.0e9,
    )
    if not capillary_number > 0:
        raise ValueError(f"capillary_number = {capillary_number!r}: the comparison needs shear (> 0)")
    # both parameter sets are checked before the hour-long reference run starts
    rk4_parameters = SimulationParameters(time_integrator="rk4", end_time=reference_end_time,
                                          **common)
    rkc2_parameters = SimulationParameters(
        time_integrator="rkc2", end_time=reference_end_time, stop_when_settled=True,
        settle_window=settle_window, settle_tolerance=settle_tolerance,
        **{**common, **(rkc2_options or {})})
    accuracy = math.radians(accuracy_degrees)
    if progress:
        print(f"time to solution at {points}³ (ε = {interface_width:g}, L = {box_length:.4g}):",
              flush=True)
    reference = _run(rk4_parameters, progress)
    in_window = reference["times"] >= reference["times"][-1] - settle_window
    theta_ref = float(reference["angles"][in_window].mean())
    rk4_converged_at = time_to_accuracy(reference["times"], reference["angles"], theta_ref,
                                        accuracy)
    rk4_wall_to_accuracy = rk4_converged_at * reference["wall_seconds_per_unit_time"]

    settled = _run(rkc2_parameters, progress)
    rkc2_error = float(settled["angles"][-1] - theta_ref)
    rkc2_converged_at = time_to_accuracy(settled["times"], settled["angles"], theta_ref, accuracy)

    def summary(run):
        return {k: v for k, v in run.items() if k not in ("times", "angles")}

    report = {
        "case": {**common, "time_integrators": ["rk4", "rkc2"]},
        "accuracy_degrees": accuracy_degrees,
        "settle_window": settle_window,
        "settle_tolerance": settle_tolerance,
        "reference_angle_degrees": math.degrees(theta_ref),
        "rk4": {**summary(reference), "converged_time": rk4_converged_at,
                "wall_seconds_to_accuracy": rk4_wall_to_accuracy},
        "rkc2_settled": {**summary(settled), "converged_time": rkc2_converged_at,
                         "final_angle_error_degrees": math.degrees(rkc2_error),
                         "within_accuracy": abs(rkc2_error) <= accuracy},
        # the paper's protocol: a fixed-length RK4 run; and the RK4 run stopped at the best
        # possible moment (known only afterwards)
        "speedup_vs_fixed_rk4": reference["wall_seconds"] / settled["wall_seconds"],
        "speedup_vs_rk4_to_accuracy": rk4_wall_to_accuracy / settled["wall_seconds"],
        "speedup_per_unit_time": (reference["wall_seconds_per_unit_time"]
                                  / settled["wall_seconds_per_unit_time"]),
    }
    # the issue-level summary: the settled RKC2 run against the paper's fixed-length RK4 run
    report["time_to_solution"] = {"tank_treading": {
        "wall_seconds": settled["wall_seconds"],
        "reference_wall_seconds": reference["wall_seconds"],
        "speedup": report["speedup_vs_fixed_rk4"],
        "angle_error_degrees": math.degrees(rkc2_error),
        "rate_evaluations": settled["rate_evaluations"],
        "reference_rate_evaluations": reference["rate_evaluations"],
        "reference": (f"rk4 at dt = {reference['time_step']:.3g} for {reference_end_time:g} "
                      f"tau_kappa; theta_ref its mean over the last {settle_window:g}"),
    }}
    if progress:
        print(f"  θ_ref = {report['reference_angle_degrees']:.3f}°; RK4 within "
              f"{accuracy_degrees}° from t = {rk4_converged_at:.3g} "
              f"({rk4_wall_to_accuracy:.0f} s); RKC2 settled at t = {settled['simulated_time']:.3g}"
              f" with error {report['rkc2_settled']['final_angle_error_degrees']:+.3f}° "
              f"({settled['wall_seconds']:.0f} s); speed-up {report['speedup_vs_rk4_to_accuracy']:.1f}× "
              f"(to accuracy), {report['speedup_vs_fixed_rk4']:.1f}× (fixed RK4 run)", flush=True)
    return report


def _period_of(run: dict) -> tuple[list, float]:
    """The run's passage times through −90° and the mean time between them (τ_κ; nan below 2)."""
    passages = passage_times(run["times"], run["angles"])
    period = (float((passages[-1] - passages[0]) / (len(passages) - 1))
              if len(passages) >= 2 else math.nan)
    return [float(t) for t in passages], period


#: what the RK4 run of a stored reference (``stored_reference``) must hold
_REFERENCE_RUN_KEYS = ("passage_times", "period", "wall_seconds", "rate_evaluations", "time_step")


def _check_stored_reference(reference, case: dict) -> dict:
    """Return the RK4 run of a stored tumbling report after checking that it is of ``case``.

    ``reference`` is the stored report (the ``tumbling`` section of ``vesicle bench --time-to-solution
    --json``, or the whole JSON object holding it). Raises ValueError naming what differs.
    """
    if isinstance(reference, dict) and "tumbling" in reference:
        reference = reference["tumbling"]
    if not (isinstance(reference, dict) and isinstance(reference.get("case"), dict)
            and isinstance(reference.get("rk4"), dict)):
        raise ValueError("reference: not a report of the tumbling case (no 'case' and 'rk4')")
    stored = reference["case"]
    for name, value in case.items():
        if name not in stored or stored[name] != value:
            raise ValueError(f"reference: its case has {name} = {stored.get(name)!r}, this case "
                             f"{value!r}; a stored reference must be of the same case")
    run = reference["rk4"]
    missing = [key for key in _REFERENCE_RUN_KEYS if key not in run]
    if missing:
        raise ValueError(f"reference: its rk4 run lacks {', '.join(missing)}")
    if len(run["passage_times"]) < case["periods"] + 1:
        raise ValueError(f"reference: its rk4 run passed -90 deg {len(run['passage_times'])} "
                         f"times, this case needs {case['periods'] + 1}")
    return run


def measure_tumbling_time_to_solution(
    points: int = 48,
    interface_width: float = 0.15,
    box_length: float = 6.0,
    reduced_volume: float = 0.9,
    capillary_number: float = 0.5,
    viscosity_ratio: float = 20.0,
    initial_inclination: float = 0.4,
    periods: int = 2,
    max_time: float = 150.0,
    output_interval: float = 0.1,
    threads: int = 1,
    progress: bool = True,
    stokes_tolerance: float | None = None,
    stored_reference: dict | None = None,
    rkc2_options: dict | None = None,
) -> dict:
    """Time to ``periods`` tumbling periods: RK4 at its stable step (the reference) against RKC2.

    Defaults are the tumbling case of docs/performance.md: τ = 0.9, C_κ = 0.5, λ = 20 (twice the
    λ_c of ε = 0.15), ε = 0.15 on 48³ in a 6 R box, the membrane of the regime map
    (:data:`TUMBLING_MEMBRANE`), from the prolate spheroid at ``initial_inclination`` (rad). Each
    run stops once θ has passed −90° ``periods + 1`` times, or at ``max_time`` (τ_κ). The period
    is the time per half-turn, as in the regime classifier; its error is relative to RK4's.

    ``stokes_tolerance``: RKC2's relative GMRES tolerance (None: the solver's default, which the
    RK4 reference always uses). ``stored_reference``: a stored report of this case (the JSON of an
    earlier measurement) whose RK4 run is taken instead of running it again; its case must match
    this one in every parameter, which is checked before RKC2 starts. ``rkc2_options``:
    parameters of the RKC2 run alone, as in :func:`measure_time_to_solution`.
    """
    if not (isinstance(periods, int) and not isinstance(periods, bool) and periods >= 1):
        raise ValueError(f"periods = {periods!r}: must be an integer >= 1")
    for name, value in (("max_time", max_time), ("capillary_number", capillary_number),
                        ("output_interval", output_interval)):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r}: must be a finite number > 0")
    common = dict(
        reduced_volume=reduced_volume, capillary_number=capillary_number,
        viscosity_ratio=viscosity_ratio, interface_width=interface_width, grid_points=points,
        box_length=box_length, initial_inclination=initial_inclination, threads=threads,
        output_interval=output_interval, snapshot_interval=1.0e9, end_time=max_time,
        **TUMBLING_MEMBRANE,
    )
    # both parameter sets and a stored reference are checked before the first run starts
    rk4_parameters = SimulationParameters(time_integrator="rk4", **common)
    own_tolerance = {} if stokes_tolerance is None else {"stokes_tolerance": stokes_tolerance}
    rkc2_parameters = SimulationParameters(time_integrator="rkc2",
                                           **{**common, **own_tolerance, **(rkc2_options or {})})
    stored = (None if stored_reference is None
              else _check_stored_reference(stored_reference, {**common, "periods": periods}))
    if progress:
        print(f"tumbling time to solution at {points}³ (λ = {viscosity_ratio:g}, C_κ = "
              f"{capillary_number:g}, ε = {interface_width:g}, L = {box_length:.4g}), "
              f"{periods} period(s):", flush=True)
    runs = {}
    if stored is not None:
        runs["rk4"] = {**stored, "stored": True}
    for name, parameters in (("rk4", rk4_parameters), ("rkc2", rkc2_parameters)):
        if name in runs:
            continue
        run = _run(parameters, progress, observers=[PassageStop(periods + 1)])
        passages, period = _period_of(run)
        runs[name] = {**{k: v for k, v in run.items() if k not in ("times", "angles")},
                      "passage_times": passages, "period": period,
                      "gamma_period": capillary_number * period,
                      "tumbled": len(passages) >= periods + 1}
    reference, candidate = runs["rk4"], runs["rkc2"]
    error = (candidate["period"] - reference["period"]) / reference["period"]
    report = {
        "case": {**common, "periods": periods, "time_integrators": ["rk4", "rkc2"]},
        "rk4": reference,
        "rkc2": candidate,
        "period_relative_error": error,
        "speedup": reference["wall_seconds"] / candidate["wall_seconds"],
    }
    report["time_to_solution"] = {"tumbling": {
        "wall_seconds": candidate["wall_seconds"],
        "reference_wall_seconds": reference["wall_seconds"],
        "speedup": report["speedup"],
        "period": candidate["period"],
        "reference_period": reference["period"],
        "period_relative_error": error,
        "rate_evaluations": candidate["rate_evaluations"],
        "reference_rate_evaluations": reference["rate_evaluations"],
        "reference": (f"rk4 at dt = {reference['time_step']:.3g} to the same "
                      f"{periods + 1} passages through -90 deg"
                      + (", from a stored report" if stored is not None else "")),
    }}
    if progress:
        print(f"  period (time per half-turn): RK4 {reference['period']:.4g}, RKC2 "
              f"{candidate['period']:.4g} τ_κ ({100 * error:+.2f} %); wall {candidate['wall_seconds']:.0f}"
              f" s against {reference['wall_seconds']:.0f} s ({report['speedup']:.1f}×)", flush=True)
    return report
