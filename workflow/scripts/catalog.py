"""Snakemake adapter of rules ``catalog`` and ``catalog_so_far``: equilibrium run files ->
``results/catalog/`` (``results/catalog_so_far/`` with ``not_run.csv``, the runs still missing).

Every run with capillary_number = 0 is passed on, also those that failed or left no run file:
``analysis.catalog.build_catalog`` lists an unreadable run as failed, so the catalog shows it.
"""

from pathlib import Path

import pandas as pd
from adapter import setup_logging


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    from analysis.catalog import build_catalog

    run_files = [Path(p) for p in smk.params.run_files]
    for missing in (p for p in run_files if not p.exists()):
        log.warning("no run file %s: listed as failed in the catalog", missing)
    catalog = build_catalog(run_files, smk.output[0])
    not_run = smk.params.get("not_run")
    if not_run is not None:
        from analysis.catalog import NOT_RUN_COLUMNS, NOT_RUN_FILE
        from analysis.files import write_csv

        write_csv(pd.DataFrame(not_run, columns=list(NOT_RUN_COLUMNS)),
                  Path(smk.output[0]) / NOT_RUN_FILE)
        log.info("%d runs of the config not run yet", len(not_run))
    log.info("catalog of %d runs in %s", catalog.sizes.get("run", 0), smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
