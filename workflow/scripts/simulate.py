"""Snakemake adapter of rule ``simulate``: run ``vesicle run`` on one parameter set.

The solver runs in a child process (``vesicle_workflow.solver_process``) so that anything it does
(a non-zero exit, a crash, running out of memory, a timeout) becomes a recorded outcome instead of
a failed job: the job exits 0 whenever the outcome could be recorded, and a failed point stays in
the sweep (docs/workflow.md).
The solver's own run file, with status = failed and the last good state, is kept as it is; when
the solver left no run file, none is made up: ``summarize`` marks that point failed.
"""

import shlex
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
from vesicle_workflow.warmup import ensure_warm


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    run_id = smk.wildcards.run_id
    parameters = dict(smk.params.parameters)
    run_file = Path(smk.params.run_file)
    simulate = smk.config["simulate"]

    write_yaml(smk.output.config, parameters)
    # A run file from an earlier attempt would be mistaken for this attempt's result if the solver
    # now dies before writing one.
    run_file.parent.mkdir(parents=True, exist_ok=True)
    run_file.unlink(missing_ok=True)

    # Normally a no-op (rule warm_cache ran first); after a change of the solver, the first job
    # re-compiles the kernels once while the others wait for it.
    prefix = solver_command(simulate["command"])
    ensure_warm([*prefix, "warmup", "--threads", str(smk.threads)], sys.stderr)

    command = [
        *prefix,
        "run",
        "--config",
        str(smk.output.config),
        "--output",
        str(run_file),
        "--threads",
        str(smk.threads),
    ]
    log.info("run %s: %s", run_id, shlex.join(command))
    log.info(
        "run %s: N = %s per side, mem_mb = %s (the solver's estimate of the peak memory with the "
        "config's margin, or the sweep's resources.mem_mb)",
        run_id, smk.resources.grid_points, smk.resources.mem_mb,
    )
    timeout = simulate["timeout_minutes"]
    result = run_solver(command, sys.stderr, timeout * 60 if timeout else None)
    if was_interrupted(result):
        # Interrupted from outside: no outcome, so Snakemake re-runs the job, and the solver
        # resumes from its checkpoint (<run file>.checkpoint.nc).
        log.warning("run %s interrupted (checkpoint written); the next run resumes it", run_id)
        raise SystemExit(EXIT_INTERRUPTED)

    outcome = outcome_record(run_id, result, run_file, smk.threads, command)
    if outcome["solver_status"] == "failed":
        log.warning("run %s failed: %s", run_id, outcome["reason"])
    if not outcome["run_file_exists"]:
        log.warning("run %s left no run file; its point will be marked failed", run_id)
    log.info("run %s: %s in %.1f s", run_id, outcome["solver_status"], result["wall_time_seconds"])
    write_json(smk.output.outcome, outcome)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
