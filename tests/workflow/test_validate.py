"""The validation target: plan of the validation configs, dry runs, config errors, lint."""

from __future__ import annotations

import copy
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import REPO, planned_jobs, snakemake

from analysis.catalog import CATALOG_TABLE
from vesicle_workflow import validation_plan

QUICK = REPO / "config" / "validation_quick.yaml"
FULL = REPO / "config" / "validation.yaml"
SWEEP = REPO / "config" / "config.yaml"


def load(path: Path) -> dict:
    return yaml.safe_load(path.read_text())


def uses(plan: dict, case: str, role: str = "main") -> list[str]:
    return [i for i, e in plan["runs"].items() if [case, role] in e["uses"]]


def test_quick_plan_has_every_case():
    plan = validation_plan.build_plan(load(QUICK))
    assert len(uses(plan, "sphere")) == 3
    assert len(uses(plan, "equilibrium")) == 6            # 3 τ × 2 widths, prolate
    assert len(uses(plan, "equilibrium", "branch_scan")) == 2
    assert len(uses(plan, "tank_treading")) == 6            # 3 τ × 2 widths
    assert len(uses(plan, "tank_treading", "box_scan")) == 1
    assert len(uses(plan, "tank_treading", "capillary_scan")) == 1
    assert len(uses(plan, "inextensibility")) == 2
    assert len(plan["runs"]) == 21
    (bisection,) = plan["bisections"].values()
    assert bisection["bracket"] == [2.0, 8.0] and bisection["steps"] == 2
    assert "viscosity_ratio" not in bisection["parameters"]
    widths = {plan["runs"][i]["parameters"]["interface_width"] for i in plan["runs"]}
    assert widths == {0.3, 0.25, 0.2}
    for run_id in uses(plan, "equilibrium", "branch_scan"):
        assert plan["runs"][run_id]["parameters"]["initial_shape"] == "oblate"
    for run_id in uses(plan, "tank_treading", "capillary_scan"):
        p = plan["runs"][run_id]["parameters"]
        assert p["capillary_number"] == 1.0 and p["end_time"] == 1.5


def test_full_plan_covers_the_issue():
    plan = validation_plan.build_plan(load(FULL))
    # the equilibrium case reads the complete shape catalog and plans no runs of its own
    assert load(FULL)["cases"]["equilibrium"]["catalog"] == "results/catalog"
    assert not uses(plan, "equilibrium") and not uses(plan, "equilibrium", "branch_scan")
    assert validation_plan.catalog_files(load(FULL)) == [f"results/catalog/{CATALOG_TABLE}"]
    tt = [plan["runs"][i]["parameters"] for i in uses(plan, "tank_treading")]
    assert {p["reduced_volume"] for p in tt} == {0.95, 0.9, 0.85, 0.8}
    assert {p["capillary_number"] for p in tt} == {0.5}
    assert {p["box_length"] for p in tt} == {7.5}
    # sphere, tank-treading, box scan, C_κ scan, inextensibility, bracket ends
    assert len(plan["runs"]) == 3 + 12 + 3 + 3 + 3 + 4
    bisections = list(plan["bisections"].values())
    assert sorted(b["parameters"]["interface_width"] for b in bisections) == [0.15, 0.2]
    assert all(b["check_bracket"] and b["steps"] == 4 and b["max_expansions"] == 2
               for b in bisections)
    brackets = {b["parameters"]["interface_width"]: b["bracket"] for b in bisections}
    assert brackets == {0.2: [12.0, 22.0], 0.15: [9.0, 16.0]}
    assert len(uses(plan, "tumbling", "bracket")) == 4


def test_shared_runs_are_planned_once():
    config = load(QUICK)
    config["cases"]["inextensibility"] = copy.deepcopy(config["cases"]["tank_treading"])
    for key in ("box_scan", "capillary_scan"):
        config["cases"]["inextensibility"].pop(key)
    plan = validation_plan.build_plan(config)
    shared = uses(plan, "inextensibility")
    assert len(shared) == 6 and set(shared) == set(uses(plan, "tank_treading"))
    assert all(len(plan["runs"][i]["uses"]) == 2 for i in shared)


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda c: c.update(extra=1), "unknown top-level keys ['extra']"),
        (lambda c: c["cases"].update(spheres={}), "cases.spheres: unknown case"),
        (lambda c: c["cases"]["sphere"].update(end_tme=1), "cases.sphere: unknown keys"),
        (lambda c: c["cases"]["tumbling"].update(bracket=[5, 2]), "cases.tumbling.bracket"),
        (lambda c: c["cases"]["tumbling"].update(steps=0), "cases.tumbling.steps"),
        (lambda c: c["cases"]["sphere"].update(interface_width="wide"),
         "cases.sphere.interface_width"),
        (lambda c: c.pop("report"), "report: a non-empty string"),
    ],
)
def test_config_errors_name_the_key(edit, message):
    config = load(QUICK)
    edit(config)
    with pytest.raises(validation_plan.ValidationConfigError, match=None) as info:
        validation_plan.build_plan(config)
    assert message in str(info.value)


