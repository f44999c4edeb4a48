"""The solver's check of every run: its validated parameters and the grid it will compute on.

Every run is validated by the solver's own parameter contract,
:class:`vesiclecore.config.SimulationParameters` (Numba-free: importing it loads NumPy and SciPy
only), and its grid N³ and box L are the solver's own (:class:`RunPlan`); a config with bad runs is
refused with one line per run, naming the config key that most likely set the refused value.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import pandas as pd

from vesiclecore.config import SimulationParameters

from .runids import RunTableError, canonical_float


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
                        if canonical_float(key, item) == value:
                            return f"{key}[{index}]"
                return key
            if name in (sweep.get("parameters") or {}):
                return f"sweeps.{sweep_name}.parameters.{name}"
        if name in (config.get("parameters") or {}):
            return f"parameters.{name}"
    return f"sweeps.{row['sweeps'][0]}"
