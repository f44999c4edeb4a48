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

The solver's check
------------------
Every run is validated while the table is built by the solver's own parameter contract,
:class:`vesiclecore.config.SimulationParameters` (Numba-free: importing it loads NumPy and SciPy
only), and its grid N³ and box L are the solver's own (:class:`RunPlan`); a config with bad runs is
refused with one line per run. The scheduler's ``mem_mb`` is the solver's estimate of the peak
memory, and the runtime model is fed the solver's N and L (:func:`estimate_resources`).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from itertools import product
from typing import Any

import pandas as pd

from vesiclecore.config import SimulationParameters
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
#: Sweep names (keys of ``sweeps:``) are used in messages and file names.
SWEEP_NAME_PATTERN = r"[A-Za-z][A-Za-z0-9_]*"
#: Where a run's solver output lives, relative to the working directory (docs/workflow.md).
RUN_FILE = "results/runs/{run_id}.nc"
#: Parameters a seed run must share with the run it seeds: those that define the grid (the seeded
#: run is computed on the seed's grid) and the interface width (the solver refuses a seed of
#: another width).
SEED_PARAMETERS = ("grid_points", "box_length", "width_to_spacing", "interface_width")
#: Integer-valued solver parameters; any other number is a float (``2`` and ``2.0`` are one value).
INTEGER_PARAMETERS = ("grid_points",)
#: Keys of the default ``seed_match``: the seed is the run of the seed sweep with these values.
DEFAULT_SEED_MATCH = ("reduced_volume", "interface_width")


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


def _float_parameter(name: str, value: Any) -> float:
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
    for key in SEED_PARAMETERS:
        if seed["parameters"].get(key) != params.get(key):
            raise RunTableError(
                f"sweeps.{name}: {key} = {params.get(key)} differs from its seed sweep "
                f"{sweep['seed_from']!r} ({seed['parameters'].get(key)}); "
                "a seed must be on the same grid with the same interface width"
            )
    return seed


def build_run_table(config: Mapping[str, Any], check: bool = True) -> pd.DataFrame:
    """Return the run table of a validated config, indexed by ``run_id``.

    Columns: the four sweep axes; ``parameters`` (the complete canonical solver parameters, a
    dict with sorted keys, ``seed_run`` included); ``seed_run_id`` (None unless seeded);
    ``sweeps`` (names of the sweeps requesting the run, sorted tuple); ``in_sweep_dataset``
    (whether the run is a point of ``results/sweep.nc``); ``mem_mb`` and ``runtime`` (minutes)
    overrides or None; ``plan`` (the run's :class:`RunPlan`: the solver's parameters, N and L).

    With ``check`` (the default) every run is validated by the solver's contract
    (:func:`plan_runs`) and a config with bad runs is refused; without it (a cluster job, whose
    config the main process has checked) ``plan`` is None until :func:`run_plan` fills it in.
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
                    "plan": None,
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
        "plan",
    ]
    # Object columns keep None as None (pandas would turn it into NaN, or infer a string dtype).
    table = pd.DataFrame(
        {c: pd.Series([r[c] for r in records], dtype=float if c in SWEEP_AXES else object) for c in columns}
    )
    table["in_sweep_dataset"] = table["in_sweep_dataset"].astype(bool)
    table = table.set_index("run_id", drop=False).sort_index()
    table.index.name = None
    check_sweep_dataset_points(table)
    if check:
        table["plan"] = pd.Series(plan_runs(table, config), dtype=object)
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
# The solver's check of every run
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RunPlan:
    """A run as the solver will compute it: its validated parameters, its grid and its memory.

    ``grid_points`` (N per side) and ``box_length`` (L in R) are the solver's own
    (``SimulationParameters.resolved_grid_points`` and ``resolved_box_length``); for a seeded run
    they are the seed run's, since the solver takes the state and its grid from the seed's file.
    """

    parameters: SimulationParameters
    grid_points: int
    box_length: float

    @property
    def memory_bytes(self) -> float:
        """The solver's estimate of the run's peak memory (bytes) on this grid."""
        return self.parameters.estimated_memory_bytes(self.grid_points)


def plan_run(parameters: Mapping[str, Any], seed: RunPlan | None = None) -> RunPlan:
    """Validate one run's parameters with the solver's contract and return its plan.

    Raises ValueError with the solver's one-line message. ``seed`` is the plan of the run a seeded
    run starts from: SimulationParameters cannot check a seeded run's grid (it lies in the seed's
    run file, which does not exist yet), so the seed's grid is checked here with the check the
    solver applies once it has read the seed file (``SimulationParameters.check_grid``).
    """
    solver = SimulationParameters.from_mapping(parameters)
    if seed is None:
        return RunPlan(solver, solver.resolved_grid_points, solver.resolved_box_length)
    solver.check_grid(seed.grid_points, seed.box_length)
    return RunPlan(solver, seed.grid_points, seed.box_length)


def run_plan(rows: Mapping[str, dict], run_id: str) -> RunPlan:
    """Return the plan of one run of the table's rows (``to_dict("index")``), computing it (and
    its seed's) where the table was built without ``check``; the plan is stored in the row."""
    row = rows[run_id]
    if row["plan"] is None:
        seed = None if row["seed_run_id"] is None else run_plan(rows, row["seed_run_id"])
        row["plan"] = plan_run(row["parameters"], seed)
    return row["plan"]


