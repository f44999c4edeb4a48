"""Planning the workflow without running the solver: lint, job counts, config errors, re-runs."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import (
    HERE,
    REPO,
    load_config,
    mark_all_done,
    planned_jobs,
    planned_run_ids,
    snakemake,
    write_config,
)

from vesicle_workflow import runids, runtable

GRID = HERE / "config_grid.yaml"
DEFAULT_CONFIG = REPO / "config" / "config.yaml"


# The tests of one finished state or of one dry run share it (a module fixture); each group runs
# on one worker, so that the state is built once per session (pyproject.toml: --dist loadgroup).
@pytest.fixture(scope="module")
def default_dry_run(tmp_path_factory):
    """The dry run of the default config in an empty working directory."""
    return snakemake(tmp_path_factory.mktemp("default_dry_run"), "-n", configfile=DEFAULT_CONFIG)


@pytest.fixture(scope="module")
def finished_grid(tmp_path_factory):
    """A working directory in which the whole DAG of config_grid.yaml is done (--touch), with that
    config as grid.yaml. The tests only plan in it (-n), which changes nothing there."""
    workdir = tmp_path_factory.mktemp("finished_grid")
    mark_all_done(workdir, write_config(workdir / "grid.yaml", load_config("config_grid.yaml")))
    return workdir


def test_lint_is_clean(workdir):
    done = snakemake(workdir, "--lint", configfile=GRID)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Congratulations, your workflow is in a good condition!" in done.stdout + done.stderr


def test_ruff_is_clean():
    ruff = Path(sys.executable).with_name("ruff")
    done = subprocess.run(
        [str(ruff), "check", "workflow", "tests/workflow"], cwd=REPO, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stdout


def test_dry_run_plans_one_simulation_per_grid_point(workdir):
    done = snakemake(workdir, "-n", configfile=GRID)
    assert done.returncode == 0, done.stderr
    jobs = planned_jobs(done.stdout)
    assert jobs == {
        "warm_cache": 1,
        "simulate": 16,
        "summarize": 16,
        "run_view": 16,
        "aggregate": 1,
        "catalog": 1,
        "figures": 1,
        "config_record": 1,
        "all": 1,
    }
    ids = planned_run_ids(done.stdout)
    assert len(ids) == 16
    assert all(re.fullmatch(runids.RUN_ID_PATTERN, i) for i in ids)
    assert sum(i.startswith("eq-") for i in ids) == 8  # capillary_number = 0
    assert not (workdir / "results").exists()  # a dry run writes nothing


def test_dry_run_with_a_snakemake_that_lacks_the_project(workdir):
    """A Snakemake from an environment without this project plans the sweep from the checkout:
    Snakemake puts the Snakefile's directory on sys.path (the solver and the analysis library),
    and common.smk adds workflow/ for the planning library (vesicle_workflow)."""
    code = (
        "import importlib.util, sys\n"
        "sys.meta_path[:] = [f for f in sys.meta_path if '__editable__' not in f.__module__]\n"
        "for name in ('vesiclecore', 'analysis', 'vesicle_workflow'):\n"
        "    if importlib.util.find_spec(name) is not None:\n"
        "        raise SystemExit(f'SKIP {name} is installed outside the editable finder')\n"
        "from snakemake.cli import main\n"
        "sys.argv = ['snakemake', *sys.argv[1:]]\n"
        "sys.exit(main())\n"
    )
    command = [sys.executable, "-c", code, "--snakefile", str(REPO / "Snakefile")]
    command += ["--directory", str(workdir), "--configfile", str(GRID), "-n"]
    done = subprocess.run(command, cwd=workdir, capture_output=True, text=True, timeout=300, check=False)
    if done.stderr.startswith("SKIP"):
        pytest.skip(done.stderr.strip())
    assert done.returncode == 0, done.stderr
    assert planned_jobs(done.stdout)["simulate"] == 16


@pytest.mark.xdist_group("default_dry_run")
def test_default_config_plans_the_documented_sweep(default_dry_run):
    done = default_dry_run
    assert done.returncode == 0, done.stderr
    jobs = planned_jobs(done.stdout)
    seeded = planned_run_ids(done.stdout)
    assert jobs["simulate"] == len(seeded) == 5
    assert {"aggregate", "catalog", "figures"} <= set(jobs)
    assert jobs["run_view"] == len(seeded)  # one figure of each run, for the report


@pytest.mark.xdist_group("default_dry_run")
def test_dry_run_shows_the_solvers_grid_and_memory_estimate(default_dry_run):
    """Each simulate job shows N and requests the solver's memory estimate (with the margin); a
    seeded run is on its seed's grid."""
    from vesiclecore.config import SimulationParameters

    config = _validated(load_config_file(DEFAULT_CONFIG))
    done = default_dry_run
    assert done.returncode == 0, done.stderr
    shown = planned_resources(done.stdout)
    table = runtable.build_run_table(config, check=False)
    assert set(shown) == set(table.index)
    factor = config["resource_model"]["memory_safety_factor"]
    for run_id, row in table.iterrows():
        grid_of = table.loc[row["seed_run_id"]] if row["seed_run_id"] else row
        grid = SimulationParameters.from_mapping(grid_of["parameters"])
        solver = SimulationParameters.from_mapping(row["parameters"])
        assert shown[run_id]["grid_points"] == grid.resolved_grid_points, run_id
        expected = math.ceil(solver.estimated_memory_bytes(grid.resolved_grid_points) * factor / 1e6)
        assert shown[run_id]["mem_mb"] == expected, run_id


