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
           "REFERENCE_FILE", "BRANCHES"]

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


@lru_cache(maxsize=len(BRANCHES))
def _interpolant(branch: str) -> PchipInterpolator:
    table = equilibrium_reference()
    energy = table[f"{branch}_reduced_energy"].to_numpy(dtype=float)
    known = np.isfinite(energy)
    return PchipInterpolator(table["reduced_volume"].to_numpy()[known], energy[known],
                             extrapolate=False)


def reference_reduced_energy(reduced_volume, branch: str) -> np.ndarray | float:
    """Return E/(8πκ) of the reference branch at reduced volume v (monotone cubic interpolation).

    NaN outside the branch's tabulated range (the rows with a value) or for a branch without a
    reference curve.
    """
    v = np.asarray(reduced_volume, dtype=float)
    if branch not in BRANCHES:
        out = np.full(v.shape, math.nan)
    else:
        out = _interpolant(branch)(v)
    return out if out.ndim else float(out)