def plan_runs(table: pd.DataFrame, config: Mapping[str, Any]) -> dict[str, RunPlan]:
    """Validate every run of the table with the solver's contract; return the plans by run id.

    Collects the solver's refusals of all runs and raises one RunTableError with a line per bad
    run: the config key that most likely sets the refused value (:func:`_refused_key`), the run
    id and the solver's message. A run seeded from a refused run is listed as such.
    """
    plans: dict[str, RunPlan | None] = {}
    errors: list[str] = []

    def plan(run_id: str) -> RunPlan | None:
        if run_id in plans:
            return plans[run_id]
        row = table.loc[run_id]
        seed_id = row["seed_run_id"]
        seed = None if seed_id is None else plan(seed_id)
        try:
            if seed_id is not None and seed is None:
                SimulationParameters.from_mapping(row["parameters"])  # its own values, still
                raise ValueError(f"its seed run {seed_id} is refused")
            plans[run_id] = plan_run(row["parameters"], seed)
        except ValueError as error:
            plans[run_id] = None
            message = str(error)
            errors.append(f"{_refused_key(config, row, message)}: run {run_id}: {message}")
        return plans[run_id]

    for run_id in table.index:
        plan(run_id)
    if errors:
        raise RunTableError(
            f"the solver refuses {len(errors)} of {len(table)} runs:\n  " + "\n  ".join(errors)
        )
    return plans


def _refused_key(config: Mapping[str, Any], row: Mapping[str, Any], message: str) -> str:
    """Return the config key of the first parameter a solver message names (``name = value``)
    that the run's sweeps set: ``sweeps.<s>.grid.<axis>[i]``, ``sweeps.<s>.parameters.<name>`` or
    ``parameters.<name>``; ``sweeps.<s>`` when the value is a default or derived."""
    sweeps = config["sweeps"]
    names = re.findall(r"\b([a-z][a-z0-9_]*) = ", message)
    for name in names:
        for sweep_name in row["sweeps"]:
            sweep = sweeps[sweep_name]
            grid = sweep.get("grid") or {}
            if name in grid:
                key = f"sweeps.{sweep_name}.grid.{name}"
                spec = grid[name]
                if isinstance(spec, list):
                    value = row["parameters"].get(name)
                    for index, item in enumerate(spec):
                        if _float_parameter(key, item) == value:
                            return f"{key}[{index}]"
                return key
            if name in (sweep.get("parameters") or {}):
                return f"sweeps.{sweep_name}.parameters.{name}"
        if name in (config.get("parameters") or {}):
            return f"parameters.{name}"
    return f"sweeps.{row['sweeps'][0]}"


# --------------------------------------------------------------------------------------------
# Resources
# --------------------------------------------------------------------------------------------
#: Grid spacing (R) at which ``seconds_per_point_per_time`` is measured (ε = 0.2, ε/h = 1.2).
REFERENCE_SPACING = 1.0 / 6.0


