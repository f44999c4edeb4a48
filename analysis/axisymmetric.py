"""Axisymmetric vesicle shapes of least bending energy at fixed area and volume (Helfrich, c0 = 0):
the reference energies of the equilibrium branches (prolate, oblate/discocyte, stomatocyte).

The shape is the surface of revolution of a generating curve from the upper pole (arc length
s = 0) to the lower pole (s = L) on the symmetry axis, described by its tangent angle ψ(s):

    dr/ds = cos ψ,   dz/ds = −sin ψ,   ψ(0) = 0,   ψ(L) = π,   r(0) = r(L) = 0.

Its principal curvatures are ψ' and sin ψ / r, and in units of the area radius R_A
(A = 4π R_A²; τ = V/((4π/3) R_A³))

    E/(8πκ) = (1/8) ∫₀ᴸ r (ψ' + sin ψ / r)² ds          (E = κ/2 ∮ (2H)² dA, c0 = 0)
    A = 2π ∫ r ds,    V = π ∫ r² sin ψ ds.

ψ(u) = π u + Σₖ aₖ sin(kπu), u = s/L, k = 1 … ``modes``, meets both end conditions for any
coefficients; r(L) = 0, A = 4π and V = τ 4π/3 are equality constraints, r ≥ 0 inside the curve
an inequality one. The integrals are midpoint sums over ``points`` equal arcs. The energy is
minimised over (a₁ … a_K, L) by SLSQP (:func:`scipy.optimize.minimize`). Smooth shapes converge
spectrally in K; the midpoint sums are second order in 1/points.

The branches differ by their start and are followed in τ by continuation: the prolate and oblate
ones from a slightly deformed sphere at the largest τ downwards; the stomatocyte (ψ exceeds π
where the curve turns into the invagination and returns to π at the inner pole) from two nested
spheres joined by a short neck at τ = 0.6, downwards and upwards. A step that fails is halved.

With the defaults the prolate and oblate energies agree with the published table of
docs/references.md (section 2, four digits) at every τ given there, and the oblate/stomatocyte
crossing lies at τ = 0.591, the prolate/oblate one at 0.652 (Seifert, Berndl & Lipowsky 1991).
``python -m analysis.axisymmetric`` writes ``analysis/data/equilibrium_shapes_c0.csv``.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import sys
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pandas as pd
from scipy.optimize import brentq, minimize

__all__ = ["AXISYMMETRIC_BRANCHES", "BRANCH_MODES", "AxisymmetricShape", "minimise_shape",
           "initial_coefficients", "branch_shapes", "neck_radius", "reference_table",
           "write_reference_table"]

log = logging.getLogger(__name__)

#: Branches this module computes, in the column order of the reference table.
AXISYMMETRIC_BRANCHES = ("prolate", "oblate", "stomatocyte")
#: Spectral modes of ψ per branch and midpoint arcs of the sums (module docstring). The prolate
#: and oblate energies change by < 1e-6 from 24 to 40 modes; the stomatocyte's tight neck
#: converges algebraically (τ = 0.6: 1.97920, 1.97788, 1.97753 at 24, 32, 40 modes), so its
#: energies carry an error of ≈ 3e-4.
BRANCH_MODES = {"prolate": 24, "oblate": 24, "stomatocyte": 40}
DEFAULT_POINTS = 2000
#: Modes of the successive solves that carry the stomatocyte's start up to its own modes.
_STOMATOCYTE_LADDER = (8, 12, 16, 24, 32)
#: τ at which the stomatocyte continuation starts from two nested spheres.
STOMATOCYTE_START = 0.6
#: Points of the curve where r ≥ 0 is imposed (the ends excluded).
_POSITIVITY_POINTS = 80
_STEP_HALVINGS = 4
#: Largest departure of E/(8πκ) from the linear extrapolation of the last two continuation
#: steps (smooth steps: < 1e-3)
_MAX_ENERGY_JUMP = 0.02
#: SLSQP iterations of one solve: a converging solve takes 20–300
_MAX_ITERATIONS = 600


@dataclass(frozen=True)
class AxisymmetricShape:
    """A minimiser: its branch, τ, E/(8πκ), aspect ratio (height z-extent over diameter 2 max r),
    the coefficients (a₁ … a_K, L) in units of R_A, and whether SLSQP converged to a shape of
    its branch (:func:`_on_branch`)."""

    branch: str
    reduced_volume: float
    reduced_energy: float
    height_over_diameter: float
    coefficients: tuple
    converged: bool
    message: str


@lru_cache(maxsize=8)
def _basis(modes: int, points: int):
    u = (np.arange(points) + 0.5) / points
    k = np.arange(1, modes + 1)
    return u, np.sin(np.outer(u, k) * math.pi), np.cos(np.outer(u, k) * math.pi) * (k * math.pi)


def _curve(x: np.ndarray, points: int):
    """ψ, ψ' (1/R_A), r (R_A) at the arc midpoints and the arc ds of coefficients x."""
    modes = x.size - 1
    u, sines, cosines = _basis(modes, points)
    length = x[-1]
    psi = math.pi * u + sines @ x[:-1]
    curvature = (math.pi + cosines @ x[:-1]) / length
    ds = length / points
    dr = np.cos(psi) * ds
    r = np.cumsum(dr) - 0.5 * dr
    return psi, curvature, r, ds, float(dr.sum())


