# Sweep-level products: the sweep dataset, the equilibrium shape catalog and the figures.


rule aggregate:
    """Combine the per-run summaries into results/sweep.nc (one entry per run along `run`)."""
    input:
        expand(SUMMARY, run_id=SWEEP_RUNS),
    output:
        report("results/sweep.nc", caption="../report/sweep.rst", category="Data"),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    log:
        "logs/aggregate.log",
    benchmark:
        "benchmarks/aggregate.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/aggregate.py"


rule catalog:
    """Build the equilibrium shape catalog from the runs with capillary_number = 0."""
    input:
        outcomes=expand(OUTCOME, run_id=CATALOG_RUNS),
    output:
        report(
            directory("results/catalog"),
            patterns=["{name}.png", "{name}.csv"],
            caption="../report/catalog.rst",
            category="Equilibrium shapes",
        ),
    params:
        run_files=expand(RUN_FILE, run_id=CATALOG_RUNS),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    log:
        "logs/catalog.log",
    benchmark:
        "benchmarks/catalog.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/catalog.py"


rule catalog_so_far:
    """The shape catalog of the equilibrium runs that have finished (results/catalog_so_far/: the
    files of rule `catalog`, plus not_run.csv listing the config's runs still missing); it runs
    again whenever the set of finished runs has changed (input trigger). Not part of `all`: for a
    catalog too long to finish in one go (config/catalog.yaml), and for the validation report
    that reads it (config/validation_equilibrium.yaml)."""
    input:
        lambda wildcards: expand(OUTCOME, run_id=finished_catalog_runs()),
    output:
        directory("results/catalog_so_far"),
    params:
        run_files=lambda wildcards: expand(RUN_FILE, run_id=finished_catalog_runs()),
        not_run=lambda wildcards: [
            {"run_id": run_id,
             "branch": str(RUNS.loc[run_id, "parameters"].get("initial_shape", "prolate")),
             "reduced_volume": float(RUNS.loc[run_id, "reduced_volume"]),
             "interface_width": float(RUNS.loc[run_id, "interface_width"])}
            for run_id in sorted(set(CATALOG_RUNS) - set(finished_catalog_runs()))],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    log:
        "logs/catalog_so_far.log",
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/catalog.py"


rule config_record:
    """Write the configuration this sweep ran with (the config files merged and validated, with
    the schema's defaults) to results/config.yaml, for the report; re-written whenever it changes
    (params trigger). A local job: on a cluster it is written where Snakemake runs, not submitted."""
    localrule: True
    output:
        report("results/config.yaml", caption="../report/config.rst", category="Data"),
    params:
        config=config,
        configfiles=[str(path) for path in workflow.configfiles],
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    log:
        "logs/config_record.log",
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/config_record.py"


rule figures:
    """Draw the phase diagrams and parameter-dependence figures of the sweep dataset."""
    input:
        "results/sweep.nc",
    output:
        report(
            directory("results/figures"),
            patterns=["{name}.png"],
            caption="../report/figures.rst",
            category="Phase diagrams",
        ),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    log:
        "logs/figures.log",
    benchmark:
        "benchmarks/figures.tsv"
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/figures.py"


rule phase_diagram_report:
    """Write docs/phase_diagram.md (or reports.phase_diagram; the regime map λ × C_κ and the table of runs) from the shear
    runs whose summaries exist, listing the others as not yet run; it runs again whenever the set
    of finished runs has changed (input trigger). Not part of `all`: ask for it by name."""
    input:
        lambda wildcards: [path for path in shear_summaries() if os.path.exists(path)],
    output:
        report=config["reports"]["phase_diagram"] + ".md",
        figures=directory(config["reports"]["phase_diagram"]),
    params:
        summaries=shear_summaries(),
        configfiles=[str(path) for path in workflow.configfiles],
        parameters=config.get("parameters", {}),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    log:
        "logs/phase_diagram_report.log",
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/phase_diagram_report.py"


rule threshold_report:
    """Write docs/threshold.md (or reports.threshold; λ_c per interface width from the settled tank-treading angles, its
    limit ε → 0, one figure per C_κ) from the shear runs whose summaries exist, listing the others
    as not yet run; it runs again whenever the set of finished runs has changed (input trigger).
    Not part of `all`: ask for it by name (config/threshold.yaml)."""
    input:
        lambda wildcards: [path for path in shear_summaries() if os.path.exists(path)],
    output:
        report=config["reports"]["threshold"] + ".md",
        figures=directory(config["reports"]["threshold"]),
    params:
        summaries=shear_summaries(),
        configfiles=[str(path) for path in workflow.configfiles],
        parameters=config.get("parameters", {}),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    log:
        "logs/threshold_report.log",
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/threshold_report.py"


rule tension_report:
    """Write docs/tension_extension.md (or reports.tension): whether the membrane's tension holds
    in each shear run (area drift per unit strain, the stretch on φ = 0, τ_meas;
    analysis.tension_hold), from the runs whose summaries exist, listing the others as not yet
    run. Not part of `all`: ask for it by name (config/tension_extension.yaml)."""
    input:
        lambda wildcards: finished_shear_summaries(),
    output:
        report=config["reports"]["tension"] + ".md",
    params:
        run_files=shear_run_files(),
        configfiles=[str(path) for path in workflow.configfiles],
        parameters=config.get("parameters", {}),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    log:
        "logs/tension_report.log",
    conda:
        "../envs/vesicle.yaml"
    script:
        "../scripts/tension_report.py"
