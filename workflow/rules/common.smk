# Configuration, run table, wildcard constraints and the input/parameter functions of the rules.
# Everything here is evaluated once when Snakemake parses the workflow (and again in each cluster
# job, which re-parses it): keep it cheap. The run table uses the solver's parameter contract
# (vesiclecore.config, which loads NumPy and SciPy only); never import the solver's kernels
# (Numba) here.

import importlib.util
import os
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version, validate

min_version("8.10")

# One compiled-kernel cache for all jobs; a user's own NUMBA_CACHE_DIR wins. Set before the first
# import of vesiclecore (by vesicle_workflow below), which keys the cache directory on
# NUMBA_CACHE_DIR for this process and every job it starts; a numba_cache_dir of the wrong type is
# reported below.
if isinstance(config.get("numba_cache_dir"), str):
    os.environ.setdefault("NUMBA_CACHE_DIR", os.path.abspath(config["numba_cache_dir"]))

# The workflow's library (workflow/vesicle_workflow) is installed with the project
# (`pip install -e .`). A Snakemake that runs from an environment without the project, or with an
# install older than the package, imports the solver and the analysis library from this checkout
# (Snakemake puts the Snakefile's directory on sys.path) but not this package, which lies one level
# down: then workflow/ goes on sys.path, under which the package has the same name. Only a package
# that is not found takes this path; an error inside an installed one is reported as it is.
if importlib.util.find_spec("vesicle_workflow") is None:
    sys.path.insert(0, str(Path(workflow.basedir) / "workflow"))
from vesicle_workflow import plans  # noqa: E402
from vesicle_workflow.config_messages import config_errors  # noqa: E402
from vesicle_workflow.resources import check_memory_limits, estimate_resources  # noqa: E402
from vesicle_workflow.runids import RUN_ID_PATTERN, RunTableError  # noqa: E402
from vesicle_workflow.runtable import RUN_FILE, build_run_table  # noqa: E402

