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

    run_id = smk.wildcards.run_id
    run_file = Path(smk.params.run_file)
    outcome = read_json(smk.input.outcome)
    summary = summarize_run(run_file, {**smk.params.parameters, "run_id": run_id})
    if not run_file.exists() and outcome.get("reason"):
        # The solver stopped before writing a run file (bad input, a seed that failed, killed):
        # its one-line reason is the only one there is, so it becomes the point's reason.
        reason = f"{outcome['reason']} (no run file written)"
        summary["regime_reason"][...] = reason
        summary.attrs["failure_reason"] = reason
    log.info(
        "run %s: status %s, regime %s (%s)",
        run_id,
        summary.attrs.get("status"),
        summary.attrs.get("regime"),
        summary["regime_reason"].item(),
    )
    write_summary(summary, smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
