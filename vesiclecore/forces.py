"""Membrane forces per unit volume: Helfrich bending (Eq. 8 or A13) and tension (Eq. 7 / A15).

Both are localised by the gated surface delta δ_shape = f |∇φ|/2 (C16), so that F vanishes exactly
beyond |r*| = 5 where ĉ may carry the point singularities of the normal field.

- Bending, Helfrich form (Eq. 8): F_c = −κ [½(ĉ − c0)(ĉ(ĉ + c0) − 4Ĝ) + Δ_s ĉ] f ∇φ/2.
- Bending, variational form (Eq. A13):
  F_c = −(κ/2) ∇·{ (1 − n̂n̂)·∇[(ĉ − c0)|∇φ|] / |∇φ| + (ĉ − c0)² n̂/2 } f ∇φ.
- Tension (Eq. A15 with σ = T ξ): F_σ = [σ ĉ n̂ + (1 − n̂n̂)·∇σ] f |∇φ|/2.

Units: κ = 1, forces in κ/R⁴. Arrays (z, y, x); vectors (3, z, y, x) in (x, y, z) order.
"""

from __future__ import annotations

import numba
import numpy as np

from vesiclecore._runtime import jit_parallel, jit_point
from vesiclecore.geometry import (
    normal_cutoff,
    projected_gradient,
    projected_gradient_reference,
)
from vesiclecore.operators import (
    divergence,
    divergence_reference,
    grad_at,
    gradient_reference,
    neighbour_tables,
)

__all__ = [
    "helfrich_bending_factor",
    "membrane_force",
    "variational_bending_force",
    "membrane_force_reference",
    "variational_bending_force_reference",
]


def helfrich_bending_factor(mean, gauss, lb_mean, spontaneous_curvature):
    """Return ½(ĉ − c0)(ĉ(ĉ + c0) − 4Ĝ) + Δ_s ĉ, the bracket of Eq. 8 (units 1/R³)."""
    c0 = spontaneous_curvature
    return 0.5 * (mean - c0) * (mean * (mean + c0) - 4.0 * gauss) + lb_mean


def _membrane_force_point(sigma, grad_phi, normal, gate, delta, mean, gauss, lb_mean,
                          bending_modulus, c0, inv12h, force, i, im, ip, j, jm, jp, k, km, kp):
    # ∇σ is recomputed where σ is advected (model._rates_kernel): storing it here cost more
    sx, sy, sz = grad_at(sigma, i, im, ip, j, jm, jp, k, km, kp, inv12h)
    # branch-free, so that the row loop vectorises; outside the gated shell δ_shape = f|∇φ|/2 = 0
    # and F_c ∝ f, so both forces vanish there exactly. (Completing Δ_s ĉ here instead of in
    # its own pass was measured 2× slower: the larger body no longer vectorises.)
    f = gate[i, j, k]
    d = delta[i, j, k]
    nx, ny, nz = normal[0, i, j, k], normal[1, i, j, k], normal[2, i, j, k]
    c = mean[i, j, k]
    s0 = sigma[i, j, k]
    dot = nx * sx + ny * sy + nz * sz
    bracket = 0.5 * (c - c0) * (c * (c + c0) - 4.0 * gauss[i, j, k]) + lb_mean[i, j, k]
    b = -bending_modulus * bracket * 0.5 * f
    force[0, i, j, k] = (s0 * c * nx + sx - dot * nx) * d + b * grad_phi[0, i, j, k]
    force[1, i, j, k] = (s0 * c * ny + sy - dot * ny) * d + b * grad_phi[1, i, j, k]
    force[2, i, j, k] = (s0 * c * nz + sz - dot * nz) * d + b * grad_phi[2, i, j, k]


_membrane_force_at, _membrane_force_at_row_end = jit_point(_membrane_force_point)


