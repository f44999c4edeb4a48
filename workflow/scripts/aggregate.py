"""Snakemake adapter of rule ``aggregate``: per-run summaries -> ``results/sweep.nc``."""

from adapter import setup_logging


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    from analysis.sweep import combine_summaries, write_sweep

    sweep = combine_summaries(list(smk.input))
    log.info("sweep dataset: %s", dict(sweep.sizes))
    write_sweep(sweep, smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
