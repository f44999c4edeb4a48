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

__all__ = ["UnhealthyState", "OnSample", "EverySteps", "EveryWallSeconds", "AnyOf", "Observer",
           "FiniteFields", "HealthCheck", "SettleTest", "Checkpointer", "ProgressReporter"]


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


class SettleTest(Observer):
    """Stop the run once it has reached its steady regime (``stop_when_settled``).

    Shear: the unwrapped angle varies by less than ``settle_tolerance`` (rad) over the last
    ``settle_window`` (τ_κ). Relaxation: the bending energy varies by less than
    ``settle_tolerance`` (relative) over that window. Not before two windows have passed.
    """

    def __call__(self, simulation):
        p, samples = simulation.parameters, simulation.samples
        if samples[-1].time - samples[0].time < 2.0 * p.settle_window:
            return None
        t_now = samples[-1].time
        window = [i for i, s in enumerate(samples) if s.time >= t_now - p.settle_window]
        if p.capillary_number > 0:
            values = np.array([simulation.unwrapped[i] for i in window])
            variation = float(values.max() - values.min())
        else:
            energies = np.array([samples[i].bending_energy for i in window])
            variation = float((energies.max() - energies.min()) / abs(energies[-1]))
        return "settled" if variation < p.settle_tolerance else None


class Checkpointer(Observer):
    """Write the checkpoint every ``checkpoint_interval`` (as steps) and every
    ``checkpoint_wall_seconds`` of wall time."""

    def __init__(self, steps: int | None, wall_seconds: float):
        wall = EveryWallSeconds(wall_seconds)
        self.schedule = AnyOf((EverySteps(steps), wall)) if steps is not None else wall

    def __call__(self, simulation):
        simulation.write_checkpoint()


class ProgressReporter(Observer):
    """One line on stderr every ``seconds`` of wall time: time, state, step rate and ETA."""

    def __init__(self, seconds: float, first_step: int):
        self.schedule = EveryWallSeconds(seconds)
        self.first_step = first_step
        self.start = time.perf_counter()

    def __call__(self, simulation):
        s = simulation.samples[-1] if simulation.samples else None
        elapsed = time.perf_counter() - self.start
        p = simulation.parameters
        fraction = simulation.step_index / simulation.total_steps
        message = f"t = {simulation.time:.4g}/{p.end_time:g} ({100 * fraction:.1f} %)"
        if s is not None:
            message += (f"  E_b/8pi = {s.bending_energy / (8 * math.pi):.5f}"
                        f"  theta = {math.degrees(s.inclination_angle):.2f} deg"
                        f"  area drift = {s.area / simulation.samples[0].area - 1:+.2e}")
        rate = (simulation.step_index - self.first_step) / elapsed if elapsed > 0 else 0.0
        message += f"  {rate:.3g} steps/s  {elapsed:.0f} s elapsed"
        if rate > 0:
            message += f", ETA {(simulation.total_steps - simulation.step_index) / rate:.0f} s"
        print(message, file=sys.stderr, flush=True)
