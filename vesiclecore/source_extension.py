"""The membrane's stretch and tension carried along the normals to every level set of the shell.

Eq. 12 drives the tension of every level set inside the gate by that level set's own stretch,
T f ∇_s·v. Under strong shear the level sets are stretched differently (by O(ε)), and at large T
their tensions drift apart by hundreds of κ/R² across the shell, with a zigzag from one grid line
to the next along the normal that the central differences of the force do not see
(docs/physics.md, "Tension regularisation at high C_κ"). With ``tension_source_extension:
normal`` every level set is driven instead by the stretch of the membrane itself, taken at its
foot point on φ = 0:

    x₀(x) = x − d n̂,  d = √2 ε artanh φ,

the closest point of φ = 0 along the normal for the tanh profile φ = tanh(d/(√2 ε)), where
∇_s·v is read by trilinear interpolation (periodic). The source becomes T f (1 − wφ²) ∇_s·v(x₀):
the tension holds the membrane's area, as in the sharp model, and not each level set's.

With ``tension_extension_strain`` the tension itself is carried off the membrane as well: every
point of the gate relaxes towards σ(x₀), + f (σ(x₀) − σ)/τ_e, the extension of a surface field
along its normals of sharp-interface methods, held in a time τ_e instead of imposed
(docs/physics.md, "Extending the membrane's tension off φ = 0").
"""

from __future__ import annotations

import math

import numba

from vesiclecore._runtime import jit_parallel

__all__ = ["at_foot_points", "add_foot_point_source", "add_extension_relaxation", "MAX_FOOT_PHI"]

#: |φ| is clipped here before artanh (a foot point at most ≈ 13.5 √2 ε away)
MAX_FOOT_PHI = 1.0 - 1e-12


@jit_parallel
def at_foot_points(phi, gate, normal, field, interface_width, h, out):
    """out = ``field`` at the foot point x₀ = x − d n̂ on φ = 0 (d = √2 ε artanh φ, in R) of every
    point of the gate (f > 0), by trilinear interpolation on the periodic grid; ``field`` itself
    elsewhere. Arrays (z, y, x); ``normal`` (3, z, y, x) in (x, y, z) order."""
    n = phi.shape[0]
    scale = math.sqrt(2.0) * interface_width / h  # d in grid spacings per unit of artanh φ
    for i in numba.prange(n):
        for j in range(n):
            for k in range(n):
                if gate[i, j, k] <= 0.0:
                    out[i, j, k] = field[i, j, k]
                    continue
                p = min(max(phi[i, j, k], -MAX_FOOT_PHI), MAX_FOOT_PHI)
                nx, ny, nz = normal[0, i, j, k], normal[1, i, j, k], normal[2, i, j, k]
                length = math.sqrt(nx * nx + ny * ny + nz * nz)
                if length == 0.0:
                    out[i, j, k] = field[i, j, k]
                    continue
                steps = scale * math.atanh(p) / length
                fz, fy, fx = i - steps * nz, j - steps * ny, k - steps * nx
                z0, y0, x0 = math.floor(fz), math.floor(fy), math.floor(fx)
                wz, wy, wx = fz - z0, fy - y0, fx - x0
                value = 0.0
                for dz in range(2):
                    cz = wz if dz else 1.0 - wz
                    iz = (int(z0) + dz) % n
                    for dy in range(2):
                        cy = wy if dy else 1.0 - wy
                        iy = (int(y0) + dy) % n
                        for dx in range(2):
                            cx = wx if dx else 1.0 - wx
                            ix = (int(x0) + dx) % n
                            value += cz * cy * cx * field[iz, iy, ix]
                out[i, j, k] = value


@jit_parallel
def add_foot_point_source(phi, gate, stretch, foot_stretch, stiffness, profile_weight, dsigma):
    """dsigma += T f (1 − wφ²) (∇_s·v(x₀) − ∇_s·v): the source of Eq. 12 moved from each level
    set's own stretch to the membrane's (w = ``profile_weight``, 0 or 1)."""
    n = phi.shape[0]
    for i in numba.prange(n):
        for j in range(n):
            for k in range(n):
                p = phi[i, j, k]
                dsigma[i, j, k] += (stiffness * gate[i, j, k] * (1.0 - profile_weight * p * p)
                                    * (foot_stretch[i, j, k] - stretch[i, j, k]))


@jit_parallel
def add_extension_relaxation(gate, sigma, sigma_at_foot, rate, dsigma):
    """dsigma += f (σ(x₀) − σ)/τ_e with rate = 1/τ_e: σ of every level set of the gate relaxes
    towards the membrane's σ at its foot point (``tension_extension_strain``)."""
    n = sigma.shape[0]
    for i in numba.prange(n):
        for j in range(n):
            for k in range(n):
                dsigma[i, j, k] += rate * gate[i, j, k] * (sigma_at_foot[i, j, k] - sigma[i, j, k])
