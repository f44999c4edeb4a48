"""The adaptive time step of RKC2 (``time_step_control: adaptive``).

After every step the next dt follows from the step's local error estimate
(:meth:`vesiclecore.integrator.RKC2Stepper.step_with_error`, O(dt³)) and from the advection speed
the run measures, and a step that misses the tolerance is repeated with a smaller dt
(docs/physics.md, "Adaptive time step"). The stiff processes do not limit dt: RKC2's stage count
follows dt (:func:`vesiclecore.stability.rkc2_stages_for`).
"""

from __future__ import annotations

import math

import numpy as np

from vesiclecore._runtime import jit
from vesiclecore.integrator import RKC2_ERROR_ORDER
from vesiclecore.limits import MAX_RKC_STAGES
from vesiclecore.observers import UnhealthyState
from vesiclecore.stability import RKC_BETA, RKC_EDGE_ADVECTION_NUMBER

__all__ = ["proposed_time_step", "advection_time_step", "max_flow_speed", "landing_time_step",
           "stage_limited_time_step", "AdaptiveTimeStep",
           "STEP_SAFETY", "MAX_STEP_GROWTH", "MAX_STEP_SHRINK", "MIN_STEP_FRACTION"]

#: the next dt aims at this fraction of the tolerance
STEP_SAFETY = 0.8
#: dt grows by at most this factor per step (the stage count follows it as √dt)
MAX_STEP_GROWTH = 2.0
#: and shrinks by at most this factor (a non-finite estimate shrinks it by this)
MAX_STEP_SHRINK = 0.2
#: a run whose dt falls below this fraction of its first dt fails (the state cannot be advanced)
MIN_STEP_FRACTION = 1e-4


def proposed_time_step(time_step: float, error_ratio: float) -> float:
    """Return the next dt after a step of ``time_step`` with error/tolerance ``error_ratio``.

    dt · 0.8 (1/ratio)^(1/3), the exponent of the O(dt³) estimate, between 0.2 and 2 times dt;
    a non-finite ratio (a blown-up step) gives the smallest factor.
    """
    if not math.isfinite(error_ratio):
        return MAX_STEP_SHRINK * time_step
    if error_ratio <= 0.0:
        return MAX_STEP_GROWTH * time_step
    factor = STEP_SAFETY * error_ratio ** (-1.0 / RKC2_ERROR_ORDER)
    return time_step * min(MAX_STEP_GROWTH, max(MAX_STEP_SHRINK, factor))


@jit
def _max_squared_speed(ux, uy, uz):
    """max of ux² + uy² + uz² over the grid (contiguous arrays of one shape)."""
    flat = ux.size
    fx, fy, fz = ux.reshape(flat), uy.reshape(flat), uz.reshape(flat)
    largest = 0.0
    for index in range(flat):
        largest = max(largest, fx[index] ** 2 + fy[index] ** 2 + fz[index] ** 2)
    return largest


def max_flow_speed(velocity: np.ndarray) -> float:
    """Return max |u| (R/τ_κ) of a velocity field of shape (3, N, N, N)."""
    return math.sqrt(_max_squared_speed(velocity[0], velocity[1], velocity[2]))


def advection_time_step(spacing: float, shear_rate: float, box_length: float,
                        disturbance_speed: float) -> float:
    """Return the largest dt (τ_κ) that keeps the advection number dt |v|/h at
    :data:`vesiclecore.stability.RKC_EDGE_ADVECTION_NUMBER` everywhere in the box.

    |v| ≤ γ L/2 + max |u|: the imposed shear at the box edge plus the largest disturbance the run
    has measured (σ is advected in the whole box). Infinite without any flow.
    """
    speed = shear_rate * box_length / 2.0 + disturbance_speed
    if speed <= 0.0:
        return math.inf
    return RKC_EDGE_ADVECTION_NUMBER * spacing / speed


def stage_limited_time_step(spectral_radius: float) -> float:
    """Return the largest dt (τ_κ) whose RKC2 step needs at most
    :data:`vesiclecore.limits.MAX_RKC_STAGES` stages for the stiff spectral radius ρ (1/τ_κ)
    (:func:`vesiclecore.stability.rkc2_stages_for` with its stage of margin)."""
    return RKC_BETA * (MAX_RKC_STAGES - 1) ** 2 / spectral_radius


def landing_time_step(time_step: float, remaining: float) -> tuple[float, bool]:
    """Return (dt, lands): the step to take towards an output time ``remaining`` ahead.

    The whole remainder when dt reaches it (the step lands on the output time), half of it when
    dt covers more than half (two equal steps instead of a full one and a sliver), dt otherwise.
    """
    if time_step >= remaining * (1.0 - 1e-9):
        return remaining, True
    if time_step > 0.5 * remaining:
        return 0.5 * remaining, False
    return time_step, False


