"""Isotropic second-order finite-difference operators of Appendix C, periodic boundaries.

- gradient: ∂g/∂x = [2δg + δg(y+h) + δg(y−h) + δg(z+h) + δg(z−h)] / (12h), δg = g(x+h) − g(x−h);
  the leading error is O(h²) and isotropic (10 neighbours per component).
- Laplacian: ∇²g = [Σ_edges + 2 Σ_faces − 24 g] / (6h²) (the 18 nearest and next-nearest
  neighbours; 19 points with the centre).

Each compiled kernel writes into ``out`` and has a NumPy reference twin (``*_reference``, built on
``np.roll``) used by the tests. Arrays are (z, y, x); vector fields are (3, z, y, x) with components
in (x, y, z) order. Periodic neighbours in z and y are taken from precomputed index tables per
axis instead of a modulo (3× faster, docs/performance.md, "Machine facts behind the design");
along each x row the interior uses k ± 1 directly and only the two periodic ends go through the
tables, so the row loop vectorises (``_runtime.jit_point``).

Every stencil kernel of the package writes this loop nest out itself rather than having it
generated from one template: Numba's on-disk cache (``cache=True``) keys a kernel on its source
file and qualified name. A function made by ``exec`` of a template has no source file it can key
on, so it would be compiled anew in every process of a sweep (tens of seconds per job), and the
closures one factory makes share one qualified name, so their cache entries would collide (the
trap of numba issue #6845 that ``_runtime.jit_parallel`` avoids by renaming its copy).
"""

from __future__ import annotations

import functools

import numba
import numpy as np

from vesiclecore._runtime import jit_inline, jit_parallel, jit_point

__all__ = [
    "neighbour_tables",
    "gradient",
    "laplacian",
    "divergence",
    "gradient_reference",
    "laplacian_reference",
    "divergence_reference",
]


