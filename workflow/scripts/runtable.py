"""Build the run table of a sweep configuration: one row per simulation, with a stable run id.

Importable without Snakemake (the tests use it directly); ``workflow/rules/common.smk`` calls
:func:`build_run_table` once on the validated config. Nothing here knows any physics: a run is a set
of solver parameters (docs/interfaces.md), and this module only expands grids, merges the layers of
fixed parameters, resolves seeding between sweeps and names the runs.

Run ids
-------
``<kind>-tau<τ>-Ck<C_κ>-lam<λ>-eps<ε>-<hash>`` with ``kind`` = ``eq`` (C_κ = 0) or ``shear``; the
readable part uses 6 significant digits and the 8-hex hash covers *all* canonical parameters
(10 significant digits), so ``0.1``, ``0.10`` and ``0.1 + 1e-17`` (a linspace artefact) name the
same run, and two runs that differ in any parameter (end time, seed, ...) never share an id. The id
does not contain the sweep name: the same point requested by two sweeps is one run.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Iterable, Mapping
from itertools import product
from typing import Any

import pandas as pd

#: The four sweep axes, in the order of the run id and of the sweep dataset's dimensions.
SWEEP_AXES = ("reduced_volume", "capillary_number", "viscosity_ratio", "interface_width")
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
#: Sweep names (keys of ``sweeps:``) are used in messages and file names.
SWEEP_NAME_PATTERN = r"[A-Za-z][A-Za-z0-9_]*"
#: Where a run's solver output lives, relative to the working directory (DATA_MODEL.md).
RUN_FILE = "results/runs/{run_id}.nc"
#: Parameters that define the grid: a seed run must agree with the run it seeds on these.
GRID_PARAMETERS = ("grid_points", "box_length", "width_to_spacing")
#: Integer-valued solver parameters; any other number is a float (``2`` and ``2.0`` are one value).
INTEGER_PARAMETERS = ("grid_points",)
#: Keys of the default ``seed_match``: the seed is the run of the seed sweep with these values.
DEFAULT_SEED_MATCH = ("reduced_volume", "interface_width")


class RunTableError(ValueError):
    """A configuration that validates against the schema but cannot be turned into runs."""


# --------------------------------------------------------------------------------------------
# Values
# --------------------------------------------------------------------------------------------
def canonical_value(value: Any) -> Any:
    """Return ``value`` in canonical form: floats rounded to CANONICAL_DIGITS significant digits.

    Booleans, strings, ints and None pass through; lists are canonicalised item-wise. Whether an
    int is a float parameter's value is decided by :func:`canonical_parameters`.
    """
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise RunTableError(f"parameter value {value!r} is not finite")
        return float(f"{value:.{CANONICAL_DIGITS}g}")
    if isinstance(value, (list, tuple)):
        return [canonical_value(v) for v in value]
    # numpy scalars from linspace/geomspace
    if hasattr(value, "item"):
        return canonical_value(value.item())
    raise RunTableError(f"parameter value {value!r} of type {type(value).__name__} is not supported")


def _float_parameter(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) and not hasattr(value, "item"):
        raise RunTableError(f"{name} = {value!r}: must be a number")
    return canonical_value(float(value))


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
        c = _float_parameter(name, v)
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
            out[key] = _float_parameter(key, value)  # YAML's 2 and 2.0 are one end time
        else:
            out[key] = canonical_value(value)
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


# --------------------------------------------------------------------------------------------
# The run table
# --------------------------------------------------------------------------------------------
def _seed_order(sweeps: Mapping[str, Mapping]) -> list[str]:
    """Order sweep names so that every sweep comes after the one it seeds from."""
    order: list[str] = []
    visiting: list[str] = []

    def visit(name: str) -> None:
        if name in order:
            return
        if name in visiting:
            cycle = " -> ".join([*visiting[visiting.index(name) :], name])
            raise RunTableError(f"sweeps seed from each other in a cycle: {cycle}")
        seed = sweeps[name].get("seed_from")
        if seed is not None:
            if seed not in sweeps:
                raise RunTableError(
                    f"sweeps.{name}.seed_from = {seed!r}: no such sweep (known: {sorted(sweeps)})"
                )
            visiting.append(name)
            visit(seed)
            visiting.pop()
        order.append(name)

    for name in sweeps:
        visit(name)
    return order


def sweep_points(name: str, sweep: Mapping, fixed: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Return the parameter sets of one sweep: fixed ⊕ sweep parameters ⊕ each grid point."""
    grid = dict(sweep.get("grid") or {})
    own = dict(sweep.get("parameters") or {})
    both = sorted(set(grid) & set(own))
    if both:
        raise RunTableError(f"sweeps.{name}: {both} given both in grid and in parameters; keep one of them")
    axes = {axis: expand_axis(f"sweeps.{name}.grid.{axis}", spec) for axis, spec in grid.items()}
    base = {**fixed, **own}
    points = []
    for values in product(*axes.values()):
        p = {**base, **dict(zip(axes, values, strict=True))}
        missing = [a for a in SWEEP_AXES if p.get(a) is None]
        if missing:
            raise RunTableError(f"sweeps.{name}: no value for {missing} (grid, parameters or defaults)")
        points.append(canonical_parameters(p))
    return points


