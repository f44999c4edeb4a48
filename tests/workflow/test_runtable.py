"""The run table: grid expansion, canonical run ids, seeding, collisions, schema defaults."""

from __future__ import annotations

import copy
import math
import re

import numpy as np
import pytest
from conftest import REPO, load_config
from snakemake.utils import validate

from vesicle_workflow import config_messages, plans, resources, runids, runtable

SCHEMA = str(REPO / "workflow" / "schemas" / "config.schema.yaml")


def validated(config: dict) -> dict:
    config = copy.deepcopy(config)
    assert config_messages.config_errors(config, SCHEMA) == []
    validate(config, SCHEMA)
    return config


def table_of(config: dict):
    return runtable.build_run_table(validated(config))


def repo_config(name: str) -> dict:
    """A config of the repository's config/ directory, validated."""
    return validated(load_config_file(REPO / "config" / name))


def sweep(**grid):
    return {"grid": grid}


# --------------------------------------------------------------------------- values and ids
def test_ranges_include_both_ends_and_canonicalise():
    assert runids.expand_axis("x", {"start": 0.1, "stop": 0.3, "num": 3}) == [0.1, 0.2, 0.3]
    logs = runids.expand_axis("x", {"start": 1, "stop": 100, "num": 3, "spacing": "log"})
    assert logs == [1.0, 10.0, 100.0]
    assert runids.expand_axis("x", 0.5) == [0.5]
    # duplicates after canonicalisation collapse, order kept
    assert runids.expand_axis("x", [0.3, 0.1 + 0.2, 0.2]) == [0.3, 0.2]


def test_run_id_is_canonical_and_filesystem_safe():
    base = {
        "reduced_volume": 0.9,
        "capillary_number": 0,
        "viscosity_ratio": 1,
        "interface_width": 0.1,
        "end_time": 2.0,
    }
    run_id = runids.make_run_id(base)
    assert re.fullmatch(r"eq-tau0\.9-Ck0-lam1-eps0\.1-[0-9a-f]{8}", run_id)
    assert re.fullmatch(runids.RUN_ID_PATTERN, run_id)
    same = {
        "end_time": 2,  # int for float, other key order
        "interface_width": np.float64(0.1),
        "viscosity_ratio": 1.0,
        "capillary_number": 0.0,
        "reduced_volume": 0.3 * 3,  # 0.8999999999999999
        "box_length": None,  # unset is unset
    }
    assert runids.make_run_id(same) == run_id
    assert runids.make_run_id({**base, "end_time": 2.5}) != run_id
    shear = runids.make_run_id({**base, "capillary_number": 1e-5})
    assert shear.startswith("shear-tau0.9-Ck1e-05-lam1-eps0.1-")
    assert re.fullmatch(runids.RUN_ID_PATTERN, shear)


# --------------------------------------------------------------------------- the table
def test_grid_product_and_parameter_layers():
    config = {
        "sweeps": {
            "s": {
                "grid": {"reduced_volume": [0.8, 0.9], "viscosity_ratio": [1, 2, 3]},
                "parameters": {"end_time": 3.0},
            }
        },
        "parameters": {"interface_width": 0.2, "end_time": 1.5},
    }
    table = table_of(config)
    assert len(table) == 6
    params = table.iloc[0]["parameters"]
    assert params["end_time"] == 3.0  # sweep overrides top level
    assert params["interface_width"] == 0.2  # top level overrides default
    assert params["capillary_number"] == 0.0  # axis default of the schema filled in
    assert "tension_stiffness" not in params  # left to the solver
    assert "grid_points" not in params  # null defaults stay unset
    assert list(params) == sorted(params)
    assert set(table["capillary_number"]) == {0.0}


def test_same_point_in_two_sweeps_is_one_run():
    config = {
        "sweeps": {
            "a": sweep(reduced_volume=[0.8, 0.9]),
            "b": sweep(reduced_volume=[0.9, 0.95]),
        }
    }
    table = table_of(config)
    assert len(table) == 3
    shared = table[table["reduced_volume"] == 0.9].iloc[0]
    assert shared["sweeps"] == ("a", "b")


