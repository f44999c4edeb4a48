"""Snakemake adapter of rule ``run_view``: one run file -> ``results/run_views/<run_id>.png``.

A run without a usable run file (the solver stopped before writing one, or the file is damaged)
still gets its figure: a line saying so, with the outcome record's reason.
"""

from pathlib import Path

from adapter import read_json, setup_logging


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    import matplotlib

    matplotlib.use("Agg")  # batch jobs have no display
    from analysis.run_view import draw_missing_run, draw_run_file, save_run_view
    from analysis.runfile import RunFileError

    run_id = smk.wildcards.run_id
    run_file = Path(smk.params.run_file)
    try:
        figure = draw_run_file(run_file)
    except RunFileError as error:
        reason = read_json(smk.input.outcome).get("reason") or str(error)
        log.warning("run %s: no figure of the run file: %s", run_id, reason)
        figure = draw_missing_run(run_id, reason)
    save_run_view(figure, smk.output[0])
    log.info("run %s: %s", run_id, smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