def _env(config: Path | None) -> dict:
    env = dict(os.environ)
    env.pop("VESICLE_VALIDATION_CONFIG", None)
    if config is not None:
        env["VESICLE_VALIDATION_CONFIG"] = str(config)
    return env


def test_dry_run_of_the_quick_validation(workdir):
    done = snakemake(workdir, "-n", "validate", configfile=SWEEP, env=_env(QUICK))
    assert done.returncode == 0, done.stdout + done.stderr
    assert planned_jobs(done.stdout) == {
        "warm_cache": 1, "validation_run": 21, "validation_bisect": 1,
        "validation_report": 1, "validate": 1,
    }
    assert "results/validation/quick/outcomes/" in done.stdout
    assert not (workdir / "results").exists()


def test_dry_run_of_the_full_validation(workdir):
    catalog = workdir / "results" / "catalog" / "catalog.csv"
    catalog.parent.mkdir(parents=True)
    catalog.write_text("run_id\n")  # the report reads it; the dry run only needs it to exist
    done = snakemake(workdir, "-n", "validate", configfile=SWEEP, env=_env(None))
    assert done.returncode == 0, done.stdout + done.stderr
    jobs = planned_jobs(done.stdout)
    assert jobs["validation_run"] == 28 and jobs["validation_bisect"] == 2
    assert "results/validation/full/outcomes/" in done.stdout


def test_the_full_validation_needs_the_shape_catalog_first(workdir):
    done = snakemake(workdir, "-n", "validate", configfile=SWEEP, env=_env(None))
    assert done.returncode != 0
    assert "results/catalog/catalog.csv" in done.stdout + done.stderr


def test_the_equilibrium_validation_reads_the_catalog_and_runs_nothing():
    config = load(REPO / "config" / "validation_equilibrium.yaml")
    plan = validation_plan.build_plan(config)
    assert plan == {"runs": {}, "bisections": {}}
    assert validation_plan.catalog_files(config) == ["results/catalog_so_far/catalog.csv"]


@pytest.mark.parametrize(
    "case, edit, message",
    [
        ("tumbling", {"catalog": "results/catalog"}, "only the equilibrium case"),
        ("equilibrium", {"catalog": "results/catalog", "interface_width": [0.1, 0.05]},
         "runs nothing"),
        ("equilibrium", {"catalog": "results/catalog", "branch_scan": {"initial_shape": "oblate"}},
         "runs nothing"),
        ("equilibrium", {"catalog": ""}, "must be the catalog's directory"),
        ("equilibrium", {"catalog": "results/catalog", "tolerance": 2}, "tolerance: 2"),
    ],
)
def test_a_case_that_reads_the_catalog_is_checked(case, edit, message):
    config = load(QUICK)
    if case == "equilibrium":
        config["cases"]["equilibrium"] = dict(edit)
    else:
        config["cases"][case].update(edit)
    with pytest.raises(validation_plan.ValidationConfigError) as info:
        validation_plan.build_plan(config)
    assert message in str(info.value)


def test_validation_is_not_the_default_target(workdir):
    done = snakemake(workdir, "-n", configfile=SWEEP, env=_env(QUICK))
    assert done.returncode == 0, done.stdout + done.stderr
    assert not {"validation_run", "validation_bisect", "validate"} & set(planned_jobs(done.stdout))


def test_bad_validation_config_stops_before_planning(workdir, tmp_path):
    config = load(QUICK)
    config["cases"]["tumbling"]["bracket"] = [9.0, 2.0]
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(config))
    done = snakemake(workdir, "-n", "validate", configfile=SWEEP, env=_env(bad))
    assert done.returncode != 0
    assert "cases.tumbling.bracket" in done.stdout + done.stderr