def planned_resources(output: str) -> dict[str, dict[str, int]]:
    """Return {run id: {resource: value}} of the simulate jobs of a dry run's job listing."""
    found = {}
    for block in re.split(r"\n(?=(?:local)?rule \w+:)", output):
        if block.strip().startswith("rule simulate:"):
            run_id = re.search(r"wildcards: run_id=(\S+)", block).group(1)
            resources = re.search(r"resources: (.*)", block).group(1)
            found[run_id] = {
                key: int(value)
                for key, value in (item.split("=", 1) for item in resources.split(", "))
                if value.isdigit()
            }
    return found


def load_config_file(path):
    import yaml

    return yaml.safe_load(Path(path).read_text())


def test_bad_config_stops_before_any_job_naming_the_key(workdir):
    config = load_config("config_grid.yaml")
    config["sweeps"]["grid"]["grid"]["reduced_volume"] = [0.8, 1.5]
    config["sweeps"]["grid"]["parameters"]["end_tme"] = 1.0
    done = snakemake(workdir, "--cores", "1", configfile=write_config(workdir / "bad.yaml", config))
    assert done.returncode != 0
    output = done.stdout + done.stderr
    assert "sweeps.grid.grid.reduced_volume[1]: 1.5 is greater than the maximum of 1" in output
    assert "'end_tme' was unexpected" in output
    assert "Job stats" not in done.stdout + done.stderr
    assert not (workdir / "results").exists()


def test_inconsistent_seeding_stops_before_any_job(workdir):
    config = load_config("config_tiny.yaml")
    config["sweeps"]["shear"]["grid"]["reduced_volume"] = [0.85]
    done = snakemake(workdir, "-n", configfile=write_config(workdir / "bad.yaml", config))
    assert done.returncode != 0
    assert "no run of seed sweep 'equilibrium' has reduced_volume = 0.85" in done.stdout + done.stderr


@pytest.mark.xdist_group("finished_grid")
def test_editing_one_value_replans_only_its_runs(finished_grid, tmp_path):
    workdir = finished_grid
    config = load_config("config_grid.yaml")
    assert planned_jobs(snakemake(workdir, "-n", configfile=workdir / "grid.yaml").stdout) == {}
    before = set(runtable.build_run_table(_validated(config)).index)

    # One value of one axis: the 8 runs at that value, and the sweep-level products.
    config["sweeps"]["grid"]["grid"]["reduced_volume"] = [0.8, 0.95]
    edited = write_config(tmp_path / "edited.yaml", config)
    done = snakemake(workdir, "-n", configfile=edited)
    jobs = planned_jobs(done.stdout)
    assert jobs == {
        "simulate": 8,
        "summarize": 8,
        "run_view": 8,
        "aggregate": 1,
        "catalog": 1,
        "figures": 1,
        "all": 1,
    }
    new = planned_run_ids(done.stdout)
    assert all("-tau0.95-" in i for i in new)
    assert new.isdisjoint(before)


@pytest.mark.xdist_group("finished_grid")
def test_equivalent_spellings_and_job_settings_replan_nothing(finished_grid, tmp_path):
    config = load_config("config_grid.yaml")
    # The same values written differently, and settings of how jobs run (threads, timeout),
    # are not changes of any run.
    config["sweeps"]["grid"]["grid"]["viscosity_ratio"] = [1.0, 5]
    config["sweeps"]["grid"]["grid"]["interface_width"] = [0.10, 0.2000000000001]
    config["sweeps"]["grid"]["parameters"]["end_time"] = 0.50000000000001
    config["simulate"] = {"threads": 2, "timeout_minutes": 30}
    done = snakemake(finished_grid, "-n", configfile=write_config(tmp_path / "same.yaml", config))
    assert done.returncode == 0, done.stderr
    assert planned_jobs(done.stdout) == {}, done.stdout


def _validated(config):
    import copy

    from snakemake.utils import validate

    config = copy.deepcopy(config)
    validate(config, str(REPO / "workflow" / "schemas" / "config.schema.yaml"))
    return config


def test_the_catalog_so_far_takes_the_finished_runs_only(tmp_path):
    """Rule catalog_so_far plans no simulation: its input is the outcome records that exist."""
    catalog_config = REPO / "config" / "catalog.yaml"
    table = runtable.build_run_table(_validated(yaml.safe_load(catalog_config.read_text())))
    catalog_runs = table.index[table["capillary_number"] == 0].tolist()
    outcomes = tmp_path / "results" / "outcomes"
    outcomes.mkdir(parents=True)
    finished = catalog_runs[:2]
    for run_id in finished:
        (outcomes / f"{run_id}.json").write_text("{}")
    done = snakemake(tmp_path, "-n", "catalog_so_far", configfile=catalog_config)
    assert done.returncode == 0, done.stdout + done.stderr
    assert planned_jobs(done.stdout) == {"catalog_so_far": 1}
    assert all(run_id in done.stdout for run_id in finished)
    assert catalog_runs[2] not in done.stdout.split("output:")[0].split("input:")[-1]