def test_seeding_links_each_run_to_the_equilibrium_of_its_reduced_volume():
    config = load_config("config_tiny.yaml")
    table = table_of(config)
    seeded = table[table["seed_run_id"].notna()]
    assert len(seeded) > 0
    for _, row in seeded.iterrows():
        seed = table.loc[row["seed_run_id"]]
        assert seed["capillary_number"] == 0
        assert seed["reduced_volume"] == row["reduced_volume"]
        assert row["parameters"]["seed_run"] == f"results/runs/{seed.name}.nc"


def test_changing_a_seed_changes_the_seeded_run_ids():
    config = load_config("config_tiny.yaml")
    before = table_of(config)
    config["sweeps"]["equilibrium"]["parameters"]["end_time"] = 0.1
    after = table_of(config)
    assert len(after) == len(before)
    # the equilibrium runs changed, and with them the runs seeded from them; nothing else
    changed = sorted(set(before.index) - set(after.index))
    assert [before.loc[i, "sweeps"] for i in changed] == [("equilibrium",), ("shear",)]


@pytest.mark.parametrize(
    ("sweeps", "message"),
    [
        (
            {
                "eq": sweep(reduced_volume=[0.8]),
                "sh": {**sweep(reduced_volume=[0.9]), "seed_from": "eq"},
            },
            "no run of seed sweep 'eq' has reduced_volume = 0.9",
        ),
        (
            {
                "eq": sweep(reduced_volume=[0.9], viscosity_ratio=[1, 2]),
                "sh": {**sweep(reduced_volume=[0.9]), "seed_from": "eq"},
            },
            "2 runs of seed sweep 'eq'",
        ),
        (
            {
                "a": {**sweep(reduced_volume=[0.9]), "seed_from": "b"},
                "b": {**sweep(reduced_volume=[0.9]), "seed_from": "a"},
            },
            "cycle",
        ),
        ({"a": {**sweep(reduced_volume=[0.9]), "seed_from": "nope"}}, "no such sweep"),
        (
            {
                "eq": {**sweep(reduced_volume=[0.9]), "parameters": {"grid_points": 32}},
                "sh": {**sweep(reduced_volume=[0.9]), "seed_from": "eq"},
            },
            "grid_points = None differs from its seed sweep 'eq' (32)",
        ),
        (
            {"a": {**sweep(reduced_volume=[0.9]), "parameters": {"reduced_volume": 0.8}}},
            "given both in grid and in parameters",
        ),
    ],
)
def test_inconsistent_sweeps_are_refused_with_a_reason(sweeps, message):
    with pytest.raises(runids.RunTableError, match=re.escape(message)):
        table_of({"sweeps": sweeps})


def test_two_runs_at_one_sweep_dataset_point_are_refused_unless_excluded():
    sweeps = {
        "prolate": {**sweep(reduced_volume=[0.9]), "parameters": {"initial_shape": "prolate"}},
        "oblate": {**sweep(reduced_volume=[0.9]), "parameters": {"initial_shape": "oblate"}},
    }
    with pytest.raises(runids.RunTableError, match="in_sweep_dataset: false"):
        table_of({"sweeps": sweeps})
    sweeps["oblate"]["in_sweep_dataset"] = False
    table = table_of({"sweeps": sweeps})
    assert len(table) == 2
    assert table["in_sweep_dataset"].sum() == 1


# --------------------------------------------------------------------------- schema
def test_schema_messages_name_the_key():
    bad = {
        "sweeps": {"s": {"grid": {"reduced_volume": [0.8, 1.2], "viscosity_ration": 2}}},
        "parameters": {"end_time": -1},
        "simulate": {"threads": 0},
    }
    errors = config_messages.config_errors(bad, SCHEMA)
    text = "\n".join(errors)
    assert "sweeps.s.grid.reduced_volume[1]: 1.2 is greater than the maximum of 1" in text
    assert "'viscosity_ration' was unexpected" in text
    assert "parameters.end_time: -1 is less than or equal to the minimum of 0" in text
    assert "simulate.threads: 0 is less than the minimum of 1" in text


def test_default_config_is_valid_and_small():
    config = validated(load_config_file(REPO / "config" / "config.yaml"))
    table = runtable.build_run_table(config)
    assert 4 <= len(table) <= 12
    assert (table["capillary_number"] == 0).any() and (table["capillary_number"] > 0).any()


