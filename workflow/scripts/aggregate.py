"""Snakemake adapter of rule ``aggregate``: per-run summaries -> ``results/sweep.nc``."""

from adapter import setup_logging


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    from importlib.metadata import version

    from analysis.sweep import combine_summaries, write_sweep

    sweep = combine_summaries(list(smk.input))
    log.info("sweep dataset: %d runs", sweep.sizes["run"])
    # provenance: the Snakemake that ran the sweep and the hash of its configuration
    write_sweep(sweep, smk.output[0], snakemake_version=version("snakemake"), config=smk.config)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
