"""Snakemake adapter of rule ``catalog``: equilibrium run files -> ``results/catalog/``.

Every run with capillary_number = 0 is passed on, also those that failed or left no run file:
``analysis.catalog.build_catalog`` lists an unreadable run as failed, so the catalog shows it.
"""

from pathlib import Path

from adapter import setup_logging


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    from analysis.catalog import build_catalog

    run_files = [Path(p) for p in smk.params.run_files]
    for missing in (p for p in run_files if not p.exists()):
        log.warning("no run file %s: listed as failed in the catalog", missing)
    catalog = build_catalog(run_files, smk.output[0])
    log.info("catalog of %d runs in %s", catalog.sizes.get("run", 0), smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
