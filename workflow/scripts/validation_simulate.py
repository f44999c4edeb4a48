"""Snakemake adapter of rule ``validation_run``: one validation run through ``vesicle run``.

The same contract as the sweep's ``simulate`` adapter (the same solver runner and outcome record,
``vesicle_workflow.solver_process``): the solver input and an outcome record are always written, a
failed run keeps its run file (status failed), and an interruption from outside leaves a
checkpoint and fails the job so that it resumes.
"""

import sys
from pathlib import Path

from adapter import setup_logging, write_json, write_yaml

from vesicle_workflow.solver_process import (
    EXIT_INTERRUPTED,
    outcome_record,
    run_solver,
    solver_command,
    was_interrupted,
)


def run_one(run_id: str, parameters: dict, config_path: Path, run_file: Path, threads: int,
            log_stream) -> dict:
    """Write the solver input, run the solver and return the outcome record (a dict)."""
    write_yaml(config_path, parameters)
    run_file.parent.mkdir(parents=True, exist_ok=True)
    command = [*solver_command(None), "run", "--config", str(config_path),
               "--output", str(run_file), "--threads", str(threads)]
    result = run_solver(command, log_stream, None)
    if was_interrupted(result):
        raise SystemExit(EXIT_INTERRUPTED)
    return outcome_record(run_id, result, run_file, threads, command)


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    run_id = smk.wildcards.run_id
    run_file = Path(smk.params.run_file)
    run_file.unlink(missing_ok=True)
    log.info("validation run %s", run_id)
    outcome = run_one(run_id, dict(smk.params.parameters), Path(smk.output.config), run_file,
                      smk.threads, sys.stderr)
    log.info("run %s: %s in %.1f s", run_id, outcome["solver_status"], outcome["wall_time_seconds"])
    write_json(smk.output.outcome, outcome)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
