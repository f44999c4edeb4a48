"""Units and provenance of the files the project writes: the scales, the unit attributes of a
variable, and what made a file (program, references, version, git commit, parameter hash).

Every quantity is nondimensional: ``units = "1"`` (angles ``"rad"``), with the scale it is
measured in named in ``nondimensional_unit`` (R, κ, η_out, τ_κ = η_out R³/κ; docs/interfaces.md,
"Run file"), so that unit-aware tools never read "R" as roentgen.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import re
import subprocess
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from vesiclecore import __version__

__all__ = ["SCALES", "UNITS_CONVENTION", "REFERENCES", "unit_attributes", "scale_attributes",
           "provenance_attributes", "config_hash"]

#: The scales of the nondimensionalisation (docs/physics.md): global attribute → (symbol, what the
#: scale is). Every stored quantity is a number in a product of powers of these symbols.
SCALES = {
    "length_scale": ("R", "radius of the sphere of equal volume, (3 V / (4 pi))^(1/3)"),
    "energy_scale": ("kappa", "bending rigidity of the membrane"),
    "viscosity_scale": ("eta_out", "dynamic viscosity of the outer fluid"),
    "time_scale": ("tau_kappa", "bending time eta_out R^3 / kappa"),
}
#: The units convention of every file of the project (global attribute ``units_convention``).
UNITS_CONVENTION = (
    'nondimensional: every quantity has units "1" (angles "rad"); its attribute '
    "nondimensional_unit names the product of scales it is measured in (R^2, kappa/R^2, "
    "1/tau_kappa, ...), so that the dimensional value is the stored value times that product; "
    "the scales are the global attributes " + ", ".join(SCALES)
)
#: The paper whose model the solver implements (global attribute ``references``).
REFERENCES = (
    'T. Biben, K. Kassner and C. Misbah, "Phase-field approach to three-dimensional vesicle '
    'dynamics", Phys. Rev. E 71, 041921 (2005), doi:10.1103/PhysRevE.71.041921'
)
#: The program that writes run files (global attribute ``source``).
_SCALE_SYMBOLS = sorted(symbol for symbol, _ in SCALES.values())
#: a product of powers of the scale symbols ("R^2", "kappa", "eta_out R"), optionally over one
#: such product ("kappa/R^2", "1/tau_kappa", "R/(eta_out tau_kappa)")
_FACTOR = rf"(?:{'|'.join(_SCALE_SYMBOLS)})(?:\^[0-9]+)?"
_PRODUCT = rf"{_FACTOR}(?: {_FACTOR})*"
_SCALE_UNIT = re.compile(rf"(?:1|{_PRODUCT})(?:/(?:{_FACTOR}|\({_PRODUCT}\)))?")


def unit_attributes(unit: str) -> dict[str, str]:
    """The unit attributes of a variable measured in ``unit``.

    ``unit`` is ``"1"`` (a pure number), ``"rad"`` (an angle; UDUNITS knows radians), or a product
    of powers of the scale symbols of :data:`SCALES` (``"R"``, ``"R^3"``, ``"kappa/R^2"``,
    ``"1/tau_kappa"``). A scale becomes ``units = "1"`` and ``nondimensional_unit = unit``, since
    no UDUNITS unit means R or τ_κ (it reads "R" as roentgen). An unknown symbol is a ValueError.
    """
    if unit in ("1", "rad"):
        return {"units": unit}
    if not _SCALE_UNIT.fullmatch(unit):
        raise ValueError(f"unit {unit!r}: not 1, rad or a product of the scales "
                         f"{', '.join(_SCALE_SYMBOLS)}")
    return {"units": "1", "nondimensional_unit": unit}


def scale_attributes() -> dict[str, str]:
    """The global attributes that state the units convention and the scales (:data:`SCALES`),
    e.g. ``length_scale = "R: radius of the sphere of equal volume, (3 V / (4 pi))^(1/3)"``."""
    attrs = {"units_convention": UNITS_CONVENTION}
    attrs.update({name: f"{symbol}: {meaning}" for name, (symbol, meaning) in SCALES.items()})
    return attrs


@functools.lru_cache(maxsize=1)
def _git_state() -> tuple[str, bool] | None:
    """(commit, tracked files modified) of the git checkout this package is imported from, or
    None: not a checkout (an installed copy), no git, or git failing in any way."""
    package = Path(__file__).resolve().parent
    environment = {key: value for key, value in os.environ.items() if not key.startswith("GIT_")}

    def git(*arguments: str) -> str:
        return subprocess.run(["git", "-C", str(package), *arguments], capture_output=True,
                              text=True, check=True, timeout=10, env=environment).stdout.strip()

    try:
        # the package's own files must be tracked: a copy installed into a virtual environment
        # that lies inside some other checkout is not that checkout's commit
        git("ls-files", "--error-unmatch", "__init__.py")
        commit = git("rev-parse", "HEAD")
        modified = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.SubprocessError):
        return None
    return (commit, modified) if re.fullmatch(r"[0-9a-f]{40,64}", commit) else None


def provenance_attributes(source: str) -> dict[str, object]:
    """The global attributes that say what made a file: ``source`` (the program, in words),
    ``references`` (:data:`REFERENCES`), ``software_version`` (of vesicle-sweeps) and, when the
    package is imported from a git checkout, ``git_commit`` (``git rev-parse HEAD``) and
    ``git_tree_modified`` (1 when tracked files differ from that commit, else 0). Never fails:
    without a checkout or git the two git attributes are left out."""
    attrs: dict[str, object] = {"source": source, "references": REFERENCES,
                                "software_version": __version__}
    state = _git_state()
    if state is not None:
        attrs["git_commit"], modified = state
        attrs["git_tree_modified"] = np.int8(modified)
    return attrs


def _plain_number(value):
    """A NumPy scalar as the Python number JSON can write (:func:`config_hash`)."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{value!r}: not a parameter value (number, string, boolean or list)")


def config_hash(parameters: Mapping[str, object]) -> str:
    """The sha256 (64 hex digits) of the canonical text of a parameter mapping: JSON with the keys
    sorted, None values left out, tuples as lists and floats in their shortest round-trip form,
    so that the same parameters always give the same hash."""
    canonical = {key: list(value) if isinstance(value, tuple) else value
                 for key, value in parameters.items() if value is not None}
    text = json.dumps(canonical, sort_keys=True, separators=(",", ":"), allow_nan=True,
                      default=_plain_number)
    return hashlib.sha256(text.encode()).hexdigest()
