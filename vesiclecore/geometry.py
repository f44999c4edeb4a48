"""Geometry of the level sets of φ: normals, curvatures, surface operators, gate and surface delta.

Definitions (Appendix C and docs/physics.md):
- n̂ = ∇φ / max(|∇φ|, ε_n) (C14), outward since φ = −1 inside and +1 outside; ε_n = 1e-4/(2√2 ε).
- Mean curvature ĉ = −∇·n̂ (Eq. 2): a sphere of radius R has ĉ = −2/R. When evaluating the
  divergence at site i, a neighbour's normal with n̂_i·n̂_j < 0 enters as −n̂_j (the paper's
  regularisation of line singularities on symmetry axes).
- Gaussian curvature Ĝ (Eq. 9 / C15): Ĝ = ((t̂·∇)n̂ × (m̂·∇)n̂)·n̂ for any orthonormal tangents
  t̂, m̂. The compiled kernel evaluates the equivalent tangent-free invariant
  Ĝ = ½[(tr A)² − tr(A²)], A = P J P, J_ab = ∂_b n̂_a, P = 1 − n̂n̂ (the principal minors of the
  shape operator), so no tangent basis has to be chosen; the NumPy twin uses the paper's tangents
  t̂ = n̂ × ŵ, m̂ = n̂ × t̂ with ŵ the axis least aligned with n̂, and the tests check they agree.
- Gate (C16): f = (1 − tanh(10(|r*| − r*_curv)))/2 with r* = artanh(φ), r*_curv = 4, and f = 0
  for |r*| > 5. Surface delta δ_shape = f |∇φ|/2.
- Surface operators (Eqs. 10–11): (P∇)f, the projected divergence Σ_ab P_ab ∂_b w_a, hence the
  surface divergence ∇_s·v and the Laplace–Beltrami operator Δ_s f = (P∇)·(P∇f).

Arrays are (z, y, x); vector fields (3, z, y, x) in (x, y, z) order.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from vesiclecore._runtime import jit_inline, jit_parallel, jit_point
from vesiclecore.operators import (
    grad_at,
    gradient_reference,
    neighbour_tables,
    shift,
)

__all__ = [
    "GATE_RADIUS",
    "GATE_CUTOFF",
    "normal_cutoff",
    "normal_field",
    "curvatures",
    "projected_gradient",
    "projected_divergence",
    "laplace_beltrami",
    "gate_function",
    "normal_field_reference",
    "curvatures_reference",
    "projected_gradient_reference",
    "projected_divergence_reference",
]

#: r*_curv of Eq. C16 (in units of √2 ε) and the radius beyond which the gate is exactly zero.
GATE_RADIUS = 4.0
GATE_CUTOFF = 5.0
#: φ is clipped to ±PHI_CLIP before r* = artanh(φ) (|r*| ≤ 7.6, beyond the cut-off).
PHI_CLIP = 1.0 - 1e-6


def normal_cutoff(interface_width: float) -> float:
    """Return ε_n = 1e-4/(2√2 ε) in 1/R (Appendix C)."""
    return 1e-4 / (2.0 * math.sqrt(2.0) * interface_width)


#: |φ| below which the gate is 1 to double precision (|r*| < 2.5: tanh(−15) = −1 + 2e-13)
GATE_ONE_BELOW = math.tanh(2.5)
#: |φ| above which the gate is exactly 0 (|r*| > 5)
GATE_ZERO_ABOVE = math.tanh(GATE_CUTOFF)


@jit_inline
def gate_function(phi_value):
    """Return the gate f(r) of Eq. C16 at one point from φ (r* = artanh φ).

    The transcendental functions are only evaluated in the thin shell where f is neither 1 nor 0.
    """
    magnitude = abs(phi_value)
    if magnitude < GATE_ONE_BELOW:
        return 1.0
    if magnitude > GATE_ZERO_ABOVE:
        return 0.0
    r_star = math.atanh(min(magnitude, PHI_CLIP))
    return 0.5 * (1.0 - math.tanh(10.0 * (r_star - GATE_RADIUS)))


def _normal_field_point(phi, eps_n, inv12h, grad, absgrad, normal, i, im, ip, j, jm, jp, k, km, kp):
    gx, gy, gz = grad_at(phi, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    a = math.sqrt(gx * gx + gy * gy + gz * gz)
    inv = 1.0 / max(a, eps_n)
    grad[0, i, j, k] = gx
    grad[1, i, j, k] = gy
    grad[2, i, j, k] = gz
    absgrad[i, j, k] = a
    normal[0, i, j, k] = gx * inv
    normal[1, i, j, k] = gy * inv
    normal[2, i, j, k] = gz * inv


_normal_field_at, _normal_field_at_row_end = jit_point(_normal_field_point)


@jit_parallel
def _gate_kernel(phi, absgrad, gate, delta):
    """Point-wise: the gate f (C16) and δ_shape = f|∇φ|/2 (kept out of the stencil pass, whose
    row loop only vectorises without the gate's branches)."""
    n = phi.shape[0]
    for i in numba.prange(n):
        for j in range(n):
            for k in range(n):
                f = gate_function(phi[i, j, k])
                gate[i, j, k] = f
                delta[i, j, k] = 0.5 * absgrad[i, j, k] * f


@jit_parallel
def _normal_field_kernel(phi, h, eps_n, plus, minus, grad, absgrad, normal, gate, delta):
    n = phi.shape[0]
    inv12h = 1.0 / (12.0 * h)
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            _normal_field_at_row_end(phi, eps_n, inv12h, grad, absgrad, normal,
                                     i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _normal_field_at(phi, eps_n, inv12h, grad, absgrad, normal,
                                 i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _normal_field_at_row_end(phi, eps_n, inv12h, grad, absgrad, normal,
                                     i, im, ip, j, jm, jp, n - 1, n - 2, 0)


def normal_field(phi, h, interface_width, grad, absgrad, normal, gate, delta):
    """Fill ∇φ, |∇φ|, n̂ (C14), the gate f (C16) and δ_shape = f|∇φ|/2.

    One stencil pass over φ and a point-wise pass for the gate.
    """
    plus, minus = neighbour_tables(phi.shape[0])
    _normal_field_kernel(
        phi, h, normal_cutoff(interface_width), plus, minus, grad, absgrad, normal, gate, delta
    )
    _gate_kernel(phi, absgrad, gate, delta)


@jit_inline
def _flipped(nx, ny, nz, i, j, k, ax, ay, az):
    """Return the normal at (i, j, k), reversed when it points against (ax, ay, az)."""
    bx, by, bz = nx[i, j, k], ny[i, j, k], nz[i, j, k]
    if ax * bx + ay * by + az * bz < 0.0:
        return -bx, -by, -bz
    return bx, by, bz


@jit_inline
def regularised_jacobian_at(nx, ny, nz, i, im, ip, j, jm, jp, k, km, kp, inv12h):
    """Return J_ab = ∂_b n̂_a at one point (isotropic stencil, neighbours flipped to n̂_i's side).

    Each of the 18 neighbours is loaded and flipped once (``n_<dz><dy><dx>``, p/m/0 offsets);
    ∂_x uses 2 δ(y, z) + δ(y ± h) + δ(z ± h) with δ = n(x + h) − n(x − h), and likewise ∂_y, ∂_z.
    """
    ax, ay, az = nx[i, j, k], ny[i, j, k], nz[i, j, k]
    n_mm0x, n_mm0y, n_mm0z = _flipped(nx, ny, nz, im, jm, k, ax, ay, az)
    n_m0mx, n_m0my, n_m0mz = _flipped(nx, ny, nz, im, j, km, ax, ay, az)
    n_m00x, n_m00y, n_m00z = _flipped(nx, ny, nz, im, j, k, ax, ay, az)
    n_m0px, n_m0py, n_m0pz = _flipped(nx, ny, nz, im, j, kp, ax, ay, az)
    n_mp0x, n_mp0y, n_mp0z = _flipped(nx, ny, nz, im, jp, k, ax, ay, az)
    n_0mmx, n_0mmy, n_0mmz = _flipped(nx, ny, nz, i, jm, km, ax, ay, az)
    n_0m0x, n_0m0y, n_0m0z = _flipped(nx, ny, nz, i, jm, k, ax, ay, az)
    n_0mpx, n_0mpy, n_0mpz = _flipped(nx, ny, nz, i, jm, kp, ax, ay, az)
    n_00mx, n_00my, n_00mz = _flipped(nx, ny, nz, i, j, km, ax, ay, az)
    n_00px, n_00py, n_00pz = _flipped(nx, ny, nz, i, j, kp, ax, ay, az)
    n_0pmx, n_0pmy, n_0pmz = _flipped(nx, ny, nz, i, jp, km, ax, ay, az)
    n_0p0x, n_0p0y, n_0p0z = _flipped(nx, ny, nz, i, jp, k, ax, ay, az)
    n_0ppx, n_0ppy, n_0ppz = _flipped(nx, ny, nz, i, jp, kp, ax, ay, az)
    n_pm0x, n_pm0y, n_pm0z = _flipped(nx, ny, nz, ip, jm, k, ax, ay, az)
    n_p0mx, n_p0my, n_p0mz = _flipped(nx, ny, nz, ip, j, km, ax, ay, az)
    n_p00x, n_p00y, n_p00z = _flipped(nx, ny, nz, ip, j, k, ax, ay, az)
    n_p0px, n_p0py, n_p0pz = _flipped(nx, ny, nz, ip, j, kp, ax, ay, az)
    n_pp0x, n_pp0y, n_pp0z = _flipped(nx, ny, nz, ip, jp, k, ax, ay, az)
    jxx = (
        2.0 * (n_00px - n_00mx)
        + (n_p0px - n_p0mx)
        + (n_m0px - n_m0mx)
        + (n_0ppx - n_0pmx)
        + (n_0mpx - n_0mmx)
    ) * inv12h
    jxy = (
        2.0 * (n_0p0x - n_0m0x)
        + (n_pp0x - n_pm0x)
        + (n_mp0x - n_mm0x)
        + (n_0ppx - n_0mpx)
        + (n_0pmx - n_0mmx)
    ) * inv12h
    jxz = (
        2.0 * (n_p00x - n_m00x)
        + (n_pp0x - n_mp0x)
        + (n_pm0x - n_mm0x)
        + (n_p0px - n_m0px)
        + (n_p0mx - n_m0mx)
    ) * inv12h
    jyx = (
        2.0 * (n_00py - n_00my)
        + (n_p0py - n_p0my)
        + (n_m0py - n_m0my)
        + (n_0ppy - n_0pmy)
        + (n_0mpy - n_0mmy)
    ) * inv12h
    jyy = (
        2.0 * (n_0p0y - n_0m0y)
        + (n_pp0y - n_pm0y)
        + (n_mp0y - n_mm0y)
        + (n_0ppy - n_0mpy)
        + (n_0pmy - n_0mmy)
    ) * inv12h
    jyz = (
        2.0 * (n_p00y - n_m00y)
        + (n_pp0y - n_mp0y)
        + (n_pm0y - n_mm0y)
        + (n_p0py - n_m0py)
        + (n_p0my - n_m0my)
    ) * inv12h
    jzx = (
        2.0 * (n_00pz - n_00mz)
        + (n_p0pz - n_p0mz)
        + (n_m0pz - n_m0mz)
        + (n_0ppz - n_0pmz)
        + (n_0mpz - n_0mmz)
    ) * inv12h
    jzy = (
        2.0 * (n_0p0z - n_0m0z)
        + (n_pp0z - n_pm0z)
        + (n_mp0z - n_mm0z)
        + (n_0ppz - n_0mpz)
        + (n_0pmz - n_0mmz)
    ) * inv12h
    jzz = (
        2.0 * (n_p00z - n_m00z)
        + (n_pp0z - n_mp0z)
        + (n_pm0z - n_mm0z)
        + (n_p0pz - n_m0pz)
        + (n_p0mz - n_m0mz)
    ) * inv12h
    return jxx, jxy, jxz, jyx, jyy, jyz, jzx, jzy, jzz


@jit_inline
def gaussian_curvature_invariant(j, nx, ny, nz):
    """Return ½[(tr A)² − tr(A²)] with A = P J P, P = 1 − n̂n̂ (J as a row-major 9-tuple)."""
    p00, p11, p22 = 1.0 - nx * nx, 1.0 - ny * ny, 1.0 - nz * nz
    p01, p02, p12 = -nx * ny, -nx * nz, -ny * nz
    # M = J P
    m00 = j[0] * p00 + j[1] * p01 + j[2] * p02
    m01 = j[0] * p01 + j[1] * p11 + j[2] * p12
    m02 = j[0] * p02 + j[1] * p12 + j[2] * p22
    m10 = j[3] * p00 + j[4] * p01 + j[5] * p02
    m11 = j[3] * p01 + j[4] * p11 + j[5] * p12
    m12 = j[3] * p02 + j[4] * p12 + j[5] * p22
    m20 = j[6] * p00 + j[7] * p01 + j[8] * p02
    m21 = j[6] * p01 + j[7] * p11 + j[8] * p12
    m22 = j[6] * p02 + j[7] * p12 + j[8] * p22
    # A = P M
    a00 = p00 * m00 + p01 * m10 + p02 * m20
    a01 = p00 * m01 + p01 * m11 + p02 * m21
    a02 = p00 * m02 + p01 * m12 + p02 * m22
    a10 = p01 * m00 + p11 * m10 + p12 * m20
    a11 = p01 * m01 + p11 * m11 + p12 * m21
    a12 = p01 * m02 + p11 * m12 + p12 * m22
    a20 = p02 * m00 + p12 * m10 + p22 * m20
    a21 = p02 * m01 + p12 * m11 + p22 * m21
    a22 = p02 * m02 + p12 * m12 + p22 * m22
    # second invariant: sum of the principal 2×2 minors
    return (a00 * a11 - a01 * a10) + (a00 * a22 - a02 * a20) + (a11 * a22 - a12 * a21)


def _curvatures_point(nx, ny, nz, inv12h, mean_out, gauss_out, i, im, ip, j, jm, jp, k, km, kp):
    jac = regularised_jacobian_at(nx, ny, nz, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    mean_out[i, j, k] = -(jac[0] + jac[4] + jac[8])
    gauss_out[i, j, k] = gaussian_curvature_invariant(jac, nx[i, j, k], ny[i, j, k], nz[i, j, k])


_curvatures_at, _curvatures_at_row_end = jit_point(_curvatures_point)


@jit_parallel
def _curvatures_kernel(normal, h, plus, minus, mean_out, gauss_out):
    n = normal.shape[1]
    inv12h = 1.0 / (12.0 * h)
    nx, ny, nz = normal[0], normal[1], normal[2]
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            _curvatures_at_row_end(nx, ny, nz, inv12h, mean_out, gauss_out,
                                   i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _curvatures_at(nx, ny, nz, inv12h, mean_out, gauss_out,
                               i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _curvatures_at_row_end(nx, ny, nz, inv12h, mean_out, gauss_out,
                                   i, im, ip, j, jm, jp, n - 1, n - 2, 0)


def curvatures(normal, h, mean_out, gauss_out):
    """Fill the mean curvature ĉ = −∇·n̂ (Eq. 2) and the Gaussian curvature Ĝ (Eq. 9)."""
    plus, minus = neighbour_tables(normal.shape[1])
    _curvatures_kernel(normal, h, plus, minus, mean_out, gauss_out)


def _projected_gradient_point(f, normal, inv12h, out, i, im, ip, j, jm, jp, k, km, kp):
    gx, gy, gz = grad_at(f, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    nx, ny, nz = normal[0, i, j, k], normal[1, i, j, k], normal[2, i, j, k]
    dot = nx * gx + ny * gy + nz * gz
    out[0, i, j, k] = gx - dot * nx
    out[1, i, j, k] = gy - dot * ny
    out[2, i, j, k] = gz - dot * nz


_projected_gradient_at, _projected_gradient_at_row_end = jit_point(_projected_gradient_point)


@jit_parallel
def _projected_gradient_kernel(f, normal, h, plus, minus, out):
    n = f.shape[0]
    inv12h = 1.0 / (12.0 * h)
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            _projected_gradient_at_row_end(f, normal, inv12h, out, i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _projected_gradient_at(f, normal, inv12h, out, i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _projected_gradient_at_row_end(f, normal, inv12h, out, i, im, ip, j, jm, jp,
                                           n - 1, n - 2, 0)


def projected_gradient(f, normal, h, out):
    """Fill (1 − n̂n̂)·∇f, the surface gradient of f (Eq. 33)."""
    plus, minus = neighbour_tables(f.shape[0])
    _projected_gradient_kernel(f, normal, h, plus, minus, out)


@jit_inline
def projected_divergence_at(wx, wy, wz, normal, i, im, ip, j, jm, jp, k, km, kp, inv12h):
    """Return Σ_ab (δ_ab − n_a n_b) ∂_b w_a at one point (components w_x, w_y, w_z).

    The components are passed as separate 3D arrays, split once per kernel call: a view
    ``w[0]`` taken per grid point costs a reference-count update each time.
    """
    ax = grad_at(wx, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    ay = grad_at(wy, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    az = grad_at(wz, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    nx, ny, nz = normal[0, i, j, k], normal[1, i, j, k], normal[2, i, j, k]
    div = ax[0] + ay[1] + az[2]
    # n·(∇w)·n = Σ_ab n_a n_b ∂_b w_a
    nn = (
        nx * (nx * ax[0] + ny * ax[1] + nz * ax[2])
        + ny * (nx * ay[0] + ny * ay[1] + nz * ay[2])
        + nz * (nx * az[0] + ny * az[1] + nz * az[2])
    )
    return div - nn


def _projected_divergence_point(wx, wy, wz, normal, inv12h, out,
                                i, im, ip, j, jm, jp, k, km, kp):
    out[i, j, k] = projected_divergence_at(wx, wy, wz, normal, i, im, ip, j, jm, jp, k, km, kp,
                                           inv12h)


_projected_divergence_at, _projected_divergence_at_row_end = jit_point(_projected_divergence_point)


@jit_parallel
def _projected_divergence_kernel(w, normal, h, plus, minus, out):
    n = w.shape[1]
    inv12h = 1.0 / (12.0 * h)
    wx, wy, wz = w[0], w[1], w[2]
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            _projected_divergence_at_row_end(wx, wy, wz, normal, inv12h, out, i, im, ip, j, jm, jp,
                                             0, n - 1, 1)
            for k in range(1, n - 1):
                _projected_divergence_at(wx, wy, wz, normal, inv12h, out, i, im, ip, j, jm, jp,
                                         k, k - 1, k + 1)
            _projected_divergence_at_row_end(wx, wy, wz, normal, inv12h, out, i, im, ip, j, jm, jp,
                                             n - 1, n - 2, 0)


def projected_divergence(w, normal, h, out):
    """Fill (1 − n̂n̂):∇w (Eq. 11); for w = v the surface divergence ∇_s·v."""
    plus, minus = neighbour_tables(w.shape[1])
    _projected_divergence_kernel(w, normal, h, plus, minus, out)


def laplace_beltrami(f, normal, h, work, out):
    """Fill Δ_s f = [(1 − n̂n̂)·∇]·[(1 − n̂n̂)·∇f] (Eq. 10); ``work`` is a (3, N, N, N) scratch."""
    projected_gradient(f, normal, h, work)
    projected_divergence(work, normal, h, out)


# --------------------------------------------------------------------------- NumPy reference twins
def normal_field_reference(phi, h, interface_width):
    """NumPy twin of :func:`normal_field`: return (grad, absgrad, normal, gate, delta)."""
    grad = gradient_reference(phi, h)
    absgrad = np.sqrt((grad**2).sum(axis=0))
    normal = grad / np.maximum(absgrad, normal_cutoff(interface_width))
    r_star = np.abs(np.arctanh(np.clip(phi, -PHI_CLIP, PHI_CLIP)))
    gate = np.where(r_star > GATE_CUTOFF, 0.0, 0.5 * (1.0 - np.tanh(10.0 * (r_star - GATE_RADIUS))))
    return grad, absgrad, normal, gate, 0.5 * absgrad * gate


def _regularised_jacobian_reference(normal, h):
    """Return J[a, b] = ∂_b n_a with the neighbour flip, as a (3, 3, N, N, N) array."""
    jac = np.empty((3, 3) + normal.shape[1:])

    def flipped(offset):
        nb = shift(normal, *offset)
        sign = np.where((nb * normal).sum(axis=0) < 0.0, -1.0, 1.0)
        return nb * sign

    for b, axis in enumerate((2, 1, 0)):  # derivative direction x, y, z ↔ array axis 2, 1, 0
        transverse = [(0, 0, 0)]
        for a in (0, 1, 2):
            if a != axis:
                for s in (1, -1):
                    o = [0, 0, 0]
                    o[a] = s
                    transverse.append(tuple(o))
        acc = 0.0
        for t in transverse:
            up = list(t)
            up[axis] += 1
            down = list(t)
            down[axis] -= 1
            weight = 2.0 if t == (0, 0, 0) else 1.0
            acc = acc + weight * (flipped(tuple(up)) - flipped(tuple(down)))
        jac[:, b] = acc / (12.0 * h)
    return jac


def curvatures_reference(normal, h):
    """NumPy twin of :func:`curvatures` using the paper's tangent construction (C15)."""
    jac = _regularised_jacobian_reference(normal, h)
    mean = -(jac[0, 0] + jac[1, 1] + jac[2, 2])
    # ŵ: the coordinate axis least aligned with n̂, so that t̂ = n̂ × ŵ never degenerates
    least = np.argmin(np.abs(normal), axis=0)
    w = np.zeros_like(normal)
    for c in range(3):
        w[c] = least == c
    t = np.cross(normal, w, axis=0)
    t /= np.maximum(np.sqrt((t**2).sum(axis=0)), 1e-300)
    m = np.cross(normal, t, axis=0)
    jt = np.einsum("ab...,b...->a...", jac, t)
    jm = np.einsum("ab...,b...->a...", jac, m)
    gauss = (np.cross(jt, jm, axis=0) * normal).sum(axis=0)
    return mean, gauss


def projected_gradient_reference(f, normal, h):
    """NumPy twin of :func:`projected_gradient`."""
    g = gradient_reference(f, h)
    return g - (g * normal).sum(axis=0) * normal


def projected_divergence_reference(w, normal, h):
    """NumPy twin of :func:`projected_divergence`."""
    jac = np.stack([gradient_reference(w[a], h) for a in range(3)])  # jac[a, b] = ∂_b w_a
    div = jac[0, 0] + jac[1, 1] + jac[2, 2]
    nn = np.einsum("a...,ab...,b...->...", normal, jac, normal)
    return div - nn
