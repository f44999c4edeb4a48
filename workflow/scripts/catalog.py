"""Snakemake adapter of rule ``catalog``: equilibrium run files -> ``results/catalog/``.

Only run files that exist are catalogued: a run that left none has no shape to show (its point is
still in the sweep dataset, marked failed).
"""

from pathlib import Path

from adapter import setup_logging


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    from analysis.catalog import build_catalog

    run_files = [Path(p) for p in smk.params.run_files]
    present = [p for p in run_files if p.exists()]
    for missing in sorted(set(run_files) - set(present)):
        log.warning("no run file %s: left out of the catalog", missing)
    Path(smk.output[0]).mkdir(parents=True, exist_ok=True)
    build_catalog(present, smk.output[0])
    log.info("catalog of %d runs in %s", len(present), smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
