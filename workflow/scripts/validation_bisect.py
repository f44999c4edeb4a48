"""Snakemake adapter of rule ``validation_bisect``: locate the tumbling threshold λ_c by bisection.

Each step is one solver run at the midpoint of the current bracket [λ tank-treading, λ beyond];
``analysis.validation.tumbling_verdict`` decides on which side it lies, and the bracket halves
towards the boundary. Runs already finished (same run id, run file completed) are reused, so an
interrupted bisection resumes where it stopped. The record lists every step.
"""

import sys
from pathlib import Path

from adapter import read_json, setup_logging, write_json
from runtable import canonical_parameters, make_run_id
from validation_simulate import run_one

from analysis.runfile import RunFileError, open_run
from analysis.validation import tumbling_verdict


def run_step(base: dict, viscosity_ratio: float, runs_dir: Path, threads: int, log,
             decision_fraction: float = 0.5) -> dict:
    """Run (or reuse) one step and return its record: λ, run id, verdict and reason."""
    parameters = canonical_parameters({**base, "viscosity_ratio": viscosity_ratio})
    run_id = make_run_id(parameters)
    run_file = runs_dir / "runs" / f"{run_id}.nc"
    outcome_file = runs_dir / "outcomes" / f"{run_id}.json"
    if not outcome_file.exists():
        run_file.unlink(missing_ok=True)
        outcome = run_one(parameters, runs_dir / "configs" / f"{run_id}.yaml", run_file, threads,
                          sys.stderr)
        write_json(outcome_file, {**outcome, "run_id": run_id})
    outcome = read_json(outcome_file)
    try:
        with open_run(run_file) as run:
            verdict = tumbling_verdict(run, decision_fraction)
    except RunFileError as error:
        verdict = {"side": "failed", "reason": str(error), "provisional": True}
    log.info("lambda = %g: %s (%s)", viscosity_ratio, verdict["side"], verdict["reason"])
    return {"viscosity_ratio": viscosity_ratio, "run_id": run_id, "run_file": str(run_file),
            "wall_time_seconds": outcome.get("wall_time_seconds"), **verdict}


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    spec = dict(smk.params.bisection)
    runs_dir = Path(smk.params.runs_dir)
    low, high = spec["bracket"]
    steps = []
    if spec["check_bracket"]:
        for value, expected in ((low, "tank_treading"), (high, "beyond")):
            step = run_step(spec["parameters"], value, runs_dir, smk.threads, log,
                            spec["decision_fraction"])
            step["role"] = "bracket"
            step["expected"] = expected
            steps.append(step)
    for _ in range(spec["steps"]):
        middle = 0.5 * (low + high)
        step = run_step(spec["parameters"], middle, runs_dir, smk.threads, log,
                        spec["decision_fraction"])
        step["role"] = "bisection"
        steps.append(step)
        if step["side"] == "beyond":
            high = middle
        elif step["side"] == "tank_treading":
            low = middle
        else:
            log.warning("lambda = %g undecided: bisection stops", middle)
            break
    write_json(smk.output[0], {**spec, "name": smk.wildcards.name, "steps": steps,
                               "final_bracket": [low, high]})


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
