"""Snakemake adapter of rule ``summarize``: one run file -> one sweep-dataset point.

``analysis.summary.summarize_run`` is given the run's parameters so that it can place a missing or
unreadable run file at its coordinates with status = failed; the outcome record of the simulation
says why a run file is missing, and that reason is kept with the point.
"""

from pathlib import Path

from adapter import read_json, setup_logging


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    from analysis.summary import summarize_run, write_summary

    run_file = Path(smk.params.run_file)
    outcome = read_json(smk.input.outcome)
    summary = summarize_run(run_file, dict(smk.params.parameters))
    if not run_file.exists() and outcome.get("reason"):
        # The solver died before writing anything: its last words are the only reason there is.
        summary.attrs["failure_reason"] = outcome["reason"]
    log.info(
        "run %s: status %s%s",
        smk.wildcards.run_id,
        summary.attrs.get("status", "?"),
        f" ({summary.attrs['failure_reason']})" if summary.attrs.get("failure_reason") else "",
    )
    write_summary(summary, smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