def test_the_threshold_study_reuses_the_regime_maps_runs_at_its_width():
    """config/threshold.yaml has the numerics of config/phase_diagram.yaml, so its ε = 0.15 runs at
    C_κ = 0.5 are the map's own runs (same ids) and every width is seeded from its own shape."""
    def table(name):
        return runtable.build_run_table(validated(load_config_file(REPO / "config" / name)),
                                        check=False)

    threshold, regime_map = table("threshold.yaml"), table("phase_diagram.yaml")
    shared = set(threshold.index) & set(regime_map.index)
    at_width = threshold[(threshold["interface_width"] == 0.15)
                         & (threshold["capillary_number"] == 0.5) & threshold["in_sweep_dataset"]]
    assert set(at_width.index) <= shared and len(at_width) == 4  # λ = 3, 5, 7 and the bound 10
    shear = threshold[threshold["capillary_number"] > 0]
    assert sorted(set(shear["interface_width"])) == [0.1, 0.15, 0.2]
    assert shear["in_sweep_dataset"].all()
    for _, row in shear.iterrows():
        seed = threshold.loc[row["seed_run_id"]]
        assert seed["capillary_number"] == 0 and seed["interface_width"] == row["interface_width"]


def test_the_box_threshold_study_seeds_every_run_in_its_own_box():
    """config/threshold_box.yaml is config/threshold.yaml in a box of 7.5 R: new runs, each seeded
    from a shape relaxed in that box at its own width, and a report of its own."""
    config = validated(load_config_file(REPO / "config" / "threshold_box.yaml"))
    box = runtable.build_run_table(config, check=False)
    base = runtable.build_run_table(
        validated(load_config_file(REPO / "config" / "threshold.yaml")), check=False)
    def boxes(table):
        return {parameters["box_length"] for parameters in table["parameters"]}

    assert boxes(box) == {7.5} and boxes(base) == {6.0}
    assert not set(box.index) & set(base.index)
    shear = box[box["capillary_number"] > 0]
    assert sorted(set(shear["interface_width"])) == [0.15, 0.2] and len(shear) == 7
    for _, row in shear.iterrows():
        seed = box.loc[row["seed_run_id"]]
        assert seed["capillary_number"] == 0 and seed["parameters"]["box_length"] == 7.5
        assert seed["interface_width"] == row["interface_width"]
    assert config["reports"]["threshold"] == "docs/threshold_box"


def threshold_variant_shear_runs(name: str, report: str):
    """The shear runs of a variant of config/threshold.yaml, checked to reuse its three relaxed
    shapes (same ids), to be new runs themselves and to write their own report."""
    variant, threshold = repo_config(name), repo_config("threshold.yaml")
    assert variant["reports"]["threshold"] == report
    new, old = (runtable.build_run_table(c, check=False) for c in (variant, threshold))
    seeds = new[new["capillary_number"] == 0]
    assert len(seeds) == 3 and set(seeds.index) <= set(old.index)
    shear = new[new["capillary_number"] > 0]
    assert not set(shear.index) & set(old.index)
    assert set(shear["seed_run_id"]) == set(seeds.index)
    return shear


def test_the_order4_threshold_study_reuses_the_seeds_and_has_its_own_report():
    """config/threshold_order4.yaml changes the grid damping of the shear runs only: its relaxed
    shapes are those of config/threshold.yaml (same ids), its shear runs are new, and its report
    goes to docs/threshold_order4 while the others keep the default paths."""
    assert repo_config("threshold.yaml")["reports"] == {"threshold": "docs/threshold",
                                                        "phase_diagram": "docs/phase_diagram",
                                                        "tension": "docs/tension_extension"}
    shear = threshold_variant_shear_runs("threshold_order4.yaml", "docs/threshold_order4")
    assert len(shear) == 9