def _measures(x: np.ndarray, points: int):
    """(E/(8πκ), A/(4π), V/(4π/3), r at the lower pole) of coefficients x."""
    psi, curvature, r, ds, r_end = _curve(x, points)
    energy = 0.125 * ds * float(np.sum(r * (curvature + np.sin(psi) / r) ** 2))
    area = 0.5 * ds * float(np.sum(r))
    volume = 0.75 * ds * float(np.sum(r**2 * np.sin(psi)))
    return energy, area, volume, r_end


def _heights(x: np.ndarray, points: int):
    """(z-extent over diameter, z of the lower pole) with z = 0 at the upper pole."""
    psi, _curvature, r, ds, _ = _curve(x, points)
    z = -np.cumsum(np.sin(psi) * ds)
    return float((z.max() - z.min()) / (2.0 * r.max())), float(z[-1])


def neck_radius(shape: AxisymmetricShape, points: int = DEFAULT_POINTS) -> float:
    """The distance from the symmetry axis of the shape's narrowest neck, in R (the radius of the
    sphere of equal volume, R = τ^(1/3) R_A): the smallest local minimum of r(s) between the
    poles (the stomatocyte's neck, through which the invagination opens, or a dumbbell's
    waist); NaN for a shape without one (convex) or not converged. A phase field of width ε
    keeps the stomatocyte's channel open only while it is several ε wide (docs/physics.md,
    "Initial shapes")."""
    if not shape.converged:
        return math.nan
    r = _curve(np.asarray(shape.coefficients, dtype=float), points)[2]
    inner = r[1:-1]
    minima = (inner < r[:-2]) & (inner < r[2:])
    if not minima.any():
        return math.nan
    return float(inner[minima].min() * shape.reduced_volume ** (-1.0 / 3.0))


def _on_branch(branch: str, x: np.ndarray, ratio: float, points: int) -> bool:
    """Whether a minimiser is of ``branch``: longer than wide (prolate) or flatter than wide
    (oblate, the discocyte's lower dimple turning ψ a little beyond π), or with the curve turned
    upwards into an invagination, ψ > 3π/2 somewhere (stomatocyte); a start may slide onto a
    neighbouring branch."""
    turned = float(_curve(x, points)[0].max()) > 1.5 * math.pi
    if branch == "prolate":
        return ratio > 1.0 and not turned
    if branch == "oblate":
        return ratio < 1.0 and not turned
    return turned


