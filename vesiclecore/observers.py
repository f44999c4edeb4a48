"""Scheduled observers of the time loop: health checks, the settle test, checkpoints, progress.

The loop of :class:`vesiclecore.simulation.Simulation` only advances the state and takes a sample
every ``output_interval``; everything around that is an observer with a schedule, in the manner
of Dedalus' file handlers and Oceananigans' callbacks. An observer is called with the simulation
when its schedule is due and returns ``None`` to go on, or a reason to stop the run early (the
settle test); a health check raises :class:`UnhealthyState`, which fails the run with that reason
and keeps the last good state.

Schedules: :class:`OnSample` (after every recorded sample), :class:`EverySteps`,
:class:`EveryWallSeconds` and :class:`AnyOf`. Observers of the samples run in their list order
(health before the settle test); step observers after every step.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["UnhealthyState", "OnSample", "EverySteps", "EverySimulatedTime", "EveryWallSeconds",
           "AnyOf", "Observer", "FiniteFields", "HealthCheck", "SettleTest", "PassageStop",
           "Checkpointer", "ProgressReporter", "passage_times", "tension_instability_hint"]


class UnhealthyState(Exception):
    """The numerical state became unhealthy; the message is the run's failure reason."""


# ------------------------------------------------------------------------------ schedules
class OnSample:
    """Due after every recorded sample (every ``output_interval``)."""

    def due(self, step: int, wall: float) -> bool:
        return True


@dataclass
class EverySteps:
    """Due every ``steps`` time steps."""

    steps: int

    def due(self, step: int, wall: float) -> bool:
        return step % self.steps == 0


class EverySimulatedTime:
    """Due once the simulated time, read from ``clock`` (τ_κ), has reached the next multiple of
    ``interval`` (τ_κ): the schedule of a run whose steps vary (``time_step_control:
    adaptive``), where a count of steps is no measure of time."""

    def __init__(self, interval: float, clock):
        self.interval = float(interval)
        self.clock = clock
        self.next = self._after(clock())

    def _after(self, now: float) -> float:
        return (math.floor(now / self.interval + 1e-9) + 1) * self.interval

    def due(self, step: int, wall: float) -> bool:
        now = self.clock()
        if now >= self.next - 1e-12:
            self.next = self._after(now)
            return True
        return False


@dataclass
class EveryWallSeconds:
    """Due once ``seconds`` of wall time have passed since it was last due (or since ``start``)."""

    seconds: float
    start: float = field(default_factory=time.perf_counter)

    def due(self, step: int, wall: float) -> bool:
        if wall - self.start > self.seconds:
            self.start = wall
            return True
        return False


@dataclass
class AnyOf:
    """Due when any of its schedules is; every wall-clock schedule among them restarts then."""

    schedules: tuple

    def due(self, step: int, wall: float) -> bool:
        fired = [schedule.due(step, wall) for schedule in self.schedules]
        if any(fired):
            for schedule in self.schedules:
                if isinstance(schedule, EveryWallSeconds):
                    schedule.start = wall
            return True
        return False


# ------------------------------------------------------------------------------ observers
class Observer:
    """Something done to a running simulation on a schedule."""

    schedule = OnSample()

    def __call__(self, simulation) -> str | None:
        raise NotImplementedError


class FiniteFields(Observer):
    """Fail the run as soon as φ or σ holds NaN or Inf (after every step)."""

    schedule = EverySteps(1)

    def __call__(self, simulation):
        if not (math.isfinite(float(simulation.phi.sum()))
                and math.isfinite(float(simulation.sigma.sum()))):
            raise UnhealthyState(f"NaN or Inf in the fields at t = {simulation.time:.6g} "
                                 f"(step {simulation.step_index})")


class HealthCheck(Observer):
    """Fail the run when the φ = 0 area or volume drifts beyond ``max_area_drift`` /
    ``max_volume_drift`` (relative to the first sample) or the max local stretch exceeds
    ``max_local_stretch_limit`` (1/τ_κ), checked on every sample."""

    def __call__(self, simulation):
        p = simulation.parameters
        sample, first = simulation.samples[-1], simulation.samples[0]
        where = f"at t = {simulation.time:.6g} (step {simulation.step_index})"
        area_drift = abs(sample.area / first.area - 1.0)
        volume_drift = abs(sample.volume / first.volume - 1.0)
        if not area_drift <= p.max_area_drift:
            raise UnhealthyState(f"area drift {area_drift:.3g} beyond max_area_drift = "
                                 f"{p.max_area_drift:g} {where}")
        if not volume_drift <= p.max_volume_drift:
            raise UnhealthyState(f"volume drift {volume_drift:.3g} beyond max_volume_drift = "
                                 f"{p.max_volume_drift:g} {where}")
        if not sample.max_local_stretch <= p.max_local_stretch_limit:
            raise UnhealthyState(f"max local stretch {sample.max_local_stretch:.3g} beyond "
                                 f"max_local_stretch_limit = {p.max_local_stretch_limit:g} {where}")