def _find_seed(name: str, sweep: Mapping, params: dict, seed_rows: list[dict]) -> dict:
    match = tuple(sweep.get("seed_match") or DEFAULT_SEED_MATCH)
    candidates = [r for r in seed_rows if all(r["parameters"].get(k) == params.get(k) for k in match)]
    where = ", ".join(f"{k} = {params.get(k)}" for k in match)
    if not candidates:
        raise RunTableError(
            f"sweeps.{name}: no run of seed sweep {sweep['seed_from']!r} has {where}; "
            f"add that point to {sweep['seed_from']!r} or change seed_match"
        )
    if len(candidates) > 1:
        raise RunTableError(
            f"sweeps.{name}: {len(candidates)} runs of seed sweep {sweep['seed_from']!r} have "
            f"{where}; add the parameter that tells them apart to seed_match"
        )
    seed = candidates[0]
    for key in GRID_PARAMETERS:
        if seed["parameters"].get(key) != params.get(key):
            raise RunTableError(
                f"sweeps.{name}: {key} = {params.get(key)} differs from its seed sweep "
                f"{sweep['seed_from']!r} ({seed['parameters'].get(key)}); "
                "a seed must be on the same grid"
            )
    return seed


def build_run_table(config: Mapping[str, Any]) -> pd.DataFrame:
    """Return the run table of a validated config, indexed by ``run_id``.

    Columns: the four sweep axes; ``parameters`` (the complete canonical solver parameters, a
    dict with sorted keys, ``seed_run`` included); ``seed_run_id`` (None unless seeded);
    ``sweeps`` (names of the sweeps requesting the run, sorted tuple); ``in_sweep_dataset``
    (whether the run is a point of ``results/sweep.nc``); ``mem_mb`` and ``runtime`` (minutes)
    overrides or None.
    """
    sweeps = config["sweeps"]
    fixed = dict(config.get("parameters") or {})
    rows: dict[str, dict] = {}
    by_sweep: dict[str, list[dict]] = {}
    for name in _seed_order(sweeps):
        sweep = sweeps[name]
        by_sweep[name] = []
        seen: set[str] = set()
        for params in sweep_points(name, sweep, fixed):
            seed_id = None
            if sweep.get("seed_from") is not None:
                seed = _find_seed(name, sweep, params, by_sweep[sweep["seed_from"]])
                seed_id = seed["run_id"]
                params = canonical_parameters({**params, "seed_run": RUN_FILE.format(run_id=seed_id)})
            run_id = make_run_id(params)
            row = rows.get(run_id)
            if row is None:
                row = rows[run_id] = {
                    "run_id": run_id,
                    **{a: params[a] for a in SWEEP_AXES},
                    "parameters": params,
                    "seed_run_id": seed_id,
                    "sweeps": (),
                    "in_sweep_dataset": False,
                    "mem_mb": None,
                    "runtime": None,
                }
            row["sweeps"] = tuple(sorted({*row["sweeps"], name}))
            row["in_sweep_dataset"] |= bool(sweep.get("in_sweep_dataset", True))
            for key in ("mem_mb", "runtime"):
                if (sweep.get("resources") or {}).get(key) is not None:
                    row[key] = max(row[key] or 0, sweep["resources"][key])
            if run_id not in seen:
                seen.add(run_id)
                by_sweep[name].append(row)
    records = list(rows.values())
    columns = [
        "run_id",
        *SWEEP_AXES,
        "parameters",
        "seed_run_id",
        "sweeps",
        "in_sweep_dataset",
        "mem_mb",
        "runtime",
    ]
    # Object columns keep None as None (pandas would turn it into NaN, or infer a string dtype).
    table = pd.DataFrame(
        {c: pd.Series([r[c] for r in records], dtype=float if c in SWEEP_AXES else object) for c in columns}
    )
    table["in_sweep_dataset"] = table["in_sweep_dataset"].astype(bool)
    table = table.set_index("run_id", drop=False).sort_index()
    table.index.name = None
    check_sweep_dataset_points(table)
    return table


