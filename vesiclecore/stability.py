"""Explicit-stability estimates of the stiff processes, and RKC2's stage count.

Used by the parameters to choose and check the time step (:mod:`vesiclecore.config`) and by the
steppers (:mod:`vesiclecore.integrator`); docs/physics.md, "Time integration". Free of Numba.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

__all__ = ["TimeStepLimits", "time_step_limits", "rkc2_stages_for", "RK4_REAL_STABILITY",
           "TIME_STEP_SAFETY", "RKC_ADVECTION_NUMBER", "RKC_MAX_ADVECTION_NUMBER", "RKC_BETA"]

#: RK4's stability limit on the negative real axis is ≈ 2.785/rate
RK4_REAL_STABILITY = 2.785
#: automatic dt is this fraction of the tightest stability estimate
TIME_STEP_SAFETY = 0.5
#: RKC2's automatic dt keeps dt |v|/h below this (near-neutral advection, see integrator.RKC2Stepper)
RKC_ADVECTION_NUMBER = 0.1
#: a user's RKC2 step beyond dt |v|/h = 0.5 is refused (|R(iy)| − 1 ≈ 3e-3 per step there)
RKC_MAX_ADVECTION_NUMBER = 0.5
#: real stability interval of damped RKC2 with s stages ≈ RKC_BETA s² (damping 2/13)
RKC_BETA = 0.653


def rkc2_stages_for(time_step: float, spectral_radius: float) -> int:
    """Return the number of stages that makes RKC2 stable for dt·ρ (with one stage of margin)."""
    return max(2, int(math.ceil(math.sqrt(time_step * spectral_radius / RKC_BETA))) + 1)


@dataclass(frozen=True)
class TimeStepLimits:
    """Explicit-stability estimates of RK4 for the stiff processes, in τ_κ (docs/physics.md,
    "Time integration")."""

    tension: float
    bending: float
    advection: float
    phase_field: float

    @property
    def tightest(self) -> float:
        return min(self.tension, self.bending, self.advection, self.phase_field)

    @property
    def stiff_spectral_radius(self) -> float:
        """ρ of the stiff real-axis processes, with the factor-2 margin of the RK4 step (1/τ_κ)."""
        return RK4_REAL_STABILITY / (TIME_STEP_SAFETY * min(self.tension, self.bending,
                                                            self.phase_field))

    @property
    def limiting_process(self) -> str:
        values = dataclasses.asdict(self)
        return min(values, key=values.get)


def time_step_limits(
    spacing: float,
    tension_stiffness: float,
    viscosity_ratio: float,
    interface_width: float,
    phase_field_relaxation_time: float,
    box_length: float,
    capillary_number: float,
) -> TimeStepLimits:
    """Return the RK4 stability estimates for a grid of spacing h.

    Central differences resolve wavenumbers up to q ≈ 1/h. A membrane mode relaxes at
    ≈ T q/(η_in + η_out) under tension and ≈ κ q³/(2(η_in + η_out)) under bending; the phase
    field diffuses at ε_φ ε² λ_max with λ_max = 16/(3h²) the largest eigenvalue of the 19-point
    Laplacian; advection by |v| ≲ γ L/2 + 1 has the RK4 imaginary-axis limit 2√2 h/|v|.
    """
    q = 1.0 / spacing
    viscosity_sum = 1.0 + viscosity_ratio
    tension_rate = tension_stiffness * q / viscosity_sum
    bending_rate = q**3 / (2.0 * viscosity_sum)
    diffusion_rate = interface_width**2 * (16.0 / 3.0) * q * q / phase_field_relaxation_time
    speed = capillary_number * box_length / 2.0 + 1.0
    return TimeStepLimits(
        tension=RK4_REAL_STABILITY / tension_rate,
        bending=RK4_REAL_STABILITY / bending_rate,
        advection=2.0 * math.sqrt(2.0) * spacing / speed,
        phase_field=RK4_REAL_STABILITY / diffusion_rate,
    )
