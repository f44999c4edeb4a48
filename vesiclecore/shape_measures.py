"""Global shape measures of a vesicle given by its phase field.

The gyration tensor of the interior (weight (1 − φ)/2, docs/physics.md) gives the orientation and the
semi-axes of the equivalent ellipsoid; the φ = 0 isosurface (marching cubes) gives the area and volume
of the sharp membrane, which are what users are told (the diffuse integrals carry O(ε²) biases).

All arrays are indexed (z, y, x); vectors and tensors returned here are in (x, y, z) order.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from skimage import measure

__all__ = [
    "gyration_tensor",
    "principal_semi_axes",
    "inclination_angle",
    "membrane_mesh",
    "mesh_area_volume",
    "values_on_membrane",
    "reduced_volume",
]


def _cell_coordinates(shape: tuple[int, int, int], spacing: float) -> tuple[np.ndarray, ...]:
    """Return 1-D cell-centre coordinates (x, y, z) in R, origin at the box centre."""
    nz, ny, nx = shape
    return tuple((np.arange(n) - (n - 1) / 2.0) * spacing for n in (nx, ny, nz))


def gyration_tensor(phi: np.ndarray, spacing: float) -> np.ndarray:
    """Return the gyration tensor G_ij = <(x_i − x̄_i)(x_j − x̄_j)> of the vesicle interior.

    Parameters
    ----------
    phi : (nz, ny, nx) array, phase field (−1 inside, +1 outside).
    spacing : grid spacing h in R.

    Returns
    -------
    (3, 3) array in (x, y, z) order, units R².

    The weight is the interior indicator w = (1 − φ)/2 clipped to [0, 1]. Moments are taken about the
    weighted centroid, so the result does not depend on where the vesicle sits in the box (it must not
    straddle the periodic boundary).
    """
    weight = np.clip(0.5 * (1.0 - np.asarray(phi, dtype=np.float64)), 0.0, 1.0)
    total = weight.sum()
    if not np.isfinite(total) or total <= 0.0:
        raise ValueError("phi: the phase field has no interior (no point with phi < 1)")
    x, y, z = _cell_coordinates(weight.shape, spacing)
    # Marginal sums keep this O(N³) with only a few passes instead of building 3-D coordinate arrays.
    w_x = weight.sum(axis=(0, 1))
    w_y = weight.sum(axis=(0, 2))
    w_z = weight.sum(axis=(1, 2))
    mean = np.array([w_x @ x, w_y @ y, w_z @ z]) / total
    dx, dy, dz = x - mean[0], y - mean[1], z - mean[2]
    w_yx = weight.sum(axis=0)
    w_zx = weight.sum(axis=1)
    w_zy = weight.sum(axis=2)
    g = np.empty((3, 3))
    g[0, 0] = w_x @ dx**2
    g[1, 1] = w_y @ dy**2
    g[2, 2] = w_z @ dz**2
    g[0, 1] = g[1, 0] = dy @ w_yx @ dx
    g[0, 2] = g[2, 0] = dz @ w_zx @ dx
    g[1, 2] = g[2, 1] = dz @ w_zy @ dy
    return g / total


def principal_semi_axes(gyration: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the semi-axes (descending, R) and principal directions of the equivalent ellipsoid.

    A uniform solid ellipsoid with semi-axes a_i has gyration eigenvalues a_i²/5, hence
    a_i = sqrt(5 λ_i). The directions are the columns of the returned (3, 3) array, in (x, y, z).
    """
    eigenvalues, eigenvectors = np.linalg.eigh(np.asarray(gyration, dtype=np.float64))
    order = np.argsort(eigenvalues)[::-1]
    semi_axes = np.sqrt(5.0 * np.clip(eigenvalues[order], 0.0, None))
    return semi_axes, eigenvectors[:, order]


def inclination_angle(gyration: np.ndarray) -> float:
    """Return the inclination angle θ in rad, in (−π/2, π/2].

    θ is the angle between the flow direction x̂ and the long axis of the gyration tensor restricted
    to the flow–gradient (x–y) plane, measured from +x towards +y (docs/analysis.md). Using the in-plane
    2×2 block avoids the sign ambiguity of eigenvectors: θ = ½ atan2(2 G_xy, G_xx − G_yy).
    """
    g = np.asarray(gyration, dtype=np.float64)
    theta = 0.5 * np.arctan2(2.0 * g[0, 1], g[0, 0] - g[1, 1])
    if theta <= -np.pi / 2:
        theta += np.pi
    return float(theta)


def membrane_mesh(phi: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Return the φ = 0 isosurface as (vertices (n, 3) in (x, y, z) R about the box centre, faces).

    Faces are oriented so that normals point outward (towards φ > 0).
    """
    phi = np.asarray(phi, dtype=np.float64)
    if not (phi.min() < 0.0 < phi.max()):
        raise ValueError(
            f"phi: no phi = 0 surface (phi in [{phi.min():.3g}, {phi.max():.3g}]); the vesicle is lost"
        )
    verts_zyx, faces, _normals, _values = measure.marching_cubes(
        phi, level=0.0, spacing=(spacing, spacing, spacing), gradient_direction="ascent"
    )
    origin = np.array([(n - 1) / 2.0 * spacing for n in phi.shape])
    verts = (verts_zyx - origin)[:, ::-1].copy()
    return verts, faces


def values_on_membrane(field: np.ndarray, vertices: np.ndarray, spacing: float) -> np.ndarray:
    """Return a grid field (z, y, x) at the vertices of :func:`membrane_mesh`, the φ = 0 surface.

    The vertices lie on grid edges, where φ changes sign, so the (tri)linear interpolation is
    the linear one along the edge: the field on the sharp membrane rather than in its shell.
    """
    origin = np.array([(n - 1) / 2.0 for n in field.shape[::-1]])  # (x, y, z) in cells
    indices_xyz = vertices / spacing + origin
    return ndimage.map_coordinates(np.asarray(field, dtype=np.float64), indices_xyz[:, ::-1].T,
                                   order=1, mode="nearest")


def mesh_area_volume(vertices: np.ndarray, faces: np.ndarray) -> tuple[float, float]:
    """Return (area, enclosed volume) of a closed triangle mesh, by the divergence theorem."""
    a = vertices[faces[:, 0]]
    b = vertices[faces[:, 1]]
    c = vertices[faces[:, 2]]
    cross = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cross, axis=1).sum()
    volume = np.einsum("ij,ij->i", a, cross).sum() / 6.0
    return float(area), float(abs(volume))


def reduced_volume(volume: float, area: float) -> float:
    """Return τ = V / ((4π/3)(A/4π)^{3/2}) (Eq. 58); 1 for a sphere."""
    return float(volume / ((4.0 * np.pi / 3.0) * (area / (4.0 * np.pi)) ** 1.5))
