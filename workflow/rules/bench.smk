# `snakemake bench`: the solver's performance report (vesicle bench --json) as a workflow target,
# so that the figures of docs/performance.md can be reproduced where the sweeps run (e.g. on a
# cluster node through the same profile). Not part of the default target.


rule bench:
    """Run `vesicle bench` on all grid sizes and keep its JSON report."""
    output:
        "results/bench.json",
    log:
        "logs/bench/bench.log",
    threads: 2
    resources:
        mem_mb=3000,
        runtime=60,
    params:
        # the interpreter running Snakemake has the project installed (no PATH assumption)
        python=sys.executable,
    conda:
        "../envs/vesicle.yaml"
    shell:
        "{params.python} -m vesiclecore.cli bench --json --threads {threads} > {output} 2> {log}"
