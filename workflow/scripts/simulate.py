"""Snakemake adapter of rule ``simulate``: run ``vesicle run`` on one parameter set.

The solver runs in a child process so that anything it does (a non-zero exit, a crash, running
out of memory, a timeout) becomes a recorded outcome instead of a failed job: the job exits 0
whenever the outcome could be recorded, and a failed point stays in the sweep (docs/workflow.md).
The solver's own run file, with status = failed and the last good state, is kept as it is; when
the solver left no run file, none is made up: ``summarize`` marks that point failed.
"""

import collections
import platform
import shlex
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from adapter import setup_logging, solver_command, write_json, write_yaml
from warmup import ensure_warm

#: Exit status of ``vesicle run`` after SIGTERM/SIGINT: a checkpoint was written and the same
#: command resumes the run (vesiclecore/cli.py).
EXIT_INTERRUPTED = 3
#: Seconds the solver gets to write its checkpoint after SIGTERM before it is killed.
GRACE_SECONDS = 60


def run_solver(command: list[str], log_stream, timeout_seconds: float | None) -> dict:
    """Run the solver, copy its output into the log, return exit code, reason and wall time.

    SIGTERM and SIGINT sent to this adapter (a scheduler's time limit, Ctrl-C) are passed on to
    the solver, which checkpoints and exits with EXIT_INTERRUPTED; the caller then fails the job
    so that the next workflow run resumes the simulation instead of recording a failure.
    """
    start = time.monotonic()
    last_lines: collections.deque[str] = collections.deque(maxlen=20)
    timed_out = threading.Event()
    try:
        process = subprocess.Popen(
            command,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            bufsize=1,
        )
    except OSError as error:
        return {
            "exit_code": None,
            "reason": f"cannot start the solver {command[0]!r}: {error}",
            "wall_time_seconds": 0.0,
        }

    def forward(signum, _frame) -> None:
        if process.poll() is None:
            process.send_signal(signum)

    previous = {sig: signal.signal(sig, forward) for sig in (signal.SIGTERM, signal.SIGINT)}

    def stop() -> None:
        # Ask for a checkpoint first (the run can be resumed later), then insist.
        timed_out.set()
        process.terminate()
        try:
            process.wait(GRACE_SECONDS)
        except subprocess.TimeoutExpired:
            process.kill()

    timer = threading.Timer(timeout_seconds, stop) if timeout_seconds else None
    if timer:
        timer.daemon = True
        timer.start()
    try:
        for line in process.stdout:
            log_stream.write(line)
            if line.strip():
                last_lines.append(line.strip())
        code = process.wait()
    finally:
        if timer:
            timer.cancel()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    wall = time.monotonic() - start

    if timed_out.is_set():
        reason = f"stopped at the time limit of {timeout_seconds / 60:g} minutes"
    elif code < 0:
        name = signal.Signals(-code).name if -code in signal.valid_signals() else str(-code)
        hint = " (out of memory?)" if -code == signal.SIGKILL else ""
        reason = f"solver killed by signal {name}{hint}"
    elif code != 0:
        # The CLI contract: a one-line reason, last on stderr ("vesicle: error: <reason>").
        reason = last_lines[-1] if last_lines else f"solver exited with code {code}"
        reason = reason.removeprefix("vesicle: error: ")
    else:
        reason = None
    return {
        "exit_code": code,
        "reason": reason,
        "timed_out": timed_out.is_set(),
        "wall_time_seconds": round(wall, 3),
    }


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
    ensure_warm([*prefix, "warmup"], sys.stderr)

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
    if result["exit_code"] == EXIT_INTERRUPTED and not result["timed_out"]:
        # Interrupted from outside: no outcome, so Snakemake re-runs the job, and the solver
        # resumes from its checkpoint (<run file>.checkpoint.nc).
        log.warning("run %s interrupted (checkpoint written); the next run resumes it", run_id)
        raise SystemExit(EXIT_INTERRUPTED)

    outcome = {
        "run_id": run_id,
        "solver_status": "completed" if result["exit_code"] == 0 else "failed",
        **result,
        "run_file": str(run_file),
        "run_file_exists": run_file.exists(),
        "threads": smk.threads,
        "host": platform.node(),
        "command": shlex.join(command),
    }
    if outcome["solver_status"] == "failed":
        log.warning("run %s failed: %s", run_id, outcome["reason"])
    if not outcome["run_file_exists"]:
        log.warning("run %s left no run file; its point will be marked failed", run_id)
    log.info("run %s: %s in %.1f s", run_id, outcome["solver_status"], result["wall_time_seconds"])
    write_json(smk.output.outcome, outcome)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
