"""Reference equilibrium shapes (c0 = 0) shipped with the package, for the catalog figures.

The table ``analysis/data/equilibrium_shapes_c0.csv`` holds the reduced bending energy
E/(8πκ) and aspect ratios of the prolate, oblate and stomatocyte branches of the
spontaneous-curvature model at c0 = 0, computed by :mod:`analysis.axisymmetric` (axisymmetric
Helfrich minimisation at fixed area and volume; its prolate and oblate values are those of
docs/references.md, section 2, consistent with Seifert, Berndl & Lipowsky, PRA 44, 1182 (1991));
the file header gives the source. The stomatocytes are tabulated below τ = 0.7 only.
"""

from __future__ import annotations

import math
from functools import lru_cache
from importlib import resources

import numpy as np
import pandas as pd
from scipy.interpolate import PchipInterpolator

__all__ = ["equilibrium_reference", "reference_reduced_energy", "reference_branch",
           "REFERENCE_FILE", "BRANCHES", "EXTRAPOLATION_MARGIN"]

REFERENCE_FILE = "equilibrium_shapes_c0.csv"

#: Branches with a reference curve.
BRANCHES = ("prolate", "oblate", "stomatocyte")
#: The reference branch a relaxation from each initial shape belongs to: the biconcave
#: ``discocyte`` start relaxes onto the oblate branch (biconcave below τ ≈ 0.88).
_BRANCH_OF_INITIAL_SHAPE = {"prolate": "prolate", "oblate": "oblate", "discocyte": "oblate",
                            "stomatocyte": "stomatocyte"}


def reference_branch(initial_shape: str) -> str | None:
    """Return the reference branch of a relaxation from ``initial_shape`` (None: no reference)."""
    return _BRANCH_OF_INITIAL_SHAPE.get(str(initial_shape))


@lru_cache(maxsize=1)
def equilibrium_reference() -> pd.DataFrame:
    """Return the reference table (one row per reduced volume, ascending)."""
    with resources.files("analysis").joinpath("data").joinpath(REFERENCE_FILE).open("r") as handle:
        frame = pd.read_csv(handle, comment="#")
    return frame.sort_values("reduced_volume").reset_index(drop=True)


#: How far beyond a branch's tabulated range (in τ) its curve is continued by the end
#: polynomials of the interpolant: a run relaxed at the range's end (the stomatocytes at
#: τ = 0.65) measures its τ a few thousandths outside it. There the continuation gives 1.9654 at
#: τ = 0.655, and the minimisation at 0.66 1.9634, 3e-4 below the line through 0.65 and 0.66
#: (:mod:`analysis.axisymmetric`). τ > 1 is no shape: the curves end at 1.
EXTRAPOLATION_MARGIN = 0.005


@lru_cache(maxsize=len(BRANCHES))
def _interpolant(branch: str):
    table = equilibrium_reference()
    energy = table[f"{branch}_reduced_energy"].to_numpy(dtype=float)
    known = np.isfinite(energy)
    volumes = table["reduced_volume"].to_numpy()[known]
    curve = PchipInterpolator(volumes, energy[known], extrapolate=True)
    low, high = volumes.min() - EXTRAPOLATION_MARGIN, min(1.0, volumes.max() + EXTRAPOLATION_MARGIN)

    def interpolant(v):
        v = np.asarray(v, dtype=float)
        return np.where((v >= low) & (v <= high), curve(v), math.nan)

    return interpolant


def reference_reduced_energy(reduced_volume, branch: str) -> np.ndarray | float:
    """Return E/(8πκ) of the reference branch at reduced volume v (monotone cubic interpolation).

    NaN farther than :data:`EXTRAPOLATION_MARGIN` outside the branch's tabulated range (the rows
    with a value) or for a branch without a reference curve.
    """
    v = np.asarray(reduced_volume, dtype=float)
    if branch not in BRANCHES:
        out = np.full(v.shape, math.nan)
    else:
        out = _interpolant(branch)(v)
    return out if out.ndim else float(out)
