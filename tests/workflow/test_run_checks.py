"""Configs the solver would refuse, or that cannot fit the memory limit, stop the workflow when it
is planned: every case once against the run table and once as a dry run, with the same message.

Each case is a one-sweep config changed by a few keys, the extra Snakemake arguments of its dry
run, and the message (fragments of one line) that must name the key or run, the value and the
reason. A dry run of a small config takes 2-3 s, most of it Snakemake's start-up.
"""

from __future__ import annotations

import copy
import math

import pytest
from conftest import REPO, snakemake, write_config
from snakemake.utils import validate

from vesicle_workflow import config_messages, resources, runids, runtable

SCHEMA = str(REPO / "workflow" / "schemas" / "config.schema.yaml")
#: One equilibrium run on a 36³ grid (ε = 0.2 R), about 0.55 GB with the default margin; ε = 0.05
#: gives N = 100 and about 0.95 GB.
BASE = {
    "sweeps": {"s": {"grid": {"reduced_volume": [0.9]}, "parameters": {"end_time": 0.5}}},
    "parameters": {"interface_width": 0.2},
}


def config_with(changes: dict) -> dict:
    """Return BASE with ``changes`` merged in (nested mappings merged, other values replaced)."""

    def merge(into: dict, new: dict) -> dict:
        for key, value in new.items():
            if isinstance(value, dict) and isinstance(into.get(key), dict):
                merge(into[key], value)
            else:
                into[key] = value
        return into

    return merge(copy.deepcopy(BASE), changes)


def sweep_parameters(**parameters) -> dict:
    return {"sweeps": {"s": {"parameters": parameters}}}


#: (config changes, extra dry-run arguments, the message's header or None, the fragments of its
#: line: the first one starts the line, so the key or run comes first)
CASES = [
    pytest.param(
        {"sweeps": {"s": {"grid": {"interface_width": [0.2, 0.001]}}}},
        [],
        "the solver refuses 1 of 2 runs:",
        [
            "sweeps.s.grid.interface_width[1]: run eq-tau0.9-Ck0-lam1-eps0.001-",
            "grid_points = 4800 (derived from interface_width = 0.001",
            "must be <= 512 per side",
        ],
        id="derived-grid-too-big",
    ),
    pytest.param(
        {"parameters": {"interface_width": 0.02, "viscosity_ratio": 5.0}},
        [],
        "the solver refuses 1 of 1 runs:",
        [
            "sweeps.s: run eq-tau0.9-Ck0-lam5-eps0.02-",
            "max_memory_gb = 16: the run needs about ",
            " GB (N = 240 per side",
        ],
        id="over-max_memory_gb",
    ),
    pytest.param(
        {"sweeps": {"s": {"grid": {"interface_width": [0.2, 0.05]}}}},
        ["--resources", "mem_mb=800"],
        "1 of 2 runs do not fit the memory limit:",
        [
            "sweeps.s: run eq-tau0.9-Ck0-lam1-eps0.05-",
            ": N = 100 per side, estimated peak memory ",
            " GB: mem_mb = ",
            " exceeds --resources mem_mb = 800;",
        ],
        id="over-resources-mem_mb",
    ),
    pytest.param(
        {"sweeps": {"s": {"grid": {"interface_width": [0.2, 0.05]}}}, "simulate": {"max_mem_mb": 800}},
        [],
        "1 of 2 runs do not fit the memory limit:",
        [
            "sweeps.s: run eq-tau0.9-Ck0-lam1-eps0.05-",
            ": N = 100 per side, estimated peak memory ",
            " exceeds simulate.max_mem_mb = 800;",
        ],
        id="over-simulate.max_mem_mb",
    ),
    pytest.param(
        {
            "sweeps": {"s": {"grid": {"viscosity_ratio": [1.0, 5.0]}}},
            "parameters": {"stokes_solver": "direct"},
        },
        [],
        "the solver refuses 1 of 2 runs:",
        [
            "parameters.stokes_solver: run eq-tau0.9-Ck0-lam5-eps0.2-",
            "stokes_solver = 'direct' with viscosity_ratio = 5.0: the direct solve needs viscosity_ratio = 1",
        ],
        id="direct-stokes-with-viscosity-contrast",
    ),
    pytest.param(
        sweep_parameters(time_step=1.0, end_time=2.0),
        [],
        "the solver refuses 1 of 1 runs:",
        [
            "sweeps.s.parameters.time_step: run eq-tau0.9-",
            "time_step = 1.0: beyond the advection limit of RKC2 on this grid",
        ],
        id="time-step-beyond-stability",
    ),
    pytest.param(
        sweep_parameters(tension_stiffness=1e300),
        [],
        "the solver refuses 1 of 1 runs:",
        [
            "sweeps.s.parameters.tension_stiffness: run eq-tau0.9-",
            "tension_stiffness = 1e+300: RKC2 would need",
            "more than the 200 allowed",
        ],
        id="rkc-stages",
    ),
    pytest.param(
        {"parameters": {"spontaneous_curvature": math.nan}},
        [],
        None,
        ["parameters.spontaneous_curvature: nan is not a finite number"],
        id="nan-parameter",
    ),
    pytest.param(
        {"sweeps": {"s": {"grid": {"viscosity_ratio": [1.0, math.inf]}}}},
        [],
        None,
        ["sweeps.s.grid.viscosity_ratio[1]: inf is not a finite number"],
        id="infinite-grid-value",
    ),
]