@functools.lru_cache(maxsize=16)
def neighbour_tables(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the periodic index tables (i + 1) mod n and (i − 1) mod n.

    Built once per grid size and shared by every kernel call on that grid (the kernels only read
    them); they stay writeable arrays, since a read-only array is another Numba type and would
    compile every kernel a second time."""
    idx = np.arange(n, dtype=np.int64)
    return (idx + 1) % n, (idx - 1) % n


@jit_inline
def grad_at(g, i, im, ip, j, jm, jp, k, km, kp, inv12h):
    """Return the isotropic gradient (∂x, ∂y, ∂z) of g at (i, j, k) = (z, y, x)."""
    gx = (
        2.0 * (g[i, j, kp] - g[i, j, km])
        + (g[i, jp, kp] - g[i, jp, km])
        + (g[i, jm, kp] - g[i, jm, km])
        + (g[ip, j, kp] - g[ip, j, km])
        + (g[im, j, kp] - g[im, j, km])
    ) * inv12h
    gy = (
        2.0 * (g[i, jp, k] - g[i, jm, k])
        + (g[i, jp, kp] - g[i, jm, kp])
        + (g[i, jp, km] - g[i, jm, km])
        + (g[ip, jp, k] - g[ip, jm, k])
        + (g[im, jp, k] - g[im, jm, k])
    ) * inv12h
    gz = (
        2.0 * (g[ip, j, k] - g[im, j, k])
        + (g[ip, j, kp] - g[im, j, kp])
        + (g[ip, j, km] - g[im, j, km])
        + (g[ip, jp, k] - g[im, jp, k])
        + (g[ip, jm, k] - g[im, jm, k])
    ) * inv12h
    return gx, gy, gz


@jit_inline
def lap_at(g, i, im, ip, j, jm, jp, k, km, kp, inv6h2):
    """Return the isotropic 19-point Laplacian of g at (i, j, k) = (z, y, x)."""
    faces = g[i, j, kp] + g[i, j, km] + g[i, jp, k] + g[i, jm, k] + g[ip, j, k] + g[im, j, k]
    edges = (
        g[i, jp, kp]
        + g[i, jp, km]
        + g[i, jm, kp]
        + g[i, jm, km]
        + g[ip, j, kp]
        + g[ip, j, km]
        + g[im, j, kp]
        + g[im, j, km]
        + g[ip, jp, k]
        + g[ip, jm, k]
        + g[im, jp, k]
        + g[im, jm, k]
    )
    return (edges + 2.0 * faces - 24.0 * g[i, j, k]) * inv6h2


def _gradient_point(g, inv12h, out, i, im, ip, j, jm, jp, k, km, kp):
    gx, gy, gz = grad_at(g, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    out[0, i, j, k] = gx
    out[1, i, j, k] = gy
    out[2, i, j, k] = gz


_gradient_at, _gradient_at_row_end = jit_point(_gradient_point)


@jit_parallel
def _gradient_kernel(g, h, plus, minus, out):
    n = g.shape[0]
    inv12h = 1.0 / (12.0 * h)
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            _gradient_at_row_end(g, inv12h, out, i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _gradient_at(g, inv12h, out, i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _gradient_at_row_end(g, inv12h, out, i, im, ip, j, jm, jp, n - 1, n - 2, 0)


def _laplacian_point(g, inv6h2, out, i, im, ip, j, jm, jp, k, km, kp):
    out[i, j, k] = lap_at(g, i, im, ip, j, jm, jp, k, km, kp, inv6h2)


_laplacian_at, _laplacian_at_row_end = jit_point(_laplacian_point)


@jit_parallel
def _laplacian_kernel(g, h, plus, minus, out):
    n = g.shape[0]
    inv6h2 = 1.0 / (6.0 * h * h)
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            _laplacian_at_row_end(g, inv6h2, out, i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _laplacian_at(g, inv6h2, out, i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _laplacian_at_row_end(g, inv6h2, out, i, im, ip, j, jm, jp, n - 1, n - 2, 0)


def _divergence_point(wx, wy, wz, inv12h, out, i, im, ip, j, jm, jp, k, km, kp):
    dxx = grad_at(wx, i, im, ip, j, jm, jp, k, km, kp, inv12h)[0]
    dyy = grad_at(wy, i, im, ip, j, jm, jp, k, km, kp, inv12h)[1]
    dzz = grad_at(wz, i, im, ip, j, jm, jp, k, km, kp, inv12h)[2]
    out[i, j, k] = dxx + dyy + dzz


_divergence_at, _divergence_at_row_end = jit_point(_divergence_point)


@jit_parallel
def _divergence_kernel(w, h, plus, minus, out):
    n = w.shape[1]
    inv12h = 1.0 / (12.0 * h)
    wx, wy, wz = w[0], w[1], w[2]
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            _divergence_at_row_end(wx, wy, wz, inv12h, out, i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _divergence_at(wx, wy, wz, inv12h, out, i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _divergence_at_row_end(wx, wy, wz, inv12h, out, i, im, ip, j, jm, jp, n - 1, n - 2, 0)


def gradient(g: np.ndarray, h: float, out: np.ndarray | None = None) -> np.ndarray:
    """Return the isotropic gradient of the scalar field g (shape (3, N, N, N), (x, y, z) order)."""
    if out is None:
        out = np.empty((3,) + g.shape)
    plus, minus = neighbour_tables(g.shape[0])
    _gradient_kernel(g, h, plus, minus, out)
    return out


def laplacian(g: np.ndarray, h: float, out: np.ndarray | None = None) -> np.ndarray:
    """Return the isotropic 19-point Laplacian of g."""
    if out is None:
        out = np.empty_like(g)
    plus, minus = neighbour_tables(g.shape[0])
    _laplacian_kernel(g, h, plus, minus, out)
    return out


def divergence(w: np.ndarray, h: float, out: np.ndarray | None = None) -> np.ndarray:
    """Return ∇·w of the vector field w (3, N, N, N) with the isotropic gradient."""
    if out is None:
        out = np.empty(w.shape[1:])
    plus, minus = neighbour_tables(w.shape[1])
    _divergence_kernel(w, h, plus, minus, out)
    return out


# --------------------------------------------------------------------------- NumPy reference twins
def shift(g: np.ndarray, dz: int = 0, dy: int = 0, dx: int = 0) -> np.ndarray:
    """Return g evaluated at (z + dz h, y + dy h, x + dx h) on the periodic grid."""
    return np.roll(g, shift=(-dz, -dy, -dx), axis=(-3, -2, -1))


def _delta(g, axis):
    offsets = [0, 0, 0]
    offsets[axis] = 1
    plus = shift(g, *offsets)
    offsets[axis] = -1
    return plus - shift(g, *offsets)


def gradient_reference(g: np.ndarray, h: float) -> np.ndarray:
    """NumPy twin of :func:`gradient`."""
    out = np.empty((3,) + g.shape)
    # component c differentiates along array axis 2 − c; the two transverse axes carry the weights
    for component, axis in enumerate((2, 1, 0)):
        d = _delta(g, axis)
        transverse = [a for a in (0, 1, 2) if a != axis]
        acc = 2.0 * d
        for a in transverse:
            offsets = [0, 0, 0]
            offsets[a] = 1
            acc = acc + shift(d, *offsets)
            offsets[a] = -1
            acc = acc + shift(d, *offsets)
        out[component] = acc / (12.0 * h)
    return out


def laplacian_reference(g: np.ndarray, h: float) -> np.ndarray:
    """NumPy twin of :func:`laplacian`."""
    faces = sum(shift(g, *o) for o in _offsets(1))
    edges = sum(shift(g, *o) for o in _offsets(2))
    return (edges + 2.0 * faces - 24.0 * g) / (6.0 * h * h)


def divergence_reference(w: np.ndarray, h: float) -> np.ndarray:
    """NumPy twin of :func:`divergence`."""
    return sum(gradient_reference(w[c], h)[c] for c in range(3))


def _offsets(order: int) -> list[tuple[int, int, int]]:
    """Offsets to the 6 face (order 1) or 12 edge (order 2) neighbours."""
    result = []
    for dz in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if abs(dz) + abs(dy) + abs(dx) == order and max(abs(dz), abs(dy), abs(dx)) == 1:
                    result.append((dz, dy, dx))
    return result
