"""The run table of a sweep configuration: one row per simulation, with a stable run id.

``workflow/rules/common.smk`` calls :func:`build_run_table` once on the validated config. The
table expands each sweep's grid (:func:`sweep_points`), merges the layers of fixed parameters
(schema defaults, top-level ``parameters``, the sweep's ``parameters``), resolves seeding between
sweeps (:mod:`.seeding`), names the runs (:func:`.runids.make_run_id`) and has the solver check
each of them (:mod:`.plans`).
"""

from __future__ import annotations

from collections.abc import Mapping
from itertools import product
from typing import Any

import pandas as pd

from .plans import plan_runs
from .runids import SWEEP_AXES, RunTableError, canonical_parameters, expand_axis, make_run_id
from .seeding import find_seed, seed_order

#: Where a run's solver output lives, relative to the working directory (docs/workflow.md).
RUN_FILE = "results/runs/{run_id}.nc"
#: Columns of the run table, in order (see :func:`build_run_table`).
COLUMNS = (
    "run_id",
    *SWEEP_AXES,
    "parameters",
    "seed_run_id",
    "sweeps",
    "in_sweep_dataset",
    "mem_mb",
    "runtime",
    "plan",
)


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


def build_run_table(config: Mapping[str, Any], check: bool = True) -> pd.DataFrame:
    """Return the run table of a validated config, indexed by ``run_id``.

    Columns: the four sweep axes; ``parameters`` (the complete canonical solver parameters, a
    dict with sorted keys, ``seed_run`` included); ``seed_run_id`` (None unless seeded);
    ``sweeps`` (names of the sweeps requesting the run, sorted tuple); ``in_sweep_dataset``
    (whether the run is a point of ``results/sweep.nc``); ``mem_mb`` and ``runtime`` (minutes)
    overrides or None; ``plan`` (the run's :class:`.plans.RunPlan`: the solver's parameters, N
    and L).

    With ``check`` (the default) every run is validated by the solver's contract
    (:func:`.plans.plan_runs`) and a config with bad runs is refused; without it (a cluster job,
    whose config the main process has checked) ``plan`` is None until :func:`.plans.run_plan`
    fills it in.
    """
    sweeps = config["sweeps"]
    fixed = dict(config.get("parameters") or {})
    rows: dict[str, dict] = {}
    by_sweep: dict[str, list[dict]] = {}
    for name in seed_order(sweeps):
        sweep = sweeps[name]
        by_sweep[name] = []
        seen: set[str] = set()
        for params in sweep_points(name, sweep, fixed):
            seed_id = None
            if sweep.get("seed_from") is not None:
                seed = find_seed(name, sweep, params, by_sweep[sweep["seed_from"]])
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
    # Object columns keep None as None (pandas would turn it into NaN, or infer a string dtype).
    table = pd.DataFrame(
        {c: pd.Series([r[c] for r in records], dtype=float if c in SWEEP_AXES else object) for c in COLUMNS}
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
