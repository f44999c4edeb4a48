"""Explicit-stability estimates of the stiff processes, and RKC2's stage count.

Used by the parameters to choose and check the time step (:mod:`vesiclecore.config`) and by the
steppers (:mod:`vesiclecore.integrator`); docs/physics.md, "Time integration". Free of Numba.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

__all__ = ["TimeStepLimits", "time_step_limits", "rkc2_stages_for", "rkc2_time_step",
           "advection_speeds", "RK4_REAL_STABILITY", "TIME_STEP_SAFETY",
           "RKC_MEMBRANE_ADVECTION_NUMBER", "RKC_EDGE_ADVECTION_NUMBER",
           "RKC_MAX_ADVECTION_NUMBER", "RKC_BETA", "DISTURBANCE_SPEED",
           "LAPLACIAN_MAX_EIGENVALUE_FACTOR"]

#: RK4's stability limit on the negative real axis is ≈ 2.785/rate
RK4_REAL_STABILITY = 2.785
#: automatic dt is this fraction of the tightest stability estimate
TIME_STEP_SAFETY = 0.5
#: RKC2's automatic dt keeps dt |v|/h at the membrane below this (with |v| the bound of
#: :func:`advection_speeds`, about twice the measured speeds): |R(iy)| − 1 ≈ 2.2e-3 per step, far
#: below the damping of the membrane's shape and tension modes; measured stable at twice it
RKC_MEMBRANE_ADVECTION_NUMBER = 0.5
#: ... and at the box edge, where only σ is advected (φ = 1 there, its modes damped at 2/τ_φ):
#: |R(iy)| − 1 ≈ 2.2e-3 per step for the grid-scale σ modes, which D_σ q² dt offsets
RKC_EDGE_ADVECTION_NUMBER = 0.5
#: a user's RKC2 step beyond dt |v|/h = 0.8 at the box edge is refused (|R(iy)| − 1 ≈ 1.5e-2)
RKC_MAX_ADVECTION_NUMBER = 0.8
#: bound of the flow of bending relaxation (R/τ_κ): measured |u| ≤ 0.6 at the start of
#: relaxations from spheroids of τ ≥ 0.7, falling to ≈ 0.15 within 0.3 τ_κ
DISTURBANCE_SPEED = 1.0
#: Λ h² with Λ the largest eigenvalue of the 19-point Laplacian (the (π/h, π/h, 0) mode)
LAPLACIAN_MAX_EIGENVALUE_FACTOR = 16.0 / 3.0
#: real stability interval of damped RKC2 with s stages ≈ RKC_BETA s² (damping 2/13)
RKC_BETA = 0.653
#: RKC2's dt is held below this many τ_e of the tension's extension (``tension_extension_strain``):
#: the extension's decay rates are complex (a disc of radius 1/τ_e about −1/τ_e), outside the
#: thin band about the real axis that RKC2's stages make stable; measured at C_κ = 10, stable at
#: dt/τ_e = 2.5 (48³) and 3 (32³), failing within 0.06 τ_κ at 5 (docs/physics.md, "Extending
#: the membrane's tension off φ = 0")
RKC_EXTENSION_STEP_RATIO = 2.0


def rkc2_stages_for(time_step: float, spectral_radius: float) -> int:
    """Return the number of stages that makes RKC2 stable for dt·ρ (with one stage of margin)."""
    return max(2, int(math.ceil(math.sqrt(time_step * spectral_radius / RKC_BETA))) + 1)


def advection_speeds(shear_rate: float, box_length: float, membrane_extent: float):
    """Return bounds of the advection speed (at the membrane, at the box edge) in R/τ_κ.

    At the membrane: the imposed shear γ a at the membrane's half-extent a, the disturbance of
    the same size that the membrane's surface flow adds (tank-treading: |u| ≈ 0.5–1.5 γ a,
    largest at start-up while σ builds up), and :data:`DISTURBANCE_SPEED` for the flows of
    bending relaxation. At the box edge: γ L/2 + :data:`DISTURBANCE_SPEED`.
    """
    return (2.0 * shear_rate * membrane_extent + DISTURBANCE_SPEED,
            shear_rate * box_length / 2.0 + DISTURBANCE_SPEED)


def rkc2_time_step(spacing: float, shear_rate: float, box_length: float, membrane_extent: float,
                   max_time_step: float) -> float:
    """RKC2's automatic dt (τ_κ) before rounding to the sampling: the advection numbers
    dt |v|/h at the membrane and at the box edge stay below :data:`RKC_MEMBRANE_ADVECTION_NUMBER`
    and :data:`RKC_EDGE_ADVECTION_NUMBER`, and dt below the accuracy bound ``max_time_step``.

    The stiff processes do not enter: RKC2's stage count absorbs them (:func:`rkc2_stages_for`).
    φ changes only near the membrane, so its advection is resolved where it matters; σ is
    advected in the whole box, so the box edge keeps a looser bound (docs/physics.md, "Time
    integration").
    """
    membrane_speed, edge_speed = advection_speeds(shear_rate, box_length, membrane_extent)
    return min(RKC_MEMBRANE_ADVECTION_NUMBER * spacing / membrane_speed,
               RKC_EDGE_ADVECTION_NUMBER * spacing / edge_speed, max_time_step)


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
        """ρ of the stiff real-axis processes (1/τ_κ): the sum of their decay rates, which
        bounds the spectral radius of their sum where their operators commute and is the estimate
        otherwise (checked against the earlier 2 × largest rate: docs/physics.md, "Time
        integration"). RKC2's stage count keeps its own margin of one stage
        (:func:`rkc2_stages_for`); the RK4 step's factor-2 safety (:data:`TIME_STEP_SAFETY`)
        does not enter."""
        return RK4_REAL_STABILITY * (1.0 / self.tension + 1.0 / self.bending
                                     + 1.0 / self.phase_field)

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
    tension_grid_damping: float = 0.0,
) -> TimeStepLimits:
    """Return the RK4 stability estimates for a grid of spacing h.

    Central differences resolve wavenumbers up to q ≈ 1/h. A membrane mode relaxes at
    ≈ T q/(η_in + η_out) under tension and ≈ κ q³/(2(η_in + η_out)) under bending; the phase
    field diffuses at ε_φ ε² λ_max with λ_max = 16/(3h²) the largest eigenvalue of the 19-point
    Laplacian; advection by |v| ≲ γ L/2 + |u| has the RK4 imaginary-axis limit 2√2 h/|v|. The
    grid damping of σ (``tension_grid_damping``, a rate) adds to the tension's rate.
    """
    q = 1.0 / spacing
    viscosity_sum = 1.0 + viscosity_ratio
    tension_rate = tension_stiffness * q / viscosity_sum + tension_grid_damping
    bending_rate = q**3 / (2.0 * viscosity_sum)
    diffusion_rate = (interface_width**2 * LAPLACIAN_MAX_EIGENVALUE_FACTOR * q * q
                      / phase_field_relaxation_time)
    speed = capillary_number * box_length / 2.0 + DISTURBANCE_SPEED
    return TimeStepLimits(
        tension=RK4_REAL_STABILITY / tension_rate,
        bending=RK4_REAL_STABILITY / bending_rate,
        advection=2.0 * math.sqrt(2.0) * spacing / speed,
        phase_field=RK4_REAL_STABILITY / diffusion_rate,
    )
