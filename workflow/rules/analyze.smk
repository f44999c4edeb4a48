# Per-run analysis: one summary per run, also for runs that failed or left no run file.


rule summarize:
    """Reduce one run file to its sweep-dataset point (regime, angles, energies, status).

    Depends on the outcome record, not on the run file, which may be missing: summarize_run then
    returns a point with status = failed, so the point stays in the sweep dataset.
    """
    input:
        outcome=OUTCOME,
    output:
        SUMMARY,
    params:
        parameters=run_parameters,
        run_file=lambda wildcards: RUN_FILE.format(run_id=wildcards.run_id),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    log:
        "logs/summarize/{run_id}.log",
    benchmark:
        "benchmarks/summarize/{run_id}.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/summarize.py"


rule run_view:
    """Draw one run (analysis.run_view): θ(t) with its settled window and the theories, E_b(t),
    area and volume drift, semi-axes and the membrane at a few snapshots; the report shows it.

    Depends on the outcome record, not on the run file, which may be missing: the figure then
    says that there is no run file and why (the outcome's reason).
    """
    input:
        outcome=OUTCOME,
    output:
        report(
            RUN_VIEW,
            caption="../report/run_view.rst",
            category="Runs",
        ),
    params:
        run_file=lambda wildcards: RUN_FILE.format(run_id=wildcards.run_id),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    log:
        "logs/run_view/{run_id}.log",
    benchmark:
        "benchmarks/run_view/{run_id}.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/run_view.py"
