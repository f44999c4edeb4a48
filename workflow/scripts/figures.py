"""Snakemake adapter of rule ``figures``: ``results/sweep.nc`` -> ``results/figures/``."""

from pathlib import Path

from adapter import setup_logging


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    import matplotlib

    matplotlib.use("Agg")  # batch jobs have no display
    from analysis.phase_diagram import make_all_figures
    from analysis.sweep import open_sweep

    Path(smk.output[0]).mkdir(parents=True, exist_ok=True)
    with open_sweep(smk.input[0]) as sweep:
        sweep.load()
    figures = make_all_figures(sweep, smk.output[0])
    log.info("figures: %s", figures)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