def check_sweep_dataset_points(table: pd.DataFrame) -> None:
    """Refuse two different runs at the same (τ, C_κ, λ, ε) point of the sweep dataset."""
    points = table[table["in_sweep_dataset"]]
    for key, group in points.groupby(list(SWEEP_AXES)):
        if len(group) > 1:
            where = ", ".join(f"{a} = {v}" for a, v in zip(SWEEP_AXES, key, strict=True))
            names = sorted({s for ss in group["sweeps"] for s in ss})
            raise RunTableError(
                f"{len(group)} different runs (sweeps {names}) share the sweep-dataset point "
                f"{where}; "
                "they differ in a fixed parameter. Set in_sweep_dataset: false on all but one of "
                "those sweeps (their runs are still simulated, summarised and catalogued)"
            )


# --------------------------------------------------------------------------------------------
# Resources
# --------------------------------------------------------------------------------------------
def next_fft_size(n: int) -> int:
    """Return the smallest even integer >= max(n, 8) whose prime factors are 2, 3 and 5.

    The sizes the solver rounds a derived grid up to (vesiclecore.grid.fft_friendly_size).
    """
    n = max(int(n), 8)
    while True:
        m = n
        for p in (2, 3, 5):
            while m % p == 0:
                m //= p
        if m == 1 and n % 2 == 0:
            return n
        n += 1


def estimate_grid_points(parameters: Mapping[str, Any], default_box_length: float) -> int:
    """Estimate N per side: ``grid_points`` if set, else L / (ε / (ε/h)) rounded to an FFT size."""
    if parameters.get("grid_points"):
        return int(parameters["grid_points"])
    box = parameters.get("box_length") or default_box_length
    spacing = parameters["interface_width"] / parameters.get("width_to_spacing", 1.2)
    return next_fft_size(math.ceil(box / spacing - 1e-9))


#: Grid spacing (R) at which ``seconds_per_point_per_time`` is measured (ε = 0.2, ε/h = 1.2).
REFERENCE_SPACING = 1.0 / 6.0


def estimate_resources(
    parameters: Mapping[str, Any], threads: int, model: Mapping[str, float]
) -> dict[str, int]:
    """Estimate ``mem_mb`` and ``runtime`` (minutes) of one simulation for the scheduler.

    Memory: a base plus bytes per grid point. Time: a start-up plus the simulated time times the
    cost of one τ_κ per grid point, measured at the spacing REFERENCE_SPACING and scaled like 1/h
    (the solver's time step falls like h), times a factor for the iterative Stokes solver that a
    viscosity contrast needs, divided by the threads, times a safety factor. The constants are
    the config's ``resource_model``; they describe the solver as measured, not its algorithm, so
    a sweep far from the calibration should set its own ``resources``.
    """
    n = estimate_grid_points(parameters, model["default_box_length"])
    box = parameters.get("box_length") or model["default_box_length"]
    points = n**3
    mem_mb = model["base_mem_mb"] + points * model["bytes_per_point"] / 1e6
    cost = model["seconds_per_point_per_time"] * REFERENCE_SPACING / (box / n)
    solver = parameters.get("stokes_solver", "auto")
    if solver == "relaxation" or (solver == "auto" and parameters["viscosity_ratio"] != 1):
        cost *= model["iterative_stokes_factor"]
    seconds = model["startup_seconds"] + parameters.get("end_time", 1.0) * points * cost / threads
    minutes = seconds * model["runtime_safety_factor"] / 60
    return {"mem_mb": int(math.ceil(mem_mb)), "runtime": max(1, int(math.ceil(minutes)))}


# --------------------------------------------------------------------------------------------
# Validation messages
# --------------------------------------------------------------------------------------------
def config_errors(config: Mapping[str, Any], schema_path: str) -> list[str]:
    """Return one short line per schema violation of ``config``: the key path, then the problem.

    Snakemake's own ``validate`` reports the same violations with the whole sub-schema printed;
    these lines name the offending key first (``sweeps.shear.grid.reduced_volume[1]: 1.2 is
    greater than the maximum of 1``), and for a ``oneOf`` the branch that fits the value's type.
    """
    import jsonschema
    import yaml

    with open(schema_path) as handle:
        schema = yaml.safe_load(handle)
    validator = jsonschema.Draft202012Validator(schema)
    lines = []
    for error in sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.path))):
        best = jsonschema.exceptions.best_match([error])
        lines.append(f"{_key_path(best.absolute_path) or '(top level)'}: {best.message}")
    return lines


def _key_path(path: Iterable[Any]) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text