def minimise_shape(branch: str, reduced_volume: float, start, points: int = DEFAULT_POINTS
                   ) -> AxisymmetricShape:
    """Minimise E at A = 4π R_A² and V = τ (4π/3) R_A³ from the coefficients ``start``
    ((a₁ … a_K, L), e.g. :func:`initial_coefficients` or a neighbouring τ's minimiser)."""
    start = np.asarray(start, dtype=float)
    inside = np.linspace(0, points - 1, _POSITIVITY_POINTS).astype(int)[1:-1]
    constraints = [
        {"type": "eq", "fun": lambda x: _measures(x, points)[1] - 1.0},
        {"type": "eq", "fun": lambda x: _measures(x, points)[2] - reduced_volume},
        {"type": "eq", "fun": lambda x: _measures(x, points)[3]},
        {"type": "ineq", "fun": lambda x: _curve(x, points)[2][inside]},
    ]
    result = minimize(lambda x: _measures(x, points)[0], start, method="SLSQP",
                      constraints=constraints, options={"maxiter": _MAX_ITERATIONS, "ftol": 1e-13})
    energy, area, volume, r_end = _measures(result.x, points)
    ratio, lower_pole = _heights(result.x, points)
    # the lower pole below the upper one: the two halves of a thin centre have not crossed
    converged = bool(result.success and abs(area - 1.0) < 1e-8 and lower_pole < 0.0
                     and abs(volume - reduced_volume) < 1e-8 and abs(r_end) < 1e-8
                     and _on_branch(branch, result.x, ratio, points))
    return AxisymmetricShape(branch, float(reduced_volume), energy, ratio,
                             tuple(float(c) for c in result.x), converged, str(result.message))


def initial_coefficients(branch: str, reduced_volume: float, modes: int | None = None,
                         points: int = DEFAULT_POINTS) -> np.ndarray:
    """A start for :func:`minimise_shape`: a sphere stretched along (prolate) or across (oblate)
    the axis, or two nested spheres of the right area and volume joined by a neck (stomatocyte;
    best refined through :func:`_stomatocyte_start`). ``modes``: :data:`BRANCH_MODES`."""
    if branch not in AXISYMMETRIC_BRANCHES:
        raise ValueError(f"branch = {branch!r}: must be one of {', '.join(AXISYMMETRIC_BRANCHES)}")
    modes = BRANCH_MODES[branch] if modes is None else modes
    if branch in ("prolate", "oblate"):
        start = np.zeros(modes + 1)
        start[1] = 0.05 if branch == "prolate" else -0.05
        start[-1] = math.pi
        return start
    if not 0.0 < reduced_volume < 1.0:
        raise ValueError(f"reduced_volume = {reduced_volume!r}: a stomatocyte needs 0 < τ < 1")
    # outer and inner radii with R1² + R2² = 1 (A = 4π) and R1³ − R2³ = τ
    inner = brentq(lambda r2: (1.0 - r2**2) ** 1.5 - r2**3 - reduced_volume, 0.0, math.sqrt(0.5))
    outer = math.sqrt(1.0 - inner**2)
    outer_arc, neck_arc, inner_arc = math.pi * outer, 0.15, math.pi * inner
    length = outer_arc + neck_arc + inner_arc
    u, sines, _ = _basis(modes, points)
    s = u * length
    psi = np.where(s < outer_arc, math.pi * s / outer_arc,
                   np.where(s < outer_arc + neck_arc,
                            math.pi * (1.0 + (s - outer_arc) / neck_arc),
                            2.0 * math.pi - math.pi * (s - outer_arc - neck_arc) / inner_arc))
    coefficients, *_ = np.linalg.lstsq(sines, psi - math.pi * u, rcond=None)
    return np.concatenate((coefficients, [length]))


def _padded(coefficients, modes: int) -> np.ndarray:
    """(a₁ … a_K, L) with zeros appended up to ``modes`` coefficients."""
    x = np.asarray(coefficients, dtype=float)
    return np.concatenate((x[:-1], np.zeros(modes - (x.size - 1)), x[-1:]))


