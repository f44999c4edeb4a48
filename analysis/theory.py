"""Closed-form theories of vesicles in simple shear, for comparison with the simulations.

Two approximations are implemented (docs/references.md, section 4); the spread
between them measures the theoretical uncertainty.

* Small-deformation (quasi-spherical) theory at leading order (Misbah, PRL 96, 028104 (2006);
  Vlahovska & Gracia, PRE 75, 016313 (2007); Lebedev, Turitsyn & Vergeles, PRL 99, 218101 (2007)):
  Λ = (32 + 23λ)√Δ / (8√(30π)), tank-treading iff Λ < 1 with cos 2θ = Λ, and
  λ_c = −32/23 + (120/23)√(2π/(15Δ)). Only meaningful near the sphere (v ≳ 0.95); it is defined
  at all only where Λ(λ = 1) < 1, i.e. v > 0.8018.
* Keller & Skalak, J. Fluid Mech. 120, 27 (1982): a fixed ellipsoid with a tank-treading membrane,
  dθ/dt = (γ/2)(−1 + B cos 2θ), B = r + (1 − r²)/(r[1 + f2(λ − 1)]), r = (a1² − a2²)/(a1² + a2²).
  Tank-treading iff B ≥ 1 with cos 2θ = 1/B, otherwise tumbling with γT = 2π/√(1 − B²) (T: the
  time of one half-turn, θ → θ − π). λ_c = 1 + 1/(r f2).

Conventions: v is the reduced volume τ (docs/physics.md), Δ = 4π(v^{-2/3} − 1) the excess area, λ the
viscosity ratio, angles in rad (the tables of docs/references.md are in degrees), times in units of
1/γ unless a function says otherwise. In code units (R = η_out = κ = 1) the shear rate is γ = C_κ,
so a period T in τ_κ is (γT)/C_κ.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

__all__ = [
    "excess_area",
    "spheroid_reduced_volume",
    "spheroid_semi_axes",
    "small_deformation_parameter",
    "small_deformation_angle",
    "small_deformation_critical_viscosity_ratio",
    "small_deformation_valid",
    "keller_skalak_f2",
    "keller_skalak_b",
    "keller_skalak_b_of",
    "keller_skalak_angle",
    "keller_skalak_critical_viscosity_ratio",
    "keller_skalak_tumbling_period",
    "keller_skalak_prolate_angle",
    "keller_skalak_prolate_critical_viscosity_ratio",
    "SMALL_DEFORMATION_MIN_REDUCED_VOLUME",
]


def excess_area(reduced_volume: float) -> float:
    """Return the excess area Δ = 4π(v^{-2/3} − 1) of reduced volume v (dimensionless)."""
    v = _check_reduced_volume(reduced_volume)
    return 4.0 * math.pi * (v ** (-2.0 / 3.0) - 1.0)


def _check_reduced_volume(reduced_volume: float) -> float:
    v = float(reduced_volume)
    if not 0.0 < v <= 1.0:
        raise ValueError(f"reduced_volume = {reduced_volume}: must be in (0, 1]")
    return v


# --------------------------------------------------------------------------- spheroids


def spheroid_reduced_volume(aspect_ratio: float) -> float:
    """Return the reduced volume of a spheroid with polar/equatorial semi-axis ratio c/a.

    c/a > 1 is prolate, c/a < 1 oblate, 1 the sphere. Closed-form spheroid areas:
    prolate A = 2πa²(1 + (c/(a e)) arcsin e), e² = 1 − a²/c²; oblate
    A = 2πa²(1 + ((1 − e²)/e) artanh e), e² = 1 − c²/a². Scale-free, so a = 1 here.
    """
    q = float(aspect_ratio)
    if q <= 0.0:
        raise ValueError(f"aspect_ratio = {aspect_ratio}: must be > 0")
    if abs(q - 1.0) < 1e-12:
        return 1.0
    if q > 1.0:
        e = math.sqrt(1.0 - 1.0 / q**2)
        area = 2.0 * math.pi * (1.0 + q / e * math.asin(e))
    else:
        e = math.sqrt(1.0 - q**2)
        area = 2.0 * math.pi * (1.0 + (1.0 - e**2) / e * math.atanh(e))
    volume = 4.0 * math.pi / 3.0 * q
    return volume / ((4.0 * math.pi / 3.0) * (area / (4.0 * math.pi)) ** 1.5)


@lru_cache(maxsize=256)
def spheroid_semi_axes(reduced_volume: float, branch: str = "prolate") -> tuple[float, float]:
    """Return (a, c): equatorial and polar semi-axes (R) of the spheroid with V = 4π/3 and v.

    ``branch`` is ``"prolate"`` (c ≥ a) or ``"oblate"`` (c ≤ a). Reproduces the table of
    docs/references.md, section 3, e.g. v = 0.9 prolate: a = 0.7988, c = 1.5673.
    """
    v = _check_reduced_volume(reduced_volume)
    if v == 1.0:
        return 1.0, 1.0
    if branch == "prolate":
        lo, hi = 1.0 + 1e-12, 2.0
        while spheroid_reduced_volume(hi) > v:
            hi *= 2.0
    elif branch == "oblate":
        lo, hi = 0.5, 1.0 - 1e-12
        while spheroid_reduced_volume(lo) > v:
            lo *= 0.5
    else:
        raise ValueError(f"branch = {branch!r}: must be 'prolate' or 'oblate'")
    q = brentq(lambda s: spheroid_reduced_volume(s) - v, lo, hi, xtol=1e-14, rtol=1e-14)
    a = q ** (-1.0 / 3.0)  # a² c = 1 for V = 4π/3
    return a, q * a


# --------------------------------------------------------------------------- small deformation

#: Below this reduced volume Λ(λ = 1) ≥ 1: the leading-order small-deformation theory predicts no
#: tank-treading at all and its formulas lose meaning (docs/references.md: outside its validity at v = 0.80).
SMALL_DEFORMATION_MIN_REDUCED_VOLUME = 0.8018


def small_deformation_parameter(reduced_volume: float, viscosity_ratio: float) -> float:
    """Return Λ = (32 + 23λ)√Δ / (8√(30π)) of the leading-order quasi-spherical theory."""
    delta = excess_area(reduced_volume)
    return (32.0 + 23.0 * float(viscosity_ratio)) * math.sqrt(delta) / (8.0 * math.sqrt(30.0 * math.pi))


def small_deformation_valid(reduced_volume: float) -> bool:
    """Return whether the leading-order theory predicts tank-treading at λ = 1 (Λ(1) < 1)."""
    return small_deformation_parameter(reduced_volume, 1.0) < 1.0


def small_deformation_angle(reduced_volume: float, viscosity_ratio: float) -> float:
    """Return the tank-treading angle θ = ½ arccos Λ (rad); NaN where Λ ≥ 1 (no tank-treading)."""
    lam = small_deformation_parameter(reduced_volume, viscosity_ratio)
    if lam >= 1.0:
        return math.nan
    return 0.5 * math.acos(lam)


def small_deformation_critical_viscosity_ratio(reduced_volume: float) -> float:
    """Return λ_c = −32/23 + (120/23)√(2π/(15Δ)); NaN where the theory is not defined (Λ(1) ≥ 1)."""
    if reduced_volume >= 1.0:
        return math.inf
    if not small_deformation_valid(reduced_volume):
        return math.nan
    delta = excess_area(reduced_volume)
    return -32.0 / 23.0 + (120.0 / 23.0) * math.sqrt(2.0 * math.pi / (15.0 * delta))


# --------------------------------------------------------------------------- Keller–Skalak


def keller_skalak_f2(a1: float, a2: float, a3: float) -> float:
    """Return the Keller–Skalak shape factor f2 (dimensionless; 2/5 for a sphere).

    f2 = ½ a1 a2 a3 (a1² + a2²) ∫₀^∞ ds / [(a1² + s)(a2² + s) √((a1² + s)(a2² + s)(a3² + s))],
    integrated with scipy.integrate.quad. a1, a2: semi-axes in the shear plane; a3: along the
    vorticity.
    """
    a1, a2, a3 = (float(a) for a in (a1, a2, a3))
    if min(a1, a2, a3) <= 0.0:
        raise ValueError(f"semi-axes ({a1}, {a2}, {a3}): must all be > 0")
    s1, s2, s3 = a1**2, a2**2, a3**2

    def integrand(s):
        return 1.0 / ((s1 + s) * (s2 + s) * math.sqrt((s1 + s) * (s2 + s) * (s3 + s)))

    integral, _ = quad(integrand, 0.0, math.inf, epsabs=0.0, epsrel=1e-11, limit=200)
    return 0.5 * a1 * a2 * a3 * (s1 + s2) * integral


def _shape_r(a1: float, a2: float) -> float:
    return (a1**2 - a2**2) / (a1**2 + a2**2)


def keller_skalak_b_of(r, f2, viscosity_ratio):
    """Return B = r + (1 − r²)/(r[1 + f2(λ − 1)]) from the shape constants r ∈ (0, 1] and f2 > 0
    (scalars or NumPy arrays): the form the validation fits to measured B(λ)."""
    return r + (1.0 - r * r) / (r * (1.0 + f2 * (viscosity_ratio - 1.0)))


def keller_skalak_b(a1: float, a2: float, a3: float, viscosity_ratio: float) -> float:
    """Return B of the Keller–Skalak equation (:func:`keller_skalak_b_of`) for an ellipsoid with
    semi-axes a1, a2 (shear plane) and a3; inf for a1 = a2."""
    r = _shape_r(a1, a2)
    if r <= 0.0:
        return math.inf
    return float(keller_skalak_b_of(r, keller_skalak_f2(a1, a2, a3), float(viscosity_ratio)))


def keller_skalak_angle(a1: float, a2: float, a3: float, viscosity_ratio: float) -> float:
    """Return the tank-treading angle θ = ½ arccos(1/B) (rad); NaN if B < 1 (tumbling)."""
    b = keller_skalak_b(a1, a2, a3, viscosity_ratio)
    if b < 1.0:
        return math.nan
    return 0.5 * math.acos(1.0 / b)


def keller_skalak_critical_viscosity_ratio(a1: float, a2: float, a3: float) -> float:
    """Return λ_c = 1 + 1/(r f2), the viscosity ratio where B = 1 (tank-treading ↔ tumbling)."""
    r = _shape_r(a1, a2)
    if r <= 0.0:
        return math.inf
    return 1.0 + 1.0 / (r * keller_skalak_f2(a1, a2, a3))


def keller_skalak_tumbling_period(
    a1: float, a2: float, a3: float, viscosity_ratio: float
) -> float:
    """Return γT = 2π/√(1 − B²), the dimensionless time of one half-turn; NaN if tank-treading."""
    b = keller_skalak_b(a1, a2, a3, viscosity_ratio)
    if b >= 1.0:
        return math.nan
    return 2.0 * math.pi / math.sqrt(1.0 - b**2)


def _prolate_axes(reduced_volume: float) -> tuple[float, float, float]:
    a, c = spheroid_semi_axes(float(reduced_volume), "prolate")
    return c, a, a


def keller_skalak_prolate_angle(reduced_volume: float, viscosity_ratio: float) -> float:
    """Return the Keller–Skalak θ (rad) of the prolate spheroid of reduced volume v (axis in plane).

    docs/references.md, section 4: v = 0.9, λ = 1 gives 27.0°.
    """
    if reduced_volume >= 1.0:
        return math.pi / 4.0
    return keller_skalak_angle(*_prolate_axes(reduced_volume), viscosity_ratio)


def keller_skalak_prolate_critical_viscosity_ratio(reduced_volume: float) -> float:
    """Return the Keller–Skalak λ_c of the prolate spheroid of reduced volume v (v = 0.9: 5.27)."""
    if reduced_volume >= 1.0:
        return math.inf
    return keller_skalak_critical_viscosity_ratio(*_prolate_axes(reduced_volume))


def keller_skalak_prolate_tumbling_period(reduced_volume: float, viscosity_ratio: float) -> float:
    """Return γT per half-turn (:func:`keller_skalak_tumbling_period`) of the prolate spheroid of
    reduced volume v; NaN where it tank-treads (λ below λ_c) and for the sphere."""
    if reduced_volume >= 1.0:
        return math.nan
    return keller_skalak_tumbling_period(*_prolate_axes(reduced_volume), viscosity_ratio)


def vectorize(func):
    """Return a NumPy-vectorised version of one of the scalar theory functions (float output)."""
    return np.vectorize(func, otypes=[float])
