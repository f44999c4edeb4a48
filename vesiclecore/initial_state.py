"""The initial phase field: φ = tanh(d/(√2 ε)) of an initial shape on the grid.

d is the Euclidean signed distance to the initial surface (positive outside), so the φ = 0
surface is exactly that surface and carries the target volume and reduced volume
(docs/physics.md, "Initial shapes"). The geometry of the shapes is :mod:`vesiclecore.shapes`; the
distance to an ellipsoid is a Numba kernel, the distance to a discocyte its profile's k-d tree,
the distance to a stomatocyte (a cup) closed-form.

Orientation: the semi-axes (a ≥ b ≥ c) lie along (x, y, z), then the shape is rotated about z by
``inclination`` (rad, from +x towards +y).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from vesiclecore._runtime import jit_parallel
from vesiclecore.shapes import (
    DEFAULT_DIMPLE_DEPTH,
    discocyte_profile_for,
    semi_axes_for,
    stomatocyte_profile_for,
)

__all__ = [
    "signed_distance_to_ellipsoid",
    "ellipsoid_phase_field",
    "initial_phase_field",
    "initial_phase_field_of",
]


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
    n = np.asarray(coordinates).size
    body_x, body_y, z = _body_coordinates(coordinates, inclination)
    out = np.empty(n**3)
    _signed_distance_kernel(
        body_x.ravel(), body_y.ravel(), z.ravel(), *(float(a) for a in semi_axes), out
    )
    return out.reshape(n, n, n)


def ellipsoid_phase_field(coordinates, semi_axes, interface_width, inclination=0.0):
    """Return φ = tanh(d/(√2 ε)) for the ellipsoid (φ = −1 inside, +1 outside)."""
    d = signed_distance_to_ellipsoid(coordinates, semi_axes, inclination)
    return np.tanh(d / (math.sqrt(2.0) * interface_width))


def _body_coordinates(coordinates, inclination):
    c = np.asarray(coordinates, dtype=float)
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    cos_t, sin_t = math.cos(inclination), math.sin(inclination)
    return cos_t * x + sin_t * y, -sin_t * x + cos_t * y, z


def initial_phase_field(initial_shape: str, reduced_volume: float, coordinates,
                        interface_width: float, inclination: float = 0.0, axis_ratios=None,
                        dimple_depth: float = DEFAULT_DIMPLE_DEPTH) -> np.ndarray:
    """Return φ = tanh(d/(√2 ε)) on the grid (z, y, x) of the named initial shape (V = 4π/3)."""
    if initial_shape not in ("discocyte", "stomatocyte"):
        axes = semi_axes_for(initial_shape, reduced_volume, axis_ratios)
        return ellipsoid_phase_field(coordinates, axes, interface_width, inclination)
    if initial_shape == "discocyte":
        profile = discocyte_profile_for(reduced_volume, dimple_depth)
    else:
        profile = stomatocyte_profile_for(reduced_volume)
    body_x, body_y, z = _body_coordinates(coordinates, inclination)
    d = profile.signed_distance(np.hypot(body_x, z), body_y)
    return np.tanh(d / (math.sqrt(2.0) * interface_width))


def initial_phase_field_of(parameters, coordinates, inclination: float | None = None) -> np.ndarray:
    """φ of the initial shape that :class:`~vesiclecore.config.SimulationParameters` describe, on
    the grid with these cell centres; ``inclination`` (rad) defaults to ``initial_inclination``."""
    return initial_phase_field(
        parameters.initial_shape, parameters.reduced_volume, coordinates,
        parameters.interface_width,
        parameters.initial_inclination if inclination is None else inclination,
        parameters.initial_axis_ratios, parameters.initial_dimple_depth)
