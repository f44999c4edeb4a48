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
from vesiclecore.stability import RKC_BETA, RKC_EDGE_ADVECTION_NUMBER

__all__ = ["proposed_time_step", "advection_time_step", "max_flow_speed", "landing_time_step",
           "stage_limited_time_step",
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