def test_the_foot_point_threshold_study_reuses_the_seeds_and_has_its_own_report():
    """config/threshold_extension.yaml changes the tension source of the shear runs only: its
    relaxed shapes are those of config/threshold.yaml, every shear run reads the source at the
    foot points, and its report goes to docs/threshold_extension."""
    shear = threshold_variant_shear_runs("threshold_extension.yaml", "docs/threshold_extension")
    assert len(shear) == 22
    assert {p["tension_source_extension"] for p in shear["parameters"]} == {"normal"}
    # at C_κ = 2 with the normal relaxation of σ at γ τ_n = 0.1, which holds it there
    strong = shear[shear["capillary_number"] == 2.0]
    assert len(strong) == 11
    # the upper bounds: λ = 10 at ε = 0.2 and 0.15 at both C_κ, to a strain of 50 (a complete
    # half-turn in the second half of the run, which the classifier reads), more where θ swings:
    # 100 at C_κ = 0.5, ε = 0.2 (a period of ≈ 24 strain units), 80 at C_κ = 2, ε = 0.15 (≈ 18)
    bound = shear[shear["viscosity_ratio"] == 10.0]
    assert sorted(zip(bound["capillary_number"], bound["interface_width"], strict=True)) == [
        (0.5, 0.15), (0.5, 0.2), (2.0, 0.15), (2.0, 0.2)]
    for _, row in bound.iterrows():
        strain = {(0.5, 0.2): 100.0, (2.0, 0.15): 80.0}.get(
            (row["capillary_number"], row["interface_width"]), 50.0)
        assert row["capillary_number"] * row["parameters"]["end_time"] == strain
        assert row["parameters"]["stop_when_settled"] is False
    assert {p["tension_normal_relaxation_time"] for p in strong["parameters"]} == {0.05}


def test_an_integer_solver_parameter_stays_an_integer():
    """Every integer parameter of the solver's contract (not only grid_points) reaches the solver
    as an int: a sweep's ``tension_grid_damping_order: 4`` was once turned into 4.0 and refused."""
    assert set(runids.INTEGER_PARAMETERS) >= {"grid_points", "tension_grid_damping_order"}
    config = validated({"sweeps": {"s": {"grid": {"capillary_number": 0.5},
                                         "parameters": {"tension_grid_damping": 200.0,
                                                        "tension_grid_damping_order": 4}}}})
    table = runtable.build_run_table(config)
    (parameters,) = table["parameters"]
    assert parameters["tension_grid_damping_order"] == 4
    assert isinstance(parameters["tension_grid_damping_order"], int)


def load_config_file(path):
    import yaml

    return yaml.safe_load(path.read_text())


def test_schema_knows_the_solver_parameters_and_axis_defaults():
    config_module = pytest.importorskip("vesiclecore.config")
    defaults = validated({"sweeps": {"s": {}}})["parameters"]
    solver = config_module.SimulationParameters()
    assert set(defaults) == set(runids.SWEEP_AXES)
    assert runids.SWEEP_AXES is pytest.importorskip("vesiclecore.io").SWEEP_AXES  # one definition
    for name, value in defaults.items():
        assert getattr(solver, name) == value, name
    import yaml

    schema = yaml.safe_load(open(SCHEMA))
    known = set(schema["$defs"]["parameters"]["properties"])
    # threads is a job setting (simulate.threads), not a parameter of the physics
    assert known == set(config_module.SimulationParameters.field_names()) - {"threads"}


def test_resource_estimate_follows_the_solvers_grid_and_memory():
    from vesiclecore.config import SimulationParameters

    model = validated({"sweeps": {"s": {}}})["resource_model"]
    coarse = {"interface_width": 0.2, "viscosity_ratio": 1.0, "end_time": 1.0, "box_length": 8.0}
    fine = {**coarse, "interface_width": 0.1}
    contrast = {**coarse, "viscosity_ratio": 5.0}
    derived = {**coarse, "box_length": None, "reduced_volume": 0.7}
    planned = [plans.plan_run(p) for p in (coarse, fine, contrast, derived)]
    small, large, slow, long = (resources.estimate_resources(p, 1, model) for p in planned)
    assert large["mem_mb"] > small["mem_mb"]
    assert large["runtime"] > 10 * small["runtime"]  # 8x the points, 2x the steps
    assert slow["runtime"] > small["runtime"]
    assert slow["mem_mb"] > small["mem_mb"]  # the GMRES basis of λ ≠ 1
    assert resources.estimate_resources(planned[0], 2, model)["runtime"] < small["runtime"]
    # N, L and the memory are the solver's own, with the config's margin
    for params, plan, estimate in zip(
        (coarse, fine, contrast, derived), planned, (small, large, slow, long), strict=True
    ):
        solver = SimulationParameters.from_mapping(params)
        assert plan.grid_points == solver.resolved_grid_points
        assert plan.box_length == solver.resolved_box_length
        expected = math.ceil(solver.estimated_memory_bytes() * model["memory_safety_factor"] / 1e6)
        assert estimate["mem_mb"] == expected
    # the box follows the shape: a longer prolate needs a larger one
    assert planned[3].box_length > plans.plan_run({**derived, "reduced_volume": 0.9}).box_length