def _stomatocyte_start(reduced_volume: float, modes: int, points: int) -> AxisymmetricShape:
    """The stomatocyte at τ from the nested spheres, solved with few modes first and refined
    mode by mode (a direct solve with many modes from the rough start does not converge)."""
    ladder = [m for m in _STOMATOCYTE_LADDER if m < modes] + [modes]
    x = initial_coefficients("stomatocyte", reduced_volume, ladder[0], points)
    shape = None
    for count in ladder:
        shape = minimise_shape("stomatocyte", reduced_volume, _padded(x, count), points)
        if not shape.converged:
            return shape
        x = shape.coefficients
    return shape


def _jumped(path, shape: AxisymmetricShape) -> bool:
    """Whether E left the smooth curve of the last two converged steps by more than
    :data:`_MAX_ENERGY_JUMP`: a shape that changed branch (a discocyte whose centre closed
    into a stomatocyte) under criteria that still hold."""
    if len(path) < 2:
        return False
    (tau_1, energy_1), (tau_2, energy_2) = path[-2:]
    predicted = energy_2 + (energy_2 - energy_1) / (tau_2 - tau_1) * (shape.reduced_volume - tau_2)
    return abs(shape.reduced_energy - predicted) > _MAX_ENERGY_JUMP


def _continue(branch, targets, start_tau, start, points):
    """Follow the branch from (start_tau, start) through ``targets`` (in that order); after a
    target that does not converge the branch is left: the ones beyond it are further away."""
    shapes, tau_now, x_now = [], start_tau, np.asarray(start, dtype=float)
    path = []  # (τ, E) of the converged steps
    for target in targets:
        if shapes and not shapes[-1].converged:
            shapes.append(AxisymmetricShape(branch, float(target), math.nan, math.nan, (), False,
                                            f"not attempted beyond τ = {shapes[-1].reduced_volume}"))
            continue
        step, halvings, reached = target - tau_now, 0, None
        while reached is None:
            shape = minimise_shape(branch, tau_now + step, x_now, points)
            if shape.converged and _jumped(path, shape):
                shape = dataclasses.replace(shape, converged=False,
                                            message="left the branch: E jumped")
            log.info("%s τ = %.4f: %s, E/(8πκ) = %.6f (%s)", branch, tau_now + step,
                     "converged" if shape.converged else "not converged", shape.reduced_energy,
                     shape.message)
            if shape.converged:
                path.append((shape.reduced_volume, shape.reduced_energy))
                tau_now, x_now = tau_now + step, np.asarray(shape.coefficients)
                if math.isclose(tau_now, target, abs_tol=1e-12):
                    reached = shape
                else:
                    step = target - tau_now
            elif halvings < _STEP_HALVINGS:
                step, halvings = 0.5 * step, halvings + 1
            else:  # not reached: recorded at the target, with the last attempt's message
                reached = AxisymmetricShape(branch, float(target), math.nan, math.nan, (), False,
                                            f"not converged beyond τ = {tau_now:.4g}: "
                                            f"{shape.message}")
        shapes.append(reached)
    return shapes


def branch_shapes(branch: str, reduced_volumes, modes: int | None = None,
                  points: int = DEFAULT_POINTS) -> list[AxisymmetricShape]:
    """The minimisers of ``branch`` at ``reduced_volumes`` (in that order), by continuation
    (``modes``: :data:`BRANCH_MODES`)."""
    if branch not in AXISYMMETRIC_BRANCHES:
        raise ValueError(f"branch = {branch!r}: must be one of {', '.join(AXISYMMETRIC_BRANCHES)}")
    modes = BRANCH_MODES[branch] if modes is None else modes
    taus = sorted({float(t) for t in reduced_volumes}, reverse=True)
    if branch in ("prolate", "oblate"):
        first = taus[0]
        found = _continue(branch, taus, first, initial_coefficients(branch, first, modes, points),
                          points)
    else:
        start = _stomatocyte_start(STOMATOCYTE_START, modes, points)
        if not start.converged:
            raise RuntimeError(f"the stomatocyte at τ = {STOMATOCYTE_START} did not converge "
                               f"({start.message}); the continuation has no start")
        below = [t for t in taus if t <= STOMATOCYTE_START]
        above = sorted(t for t in taus if t > STOMATOCYTE_START)
        found = (_continue(branch, below, STOMATOCYTE_START, start.coefficients, points)
                 + _continue(branch, above, STOMATOCYTE_START, start.coefficients, points))
    by_tau = {shape.reduced_volume: shape for shape in found}
    return [by_tau[float(t)] for t in reduced_volumes]