def test_ruff_is_clean_on_the_validation_code():
    ruff = Path(sys.executable).with_name("ruff")
    paths = ["analysis/validation", "tests/analysis/test_validation_report.py",
             "tests/workflow/test_validate.py",
             *sorted(str(p.relative_to(REPO))
                     for p in (REPO / "workflow" / "scripts").glob("validation_*.py"))]
    done = subprocess.run([str(ruff), "check", *paths], cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout


def threshold_decider(threshold: float, failing=()):
    """A stand-in for a run: tank-treading below ``threshold``, beyond it above; λ in
    ``failing`` gives a failed run."""
    calls = []

    def decide(value):
        calls.append(value)
        if any(abs(value - f) < 1e-12 for f in failing):
            return {"viscosity_ratio": value, "side": "failed"}
        side = "tank_treading" if value < threshold else "beyond"
        return {"viscosity_ratio": value, "side": side}

    return decide, calls


def test_search_widens_a_bracket_that_misses_the_threshold_then_bisects():
    from validation_bisect import search_threshold

    decide, calls = threshold_decider(13.8)
    steps, bracket, bracketed = search_threshold(5.5, 9.0, 3, decide, check_bracket=True,
                                                 max_expansions=2)
    assert bracketed
    assert calls == [5.5, 9.0, 18.0, 13.5, 15.75, 14.625]
    assert [s["role"] for s in steps] == ["bracket", "bracket", "expansion"] + ["bisection"] * 3
    assert bracket == [13.5, 14.625] and bracket[0] < 13.8 < bracket[1]
    # without expansions the search refuses to bisect a bracket that misses the threshold
    decide, calls = threshold_decider(13.8)
    steps, bracket, bracketed = search_threshold(5.5, 9.0, 3, decide, check_bracket=True)
    assert not bracketed and calls == [5.5, 9.0] and bracket == [5.5, 9.0]
    # a low end beyond the threshold moves the bracket down
    decide, calls = threshold_decider(1.2)
    _, bracket, bracketed = search_threshold(2.0, 9.0, 1, decide, check_bracket=True,
                                             max_expansions=1)
    assert bracketed and calls == [2.0, 9.0, 1.0, 1.5] and bracket == [1.0, 1.5]


def test_search_stops_at_an_undecided_step():
    from validation_bisect import search_threshold

    decide, calls = threshold_decider(4.0, failing=(5.5,))
    steps, bracket, bracketed = search_threshold(2.0, 9.0, 4, decide)
    assert calls == [5.5] and bracket == [2.0, 9.0] and steps[-1]["side"] == "failed"


@pytest.mark.parametrize("change, key", [
    ({"max_expansions": 2, "check_bracket": False}, "cases.tumbling.max_expansions"),
    ({"max_expansions": -1, "check_bracket": True}, "cases.tumbling.max_expansions"),
    ({"expansion_factor": 1.0, "check_bracket": True}, "cases.tumbling.expansion_factor"),
])
def test_bracket_widening_settings_are_checked(change, key):
    config = load(QUICK)
    config["cases"]["tumbling"].update(change)
    with pytest.raises(validation_plan.ValidationConfigError, match=key):
        validation_plan.build_plan(config)


def two_width_search() -> dict:
    """The quick config with the threshold searched at two widths, the finer one overridden."""
    config = load(QUICK)
    tumbling = config["cases"]["tumbling"]
    tumbling.update(interface_width=[0.25, 0.2], check_bracket=True)
    tumbling["width_overrides"] = {0.2: {"bracket": [3.0, 6.0], "steps": 1,
                                         "parameters": {"end_time": 0.75, "box_length": 6.0}}}
    return config


def test_width_overrides_set_the_search_of_one_width():
    from vesicle_workflow.runids import canonical_parameters, make_run_id

    config = two_width_search()
    plan = validation_plan.build_plan(config)
    coarse = plan["bisections"]["tau0.9-Ck2-eps0.25"]
    fine = plan["bisections"]["tau0.9-Ck2-eps0.2"]
    assert coarse["bracket"] == [2.0, 8.0] and coarse["steps"] == 2
    assert fine["bracket"] == [3.0, 6.0] and fine["steps"] == 1
    assert fine["parameters"]["end_time"] == 0.75 and fine["parameters"]["box_length"] == 6.0
    # the other parameters of the case stay, and the coarse search is untouched
    shared = config["cases"]["tumbling"]["parameters"]
    assert all(fine["parameters"][k] == v for k, v in shared.items() if k != "end_time")
    assert coarse["parameters"]["end_time"] == shared["end_time"]
    assert "box_length" not in coarse["parameters"]
    # the simulated ends are runs of the plan, with the run ids the bisection computes for them
    ends = uses(plan, "tumbling", "bracket")
    assert sorted(ends) == sorted(coarse["bracket_runs"] + fine["bracket_runs"])
    for spec in (coarse, fine):
        for run_id, value in zip(spec["bracket_runs"], spec["bracket"], strict=True):
            expected = canonical_parameters({**spec["parameters"], "viscosity_ratio": value})
            assert make_run_id(expected) == run_id
            assert plan["runs"][run_id]["parameters"] == expected


@pytest.mark.parametrize("override, key", [
    ({0.15: {"steps": 1}}, "cases.tumbling.width_overrides.0.15: not one of"),
    ({0.2: {"stepz": 1}}, "cases.tumbling.width_overrides.0.2: unknown keys ['stepz']"),
    ({0.2: {"bracket": [6.0, 3.0]}}, "cases.tumbling.width_overrides.0.2.bracket"),
    ({0.2: {"max_expansions": 1, "check_bracket": False}},
     "cases.tumbling.width_overrides.0.2.max_expansions"),
    ({0.2: [3.0, 6.0]}, "cases.tumbling.width_overrides.0.2: a mapping"),
])
def test_width_override_errors_name_the_width_and_key(override, key):
    config = two_width_search()
    config["cases"]["tumbling"]["width_overrides"] = override
    with pytest.raises(validation_plan.ValidationConfigError) as info:
        validation_plan.build_plan(config)
    assert key in str(info.value)


def test_dry_run_runs_the_bracket_ends_as_their_own_jobs(workdir, tmp_path):
    path = tmp_path / "two_widths.yaml"
    path.write_text(yaml.safe_dump(two_width_search()))
    done = snakemake(workdir, "-n", "validate", configfile=SWEEP, env=_env(path))
    assert done.returncode == 0, done.stdout + done.stderr
    jobs = planned_jobs(done.stdout)
    assert jobs["validation_run"] == 21 + 4 and jobs["validation_bisect"] == 2


def test_a_scan_may_be_a_list_of_overrides():
    config = load(QUICK)
    equilibrium = config["cases"]["equilibrium"]
    single = validation_plan.build_plan(config)
    equilibrium["branch_scan"] = [
        dict(equilibrium["branch_scan"]),
        {"initial_shape": "oblate", "reduced_volume": 0.7, "interface_width": [0.25, 0.2],
         "end_time": 3.0},
    ]
    plan = validation_plan.build_plan(config)
    scanned = [plan["runs"][i]["parameters"] for i in uses(plan, "equilibrium", "branch_scan")]
    # the first entry gives the same runs as before; the second adds two long oblate runs
    assert set(uses(single, "equilibrium", "branch_scan")) < set(
        uses(plan, "equilibrium", "branch_scan"))
    long = [p for p in scanned if p["end_time"] == 3.0]
    assert len(scanned) == 4 and len(long) == 2
    assert {p["interface_width"] for p in long} == {0.25, 0.2}
    assert all(p["initial_shape"] == "oblate" and p["reduced_volume"] == 0.7 for p in long)
    equilibrium["branch_scan"].append(0.7)
    with pytest.raises(validation_plan.ValidationConfigError,
                       match=r"cases.equilibrium.branch_scan\[2\]"):
        validation_plan.build_plan(config)


def test_a_step_finished_by_another_process_is_reused_not_rerun(tmp_path, monkeypatch):
    """run_step waits for a step another process holds, then reuses its run file when the file
    carries the step's parameters (and reruns when it does not)."""
    import logging

    import numpy as np
    import validation_bisect

    from vesicle_workflow.runids import canonical_parameters, make_run_id

    monkeypatch.syspath_prepend(str(REPO / "tests" / "analysis"))
    from synthetic_runs import keller_skalak_tumbling, make_run_dataset

    base = {"reduced_volume": 0.9, "capillary_number": 2.0, "interface_width": 0.2,
            "end_time": 2.0}
    parameters = canonical_parameters({**base, "viscosity_ratio": 14.0})
    run_id = make_run_id(parameters)
    runs_dir = tmp_path / "medium"
    (runs_dir / "runs").mkdir(parents=True)
    t = np.linspace(0.0, 2.0, 201)
    ds = make_run_dataset(reduced_volume=0.9, capillary_number=2.0, viscosity_ratio=14.0,
                          interface_width=0.2, time=t,
                          theta=keller_skalak_tumbling(t, b=0.8, gamma=2.0, theta0=0.4))
    ds.attrs.update(end_time=2.0, wall_time_seconds=123.0)
    ds.to_netcdf(runs_dir / "runs" / f"{run_id}.nc")
    calls = []
    monkeypatch.setattr(validation_bisect, "run_one", lambda *a, **k: calls.append(a) or {})
    record = validation_bisect.run_step(base, 14.0, runs_dir, 1, logging.getLogger("test"))
    assert calls == [] and record["side"] == "beyond" and record["wall_time_seconds"] == 123.0
    # a file of other parameters under that name is not reused
    other = {**base, "end_time": 3.0}
    assert validation_bisect.finished_run(runs_dir / "runs" / f"{run_id}.nc",
                                          canonical_parameters(
                                              {**other, "viscosity_ratio": 14.0})) is None
