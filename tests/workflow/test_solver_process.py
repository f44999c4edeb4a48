"""The solver as a child process of a job: its result, the time limit and the outcome record."""

from __future__ import annotations

import io
import sys

from vesicle_workflow.solver_process import outcome_record, run_solver, was_interrupted


def python(code: str) -> list[str]:
    """A command that stands for ``vesicle run``."""
    return [sys.executable, "-c", code]


def test_a_failed_run_records_the_solvers_one_line_reason(tmp_path):
    log = io.StringIO()
    code = "import sys; print('step 1'); sys.exit('vesicle: error: end_time = -1: must be > 0')"
    result = run_solver(python(code), log, None)
    assert result["exit_code"] == 1 and not result["timed_out"] and not was_interrupted(result)
    assert result["reason"] == "end_time = -1: must be > 0"
    assert "step 1" in log.getvalue()  # the solver's output goes to the job's log
    outcome = outcome_record("eq-x", result, tmp_path / "run.nc", 2, python(code))
    assert outcome["run_id"] == "eq-x" and outcome["solver_status"] == "failed"
    assert outcome["run_file_exists"] is False and outcome["threads"] == 2


def test_a_completed_run_and_its_run_file(tmp_path):
    run_file = tmp_path / "run.nc"
    code = f"open({str(run_file)!r}, 'w').close()"
    result = run_solver(python(code), io.StringIO(), None)
    assert result["exit_code"] == 0 and result["reason"] is None
    outcome = outcome_record("eq-x", result, run_file, 1, python(code))
    assert outcome["solver_status"] == "completed" and outcome["run_file_exists"] is True


def test_the_time_limit_stops_the_solver_as_a_failure_not_an_interruption():
    result = run_solver(python("import time; time.sleep(30)"), io.StringIO(), 0.5)
    assert result["timed_out"] and result["wall_time_seconds"] < 20
    assert result["reason"] == "stopped at the time limit of 0.00833333 minutes"
    assert not was_interrupted(result)


def test_a_solver_that_cannot_start_is_a_failed_run(tmp_path):
    result = run_solver([str(tmp_path / "no-such-solver"), "run"], io.StringIO(), None)
    assert result["exit_code"] is None and not was_interrupted(result)
    assert result["reason"].startswith("cannot start the solver")
    assert outcome_record("eq-x", result, tmp_path / "r.nc", 1, ["x"])["solver_status"] == "failed"