# ---------------------------------------------------------------------------------------------
# Configuration
# ---------------------------------------------------------------------------------------------
# A bad config stops here, before any job is planned. First a pass that lists every violation
# as one line naming the key (Snakemake's message prints the whole sub-schema, and its
# default-filling validator fails with a Python error when a key holds a value of another type);
# then snakemake.utils.validate, which also fills the schema's defaults into `config`.
CONFIG_SCHEMA = str(Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml")
_errors = config_errors(config, CONFIG_SCHEMA)
if _errors:
    raise WorkflowError(
        "Invalid configuration (schema workflow/schemas/config.schema.yaml):\n  "
        + "\n  ".join(_errors)
    )
validate(config, "../schemas/config.schema.yaml")

# Every run is checked by the solver's own parameter validation while the table is built (one line
# per refused run). A cluster job re-parses the workflow but runs one job of a plan the main
# process has checked: it plans only the runs it needs (run_plan below).
try:
    RUNS = build_run_table(config, check=workflow.is_main_process)
except RunTableError as error:
    raise WorkflowError(f"Invalid configuration: {error}") from None

SIMULATE = config["simulate"]
RESOURCE_MODEL = config["resource_model"]

# The post-deploy script of the conda environment installs the project from here.
os.environ.setdefault("VESICLE_SWEEPS_ROOT", str(Path(workflow.basedir).resolve()))


wildcard_constraints:
    run_id=RUN_ID_PATTERN,


# ---------------------------------------------------------------------------------------------
# Paths (docs/workflow.md). The run file is written by the solver and is not a declared output: a
# solver that dies without writing one must not stop the sweep (see docs/workflow.md).
# ---------------------------------------------------------------------------------------------
RUN_CONFIG = "results/configs/{run_id}.yaml"
OUTCOME = "results/outcomes/{run_id}.json"
SUMMARY = "results/summaries/{run_id}.nc"
# per-run figure of the report (not under results/figures/, the directory of rule figures)
RUN_VIEW = "results/run_views/{run_id}.png"
WARM_CACHE_FLAG = "results/.warm_cache.done"

#: Runs that are points of results/sweep.nc, and runs of the equilibrium shape catalog.
SWEEP_RUNS = RUNS.index[RUNS["in_sweep_dataset"]].tolist()
CATALOG_RUNS = RUNS.index[RUNS["capillary_number"] == 0].tolist()


def finished_catalog_runs():
    """The catalog runs whose outcome record exists (finished, completed or failed)."""
    return [run_id for run_id in CATALOG_RUNS if os.path.exists(OUTCOME.format(run_id=run_id))]


def final_targets():
    """Return the products of the workflow that the config has data for."""
    targets = ["results/config.yaml"]
    if SWEEP_RUNS:
        targets += ["results/sweep.nc", "results/figures"]
    if CATALOG_RUNS:
        targets.append("results/catalog")
    # one figure per run (about a second each, next to minutes of simulation): in the report
    targets += expand(RUN_VIEW, run_id=RUNS.index)
    return targets


# ---------------------------------------------------------------------------------------------
# Per-run functions (wildcards -> values)
# ---------------------------------------------------------------------------------------------
# Plain dicts for the per-job lookups: Snakemake calls the functions below several times per job
# while it builds the DAG, and DataFrame.loc costs ~0.1 ms a call.
_ROWS = RUNS.to_dict("index")


def memory_limits():
    """Return the limits on one simulation's mem_mb as (MB, where it is set): Snakemake's
    ``--resources mem_mb`` (the memory of all jobs running at once, so also the most one job can
    get) and the config's simulate.max_mem_mb."""
    limits = []
    given = workflow.global_resources.get("mem_mb")
    given = getattr(given, "value", given)  # a Resource in Snakemake 9, a number in Snakemake 8
    if isinstance(given, int | float) and not isinstance(given, bool):
        limits.append((given, "--resources mem_mb"))
    if SIMULATE["max_mem_mb"] is not None:
        limits.append((SIMULATE["max_mem_mb"], "simulate.max_mem_mb"))
    return limits


# A run that cannot fit the memory limit stops the workflow before anything runs: given a smaller
# --resources mem_mb, Snakemake would lower the job's request to it without a word.
if workflow.is_main_process:
    try:
        check_memory_limits(_ROWS, RESOURCE_MODEL, memory_limits())
    except RunTableError as error:
        raise WorkflowError(f"Invalid configuration: {error}") from None


def run_row(wildcards):
    try:
        return _ROWS[wildcards.run_id]
    except KeyError:
        raise WorkflowError(
            f"run {wildcards.run_id} is not in the run table of this config"
        ) from None


def run_parameters(wildcards):
    """Return the complete solver parameters of a run (a dict with sorted keys)."""
    return dict(run_row(wildcards)["parameters"])


def seed_outcome(wildcards):
    """Return the outcome record of the run this run starts from (none when not seeded)."""
    seed = run_row(wildcards)["seed_run_id"]
    return [] if seed is None else [OUTCOME.format(run_id=seed)]


def run_plan(wildcards):
    """Return the solver's plan of a run: its validated parameters and its grid (the seed's grid
    for a seeded run)."""
    run_row(wildcards)
    return plans.run_plan(_ROWS, wildcards.run_id)


def simulate_grid_points(wildcards):
    """Return N per side of the run's grid (shown with the job's resources in a dry run)."""
    return run_plan(wildcards).grid_points


def simulate_mem_mb(wildcards, threads):
    """Return the job's memory in MB: the solver's estimate with the config's margin."""
    row = run_row(wildcards)
    if row["mem_mb"] is not None:
        return int(row["mem_mb"])
    return estimate_resources(run_plan(wildcards), threads, RESOURCE_MODEL)["mem_mb"]


def simulate_runtime(wildcards, threads):
    """Return the scheduler's wall-time limit in minutes (above the adapter's own timeout)."""
    row = run_row(wildcards)
    if row["runtime"] is not None:
        minutes = int(row["runtime"])
    else:
        minutes = estimate_resources(run_plan(wildcards), threads, RESOURCE_MODEL)["runtime"]
    if SIMULATE["timeout_minutes"] is not None:
        minutes = max(minutes, int(SIMULATE["timeout_minutes"]) + 5)
    return minutes


def warm_kernel_cache(log_path):
    """Run ``vesicle warmup`` unless the kernels of this solver are already cached
    (vesicle_workflow.warmup).

    The warm_cache job calls it from its run block, inside a Snakemake process; so it writes to
    the job's log file and leaves the process's logging alone.
    """
    from vesicle_workflow.solver_process import solver_command
    from vesicle_workflow.warmup import ensure_warm

    with open(log_path, "a") as log_file:
        compiled = ensure_warm([*solver_command(SIMULATE["command"]), "warmup", "--threads",
                                str(SIMULATE["threads"])], log_file)
        print(f"kernel cache {'compiled' if compiled else 'already warm'}", file=log_file)


def _coordinates(run_id):
    """The four sweep coordinates of a run."""
    return {axis: float(_ROWS[run_id][axis])
            for axis in ("reduced_volume", "capillary_number", "viscosity_ratio", "interface_width")}


def shear_run_ids(run_ids=None):
    """The shear runs (C_κ > 0) among ``run_ids`` (default: every run of the config, in the
    sweep dataset or not)."""
    run_ids = RUNS.index.tolist() if run_ids is None else run_ids
    return [run_id for run_id in run_ids if float(_ROWS[run_id]["capillary_number"]) > 0.0]


def shear_run_files():
    """run file -> sweep coordinates of every shear run of the config."""
    return {RUN_FILE.format(run_id=run_id): _coordinates(run_id) for run_id in shear_run_ids()}


def finished_shear_summaries():
    """The summaries that exist of every shear run of the config (a report's input trigger)."""
    paths = (SUMMARY.format(run_id=run_id) for run_id in shear_run_ids())
    return [path for path in paths if os.path.exists(path)]


def shear_summaries():
    """summary path -> sweep coordinates of every shear run (C_κ > 0) in the sweep dataset."""
    return {SUMMARY.format(run_id=run_id): _coordinates(run_id)
            for run_id in shear_run_ids(SWEEP_RUNS)}
