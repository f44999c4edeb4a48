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