def reference_table(reduced_volumes, stomatocyte_volumes, points: int = DEFAULT_POINTS
                    ) -> pd.DataFrame:
    """The reference table: one row per τ (ascending, τ = 1 the sphere), E/(8πκ) and the aspect
    ratio of each branch; NaN where a branch was not computed or did not converge."""
    taus = sorted({float(t) for t in reduced_volumes} | {float(t) for t in stomatocyte_volumes})
    table = pd.DataFrame({"reduced_volume": taus})
    columns = {"prolate": "prolate_length_over_diameter",
               "oblate": "oblate_thickness_over_diameter",
               "stomatocyte": "stomatocyte_height_over_diameter"}
    for branch in AXISYMMETRIC_BRANCHES:
        wanted = [t for t in (stomatocyte_volumes if branch == "stomatocyte" else reduced_volumes)
                  if t < 1.0]
        shapes = {s.reduced_volume: s for s in branch_shapes(branch, wanted, points=points)}
        energy, ratio = [], []
        for tau in taus:
            shape = shapes.get(tau)
            sphere = tau == 1.0 and branch != "stomatocyte"
            ok = shape is not None and shape.converged
            energy.append(1.0 if sphere else shape.reduced_energy if ok else math.nan)
            ratio.append(1.0 if sphere else shape.height_over_diameter if ok else math.nan)
        table[f"{branch}_reduced_energy"] = energy
        table[columns[branch]] = ratio
    return table


_HEADER = """\
# Equilibrium vesicle shapes of the spontaneous-curvature (Helfrich) model with c0 = 0, no
# area-difference term: reduced bending energy E/(8 pi kappa) and aspect ratio per branch, in
# units of the area radius (A = 4 pi R_A^2, v = V / (4 pi R_A^3 / 3)).
# Generated by `python -m analysis.axisymmetric` (analysis/axisymmetric.py: axisymmetric
# minimisation at fixed area and volume; modes of the tangent angle: {modes}; {points} arcs); the
# prolate and oblate columns agree with docs/references.md, section 2, to its four digits. Phase
# diagram of Seifert, Berndl & Lipowsky, Phys. Rev. A 44, 1182 (1991): prolate ground state above
# v = 0.652, oblate/discocyte between 0.591 and 0.652, stomatocyte below.
# The v = 1 row is the sphere (E = 8 pi kappa exactly). The oblate branch is biconcave
# (discocyte) below v = 0.88. Empty: not computed (the stomatocytes at v <= 0.65 only).
# Columns: reduced_volume v; per branch E/(8 pi kappa) and z-extent over diameter (prolate:
# length/diameter; oblate: thickness/diameter; stomatocyte: height/diameter).
"""


def write_reference_table(stream, points: int = DEFAULT_POINTS) -> None:
    """Write the package's reference table (τ = 0.5 … 1 every 0.025; stomatocytes to 0.65)."""
    taus = [round(0.5 + 0.025 * i, 3) for i in range(21)]
    table = reference_table(taus, [t for t in taus if t <= 0.65], points)
    modes = ", ".join(f"{branch} {count}" for branch, count in BRANCH_MODES.items())
    stream.write(_HEADER.format(modes=modes, points=points))
    table.to_csv(stream, index=False, float_format="%.6f", lineterminator="\n")


if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s", stream=sys.stderr)
    write_reference_table(sys.stdout)
