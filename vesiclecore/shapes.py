"""Initial shapes of given reduced volume with V = 4π/3: their vocabulary and geometry.

Pure geometry, free of Numba, so that the parameter checks of :mod:`vesiclecore.config` can use
it anywhere; the phase field of a shape on the grid is built by :mod:`vesiclecore.initial_state`
from the true signed distance (docs/physics.md, "Initial shapes"). The surfaces are ellipsoids
(prolate, oblate, triaxial) and a biconcave disc (``discocyte``, :class:`DiscocyteProfile`), the
start of the oblate branch below τ ≈ 0.88, where a relaxation from the convex oblate spheroid
needs ≈ 25 τ_κ to form the dimples (docs/physics.md, "Phase-field relaxation and the oblate rim").

Orientation: the semi-axes (a ≥ b ≥ c) lie along (x, y, z), then the shape is rotated about z by
``inclination`` (rad, from +x towards +y). A prolate spheroid has its long axis along x; an oblate
spheroid its short (symmetry) axis along y, so that both have a well-defined in-plane long axis.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar
from scipy.spatial import cKDTree
from scipy.special import elliprg

__all__ = [
    "INITIAL_SHAPES",
    "DEFAULT_DIMPLE_DEPTH",
    "check_dimple_depth",
    "DiscocyteProfile",
    "discocyte_profile_for",
    "discocyte_reduced_volume_limit",
    "initial_extents",
    "ellipsoid_area",
    "ellipsoid_reduced_volume",
    "semi_axes_for",
]


#: The initial shapes a run can start from (``initial_shape``).
INITIAL_SHAPES = ("prolate", "oblate", "sphere", "ellipsoid", "discocyte")
#: Default relative depth of a discocyte initial shape's dimple, 1 − centre/rim thickness: a
#: shallow dimple, so the relaxation only has to deepen it (docs/physics.md, "Initial shapes").
DEFAULT_DIMPLE_DEPTH = 0.25


def check_dimple_depth(dimple_depth) -> float:
    """Return ``initial_dimple_depth`` as a float, refusing values outside (0, 1)."""
    if (not isinstance(dimple_depth, int | float) or isinstance(dimple_depth, bool)
            or not 0.0 < float(dimple_depth) < 1.0):
        raise ValueError(
            f"initial_dimple_depth = {dimple_depth!r}: must be in (0, 1) (1 − centre/rim "
            "thickness of a discocyte initial shape)"
        )
    return float(dimple_depth)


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
            f"initial_shape = {initial_shape!r}: not an ellipsoid (prolate, oblate, sphere or "
            "ellipsoid)"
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


# ------------------------------------------------------------------------------------------------
# Biconcave disc (discocyte)
# ------------------------------------------------------------------------------------------------
#: Points on the quarter meridian (u ∈ [0, π/2]) sampled for the distance: the chords deviate from
#: the curve by ≈ (π/2 · |dx/du| / n)² κ / 8 ≈ 1e-7 R, far below any grid spacing.
_PROFILE_SAMPLES = 4001


def _centre_coefficient(dimple_depth: float) -> float:
    """Return c of the profile (c + ρ²)√(1 − ρ²) whose dimple has the relative depth given.

    The thickness √(1 − q)(c + q) (q = ρ²) peaks at q* = (2 − c)/3 with the value
    2((1 + c)/3)^{3/2}, so centre/rim = c / (2((1 + c)/3)^{3/2}), which rises from 0 (c = 0, the
    faces touch) to 1 (c = 2, no dimple).
    """
    target = 1.0 - dimple_depth

    def mismatch(c):
        return c / (2.0 * ((1.0 + c) / 3.0) ** 1.5) - target

    return float(brentq(mismatch, 0.0, 2.0, xtol=1e-15, rtol=1e-14))


class DiscocyteProfile:
    """Axisymmetric biconcave disc, symmetry axis along y (like the oblate spheroid).

    The surface is |y| = Y(r) = R s √(1 − ρ²)(c + ρ²), ρ = r/R ≤ 1, r the distance from the
    y axis: c sets the dimple (:func:`_centre_coefficient`), s the thickness, R the radius. The
    rim is a smooth ellipse-like edge (Y ∝ √(1 − ρ²)), the centre a smooth minimum of the
    thickness for c < 2. Volume V = 4π R³ s (c/3 + 2/15) from ∫ρ√(1−ρ²) = 1/3, ∫ρ³√(1−ρ²) = 2/15;
    area by quadrature over the meridian angle u (ρ = sin u), where the integrand is smooth.
    """

    def __init__(self, radius: float, thickness_scale: float, centre_coefficient: float):
        self.radius = float(radius)
        self.thickness_scale = float(thickness_scale)
        self.centre_coefficient = float(centre_coefficient)

    # geometry of the unit-radius meridian, u ∈ [0, π/2]: (ρ, Y/R) = (sin u, s cos u (c + sin²u))
    def _meridian(self, u):
        s, c = self.thickness_scale, self.centre_coefficient
        sin_u, cos_u = np.sin(u), np.cos(u)
        return sin_u, s * cos_u * (c + sin_u**2)

    def _meridian_speed(self, u):
        s, c = self.thickness_scale, self.centre_coefficient
        sin_u, cos_u = math.sin(u), math.cos(u)
        dy = s * sin_u * (2.0 * cos_u**2 - c - sin_u**2)
        return math.hypot(cos_u, dy)

    @property
    def volume(self) -> float:
        """Enclosed volume (R³ units of the profile's radius)."""
        c = self.centre_coefficient
        return 4.0 * math.pi * self.radius**3 * self.thickness_scale * (c / 3.0 + 2.0 / 15.0)

    @property
    def area(self) -> float:
        """Surface area: 2 × 2π R² ∫ sin u |d(ρ, Y/R)/du| du over the upper half."""
        integral, _ = quad(lambda u: math.sin(u) * self._meridian_speed(u), 0.0, math.pi / 2,
                           epsabs=1e-13, epsrel=1e-12, limit=200)
        return 4.0 * math.pi * self.radius**2 * integral

    @property
    def reduced_volume(self) -> float:
        """τ = V/((4π/3)(A/4π)^{3/2}) (Eq. 58)."""
        return self.volume / ((4.0 * math.pi / 3.0) * (self.area / (4.0 * math.pi)) ** 1.5)

    @property
    def half_thickness(self) -> float:
        """Largest |y| on the surface (at the rim's crest, ρ² = (2 − c)/3)."""
        c = self.centre_coefficient
        peak = 2.0 * ((1.0 + c) / 3.0) ** 1.5 if c < 2.0 else c
        return self.radius * self.thickness_scale * peak

    def extents(self) -> np.ndarray:
        """Half-extents along (x, y, z) before the rotation: (R, max |y|, R)."""
        return np.array([self.radius, self.half_thickness, self.radius])

    def signed_distance(self, radial: np.ndarray, axial: np.ndarray) -> np.ndarray:
        """Signed distance (positive outside) of points at distance ``radial`` from the symmetry
        axis and height ``axial`` along it.

        The closest point of a surface of revolution lies in the point's meridian half-plane and
        (by the mirror symmetries) on the quarter meridian r ≥ 0, y ≥ 0, so the distance is the
        planar distance from (r, |y|) to that curve: the nearest of a dense sampling (k-d tree),
        refined to the two chords at that sample.
        """
        r = np.abs(np.asarray(radial, dtype=float)).ravel()
        y = np.abs(np.asarray(axial, dtype=float)).ravel()
        u = np.linspace(0.0, math.pi / 2, _PROFILE_SAMPLES)
        rho, height = self._meridian(u)
        curve = self.radius * np.column_stack([rho, height])
        points = np.column_stack([r, y])
        _, nearest = cKDTree(curve).query(points, workers=-1)
        distance = np.full(r.size, np.inf)
        for offset in (-1, 0):
            start = np.clip(nearest + offset, 0, _PROFILE_SAMPLES - 2)
            a, b = curve[start], curve[start + 1]
            chord = b - a
            t = np.clip(((points - a) * chord).sum(axis=1) / (chord * chord).sum(axis=1), 0, 1)
            gap = points - (a + t[:, None] * chord)
            distance = np.minimum(distance, np.hypot(gap[:, 0], gap[:, 1]))
        rho_point = np.clip(r / self.radius, 0.0, 1.0)
        surface = (self.radius * self.thickness_scale * np.sqrt(1.0 - rho_point**2)
                   * (self.centre_coefficient + rho_point**2))
        inside = (r < self.radius) & (y < surface)
        return np.where(inside, -distance, distance).reshape(np.shape(radial))


def _most_spherical_discocyte(centre_coefficient: float) -> tuple[float, float]:
    """(τ, s) of the profile family at fixed c where τ(s) peaks."""
    best = minimize_scalar(lambda s: -DiscocyteProfile(1.0, s, centre_coefficient).reduced_volume,
                           bounds=(1e-3, 20.0), method="bounded", options={"xatol": 1e-10})
    return float(-best.fun), float(best.x)


def discocyte_reduced_volume_limit(dimple_depth: float = DEFAULT_DIMPLE_DEPTH) -> float:
    """Largest reduced volume of a discocyte with this dimple depth (thicker ones bulge)."""
    return _most_spherical_discocyte(_centre_coefficient(check_dimple_depth(dimple_depth)))[0]


def discocyte_profile_for(reduced_volume: float,
                          dimple_depth: float = DEFAULT_DIMPLE_DEPTH) -> DiscocyteProfile:
    """Return the discocyte with V = 4π/3, the target τ and the given dimple depth.

    At fixed dimple, τ rises with the thickness s from 0 (a flat disc) to a maximum and falls again
    (the disc bulges into a spool); the flat root s below that maximum is the discocyte.
    """
    depth = check_dimple_depth(dimple_depth)
    c = _centre_coefficient(depth)
    limit, s_peak = _most_spherical_discocyte(c)
    if not 0.0 < reduced_volume < limit:
        raise ValueError(
            f"reduced_volume = {reduced_volume!r}: a discocyte with initial_dimple_depth = "
            f"{depth:g} has reduced volume in (0, {limit:.4f}); use a shallower dimple or "
            "initial_shape = 'oblate' (the oblate branch is convex above τ ≈ 0.88)"
        )
    s = brentq(lambda s: DiscocyteProfile(1.0, s, c).reduced_volume - reduced_volume,
               1e-6, s_peak, xtol=1e-14, rtol=1e-13)
    unit = DiscocyteProfile(1.0, s, c)
    radius = (4.0 * math.pi / 3.0 / unit.volume) ** (1.0 / 3.0)
    return DiscocyteProfile(radius, s, c)


def initial_extents(initial_shape: str, reduced_volume: float, axis_ratios=None,
                    dimple_depth: float = DEFAULT_DIMPLE_DEPTH) -> np.ndarray:
    """Half-extents along (x, y, z) of the initial shape before its rotation (R): the semi-axes
    of an ellipsoid, (R, max |y|, R) of the discocyte."""
    ratios = None if axis_ratios is None else tuple(float(r) for r in axis_ratios)
    return np.array(_cached_extents(initial_shape, float(reduced_volume), ratios,
                                    float(dimple_depth)))


@functools.lru_cache(maxsize=4096)
def _cached_extents(initial_shape, reduced_volume, axis_ratios, dimple_depth) -> tuple:
    """The root finding behind :func:`initial_extents`, once per shape: a parameter set asks for
    it several times while it derives its box and grid, and a sweep plan for every run."""
    if initial_shape == "discocyte":
        return tuple(discocyte_profile_for(reduced_volume, dimple_depth).extents())
    return tuple(semi_axes_for(initial_shape, reduced_volume, axis_ratios))
