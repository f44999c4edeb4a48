"""A tiny real sweep, end to end, every job an independent batch submission.

The workflow runs through snakemake-executor-plugin-cluster-generic with ``local_submit.sh`` as
the submit command: each job is started as its own background process that re-reads the
Snakefile and config, exactly as a job submitted with sbatch would on a cluster. The sweep has
four simulations on a 20³ grid (tests/workflow/config_tiny.yaml), two of them failing on purpose.
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml
from conftest import HERE, REPO, load_config, planned_jobs, planned_run_ids, snakemake, write_config

from vesicle_workflow import runtable
from vesiclecore.io import SWEEP_AXES

xr = pytest.importorskip("xarray")
for _module in ("analysis.summary", "analysis.sweep", "analysis.catalog", "analysis.phase_diagram"):
    pytest.importorskip(_module)

# The tests share one sweep (the module's fixture): one worker runs them all, so that the sweep
# runs once per session; it starts first (tests/conftest.py, pyproject.toml: --dist loadgroup).
pytestmark = pytest.mark.xdist_group("tiny_sweep")

TINY = HERE / "config_tiny.yaml"
#: Variables of results/sweep.nc documented in docs/analysis.md.
SWEEP_VARIABLES = (
    "regime",
    "inclination_angle",
    "inclination_angle_std",
    "tumbling_period",
    "oscillation_amplitude",
    "final_bending_energy",
    "final_reduced_volume",
    "shape_class",
    "status",
)


def cluster_args(workdir: Path) -> list[str]:
    return [
        "--workflow-profile",
        str(REPO / "workflow" / "profiles" / "default"),
        "--executor",
        "cluster-generic",
        "--cluster-generic-submit-cmd",
        str(HERE / "local_submit.sh"),
        "--jobs",
        "2",
        # the default of 10 s between checks would dominate a sweep of 2-second jobs
        "--seconds-between-status-checks",
        "1",
    ]


@pytest.fixture(scope="module")
def tiny_sweep(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("tiny_sweep")
    env = {**os.environ, "SUBMIT_LOG_DIR": str(workdir / "submissions")}
    start = time.monotonic()
    done = snakemake(workdir, *cluster_args(workdir), configfile=TINY, env=env, timeout=900)
    seconds = time.monotonic() - start
    assert done.returncode == 0, done.stdout[-5000:] + done.stderr[-5000:]
    table = runtable.build_run_table(_validated(load_config("config_tiny.yaml")))
    return SimpleNamespace(workdir=workdir, done=done, seconds=seconds, table=table, env=env)


def _validated(config):
    from snakemake.utils import validate

    validate(config, str(REPO / "workflow" / "schemas" / "config.schema.yaml"))
    return config


def test_every_job_is_an_independent_batch_submission(tiny_sweep):
    submitted = (tiny_sweep.workdir / "submissions" / "submissions.txt").read_text().splitlines()
    outputs = sorted((tiny_sweep.workdir / "submissions").glob("*.out"))
    rules = []
    for out in outputs:
        match = re.search(r"--target-jobs (\w+):", out.read_text())
        assert match, out.read_text()[-2000:]
        rules.append(match.group(1))
    runs = len(tiny_sweep.table)
    assert len(submitted) == len(outputs) == 3 * runs + 4
    assert sorted(rules) == sorted(
        ["warm_cache", "aggregate", "catalog", "figures"]
        + ["simulate", "summarize", "run_view"] * runs
    )


def open_runs(workdir):
    """The sweep file, indexed by run_id."""
    from analysis.sweep import open_sweep

    return open_sweep(workdir / "results" / "sweep.nc").load().swap_dims(run="run_id")


def test_sweep_dataset_holds_the_runs_with_the_documented_variables(tiny_sweep):
    sweep = open_runs(tiny_sweep.workdir)
    assert tuple(sweep["regime"].dims) == ("run_id",)
    assert set(SWEEP_VARIABLES) <= set(sweep.data_vars)
    assert set(SWEEP_AXES) <= set(sweep.coords)
    meanings = sweep["regime"].attrs["flag_meanings"].split()
    assert meanings[:2] == ["failed", "equilibrium"]
    # exactly the runs of the table: no cell that nobody asked for
    runs = tiny_sweep.table[tiny_sweep.table["in_sweep_dataset"]]
    assert sorted(sweep["run_id"].values) == sorted(runs.index)
    for run_id, row in runs.iterrows():
        point = sweep.sel(run_id=run_id)
        assert all(float(point[a]) == row[a] for a in SWEEP_AXES)
        assert str(point["status"].item()) in ("completed", "failed")


def test_failed_runs_stay_in_the_sweep_with_their_reason(tiny_sweep):
    workdir, table = tiny_sweep.workdir, tiny_sweep.table
    fragile, after = (
        table.index[table["sweeps"].map(lambda names, n=name: names == (n,))][0]
        for name in ("fragile", "after_fragile")
    )
    # The solver failed and wrote its run file: kept. The seeded run could not start: no file.
    assert (workdir / "results" / "runs" / f"{fragile}.nc").exists()
    assert not (workdir / "results" / "runs" / f"{after}.nc").exists()
    sweep = open_runs(workdir)
    for run_id, reason in ((fragile, "max_area_drift"), (after, "a seed must be a completed")):
        point = sweep.sel(run_id=run_id)
        assert str(point["status"].item()) == "failed"
        assert meanings_of(sweep)[int(point["regime"].item())] == "failed"
        assert reason in str(point["regime_reason"].item())
    completed = [i for i in table.index if i not in (fragile, after)]
    for run_id in completed:
        assert str(sweep.sel(run_id=run_id)["status"].item()) == "completed"


def meanings_of(sweep):
    return sweep["regime"].attrs["flag_meanings"].split()


def test_catalog_figures_and_report(tiny_sweep):
    workdir = tiny_sweep.workdir
    assert list((workdir / "results" / "catalog").glob("*.png"))
    assert list((workdir / "results" / "figures").glob("*.png"))
    # one view per run, also for the run that left no run file (it says so)
    views = {p.stem for p in (workdir / "results" / "run_views").glob("*.png")}
    assert views == set(tiny_sweep.table.index)
    done = snakemake(workdir, "--report", "report.html", configfile=TINY)
    assert done.returncode == 0, done.stderr[-3000:]
    html = (workdir / "report.html").read_text(encoding="utf-8")
    # the report's entries: the data attached, and a caption of its own for each figure
    for attached in ("results/sweep.nc", "results/config.yaml", "results/catalog/catalog.csv"):
        assert f'"{attached}": {{' in html, attached
    assert "The runs by regime." in html
    figures = {p.stem for p in (workdir / "results" / "figures").glob("*.png")}
    if any(name.startswith("regime_map_") for name in figures):
        assert "Regime map: " in html
    recorded = yaml.safe_load((workdir / "results" / "config.yaml").read_text())
    assert recorded["sweeps"].keys() == load_config("config_tiny.yaml")["sweeps"].keys()


def test_the_workflow_extra_holds_what_the_report_needs():
    """`snakemake --report` imports pygments, which Snakemake itself does not install: a machine
    with only README command 1's `.[workflow]` must still build the report."""
    import tomllib

    from packaging.requirements import Requirement

    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    names = {Requirement(r).name.lower() for r in project["optional-dependencies"]["workflow"]}
    assert {"snakemake", "pygments"} <= names


def test_a_finished_sweep_replans_nothing_and_an_edit_only_its_runs(tiny_sweep):
    workdir = tiny_sweep.workdir
    done = snakemake(workdir, "-n", configfile=TINY)
    assert planned_jobs(done.stdout) == {}, done.stdout
    config = load_config("config_tiny.yaml")
    config["sweeps"]["shear"]["grid"]["viscosity_ratio"] = [1.0, 8.0]
    done = snakemake(workdir, "-n", configfile=write_config(workdir / "edited.yaml", config))
    assert planned_jobs(done.stdout) == {
        "simulate": 1,
        "summarize": 1,
        "run_view": 1,
        "aggregate": 1,
        "figures": 1,
        "config_record": 1,  # the recorded configuration is the edited one
        "all": 1,
    }
    (new,) = planned_run_ids(done.stdout)
    assert new.startswith("shear-tau0.9-Ck0.5-lam8-")
