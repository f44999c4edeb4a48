"""Initial shapes: ellipsoids of given reduced volume with V = 4π/3, from the true signed distance.

φ = tanh(d / (√2 ε)) with d the Euclidean signed distance to the ellipsoid surface (positive
outside), so the φ = 0 surface is exactly the ellipsoid and carries the target volume and reduced
volume (PHYSICS.md, "Initial condition").

Orientation: the semi-axes (a ≥ b ≥ c) lie along (x, y, z), then the shape is rotated about z by
``inclination`` (rad, from +x towards +y). A prolate spheroid has its long axis along x; an oblate
spheroid its short (symmetry) axis along y, so that both have a well-defined in-plane long axis.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from scipy.optimize import brentq
from scipy.special import elliprg

from vesiclecore._runtime import jit_parallel

__all__ = [
    "ellipsoid_area",
    "ellipsoid_reduced_volume",
    "semi_axes_for",
    "signed_distance_to_ellipsoid",
    "ellipsoid_phase_field",
]


def ellipsoid_area(a: float, b: float, c: float) -> float:
    """Return the surface area of the ellipsoid with semi-axes a, b, c (Carlson: 4π abc R_G)."""
    return float(4.0 * np.pi * a * b * c * elliprg(1.0 / a**2, 1.0 / b**2, 1.0 / c**2))


def ellipsoid_reduced_volume(a: float, b: float, c: float) -> float:
    """Return τ = V/((4π/3)(A/4π)^{3/2}) of an ellipsoid (Eq. 58)."""
    volume = 4.0 * np.pi / 3.0 * a * b * c
    area = ellipsoid_area(a, b, c)
    return float(volume / ((4.0 * np.pi / 3.0) * (area / (4.0 * np.pi)) ** 1.5))


def _unit_volume_axes(direction: np.ndarray, s: float) -> np.ndarray:
    axes = np.asarray(direction, dtype=float) ** s
    return axes / np.prod(axes) ** (1.0 / 3.0)


def semi_axes_for(initial_shape: str, reduced_volume: float, axis_ratios=None) -> np.ndarray:
    """Return the semi-axes (along x, y, z; R) of the initial shape with V = 4π/3 and target τ.

    ``prolate``: (c, a, a) with c ≥ a; ``oblate``: (a, c, a) with c ≤ a; ``sphere``: (1, 1, 1);
    ``ellipsoid``: the family (1, (b/a)^s, (c/a)^s) scaled to unit volume, with s chosen so that the
    reduced volume is the target (s = 0 is the sphere), ``axis_ratios`` = (b/a, c/a).
    """
    if initial_shape == "sphere" or reduced_volume >= 1.0:
        return np.ones(3)
    if initial_shape == "prolate":
        direction = np.array([math.e, 1.0, 1.0])
    elif initial_shape == "oblate":
        direction = np.array([math.e, 1.0, math.e])
    elif initial_shape == "ellipsoid":
        if axis_ratios is None:
            raise ValueError("initial_axis_ratios: required for initial_shape = 'ellipsoid'")
        b_over_a, c_over_a = (float(r) for r in axis_ratios)
        if not (0.0 < c_over_a <= b_over_a <= 1.0) or c_over_a == 1.0:
            raise ValueError(
                f"initial_axis_ratios = {list(axis_ratios)}: need 0 < c/a <= b/a <= 1, not a sphere"
            )
        direction = np.array([1.0, b_over_a, c_over_a])
    else:
        raise ValueError(
            f"initial_shape = {initial_shape!r}: must be prolate, oblate, sphere or ellipsoid"
        )

    def mismatch(s):
        return ellipsoid_reduced_volume(*_unit_volume_axes(direction, s)) - reduced_volume

    s_hi = 1.0
    while mismatch(s_hi) > 0.0:
        s_hi *= 2.0
        if s_hi > 1e3:
            raise ValueError(f"reduced_volume = {reduced_volume}: no {initial_shape} shape found")
    s = brentq(mismatch, 0.0, s_hi, xtol=1e-14, rtol=1e-14)
    return _unit_volume_axes(direction, s)


@jit_parallel
def _signed_distance_kernel(px, py, pz, e0, e1, e2, out):
    """Signed distance of the points (px, py, pz) to the ellipsoid x²/e0² + y²/e1² + z²/e2² = 1.

    The closest point is x_i = e_i² y_i/(t + e_i²) with t the root of
    G(t) = Σ (e_i y_i/(t + e_i²))² − 1 on t > −min e_i² (Eberly), bracketed and bisected in
    s = t + e_min² so that points deep inside stay accurate.
    """
    e = (e0, e1, e2)
    emin = min(e0, min(e1, e2))
    emax = max(e0, max(e1, e2))
    smallest = 0 if e0 == emin else (1 if e1 == emin else 2)
    # e_m² − e_min², exactly 0 for the smallest axes (computed once: inside the bisection the
    # reassociating fast-math could cancel it against s catastrophically)
    shifted = (e0 * e0 - emin * emin, e1 * e1 - emin * emin, e2 * e2 - emin * emin)
    for idx in numba.prange(px.size):
        p0, p1, p2 = abs(px[idx]), abs(py[idx]), abs(pz[idx])
        inside = (p0 / e0) ** 2 + (p1 / e1) ** 2 + (p2 / e2) ** 2 - 1.0
        # a zero coordinate along the smallest axis is nudged so the bracket stays open
        if smallest == 0:
            p0 = max(p0, 1e-12 * emax)
        elif smallest == 1:
            p1 = max(p1, 1e-12 * emax)
        else:
            p2 = max(p2, 1e-12 * emax)
        p = (p0, p1, p2)
        norm = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
        lo = emin * p[smallest]
        hi = emax * norm + emax * emax
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            g = -1.0
            for m in range(3):
                g += (e[m] * p[m] / (mid + shifted[m])) ** 2
            if g > 0.0:
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-15 * hi:
                break
        s = 0.5 * (lo + hi)
        d2 = 0.0
        for m in range(3):
            closest = e[m] * e[m] * p[m] / (s + shifted[m])
            d2 += (abs((px[idx], py[idx], pz[idx])[m]) - closest) ** 2
        d = math.sqrt(d2)
        out[idx] = d if inside > 0.0 else -d


def signed_distance_to_ellipsoid(coordinates: np.ndarray, semi_axes, inclination: float = 0.0):
    """Return the signed distance (R, positive outside) on the grid (z, y, x) to the ellipsoid.

    ``coordinates`` are the 1-D cell centres; ``semi_axes`` along (x, y, z) before the rotation by
    ``inclination`` about z (rad, from +x towards +y).
    """
    c = np.asarray(coordinates, dtype=float)
    n = c.size
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    cos_t, sin_t = math.cos(inclination), math.sin(inclination)
    body_x = cos_t * x + sin_t * y
    body_y = -sin_t * x + cos_t * y
    out = np.empty(n**3)
    _signed_distance_kernel(
        body_x.ravel(), body_y.ravel(), z.ravel(), *(float(a) for a in semi_axes), out
    )
    return out.reshape(n, n, n)


def ellipsoid_phase_field(coordinates, semi_axes, interface_width, inclination=0.0):
    """Return φ = tanh(d/(√2 ε)) for the ellipsoid (φ = −1 inside, +1 outside)."""
    d = signed_distance_to_ellipsoid(coordinates, semi_axes, inclination)
    return np.tanh(d / (math.sqrt(2.0) * interface_width))