def remaining_approach(times, energies, window: float) -> float:
    """Relative distance of E_b from the limit of its approach, from the last two windows.

    With E_1, E_2, E_3 the energies at t − 2w, t − w and t (nearest samples), the differences
    d_1 = E_2 − E_1 and d_2 = E_3 − E_2 of an exponential approach E∞ + A e^{−t/T} fall by
    r = d_2/d_1 = e^{−w/T} per window, so what is left is the geometric tail
    E_3 − E∞ = d_2 r/(1 − r) (Aitken's Δ²). Returned: |E_3 − E∞| / |E_3|, plus the variation over
    the last window (what a window test alone measures), so that noise at the floor counts too.

    A slow approach (T ≫ w) changes little per window while far from its limit; this measure
    stays large there, where a window of small changes would call it settled.

    Returns
    -------
    float ≥ 0; ``inf`` while E_b is not yet decelerating (r ≥ 1, same signs: a drift or the early
    transient). When d_1 and d_2 differ in sign (an oscillation or noise), the variation over the
    last window alone.
    """
    times = np.asarray(times, dtype=float)
    energies = np.asarray(energies, dtype=float)
    t_now = times[-1]
    indices = [int(np.argmin(np.abs(times - (t_now - k * window)))) for k in (2, 1, 0)]
    e1, e2, e3 = energies[indices]
    scale = abs(e3)
    last = energies[times >= t_now - window]
    variation = float(last.max() - last.min()) / scale
    d1, d2 = e2 - e1, e3 - e2
    if d1 == 0.0 or d2 == 0.0 or (d1 > 0) != (d2 > 0):
        return variation
    ratio = d2 / d1
    if ratio >= 1.0:
        return math.inf
    return abs(d2 * ratio / (1.0 - ratio)) / scale + variation


class SettleTest(Observer):
    """Stop the run once it has reached its steady regime (``stop_when_settled``).

    Shear: the unwrapped angle varies by less than ``settle_tolerance`` (rad) over the last
    ``settle_window`` (τ_κ). Relaxation, ``settle_criterion = approach`` (default): the bending
    energy is within ``settle_tolerance`` (relative) of the limit of its approach,
    :func:`remaining_approach`; ``window``: it varies by less than that over the last window.
    Not before two windows have passed.
    """

    def __call__(self, simulation):
        p, samples = simulation.parameters, simulation.samples
        if samples[-1].time - samples[0].time < 2.0 * p.settle_window:
            return None
        t_now = samples[-1].time
        if p.capillary_number > 0:
            window = [i for i, s in enumerate(samples) if s.time >= t_now - p.settle_window]
            values = np.array([simulation.unwrapped[i] for i in window])
            distance = float(values.max() - values.min())
        else:
            recent = [s for s in samples if s.time >= t_now - 2.0 * p.settle_window - 1e-12]
            times = np.array([s.time for s in recent])
            energies = np.array([s.bending_energy for s in recent])
            if p.settle_criterion == "approach":
                distance = remaining_approach(times, energies, p.settle_window)
            else:
                last = energies[times >= t_now - p.settle_window]
                distance = float((last.max() - last.min()) / abs(energies[-1]))
        return "settled" if distance < p.settle_tolerance else None


def passage_times(times, unwrapped) -> np.ndarray:
    """Times (τ_κ) at which a tumbling angle passes −π/2 − kπ, k = 0, 1, 2, … (ascending).

    ``unwrapped`` is the unwrapped inclination θ(t) (rad) of a vesicle in the shear flow of this
    solver, which tumbles with θ decreasing; each level is the long axis crossing the gradient
    direction, once per half-turn. The first time the series reaches a level is interpolated
    linearly between the two samples around it; levels the series never reaches are absent.
    """
    t = np.asarray(times, dtype=float)
    u = np.asarray(unwrapped, dtype=float)
    if u.size < 2:
        return np.empty(0)
    passed = -math.pi / 2 - u  # grows by π per half-turn; ≥ kπ once level k is reached
    crossings = []
    k = 0
    while np.max(passed) >= k * math.pi:
        j = int(np.argmax(passed >= k * math.pi))
        if j == 0:  # already beyond the level at the first sample: no crossing to time
            k += 1
            continue
        p0, p1 = passed[j - 1], passed[j]
        crossings.append(t[j - 1] + (k * math.pi - p0) / (p1 - p0) * (t[j] - t[j - 1]))
        k += 1
    return np.array(crossings)


