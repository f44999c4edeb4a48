"""Parameter values in canonical form, grid axes and the run ids named by them.

Run ids
-------
``<kind>-tau<τ>-Ck<C_κ>-lam<λ>-eps<ε>-<hash>`` with ``kind`` = ``eq`` (C_κ = 0) or ``shear``; the
readable part uses LABEL_DIGITS significant digits and the 8-hex hash covers *all* canonical
parameters (CANONICAL_DIGITS significant digits), so ``0.1``, ``0.10`` and ``0.1 + 1e-17`` (a
linspace artefact) name the same run, and two runs that differ in any parameter (end time, seed,
...) never share an id. The id does not contain the sweep name: the same point requested by two
sweeps is one run.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Mapping
from typing import Any

from vesiclecore.config import SimulationParameters
from vesiclecore.contract import integer_parameter_names
from vesiclecore.io import SWEEP_AXES  # the four axes, in the order of the run id and of the sweep dataset

#: Short labels of the axes in the readable part of a run id.
AXIS_LABELS = {
    "reduced_volume": "tau",
    "capillary_number": "Ck",
    "viscosity_ratio": "lam",
    "interface_width": "eps",
}
#: Significant digits that make two floats the same parameter value (hash and comparisons).
CANONICAL_DIGITS = 10
#: Significant digits of the readable part of a run id.
LABEL_DIGITS = 6
#: Every run id matches this (used as the Snakemake wildcard constraint).
RUN_ID_PATTERN = r"(eq|shear)-tau[0-9.e+-]+-Ck[0-9.e+-]+-lam[0-9.e+-]+-eps[0-9.e+-]+-[0-9a-f]{8}"
#: Integer-valued solver parameters (from the solver's contract); any other number is a float
#: (``2`` and ``2.0`` are one value).
INTEGER_PARAMETERS = integer_parameter_names(SimulationParameters)


class RunTableError(ValueError):
    """A configuration that validates against the schema but cannot be turned into runs."""


# --------------------------------------------------------------------------------------------
# Values
# --------------------------------------------------------------------------------------------
def canonical_value(value: Any, name: str = "parameter") -> Any:
    """Return ``value`` in canonical form: floats rounded to CANONICAL_DIGITS significant digits.

    Booleans, strings, ints and None pass through; lists are canonicalised item-wise. Whether an
    int is a float parameter's value is decided by :func:`canonical_parameters`. ``name`` (the
    parameter or config key) names the value in the error of a non-finite or unsupported value.
    """
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise RunTableError(f"{name} = {value!r}: must be a finite number")
        return float(f"{value:.{CANONICAL_DIGITS}g}")
    if isinstance(value, (list, tuple)):
        return [canonical_value(v, f"{name}[{i}]") for i, v in enumerate(value)]
    # numpy scalars from linspace/geomspace
    if hasattr(value, "item"):
        return canonical_value(value.item(), name)
    raise RunTableError(f"{name} = {value!r}: values of type {type(value).__name__} are not supported")


def canonical_float(name: str, value: Any) -> float:
    """Return a number (int, float or NumPy scalar) as a canonical float; refuse anything else."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) and not hasattr(value, "item"):
        raise RunTableError(f"{name} = {value!r}: must be a number")
    return canonical_value(float(value), name)


def format_label(value: float) -> str:
    """Format an axis value for the readable part of a run id (``0.9``, ``1``, ``1e-05``)."""
    return f"{value:.{LABEL_DIGITS}g}"


def expand_axis(name: str, spec: Any) -> list[float]:
    """Expand one grid axis: a number, a list of numbers, or ``{start, stop, num[, spacing]}``.

    Ranges include both ends (``numpy.linspace``/``geomspace`` semantics); ``spacing: log`` makes
    the values geometric. Values are canonicalised and de-duplicated, keeping their order.
    """
    if isinstance(spec, Mapping):
        start, stop, num = spec["start"], spec["stop"], int(spec["num"])
        spacing = spec.get("spacing", "linear")
        if num == 1:
            raw = [float(start)]
        elif spacing == "log":
            if start <= 0 or stop <= 0:
                raise RunTableError(f"{name}: a log range needs start > 0 and stop > 0, got {spec}")
            ratio = math.log(stop / start) / (num - 1)
            raw = [start * math.exp(i * ratio) for i in range(num)]
        else:
            raw = [start + (stop - start) * i / (num - 1) for i in range(num)]
        raw[-1] = float(stop) if num > 1 else raw[-1]
    elif isinstance(spec, (list, tuple)):
        raw = list(spec)
    else:
        raw = [spec]
    values: list[float] = []
    for v in raw:
        c = canonical_float(name, v)
        if c not in values:
            values.append(c)
    if not values:
        raise RunTableError(f"{name}: the grid axis is empty")
    return values


# --------------------------------------------------------------------------------------------
# Run ids
# --------------------------------------------------------------------------------------------
def canonical_parameters(parameters: Mapping[str, Any]) -> dict[str, Any]:
    """Return the parameters canonicalised, None values dropped, keys sorted."""
    out = {}
    for key in sorted(parameters):
        value = parameters[key]
        if value is None:
            continue
        if key in INTEGER_PARAMETERS:
            out[key] = int(value)
        elif isinstance(value, (int, float)) and not isinstance(value, bool) or hasattr(value, "item"):
            out[key] = canonical_float(key, value)  # YAML's 2 and 2.0 are one end time
        else:
            out[key] = canonical_value(value, key)
    return out


def parameter_hash(parameters: Mapping[str, Any]) -> str:
    """Return the 8-hex digest of the canonical parameters (the tail of the run id)."""
    text = json.dumps(canonical_parameters(parameters), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def make_run_id(parameters: Mapping[str, Any]) -> str:
    """Return the run id of a parameter set (see the module docstring)."""
    p = canonical_parameters(parameters)
    missing = [a for a in SWEEP_AXES if a not in p]
    if missing:
        raise RunTableError(f"parameters lack the sweep axes {missing}")
    kind = "eq" if p["capillary_number"] == 0 else "shear"
    label = "-".join(f"{AXIS_LABELS[a]}{format_label(p[a])}" for a in SWEEP_AXES)
    run_id = f"{kind}-{label}-{parameter_hash(p)}"
    assert re.fullmatch(RUN_ID_PATTERN, run_id), run_id
    return run_id
