# Validation against the literature (docs/validation.md): `snakemake validate`.
# The cases and their runs come from a validation config (config/validation.yaml, or the file
# named by $VESICLE_VALIDATION_CONFIG, e.g. config/validation_quick.yaml), not from the sweep
# config: the runs live under results/validation/<name>/ and never enter results/sweep.nc.

import yaml

from vesicle_workflow.validation_plan import (  # importable since common.smk
    ValidationConfigError,
    build_plan,
    catalog_files,
)

VALIDATION_CONFIG_FILE = os.environ.get("VESICLE_VALIDATION_CONFIG", "config/validation.yaml")
with open(Path(workflow.basedir) / VALIDATION_CONFIG_FILE) as _handle:
    VALIDATION = yaml.safe_load(_handle)
try:
    VALIDATION_PLAN = build_plan(VALIDATION)
except ValidationConfigError as error:
    raise WorkflowError(f"Invalid validation config {VALIDATION_CONFIG_FILE}: {error}") from None

VALIDATION_DIR = f"results/validation/{VALIDATION['name']}"
VALIDATION_RUNS = sorted(VALIDATION_PLAN["runs"])
VALIDATION_BISECTIONS = sorted(VALIDATION_PLAN["bisections"])


rule validate:
    """Run the validation cases and write the report (docs/validation.md with its figures)."""
    input:
        VALIDATION["report"],


rule validation_run:
    """Run the solver on one validation parameter set (outcome record always written)."""
    input:
        cache=ancient(WARM_CACHE_FLAG),
    output:
        config=f"{VALIDATION_DIR}/configs/{{run_id}}.yaml",
        outcome=f"{VALIDATION_DIR}/outcomes/{{run_id}}.json",
    params:
        parameters=lambda wildcards: VALIDATION_PLAN["runs"][wildcards.run_id]["parameters"],
        run_file=lambda wildcards: f"{VALIDATION_DIR}/runs/{wildcards.run_id}.nc",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=600,
    log:
        f"logs/validation/{VALIDATION['name']}/{{run_id}}.log",
    benchmark:
        f"benchmarks/validation/{VALIDATION['name']}/{{run_id}}.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/validation_simulate.py"


rule validation_bisect:
    """Bisect the viscosity ratio between tank-treading and tumbling/swinging (one run per step).

    Simulated bracket ends are ordinary validation runs (run side by side beforehand); the
    bisection reuses them by run id and runs its own steps one after another.
    """
    input:
        cache=ancient(WARM_CACHE_FLAG),
        bracket_ends=lambda wildcards: [
            f"{VALIDATION_DIR}/outcomes/{run_id}.json"
            for run_id in VALIDATION_PLAN["bisections"][wildcards.name].get("bracket_runs", [])],
    output:
        f"{VALIDATION_DIR}/bisection/{{name}}.json",
    params:
        bisection=lambda wildcards: VALIDATION_PLAN["bisections"][wildcards.name],
        # results/validation/<name>/bisection/<x>.json -> results/validation/<name>
        runs_dir=lambda wildcards, output: str(Path(output[0]).parent.parent),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=1440,
    log:
        f"logs/validation/{VALIDATION['name']}/bisect-{{name}}.log",
    benchmark:
        f"benchmarks/validation/{VALIDATION['name']}/bisect-{{name}}.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/validation_bisect.py"


rule validation_report:
    """Build the validation report: tables, figures, ε → 0 extrapolations, verdicts."""
    input:
        outcomes=expand(f"{VALIDATION_DIR}/outcomes/{{run_id}}.json", run_id=VALIDATION_RUNS),
        bisections=expand(f"{VALIDATION_DIR}/bisection/{{name}}.json", name=VALIDATION_BISECTIONS),
        # an equilibrium case that reads the shape catalog: built beforehand with
        # `snakemake --configfile config/catalog.yaml results/catalog`
        catalog=catalog_files(VALIDATION),
    output:
        report=VALIDATION["report"],
        figures=directory(VALIDATION["figures"]),
    params:
        validation_config=VALIDATION,
        plan=VALIDATION_PLAN,
        # results/validation/<name>/outcomes/<run_id>.json -> results/validation/<name> (a config
        # whose only case reads the shape catalog has no runs)
        runs_dir=lambda wildcards, input: (str(Path(input.outcomes[0]).parent.parent)
                                           if input.outcomes else VALIDATION_DIR),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    log:
        f"logs/validation/{VALIDATION['name']}/report.log",
    benchmark:
        f"benchmarks/validation/{VALIDATION['name']}/report.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/validation_report.py"