def estimate_resources(plan: RunPlan, threads: int, model: Mapping[str, float]) -> dict[str, int]:
    """Estimate ``mem_mb`` and ``runtime`` (minutes) of one simulation for the scheduler.

    Memory: the solver's estimate of the run's peak memory on its grid (``RunPlan.memory_bytes``,
    the model the solver refuses a run above ``max_memory_gb`` with) times the config's
    ``memory_safety_factor``, in MB (10⁶ bytes, Snakemake's unit). Time: a start-up plus the
    simulated time times the cost of one τ_κ per grid point, measured at the spacing
    REFERENCE_SPACING and scaled like 1/h (the solver's time step falls like h), times a factor
    for the iterative Stokes solver that a viscosity contrast needs, divided by the threads, times
    a safety factor; N and h = L/N are the solver's. The time constants are the config's
    ``resource_model``; they describe the solver as measured, not its algorithm, so a sweep far
    from the calibration should set its own ``resources``.
    """
    points = plan.grid_points**3
    mem_mb = plan.memory_bytes * model["memory_safety_factor"] / 1e6
    cost = model["seconds_per_point_per_time"] * REFERENCE_SPACING / (plan.box_length / plan.grid_points)
    if not plan.parameters.uses_direct_stokes:
        cost *= model["iterative_stokes_factor"]
    seconds = model["startup_seconds"] + plan.parameters.end_time * points * cost / threads
    minutes = seconds * model["runtime_safety_factor"] / 60
    return {"mem_mb": int(math.ceil(mem_mb)), "runtime": max(1, int(math.ceil(minutes)))}


def check_memory_limits(
    rows: Mapping[str, dict], model: Mapping[str, float], limits: Iterable[tuple[float, str]]
) -> None:
    """Refuse the runs whose ``mem_mb`` exceeds any of ``limits``, each (MB, where it is set).

    ``rows`` are the run table's rows by run id (``to_dict("index")``). A run's ``mem_mb`` is its
    sweep's ``resources.mem_mb`` if set, else the estimate of :func:`estimate_resources`. Raises
    one RunTableError with a line per run: the sweep, the run, its N, the solver's memory
    estimate and the limits exceeded.
    """
    limits = sorted(limits)
    lines = []
    for run_id in sorted(rows):
        row = rows[run_id]
        plan = run_plan(rows, run_id)
        sweep = row["sweeps"][0]
        if row["mem_mb"] is not None:
            mem_mb, source = int(row["mem_mb"]), f"sweeps.{sweep}.resources.mem_mb"
        else:
            mem_mb = estimate_resources(plan, 1, model)["mem_mb"]
            source = f"with resource_model.memory_safety_factor = {model['memory_safety_factor']:g}"
        exceeded = [f"{where} = {limit:g}" for limit, where in limits if mem_mb > limit]
        if exceeded:
            lines.append(
                f"sweeps.{sweep}: run {run_id}: N = {plan.grid_points} per side, estimated peak "
                f"memory {plan.memory_bytes / 1e9:.3g} GB: mem_mb = {mem_mb} ({source}) exceeds "
                f"{' and '.join(exceeded)}; coarsen the grid (interface_width, width_to_spacing, "
                "grid_points) or raise the limit"
            )
    if lines:
        raise RunTableError(
            f"{len(lines)} of {len(rows)} runs do not fit the memory limit:\n  " + "\n  ".join(lines)
        )


# --------------------------------------------------------------------------------------------
# Validation messages
# --------------------------------------------------------------------------------------------
def config_errors(config: Mapping[str, Any], schema_path: str) -> list[str]:
    """Return one short line per schema violation of ``config``: the key path, then the problem.

    Snakemake's own ``validate`` reports the same violations with the whole sub-schema printed;
    these lines name the offending key first (``sweeps.shear.grid.reduced_volume[1]: 1.2 is
    greater than the maximum of 1``), and for a ``oneOf`` the branch that fits the value's type.
    A NaN or infinity (YAML ``.nan``, ``.inf``) passes every bound of a JSON schema, so these are
    listed first by their key (``parameters.end_time: nan is not a finite number``).
    """
    import jsonschema
    import yaml

    with open(schema_path) as handle:
        schema = yaml.safe_load(handle)
    validator = jsonschema.Draft202012Validator(schema)
    lines = [f"{_key_path(path)}: {value!r} is not a finite number" for path, value in _non_finite(config)]
    for error in sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.path))):
        best = jsonschema.exceptions.best_match([error])
        lines.append(f"{_key_path(best.absolute_path) or '(top level)'}: {best.message}")
    return lines


def _non_finite(value: Any, path: tuple = ()) -> Iterable[tuple[tuple, float]]:
    """Yield (key path, value) of every NaN or infinite float in a nested config."""
    if isinstance(value, float) and not math.isfinite(value):
        yield path, value
    elif isinstance(value, Mapping):
        for key, item in value.items():
            yield from _non_finite(item, (*path, key))
    elif isinstance(value, (list, tuple)):
        for index, item in enumerate(value):
            yield from _non_finite(item, (*path, index))


def _key_path(path: Iterable[Any]) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text
