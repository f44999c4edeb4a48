# Simulations: one job per run of the run table, after the compiled-kernel cache is warm.


rule warm_cache:
    """Compile the solver's Numba kernels once, before any simulation.

    Every job is a new process: without a warm cache, concurrent first jobs would each compile the
    kernels (tens of seconds) and race to write the same cache entries. Re-runs when the solver's
    sources change; simulations depend on the flag through ancient(), so re-warming never re-runs
    a simulation.
    """
    input:
        solver_sources(),
    output:
        touch(WARM_CACHE_FLAG),
    threads: 1
    log:
        "logs/warm_cache.log",
    benchmark:
        "benchmarks/warm_cache.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/warm_cache.py"


rule simulate:
    """Run the solver on one parameter set.

    Declared outputs are the solver input (the parameters as YAML) and the outcome record (exit
    code, one-line reason, whether a run file exists). Both always exist when the job ends, so a
    failed simulation never stops the sweep: the solver's run file with status = failed is kept,
    and a run that left no run file at all is marked failed by `summarize`.
    """
    input:
        cache=ancient(WARM_CACHE_FLAG),
        seed=seed_outcome,
    output:
        config=RUN_CONFIG,
        outcome=OUTCOME,
    params:
        # All solver parameters: a change re-runs exactly the runs it touches (params trigger);
        # they are also hashed into the run id, so a changed run gets a new id and file.
        parameters=run_parameters,
        run_file=lambda wildcards: RUN_FILE.format(run_id=wildcards.run_id),
    # How the solver is started (config simulate.command, simulate.timeout_minutes) is read by the
    # adapter from the config, not passed as params: changing it must not re-run finished runs.
    threads: SIMULATE["threads"]
    resources:
        mem_mb=simulate_mem_mb,
        runtime=simulate_runtime,
    log:
        "logs/simulate/{run_id}.log",
    benchmark:
        "benchmarks/simulate/{run_id}.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/simulate.py"
