# Simulations: one job per run of the run table, after the compiled-kernel cache is warm.


rule warm_cache:
    """Compile the solver's Numba kernels once, before any simulation.

    Every job is a new process: without a warm cache, the first concurrent simulations would each
    compile the kernels (25-30 s) side by side. The rule has no inputs and a one-line run block on
    purpose: simulations depend on its flag through ancient(), and Snakemake 9 does not schedule
    jobs below an ancient() input whose producer has to re-run (they would be left out of that
    invocation), so this rule must only ever run when its flag is missing. A change of the solver
    is caught by the simulate adapter instead, which re-warms the cache once
    (vesicle_workflow.warmup).
    """
    output:
        touch(WARM_CACHE_FLAG),
    threads: 1
    resources:
        mem_mb=2000,  # compiling ~40 kernels, measured ~350 MB
        runtime=15,
    log:
        "logs/warm_cache.log",
    benchmark:
        "benchmarks/warm_cache.tsv"
    run:
        warm_kernel_cache(log[0])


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
    # mem_mb is the solver's estimate of the run's peak memory on its grid (with the config's
    # margin), runtime follows the solver's N and box; grid_points (N per side) is informational:
    # a dry run shows it with the job's resources.
    resources:
        mem_mb=simulate_mem_mb,
        runtime=simulate_runtime,
        grid_points=simulate_grid_points,
    log:
        "logs/simulate/{run_id}.log",
    benchmark:
        "benchmarks/simulate/{run_id}.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/simulate.py"
