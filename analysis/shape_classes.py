"""Shape measures and the equilibrium shape class of a vesicle given by its phase field.

Measures (all from :mod:`vesiclecore.shape_measures` plus a convex hull):

* semi-axes a1 ≥ a2 ≥ a3 (R) of the uniform ellipsoid with the same gyration tensor;
* asphericity A = Σ_{i<j} (λ_i − λ_j)² / (2 (Σ λ_i)²) of the gyration eigenvalues λ_i = a_i²/5
  (Rudnick & Gaspari, J. Phys. A 19, L191 (1986)): 0 for a sphere, 1/4 for a flat disc,
  1 for a needle;
* triaxiality T = (a1² − a2²)/(a1² − a3²) (1 for a prolate, 0 for an oblate spheroid);
* convexity V/V_hull of the φ = 0 mesh (1 for convex shapes; < 1 for biconcave discocytes,
  dumbbells and cups);
* dimple: 1 − (thickness at the centre)/(largest thickness) along the shortest principal axis,
  from the φ = 0 mesh (0 for a convex oblate shape, whose thickest point is its centre; > 0 for a
  biconcave disc, also one whose dimple is too shallow to lower the convexity below its threshold);
* asymmetry: the largest |skewness| ⟨ξ³⟩/⟨ξ²⟩^{3/2} of the interior (weight (1 − φ)/2) along a
  principal axis ξ: 0 for shapes with three mirror planes (ellipsoids, discocytes), large for a
  cup-shaped stomatocyte whose invagination opens on one side;
* centre phase field: φ at the interior's centroid (trilinear): −1 when the centroid lies in the
  vesicle (ellipsoids, discocytes, dumbbells), > 0 when it lies in outside fluid, as in the
  invagination of a stomatocyte, whose wall surrounds it;
* area, volume and reduced volume τ = 6√π V/A^{3/2} of the φ = 0 mesh (docs/physics.md,
  "Measured quantities": what users are told, not the diffuse integrals);
* topology: the pieces of the interior (φ < 0) and the pockets of outside fluid (φ > 0) that
  touch no face of the box, each counted when it has at least ``MIN_COMPONENT_CELLS`` grid
  points (face-connected). A closed vesicle is one piece with no pocket; a stomatocyte whose
  neck closed (the phase field's channel to the invagination pinched shut, which happens once the
  neck is narrower than a few ε) encloses a pocket, a vesicle that budded off is several pieces.

Classes (``shape_class``, docs/analysis.md) and the finer ``variant``:

* ``pinched``: the topology of a closed vesicle is lost, variant ``split`` (several pieces) or
  ``enclosed pocket`` (outside fluid sealed inside); such a state is on no branch of the
  catalog, whatever its other measures;
* ``sphere``: convex and (a1 − a3)/a1 below ``sphere_tolerance``;
* concave (convexity < ``convex_threshold``) and asymmetric (> ``asymmetry_threshold``) or
  hollow (centre phase field > 0): ``stomatocyte`` (variant ``cup``);
* otherwise by triaxiality: T ≥ 2/3 ``prolate`` (variant ``convex`` or, if concave, ``dumbbell``),
  T ≤ 1/3 ``oblate`` (``convex``, or ``discocyte`` if concave or its dimple exceeds
  ``dimple_threshold``), in between ``other`` (``triaxial``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial import ConvexHull, QhullError

from vesiclecore import shape_measures

__all__ = [
    "ShapeThresholds",
    "ShapeDescription",
    "asphericity",
    "triaxiality",
    "classify_shape",
    "describe_shape",
    "principal_frame_mesh",
    "topology",
    "MIN_COMPONENT_CELLS",
]

#: Grid points below which a connected region of φ < 0 or φ > 0 is grid noise, not a piece or a
#: pocket (a 3 × 3 × 3 block).
MIN_COMPONENT_CELLS = 27


@dataclass(frozen=True)
class ShapeThresholds:
    """Thresholds of :func:`classify_shape` (module docstring); all dimensionless."""

    sphere_tolerance: float = 0.05
    convex_threshold: float = 0.98
    #: the exact oblate shapes (analysis.axisymmetric) have a dimple of 0.004 at τ = 0.875,
    #: 0.021 at 0.85 and 0.088 at 0.8; the catalog's convex oblate runs (τ = 0.9, 0.95) ≤ 4e-4
    dimple_threshold: float = 0.01
    asymmetry_threshold: float = 0.25
    prolate_triaxiality: float = 2.0 / 3.0
    oblate_triaxiality: float = 1.0 / 3.0


@dataclass(frozen=True)
class ShapeDescription:
    """Shape measures and class of one phase field (module docstring for the definitions)."""

    shape_class: str
    variant: str
    semi_axes: tuple[float, float, float]
    asphericity: float
    triaxiality: float
    convexity: float
    asymmetry: float
    area: float
    volume: float
    reduced_volume: float
    dimple: float = math.nan
    centre_phase_field: float = math.nan
    pieces: int = 1
    enclosed_pockets: int = 0

    def as_dict(self) -> dict:
        """Return the fields as a plain dict."""
        return asdict(self)


def asphericity(semi_axes) -> float:
    """Return the asphericity of the gyration eigenvalues a_i²/5 (0 sphere … 1 needle)."""
    lam = np.asarray(semi_axes, dtype=float) ** 2 / 5.0
    total = lam.sum()
    if total <= 0.0:
        return math.nan
    pairs = (lam[0] - lam[1]) ** 2 + (lam[0] - lam[2]) ** 2 + (lam[1] - lam[2]) ** 2
    return float(pairs / (2.0 * total**2))


def triaxiality(semi_axes) -> float:
    """Return T = (a1² − a2²)/(a1² − a3²) for descending semi-axes; NaN for a sphere."""
    a1, a2, a3 = np.sort(np.asarray(semi_axes, dtype=float))[::-1]
    denominator = a1**2 - a3**2
    if denominator <= 1e-12 * a1**2:
        return math.nan
    return float((a1**2 - a2**2) / denominator)


def classify_shape(
    semi_axes,
    convexity: float = math.nan,
    asymmetry: float = math.nan,
    thresholds: ShapeThresholds | None = None,
    dimple: float = math.nan,
    centre_phase_field: float = math.nan,
    pieces: int = 1,
    enclosed_pockets: int = 0,
) -> tuple[str, str]:
    """Return (shape_class, variant) from semi-axes (R), convexity, asymmetry, dimple, the
    phase field at the interior's centroid and the topology (:func:`topology`).

    NaN convexity, asymmetry, dimple or centre phase field (not measured) are treated as convex,
    symmetric, without dimple and with the centroid inside; the variant then says ``unknown
    convexity``.
    """
    th = thresholds or ShapeThresholds()
    if pieces > 1:
        return "pinched", "split"
    if enclosed_pockets > 0:
        return "pinched", "enclosed pocket"
    a = np.sort(np.asarray(semi_axes, dtype=float))[::-1]
    if a.shape != (3,) or not np.all(np.isfinite(a)) or a[2] <= 0.0:
        return "other", "invalid semi-axes"
    measured = np.isfinite(convexity)
    concave = measured and convexity < th.convex_threshold
    asymmetric = np.isfinite(asymmetry) and asymmetry > th.asymmetry_threshold
    hollow = np.isfinite(centre_phase_field) and centre_phase_field > 0.0
    convex_word = "convex" if measured else "unknown convexity"
    if not concave and (a[0] - a[2]) / a[0] < th.sphere_tolerance:
        return "sphere", convex_word
    if concave and (asymmetric or hollow):
        return "stomatocyte", "cup"
    t = triaxiality(a)
    if t >= th.prolate_triaxiality:
        return "prolate", "dumbbell" if concave else convex_word
    if t <= th.oblate_triaxiality:
        dimpled = bool(np.isfinite(dimple) and dimple > th.dimple_threshold)
        return "oblate", "discocyte" if concave or dimpled else convex_word
    return "other", "concave triaxial" if concave else "triaxial"


def _dimple_depth(vertices, axes, spacing) -> float:
    """1 − (thickness at the centre)/(largest thickness) along the shortest principal axis.

    The mesh vertices, centred on their mean, are taken in the principal frame (ξ1, ξ2, ξ3; ξ3
    along the shortest axis); the half-thickness at distance ρ = |(ξ1, ξ2)| from that axis is the
    largest |ξ3| in an annulus of width h (R) there, and the centre's is that of ρ < h. NaN when
    the centre has no vertex (a ring) or the mesh is empty.
    """
    if len(vertices) == 0:
        return math.nan
    frame = (vertices - vertices.mean(axis=0)) @ axes
    rho = np.hypot(frame[:, 0], frame[:, 1])
    height = np.abs(frame[:, 2])
    bins = np.floor(rho / spacing).astype(int)
    half_thickness = np.zeros(bins.max() + 1)
    np.maximum.at(half_thickness, bins, height)
    if half_thickness[0] <= 0.0:
        return math.nan
    return float(1.0 - half_thickness[0] / half_thickness.max())


def _interior_skewness(phi, spacing, axes) -> float:
    """Largest |skewness| of the interior along the principal axes (columns of ``axes``)."""
    weight = np.clip(0.5 * (1.0 - np.asarray(phi, dtype=float)), 0.0, 1.0)
    nz, ny, nx = weight.shape
    coords = [(np.arange(n) - (n - 1) / 2.0) * spacing for n in (nx, ny, nz)]
    z, y, x = np.meshgrid(coords[2], coords[1], coords[0], indexing="ij")
    mask = weight > 1e-6
    w = weight[mask]
    points = np.column_stack([x[mask], y[mask], z[mask]])
    points -= (w[:, None] * points).sum(axis=0) / w.sum()
    xi = points @ axes
    m2 = (w[:, None] * xi**2).sum(axis=0) / w.sum()
    m3 = (w[:, None] * xi**3).sum(axis=0) / w.sum()
    return float(np.max(np.abs(m3) / np.maximum(m2, 1e-300) ** 1.5))


def _centre_phase_field(phi) -> float:
    """φ at the centroid of the interior (weight (1 − φ)/2), interpolated trilinearly."""
    from scipy.ndimage import map_coordinates

    weight = np.clip(0.5 * (1.0 - phi), 0.0, 1.0)
    total = weight.sum()
    if total <= 0.0:
        return math.nan
    centroid = [float((weight.sum(axis=tuple(a for a in range(3) if a != axis))
                       * np.arange(phi.shape[axis])).sum() / total) for axis in range(3)]
    return float(map_coordinates(phi, np.reshape(centroid, (3, 1)), order=1, mode="nearest")[0])


def topology(phi) -> tuple[int, int]:
    """Return (pieces, enclosed pockets) of a phase field φ(z, y, x): the face-connected regions
    of φ < 0 and those of φ > 0 touching no face of the box (outside fluid sealed in), each of at
    least :data:`MIN_COMPONENT_CELLS` points. The outside fluid that reaches the box faces is
    one region through the periodic images, so it is not counted."""
    phi = np.asarray(phi)

    def sizes(mask):
        labels, count = ndimage.label(mask)
        return labels, np.bincount(labels.ravel(), minlength=count + 1)

    _, inside_sizes = sizes(phi < 0.0)
    pieces = int(np.count_nonzero(inside_sizes[1:] >= MIN_COMPONENT_CELLS))
    outside_labels, outside_sizes = sizes(phi > 0.0)
    faces = np.concatenate([outside_labels[index].ravel() for index in (
        np.s_[0], np.s_[-1], np.s_[:, 0], np.s_[:, -1], np.s_[:, :, 0], np.s_[:, :, -1])])
    sealed = np.ones(outside_sizes.size, dtype=bool)
    sealed[0] = False
    sealed[np.unique(faces)] = False
    pockets = int(np.count_nonzero(sealed & (outside_sizes >= MIN_COMPONENT_CELLS)))
    return pieces, pockets


def describe_shape(phi, spacing: float, thresholds: ShapeThresholds | None = None
                   ) -> ShapeDescription:
    """Measure and classify the vesicle of a phase field φ(z, y, x) with grid spacing h (R)."""
    phi = np.asarray(phi, dtype=float)
    gyration = shape_measures.gyration_tensor(phi, spacing)
    semi_axes, axes = shape_measures.principal_semi_axes(gyration)
    vertices, faces = shape_measures.membrane_mesh(phi, spacing)
    area, volume = shape_measures.mesh_area_volume(vertices, faces)
    try:
        hull_volume = ConvexHull(vertices).volume
        convexity = float(min(1.0, volume / hull_volume))
    except QhullError:
        convexity = math.nan
    asymmetry = _interior_skewness(phi, spacing, axes)
    dimple = _dimple_depth(vertices, axes, spacing)
    centre = _centre_phase_field(phi)
    pieces, pockets = topology(phi)
    shape_class, variant = classify_shape(semi_axes, convexity, asymmetry, thresholds, dimple,
                                          centre, pieces, pockets)
    return ShapeDescription(
        shape_class=shape_class,
        variant=variant,
        semi_axes=tuple(float(a) for a in semi_axes),
        asphericity=asphericity(semi_axes),
        triaxiality=triaxiality(semi_axes),
        convexity=convexity,
        asymmetry=asymmetry,
        area=area,
        volume=volume,
        reduced_volume=float(6.0 * math.sqrt(math.pi) * volume / area**1.5),
        dimple=dimple,
        centre_phase_field=centre,
        pieces=pieces,
        enclosed_pockets=pockets,
    )


def principal_frame_mesh(phi, spacing: float, max_points: int = 64):
    """Return the φ = 0 mesh (vertices, faces) centred and rotated into the principal frame.

    Vertex coordinates are along (a1, a2, a3): the long axis first. Fields larger than
    ``max_points`` per side are subsampled for display (the mesh is for pictures only).
    """
    phi = np.asarray(phi, dtype=float)
    step = max(1, int(math.ceil(max(phi.shape) / max_points)))
    coarse = phi[::step, ::step, ::step]
    h = spacing * step
    gyration = shape_measures.gyration_tensor(coarse, h)
    _, axes = shape_measures.principal_semi_axes(gyration)
    vertices, faces = shape_measures.membrane_mesh(coarse, h)
    centre = vertices.mean(axis=0)
    rotated = (vertices - centre) @ axes
    if np.linalg.det(axes) < 0:  # keep the mesh orientation (outward normals)
        rotated[:, 2] *= -1.0
    return rotated, faces