def planning_error(config: dict, resources_mem_mb: float | None = None) -> str:
    """Plan ``config`` as common.smk does (schema, run table, memory limits) without Snakemake;
    return the error text, or "" when the config is accepted."""
    config = copy.deepcopy(config)
    errors = config_messages.config_errors(config, SCHEMA)
    if errors:
        return "\n".join(errors)
    validate(config, SCHEMA)
    try:
        table = runtable.build_run_table(config)
    except runids.RunTableError as error:
        return str(error)
    limits = [] if resources_mem_mb is None else [(resources_mem_mb, "--resources mem_mb")]
    if config["simulate"]["max_mem_mb"] is not None:
        limits.append((config["simulate"]["max_mem_mb"], "simulate.max_mem_mb"))
    try:
        resources.check_memory_limits(table.to_dict("index"), config["resource_model"], limits)
    except runids.RunTableError as error:
        return str(error)
    return ""


def _resources_mem_mb(arguments: list[str]) -> float | None:
    for argument in arguments:
        if argument.startswith("mem_mb="):
            return float(argument.removeprefix("mem_mb="))
    return None


def assert_message(text: str, header: str | None, fragments: list[str]) -> None:
    """``text`` has ``header`` and one line that starts with ``fragments[0]`` and holds them all."""
    if header is not None:
        assert header in text, text
    lines = [line.strip() for line in text.splitlines() if fragments[0] in line]
    assert len(lines) == 1, text
    assert lines[0].startswith(fragments[0]), lines[0]
    assert all(fragment in lines[0] for fragment in fragments), lines[0]


def test_the_base_config_is_accepted():
    assert planning_error(BASE) == ""
    assert planning_error(BASE, resources_mem_mb=800) == ""


@pytest.mark.parametrize(("changes", "arguments", "header", "fragments"), CASES)
def test_run_table_refuses_with_a_one_line_reason(changes, arguments, header, fragments):
    assert_message(planning_error(config_with(changes), _resources_mem_mb(arguments)), header, fragments)


@pytest.mark.parametrize(("changes", "arguments", "header", "fragments"), CASES)
def test_dry_run_stops_before_any_job(workdir, changes, arguments, header, fragments):
    configfile = write_config(workdir / "bad.yaml", config_with(changes))
    done = snakemake(workdir, "-n", *arguments, configfile=configfile)
    output = done.stdout + done.stderr
    assert done.returncode != 0, output
    assert_message(output, header, fragments)
    assert "Traceback" not in output
    assert "Job stats" not in output
    assert not (workdir / "results").exists()


def test_every_refused_run_is_listed():
    config = config_with(
        {
            "sweeps": {
                "s": {"grid": {"interface_width": [0.2, 0.001]}},
                "t": {"parameters": {"time_step": 1.0, "end_time": 2.0, "reduced_volume": 0.8}},
                "u": {"parameters": {"stokes_solver": "direct", "viscosity_ratio": 5.0}},
            }
        }
    )
    text = planning_error(config)
    assert "the solver refuses 3 of 4 runs" in text
    for key in ("sweeps.s.grid.interface_width[1]", "sweeps.t.parameters.time_step",
                "sweeps.u.parameters.stokes_solver"):
        assert f"\n  {key}: run " in text, text


def test_runs_seeded_from_a_refused_run_are_listed():
    config = config_with(
        {
            "sweeps": {
                "s": {"grid": {"interface_width": [0.2, 0.001]}},
                "sh": {
                    "grid": {"interface_width": [0.2, 0.001]},
                    "parameters": {"capillary_number": 1.0},
                    "seed_from": "s",
                },
            }
        }
    )
    text = planning_error(config)
    assert "the solver refuses 2 of 4 runs" in text
    assert "sweeps.sh: run shear-tau0.9-Ck1-lam1-eps0.001-" in text
    assert "its seed run eq-tau0.9-Ck0-lam1-eps0.001-" in text