class AdaptiveTimeStep:
    """The adaptive step of one run: where it stands and how it advances.

    Holds the time reached, the output intervals completed, the dt of the next step, the flow
    speed that bounds it, the rejected steps and the range of accepted dt and stage counts; a
    checkpoint stores what a resumed run needs to continue bit for bit (at λ = 1).
    """

    def __init__(self, first_time_step: float, output_interval: float, end_time: float,
                 snapshot_interval: float, tolerance: float, spacing: float, shear_rate: float,
                 box_length: float, spectral_radius: float, max_time_step: float = math.inf):
        self.first_time_step = float(first_time_step)
        self.output_interval = float(output_interval)
        self.end_time = float(end_time)
        self.tolerance = float(tolerance)
        self.spacing, self.shear_rate, self.box_length = spacing, shear_rate, box_length
        #: the dt of MAX_RKC_STAGES stages, and ``max_time_step`` (the tension's extension)
        self.largest_time_step = min(stage_limited_time_step(spectral_radius), max_time_step)
        self.total_outputs = max(1, math.ceil(self.end_time / self.output_interval - 1e-9))
        self.outputs_per_snapshot = max(1, round(snapshot_interval / self.output_interval))
        self.time = 0.0
        self.output_index = 0
        self.time_step = self.first_time_step
        self.rejected_steps = 0
        #: max |u| (R/τ_κ) of the state the next step starts from; None: not measured yet
        self.flow_speed: float | None = None
        self.time_step_range = [math.inf, 0.0]
        self.stages_range = [10**9, 0]

    def output_time(self, index: int) -> float:
        """Time of output ``index`` (the last one is end_time)."""
        return min(index * self.output_interval, self.end_time)

    def sample_due(self) -> bool:
        return math.isclose(self.time, self.output_time(self.output_index), rel_tol=0.0,
                            abs_tol=1e-12)

    def at_end(self) -> bool:
        return self.time >= self.end_time - 1e-12

    def snapshot_due(self) -> bool:
        return self.output_index % self.outputs_per_snapshot == 0

    def advance(self, stepper, phi: np.ndarray, sigma: np.ndarray, model) -> None:
        """Take one accepted step of ``stepper`` (an :class:`RKC2Stepper`) on (φ, σ).

        dt is the smallest of the controller's proposal, the advection bound from the flow of
        the current state (``model.velocity``) and the dt of MAX_RKC_STAGES stages, shortened to
        land on the next output time; a step whose error estimate exceeds the tolerance is
        undone and retried with the smaller dt the estimate asks for. A dt below
        MIN_STEP_FRACTION of the first one raises ``UnhealthyState`` (the run fails).
        """
        target = self.output_time(self.output_index + 1)
        if self.flow_speed is None:  # the flow of the rate at t = 0
            self.flow_speed = max_flow_speed(model.velocity)
        while True:
            bound = advection_time_step(self.spacing, self.shear_rate, self.box_length,
                                        self.flow_speed)
            planned = min(self.time_step, bound, self.largest_time_step)
            dt, lands = landing_time_step(planned, target - self.time)
            ratio = stepper.step_with_error(phi, sigma, dt) / self.tolerance
            if ratio <= 1.0:
                break
            self.rejected_steps += 1
            stepper.reject(phi, sigma)
            self.time_step = proposed_time_step(dt, ratio)
            if self.time_step < MIN_STEP_FRACTION * self.first_time_step:
                raise UnhealthyState(
                    f"adaptive time step fell to {self.time_step:.3g} (below "
                    f"{MIN_STEP_FRACTION:g} of the first, {self.first_time_step:.3g}): error "
                    f"estimate {ratio:.3g} times time_step_tolerance at t = {self.time:.6g}")
        stepper.accept()
        self.flow_speed = max_flow_speed(model.velocity)  # the flow at the new state
        proposal = proposed_time_step(dt, ratio)
        # a step shortened to an output time or a bound does not hold back the next one
        self.time_step = max(proposal, self.time_step) if dt < self.time_step else proposal
        self.time_step_range = [min(self.time_step_range[0], dt), max(self.time_step_range[1], dt)]
        stages = stepper.last_stages
        self.stages_range = [min(self.stages_range[0], stages), max(self.stages_range[1], stages)]
        if lands:
            self.output_index += 1
            self.time = self.output_time(self.output_index)
        else:
            self.time += dt

    def checkpoint_attributes(self) -> dict:
        """The run-file attributes a resumed run continues from (besides ``final_time``)."""
        return {"adaptive_time_step": self.time_step, "rejected_steps": self.rejected_steps,
                "adaptive_flow_speed": (self.flow_speed if self.flow_speed is not None
                                        else math.nan)}

    def resume(self, time_reached: float, stored) -> None:
        """Continue from a checkpoint at ``time_reached`` with its attributes ``stored``."""
        self.time = float(time_reached)
        self.output_index = int(math.floor(self.time / self.output_interval + 1e-9))
        self.time_step = float(stored["adaptive_time_step"])
        self.rejected_steps = int(stored["rejected_steps"])
        speed = float(stored["adaptive_flow_speed"])
        self.flow_speed = speed if math.isfinite(speed) else None

    def state(self) -> tuple:
        """What :meth:`restore` needs to return to this point (a failed run's last good state)."""
        return self.time, self.output_index, self.time_step, self.flow_speed

    def restore(self, state: tuple) -> None:
        self.time, self.output_index, self.time_step, self.flow_speed = state

    def describe(self) -> str:
        """The range of dt and stages so far, for the run file's integrator description."""
        if self.time_step_range[1] == 0.0:
            return f"RKC2 with an adaptive dt from {self.first_time_step:.3g} tau_kappa"
        low, high = self.time_step_range
        fewest, most = self.stages_range
        return (f"RKC2 with an adaptive dt of {low:.3g}-{high:.3g} tau_kappa ({fewest}-{most} "
                f"stages, {self.rejected_steps} steps rejected)")
