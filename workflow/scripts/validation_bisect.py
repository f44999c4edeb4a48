"""Snakemake adapter of rule ``validation_bisect``: locate the tumbling threshold λ_c by bisection.

Each step is one solver run at the midpoint of the current bracket [λ tank-treading, λ beyond];
``analysis.validation.tumbling_verdict`` decides on which side it lies, and the bracket halves
towards the boundary (:func:`search_threshold`; with ``check_bracket`` the ends are simulated first
and a bracket that misses the threshold is widened up to ``max_expansions`` times). Runs already
finished (same run id, run file completed) are reused, so an
interrupted bisection resumes where it stopped. A step another process is computing at that moment
(it holds the run file's lock, ``vesiclecore.io.run_file_lock``) is waited for and then reused if
its run file carries the step's parameters. The record lists every step.
"""

import sys
from pathlib import Path

from adapter import read_json, setup_logging, write_json
from validation_simulate import run_one

from analysis.runfile import RunFileError, open_run
from analysis.validation import tumbling_verdict
from vesicle_workflow.runids import canonical_parameters, make_run_id
from vesiclecore.io import mismatched_parameters, wait_for_run_file


def finished_run(run_file: Path, parameters: dict) -> dict | None:
    """The attributes of ``run_file`` if it is a finished run (completed or failed) of these
    parameters, else None."""
    try:
        with open_run(run_file) as run:
            attributes = dict(run.attrs)
    except (RunFileError, OSError):
        return None
    if attributes.get("status") not in ("completed", "failed"):
        return None
    return None if mismatched_parameters(attributes, parameters) else attributes


def run_step(base: dict, viscosity_ratio: float, runs_dir: Path, threads: int, log,
             decision_fraction: float = 0.5) -> dict:
    """Run (or reuse) one step and return its record: λ, run id, verdict and reason."""
    parameters = canonical_parameters({**base, "viscosity_ratio": viscosity_ratio})
    run_id = make_run_id(parameters)
    run_file = runs_dir / "runs" / f"{run_id}.nc"
    outcome_file = runs_dir / "outcomes" / f"{run_id}.json"
    if wait_for_run_file(run_file):
        log.info("lambda = %g: waited for another process computing %s", viscosity_ratio, run_id)
    if not outcome_file.exists():
        finished = finished_run(run_file, parameters)
        if finished is not None:
            log.info("lambda = %g: reusing the finished run file %s", viscosity_ratio, run_file)
            wall = finished.get("wall_time_seconds")
            write_json(outcome_file, {"solver_status": "reused", "run_id": run_id,
                                      "run_file": str(run_file), "run_file_exists": True,
                                      "wall_time_seconds": None if wall is None else float(wall)})
        else:
            run_file.unlink(missing_ok=True)
            outcome = run_one(run_id, parameters, runs_dir / "configs" / f"{run_id}.yaml",
                              run_file, threads, sys.stderr)
            write_json(outcome_file, outcome)
    outcome = read_json(outcome_file)
    try:
        with open_run(run_file) as run:
            verdict = tumbling_verdict(run, decision_fraction)
    except RunFileError as error:
        verdict = {"side": "failed", "reason": str(error), "provisional": True}
    log.info("lambda = %g: %s (%s)", viscosity_ratio, verdict["side"], verdict["reason"])
    return {"viscosity_ratio": viscosity_ratio, "run_id": run_id, "run_file": str(run_file),
            "wall_time_seconds": outcome.get("wall_time_seconds"), **verdict}


def search_threshold(low: float, high: float, steps: int, decide, check_bracket: bool = False,
                     max_expansions: int = 0, expansion_factor: float = 2.0, log=None):
    """Bracket and bisect the threshold of ``decide`` (λ → step record with a ``side``).

    With ``check_bracket`` the two ends are decided first; an end on the wrong side moves the
    bracket outwards (the high end × ``expansion_factor``, or the low end ÷ it, the old end
    becoming the other one) up to ``max_expansions`` times. Then ``steps`` bisection steps halve
    [low, high] towards the boundary; an undecided step (failed run, no verdict) stops the search.
    Returns (steps taken, final bracket, whether the bracket is known to hold the threshold).
    """
    records = []

    def step(value, role, expected=None):
        record = {**decide(value), "role": role}
        if expected is not None:
            record["expected"] = expected
        records.append(record)
        return record["side"]

    bracketed = not check_bracket
    if check_bracket:
        low_side = step(low, "bracket", "tank_treading")
        high_side = step(high, "bracket", "beyond")
        expansions = 0
        while expansions < max_expansions and (high_side == "tank_treading"
                                                or low_side == "beyond"):
            expansions += 1
            if high_side == "tank_treading":
                low, high = high, high * expansion_factor
                low_side, high_side = "tank_treading", step(high, "expansion", "beyond")
            else:
                low, high = low / expansion_factor, low
                high_side, low_side = "beyond", step(low, "expansion", "tank_treading")
        bracketed = low_side == "tank_treading" and high_side == "beyond"
        if not bracketed:
            if log is not None:
                log.warning("bracket [%g, %g] does not hold the threshold: no bisection", low, high)
            return records, [low, high], False
    for _ in range(steps):
        middle = 0.5 * (low + high)
        side = step(middle, "bisection")
        if side == "beyond":
            high = middle
        elif side == "tank_treading":
            low = middle
        else:
            if log is not None:
                log.warning("lambda = %g undecided: bisection stops", middle)
            break
    return records, [low, high], bracketed


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    spec = dict(smk.params.bisection)
    runs_dir = Path(smk.params.runs_dir)
    low, high = spec["bracket"]

    def decide(value):
        return run_step(spec["parameters"], value, runs_dir, smk.threads, log,
                        spec["decision_fraction"])

    steps, final_bracket, bracketed = search_threshold(
        low, high, spec["steps"], decide, check_bracket=spec["check_bracket"],
        max_expansions=spec.get("max_expansions", 0),
        expansion_factor=spec.get("expansion_factor", 2.0), log=log)
    write_json(smk.output[0], {**spec, "name": smk.wildcards.name, "steps": steps,
                               "final_bracket": final_bracket, "bracketed": bracketed})


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
