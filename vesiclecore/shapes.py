"""Initial shapes of given reduced volume with V = 4π/3: their vocabulary and geometry.

Pure geometry, free of Numba, so that the parameter checks of :mod:`vesiclecore.config` can use
it anywhere; the phase field of a shape on the grid is built by :mod:`vesiclecore.initial_state`
from the true signed distance (docs/physics.md, "Initial shapes"). The surfaces are ellipsoids
(prolate, oblate, triaxial), a biconcave disc (``discocyte``, :class:`DiscocyteProfile`), the
start of the oblate branch below τ ≈ 0.88, where a relaxation from the convex oblate spheroid
needs ≈ 25 τ_κ to form the dimples (docs/physics.md, "Phase-field relaxation and the oblate rim"),
and a cup (``stomatocyte``, :class:`StomatocyteProfile`), the start of the stomatocyte branch,
the ground state below τ ≈ 0.59 (Seifert, Berndl & Lipowsky, Phys. Rev. A 44, 1182 (1991)).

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
    "STOMATOCYTE_OPENING_ANGLE",
    "StomatocyteProfile",
    "stomatocyte_profile_for",
    "stomatocyte_reduced_volume_limit",
    "discocyte_reduced_volume_limit",
    "initial_extents",
    "ellipsoid_area",
    "ellipsoid_reduced_volume",
    "semi_axes_for",
]


#: The initial shapes a run can start from (``initial_shape``).
INITIAL_SHAPES = ("prolate", "oblate", "sphere", "ellipsoid", "discocyte", "stomatocyte")
#: Default relative depth of a discocyte initial shape's dimple, 1 − centre/rim thickness: a
#: shallow dimple, so the relaxation only has to deepen it (docs/physics.md, "Initial shapes").
DEFAULT_DIMPLE_DEPTH = 0.25
#: Half-angle α (rad, from the symmetry axis) of the opening of a stomatocyte initial shape: at
#: τ = 0.5–0.65 it leaves an opening of radius 0.3–0.45 R and a wall 0.5–0.6 R thick, both
#: several interface widths, so the phase field resolves the cup from its first step; the
#: relaxation then finds the neck and the invagination of the equilibrium shape.
STOMATOCYTE_OPENING_ANGLE = math.radians(50.0)
#: Largest wall half-thickness of a stomatocyte initial shape relative to R_c sin α (the rim
#: circle's radius): beyond it the opening would close to less than a tenth of that radius.
_STOMATOCYTE_MAX_OPENING_FILL = 0.9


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


class StomatocyteProfile:
    """Axisymmetric cup, symmetry axis along y, opening towards +y: the points within a distance
    t of a spherical cap.

    The cap is the part of the sphere of radius R_c about the origin at polar angles θ ∈ [α, π]
    from +y. The cup's surface is the outer sphere R_c + t and the inner sphere R_c − t (the
    invagination, outside fluid) over θ ≥ α, joined at the opening by a half torus of tube
    radius t about the rim circle (radius R_c sin α at height R_c cos α). The opening's radius is
    R_c sin α − t. The distance to a cap is exact: for a point at polar angle θ ≥ α it is
    |ρ − R_c| (ρ the distance from the origin), otherwise the distance to the rim circle in the
    point's meridian plane; the signed distance to the cup is that minus t. Volume and area in
    closed form (Pappus for the rim's half disc and half circle, whose centroids lie 4t/(3π) and
    2t/π from the rim circle towards the axis side of the cone θ = α):

        V = (2π/3) ((R_c + t)³ − (R_c − t)³)(1 + cos α) + π² t² (R_c sin α − 4t cos α/(3π)),
        A = 2π ((R_c + t)² + (R_c − t)²)(1 + cos α) + 2π² t (R_c sin α − 2t cos α/π).
    """

    def __init__(self, cap_radius: float, half_thickness: float,
                 opening_angle: float = STOMATOCYTE_OPENING_ANGLE):
        self.cap_radius = float(cap_radius)
        self.half_thickness = float(half_thickness)
        self.opening_angle = float(opening_angle)
        if not 0.0 < self.half_thickness < self.cap_radius * math.sin(self.opening_angle):
            raise ValueError(
                f"half_thickness = {half_thickness!r}: a cup needs 0 < t < R_c sin α = "
                f"{self.cap_radius * math.sin(self.opening_angle):.4g} (an open cup)")

    @property
    def volume(self) -> float:
        """Enclosed volume (units of the profile's lengths cubed)."""
        rc, t, a = self.cap_radius, self.half_thickness, self.opening_angle
        shell = (2.0 * math.pi / 3.0) * ((rc + t) ** 3 - (rc - t) ** 3) * (1.0 + math.cos(a))
        rim = math.pi**2 * t**2 * (rc * math.sin(a) - 4.0 * t * math.cos(a) / (3.0 * math.pi))
        return shell + rim

    @property
    def area(self) -> float:
        """Surface area: the two spherical zones and the rim's half torus."""
        rc, t, a = self.cap_radius, self.half_thickness, self.opening_angle
        zones = 2.0 * math.pi * ((rc + t) ** 2 + (rc - t) ** 2) * (1.0 + math.cos(a))
        rim = 2.0 * math.pi**2 * t * (rc * math.sin(a) - 2.0 * t * math.cos(a) / math.pi)
        return zones + rim

    @property
    def reduced_volume(self) -> float:
        """τ = V/((4π/3)(A/4π)^{3/2}) (Eq. 58)."""
        return self.volume / ((4.0 * math.pi / 3.0) * (self.area / (4.0 * math.pi)) ** 1.5)

    @property
    def opening_radius(self) -> float:
        """Radius of the opening of the invagination, R_c sin α − t."""
        return self.cap_radius * math.sin(self.opening_angle) - self.half_thickness

    def extents(self) -> np.ndarray:
        """Half-extents along (x, y, z) before the rotation: R_c + t on every axis (the outer
        sphere reaches its equator and its bottom pole; the rim lies lower than the top)."""
        return np.full(3, self.cap_radius + self.half_thickness)

    def signed_distance(self, radial: np.ndarray, axial: np.ndarray) -> np.ndarray:
        """Signed distance (positive outside) of points at distance ``radial`` from the symmetry
        axis and height ``axial`` along it (class docstring)."""
        r = np.abs(np.asarray(radial, dtype=float))
        y = np.asarray(axial, dtype=float)
        rc, a = self.cap_radius, self.opening_angle
        polar = np.arctan2(r, y)  # from +y, in [0, π]
        to_rim = np.hypot(r - rc * math.sin(a), y - rc * math.cos(a))
        to_cap = np.where(polar >= a, np.abs(np.hypot(r, y) - rc), to_rim)
        return to_cap - self.half_thickness


def stomatocyte_reduced_volume_limit(opening_angle: float = STOMATOCYTE_OPENING_ANGLE) -> float:
    """Largest reduced volume of a stomatocyte initial shape with this opening angle: the wall
    at its thickest (:data:`_STOMATOCYTE_MAX_OPENING_FILL`)."""
    thickest = _STOMATOCYTE_MAX_OPENING_FILL * math.sin(opening_angle)
    return StomatocyteProfile(1.0, thickest, opening_angle).reduced_volume


def stomatocyte_profile_for(reduced_volume: float,
                            opening_angle: float = STOMATOCYTE_OPENING_ANGLE) -> StomatocyteProfile:
    """Return the cup with V = 4π/3, the target τ and this opening angle.

    At fixed α, τ rises monotonically with the relative wall thickness t/R_c, from 0 (a thin
    spherical bowl) to :func:`stomatocyte_reduced_volume_limit`.
    """
    limit = stomatocyte_reduced_volume_limit(opening_angle)
    if not 0.0 < reduced_volume < limit:
        raise ValueError(
            f"reduced_volume = {reduced_volume!r}: a stomatocyte initial shape has reduced "
            f"volume in (0, {limit:.4f}); the stomatocyte branch is the ground state below "
            "τ ≈ 0.59, use initial_shape = 'discocyte' or 'prolate' above")
    thickest = _STOMATOCYTE_MAX_OPENING_FILL * math.sin(opening_angle)
    x = brentq(lambda x: StomatocyteProfile(1.0, x, opening_angle).reduced_volume
               - reduced_volume, 1e-6, thickest, xtol=1e-14, rtol=1e-13)
    unit = StomatocyteProfile(1.0, x, opening_angle)
    scale = (4.0 * math.pi / 3.0 / unit.volume) ** (1.0 / 3.0)
    return StomatocyteProfile(scale, scale * x, opening_angle)


def initial_extents(initial_shape: str, reduced_volume: float, axis_ratios=None,
                    dimple_depth: float = DEFAULT_DIMPLE_DEPTH) -> np.ndarray:
    """Half-extents along (x, y, z) of the initial shape before its rotation (R): the semi-axes
    of an ellipsoid, (R, max |y|, R) of the discocyte, R_c + t of the stomatocyte."""
    ratios = None if axis_ratios is None else tuple(float(r) for r in axis_ratios)
    return np.array(_cached_extents(initial_shape, float(reduced_volume), ratios,
                                    float(dimple_depth)))


@functools.lru_cache(maxsize=4096)
def _cached_extents(initial_shape, reduced_volume, axis_ratios, dimple_depth) -> tuple:
    """The root finding behind :func:`initial_extents`, once per shape: a parameter set asks for
    it several times while it derives its box and grid, and a sweep plan for every run."""
    if initial_shape == "discocyte":
        return tuple(discocyte_profile_for(reduced_volume, dimple_depth).extents())
    if initial_shape == "stomatocyte":
        return tuple(stomatocyte_profile_for(reduced_volume).extents())
    return tuple(semi_axes_for(initial_shape, reduced_volume, axis_ratios))