def test_seeded_run_is_planned_on_its_seeds_grid():
    from vesiclecore.config import SimulationParameters

    config = {
        "sweeps": {
            "eq": {"grid": {"reduced_volume": [0.7]}, "parameters": {"interface_width": 0.2}},
            "sh": {
                "grid": {"reduced_volume": [0.95]},
                "parameters": {"interface_width": 0.2, "capillary_number": 1.0},
                "seed_from": "eq",
                "seed_match": ["interface_width"],
            },
        }
    }
    table = table_of(config)
    seeded = table[table["seed_run_id"].notna()].iloc[0]
    seed = table.loc[seeded["seed_run_id"]]
    own = SimulationParameters.from_mapping({**seeded["parameters"], "seed_run": None})
    assert own.resolved_grid_points != seed["plan"].grid_points  # a τ = 0.95 box would be smaller
    assert seeded["plan"].grid_points == seed["plan"].grid_points
    assert seeded["plan"].box_length == seed["plan"].box_length
    assert seeded["plan"].memory_bytes == own.estimated_memory_bytes(seed["plan"].grid_points)
    # the seed's grid is checked as the solver checks it when it reads the seed file
    config["sweeps"]["sh"]["parameters"]["time_step"] = 0.05
    with pytest.raises(runids.RunTableError, match=r"sweeps\.sh\.parameters\.time_step: run shear-"):
        table_of(config)


def test_seed_of_another_interface_width_is_refused():
    config = {
        "sweeps": {
            "eq": {"grid": {"interface_width": [0.2]}},
            "sh": {
                "grid": {"interface_width": [0.15]},
                "parameters": {"capillary_number": 1.0},
                "seed_from": "eq",
                "seed_match": ["reduced_volume"],
            },
        }
    }
    with pytest.raises(runids.RunTableError, match="interface_width = 0.15 differs from its seed"):
        table_of(config)


def test_cluster_job_plans_only_the_runs_it_needs():
    config = validated(load_config("config_tiny.yaml"))
    checked = runtable.build_run_table(config)
    unchecked = runtable.build_run_table(config, check=False)
    assert unchecked["plan"].isna().all()
    rows = unchecked.to_dict("index")
    seeded = checked.index[checked["seed_run_id"].notna()][0]
    assert plans.run_plan(rows, seeded) == checked.loc[seeded, "plan"]
    assert rows[checked.loc[seeded, "seed_run_id"]]["plan"] is not None  # its seed, on the way
    assert sum(row["plan"] is not None for row in rows.values()) == 2


def test_planning_does_not_load_the_compiler():
    import subprocess
    import sys

    # everything workflow/rules/*.smk imports while Snakemake parses the workflow
    code = (
        "import sys; from vesicle_workflow import config_messages, plans, resources, runtable, "
        "validation_plan; plans.plan_run({'interface_width': 0.2}); print('numba' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"


def test_the_tension_study_seeds_from_the_regime_maps_shape_and_holds_each_run_to_strain_20():
    """config/tension_extension.yaml: its relaxed shape is the regime map's (same id), every
    shear run carries the membrane's tension off φ = 0 and runs to a strain of 20 without a
    settle stop, and its report goes to docs/tension_extension."""
    runs, map_runs = (runtable.build_run_table(repo_config(name), check=False)
                      for name in ("tension_extension.yaml", "phase_diagram.yaml"))
    shear = runs[runs["capillary_number"] > 0]
    assert set(shear["seed_run_id"]) <= set(map_runs.index)
    parameters = list(shear["parameters"])
    assert len(parameters) == 30
    assert {p["tension_source_extension"] for p in parameters} == {"normal"}
    assert {p["tension_extension_strain"] for p in parameters} == {0.005, 0.02}
    # ten points with the source's stretch from the flow's exact gradient, at γ τ_e = 0.02
    spectral = [p for p in parameters if p.get("tension_stretch_gradient") == "spectral"]
    assert len(spectral) == 10 and {p["tension_extension_strain"] for p in spectral} == {0.02}
    assert {round(p["capillary_number"] * p["end_time"], 9) for p in parameters} == {20.0}
    assert not any(p["stop_when_settled"] for p in parameters)
    assert repo_config("tension_extension.yaml")["reports"]["tension"] == "docs/tension_extension"
