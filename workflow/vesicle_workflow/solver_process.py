"""The solver as a child process of a workflow job: how it is started, run and recorded.

A job runs ``vesicle run`` in a child process so that anything the solver does (a non-zero exit, a
crash, running out of memory, a timeout) becomes a recorded outcome instead of a failed job
(docs/workflow.md). The ``simulate`` and ``validation_run`` adapters, the bisection and the
kernel-cache warm-up start the solver through :func:`solver_command`; the adapters write the
:func:`outcome_record` of each run.
"""

from __future__ import annotations

import collections
import platform
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

# EXIT_INTERRUPTED: the exit status of ``vesicle run`` after SIGTERM/SIGINT (a checkpoint was
# written and the same command resumes the run); the command line is free of Numba to import
from vesiclecore.cli import EXIT_INTERRUPTED

#: Seconds the solver gets to write its checkpoint after SIGTERM before it is killed.
GRACE_SECONDS = 60


def solver_command(configured: str | None) -> list[str]:
    """Return the command prefix that starts the solver CLI (config ``simulate.command``).

    The ``vesicle`` entry point installed next to the running interpreter comes first, so that a
    workflow started as ``venv/bin/snakemake`` uses that venv's solver without activating it.
    """
    if configured:
        return shlex.split(configured)
    beside = Path(sys.executable).parent / "vesicle"
    if beside.exists():
        return [str(beside)]
    on_path = shutil.which("vesicle")
    if on_path:
        return [on_path]
    return [sys.executable, "-m", "vesiclecore.cli"]


def run_solver(command: list[str], log_stream, timeout_seconds: float | None) -> dict:
    """Run the solver, copy its output into the log, return exit code, reason and wall time.

    ``timeout_seconds`` (None: no limit) stops the solver (SIGTERM, then SIGKILL after
    GRACE_SECONDS); the result then says ``timed_out``. SIGTERM and SIGINT sent to this process (a
    scheduler's time limit, Ctrl-C) are passed on to the solver, which checkpoints and exits with
    EXIT_INTERRUPTED (:func:`was_interrupted`); the caller then fails the job so that the next
    workflow run resumes the simulation instead of recording a failure.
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
            "timed_out": False,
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


def was_interrupted(result: dict[str, Any]) -> bool:
    """Return whether the solver was interrupted from outside (not by the time limit) and left a
    checkpoint: the job must then fail, so that the next workflow run resumes the simulation."""
    return result["exit_code"] == EXIT_INTERRUPTED and not result["timed_out"]


def outcome_record(
    run_id: str, result: dict[str, Any], run_file: Path, threads: int, command: list[str]
) -> dict[str, Any]:
    """Return the outcome record of one solver run (written as results/.../outcomes/<run_id>.json).

    ``result`` is :func:`run_solver`'s; the run is ``completed`` when the solver exited 0 and
    ``failed`` otherwise (its reason is the solver's one-line message). The record adds whether
    the solver left a run file at ``run_file`` (a failed run may keep its last good state there),
    the job's threads, the host and the command line.
    """
    return {
        "run_id": run_id,
        "solver_status": "completed" if result["exit_code"] == 0 else "failed",
        **result,
        "run_file": str(run_file),
        "run_file_exists": run_file.exists(),
        "threads": threads,
        "host": platform.node(),
        "command": shlex.join(command),
    }