@jit_parallel
def _membrane_force_kernel(
    sigma, grad_phi, normal, gate, delta, mean, gauss, lb_mean, bending_modulus, c0, h, plus,
    minus, force,
):
    n = sigma.shape[0]
    inv12h = 1.0 / (12.0 * h)
    for i in numba.prange(n):
        ip, im = plus[i], minus[i]
        for j in range(n):
            jp, jm = plus[j], minus[j]
            _membrane_force_at_row_end(sigma, grad_phi, normal, gate, delta, mean, gauss, lb_mean,
                                       bending_modulus, c0, inv12h, force,
                                       i, im, ip, j, jm, jp, 0, n - 1, 1)
            for k in range(1, n - 1):
                _membrane_force_at(sigma, grad_phi, normal, gate, delta, mean, gauss, lb_mean,
                                   bending_modulus, c0, inv12h, force,
                                   i, im, ip, j, jm, jp, k, k - 1, k + 1)
            _membrane_force_at_row_end(sigma, grad_phi, normal, gate, delta, mean, gauss, lb_mean,
                                       bending_modulus, c0, inv12h, force,
                                       i, im, ip, j, jm, jp, n - 1, n - 2, 0)


def membrane_force(
    sigma,
    grad_phi,
    normal,
    gate,
    delta,
    mean,
    gauss,
    lb_mean,
    h,
    force,
    bending_modulus=1.0,
    spontaneous_curvature=0.0,
    include_bending=True,
):
    """Fill ``force`` with F_σ (+ the Helfrich F_c of Eq. 8 when ``include_bending``), one pass.

    ``lb_mean`` (Δ_s ĉ) is only read when ``include_bending``.
    """
    plus, minus = neighbour_tables(sigma.shape[0])
    _membrane_force_kernel(
        sigma,
        grad_phi,
        normal,
        gate,
        delta,
        mean,
        gauss,
        lb_mean,
        float(bending_modulus) if include_bending else 0.0,
        float(spontaneous_curvature),
        h,
        plus,
        minus,
        force,
    )


def variational_bending_force(
    mean, absgrad, grad_phi, normal, gate, h, interface_width, work, out, spontaneous_curvature=0.0
):
    """Return the variational bending force of Eq. A13 added to ``out`` (3, N, N, N).

    ``work`` is a (3, N, N, N) scratch array. |∇φ| in the denominator uses the cut-off ε_n of C14.
    """
    c_rel = mean - spontaneous_curvature
    projected_gradient(c_rel * absgrad, normal, h, work)
    work /= np.maximum(absgrad, normal_cutoff(interface_width))
    work += 0.5 * c_rel**2 * normal
    div = divergence(work, h)
    out += (-0.5 * div * gate) * grad_phi
    return out


# --------------------------------------------------------------------------- NumPy reference twins
def membrane_force_reference(
    sigma,
    grad_phi,
    normal,
    gate,
    delta,
    mean,
    gauss,
    lb_mean,
    h,
    bending_modulus=1.0,
    spontaneous_curvature=0.0,
    include_bending=True,
):
    """NumPy twin of :func:`membrane_force`: return (grad_sigma, force)."""
    grad_sigma = gradient_reference(sigma, h)
    tangential = grad_sigma - (grad_sigma * normal).sum(axis=0) * normal
    force = (sigma * mean * normal + tangential) * delta
    if include_bending:
        bracket = helfrich_bending_factor(mean, gauss, lb_mean, spontaneous_curvature)
        force = force - bending_modulus * bracket * 0.5 * gate * grad_phi
    return grad_sigma, force


def variational_bending_force_reference(
    mean, absgrad, grad_phi, normal, gate, h, interface_width, spontaneous_curvature=0.0
):
    """NumPy twin of :func:`variational_bending_force` (returns the force alone)."""
    c_rel = mean - spontaneous_curvature
    flux = projected_gradient_reference(c_rel * absgrad, normal, h)
    flux = flux / np.maximum(absgrad, normal_cutoff(interface_width)) + 0.5 * c_rel**2 * normal
    return (-0.5 * divergence_reference(flux, h) * gate) * grad_phi