class PassageStop(Observer):
    """Stop a tumbling run once its angle has passed ``passages`` levels −π/2 − kπ
    (:func:`passage_times`), i.e. after ``passages − 1`` full periods from the first passage."""

    def __init__(self, passages: int):
        if not (isinstance(passages, int) and passages >= 1):
            raise ValueError(f"passages = {passages!r}: must be an integer >= 1")
        self.passages = passages

    def __call__(self, simulation):
        theta = simulation.unwrapped[-1]
        passed = math.floor((-math.pi / 2 - theta) / math.pi) + 1
        return f"passed -90 deg {self.passages} times" if passed >= self.passages else None


class Checkpointer(Observer):
    """Write the checkpoint on ``interval`` (``checkpoint_interval`` as an :class:`EverySteps`
    or :class:`EverySimulatedTime` schedule, or None) and every ``checkpoint_wall_seconds`` of
    wall time."""

    def __init__(self, interval, wall_seconds: float):
        wall = EveryWallSeconds(wall_seconds)
        self.schedule = AnyOf((interval, wall)) if interval is not None else wall

    def __call__(self, simulation):
        simulation.write_checkpoint()


class ProgressReporter(Observer):
    """One line on stderr every ``seconds`` of wall time: time, state, step rate and ETA (from
    the simulated time per wall second, so that it holds for an adaptive step too)."""

    def __init__(self, seconds: float, first_step: int, first_time: float = 0.0):
        self.schedule = EveryWallSeconds(seconds)
        self.first_step = first_step
        self.first_time = first_time
        self.start = time.perf_counter()

    def __call__(self, simulation):
        s = simulation.samples[-1] if simulation.samples else None
        elapsed = time.perf_counter() - self.start
        p = simulation.parameters
        fraction = simulation.time / p.end_time
        message = f"t = {simulation.time:.4g}/{p.end_time:g} ({100 * fraction:.1f} %)"
        if s is not None:
            message += (f"  E_b/8pi = {s.bending_energy / (8 * math.pi):.5f}"
                        f"  theta = {math.degrees(s.inclination_angle):.2f} deg"
                        f"  area drift = {s.area / simulation.samples[0].area - 1:+.2e}")
        rate = (simulation.step_index - self.first_step) / elapsed if elapsed > 0 else 0.0
        message += f"  {rate:.3g} steps/s  {elapsed:.0f} s elapsed"
        advanced = simulation.time - self.first_time
        if advanced > 0 and elapsed > 0:
            message += f", ETA {(p.end_time - simulation.time) * elapsed / advanced:.0f} s"
        print(message, file=sys.stderr, flush=True)


#: growth of the max local stretch over a run that makes a failure name the tension's grid mode
STRETCH_GROWTH_FOR_HINT = 10.0


def tension_instability_hint(stretch_history, tension_diffusion_time: float,
                             tension_grid_damping: float = 0.0) -> str:
    """A sentence to append to a failure reason when the local stretch ran away before it.

    The grid-scale tension mode of strong shear (docs/physics.md, "Tension regularisation at high
    C_κ") shows as a max local stretch |∇_s·v| that grows by an order of magnitude over the last
    samples; the remedy is the grid damping of σ (or a stronger tension diffusion). Returns ""
    when the history shows no such growth (fewer than four samples, or growth below
    ``STRETCH_GROWTH_FOR_HINT``).
    """
    history = [float(value) for value in stretch_history if math.isfinite(value)]
    if len(history) < 4:
        return ""
    early = float(np.median(history[: len(history) // 2]))
    latest = max(history[-3:])
    if early <= 0.0 or latest < STRETCH_GROWTH_FOR_HINT * early:
        return ""
    return (f"; the max local stretch grew from {early:.3g} to {latest:.3g} before the failure, the "
            f"signature of the grid-scale tension mode (of strong shear; also seen where a "
            f"stomatocyte's neck closes): raise "
            f"tension_grid_damping (now {tension_grid_damping:g}; 200 holds C_kappa = 2 and 5) or "
            f"lower tension_diffusion_time (now {tension_diffusion_time:g}; about 1 is stable at "
            f"C_kappa = 2, at a cost in area), see docs/physics.md")
