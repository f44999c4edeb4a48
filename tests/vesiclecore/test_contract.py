"""One declaration per parameter: the checks, the workflow schema, the docs table and the command
line's help all come from vesiclecore.contract, and cannot drift apart."""

import dataclasses
from pathlib import Path

import jsonschema
import pytest
import yaml

from vesiclecore.cli import build_parser
from vesiclecore.config import SimulationParameters
from vesiclecore.contract import GROUPS, parameter_schema, parameter_table, spec_of

REPO = Path(__file__).resolve().parents[2]
SCHEMA = yaml.safe_load((REPO / "workflow" / "schemas" / "config.schema.yaml").read_text())
FIELDS = dataclasses.fields(SimulationParameters)
BOUNDS = ("minimum", "exclusive_minimum", "maximum", "exclusive_maximum")


def test_the_workflow_schema_holds_the_generated_parameter_section():
    """Type, bounds, choices and description of every parameter, field by field."""
    committed = SCHEMA["$defs"]["parameters"]
    generated = parameter_schema(SimulationParameters)
    assert set(committed["properties"]) == set(generated["properties"])
    for name, entry in generated["properties"].items():
        assert committed["properties"][name] == entry, name
    assert committed == generated  # regenerate with `python -m vesiclecore.config schema`


def test_the_axis_defaults_of_the_schema_are_the_solvers():
    defaults = SCHEMA["properties"]["parameters"]["properties"]
    for name, entry in defaults.items():
        assert entry["default"] == getattr(SimulationParameters(), name), name


def test_the_docs_table_is_the_generated_one():
    docs = (REPO / "docs" / "interfaces.md").read_text()
    assert parameter_table(SimulationParameters) in docs  # `python -m vesiclecore.config table`


def test_every_option_of_vesicle_run_explains_its_parameter():
    run = build_parser()._subparsers._group_actions[0].choices["run"]
    helps = {action.dest: action.help for action in run._actions}
    for field in FIELDS:
        spec = spec_of(field)
        assert spec.group in GROUPS
        assert spec.description and spec.description in helps[field.name], field.name


def test_boolean_parameters_are_switch_pairs_on_the_command_line():
    parser = build_parser()
    base = ["run", "--output", "x.nc"]
    assert parser.parse_args([*base, "--conserve-volume"]).conserve_volume is True
    assert parser.parse_args([*base, "--no-stop-when-settled"]).stop_when_settled is False
    assert not hasattr(parser.parse_args(base), "conserve_volume")  # the YAML/default decides
    with pytest.raises(SystemExit):  # a value after a switch is not an option's argument
        parser.parse_args([*base, "--conserve-volume", "false"])


def _just_outside(spec, integer):
    """A value just beyond each declared bound (the bound itself for a strict one)."""
    for key in BOUNDS:
        bound = getattr(spec, key)
        if bound is None:
            continue
        step = 2 if integer else max(abs(bound), 1.0) * 1e-6  # 2: stay even for grid_points
        outside = bound if key.startswith("exclusive") else (
            bound - step if key.endswith("minimum") else bound + step)
        yield int(outside) if integer else outside


@pytest.mark.parametrize("field", [f for f in FIELDS if any(getattr(spec_of(f), k) is not None
                                                             for k in BOUNDS)],
                         ids=lambda f: f.name)
def test_every_declared_bound_is_enforced_with_a_message_naming_it(field):
    integer = str(field.type).startswith("int")
    for value in _just_outside(spec_of(field), integer):
        with pytest.raises(ValueError, match=rf"^{field.name} = "):
            SimulationParameters(**{field.name: value})
        # the JSON schema refuses the same value, so the workflow plans nothing it cannot run
        if spec_of(field).in_sweep_config:
            entry = SCHEMA["$defs"]["parameters"]["properties"][field.name]
            with pytest.raises(jsonschema.ValidationError):
                jsonschema.validate(value, entry)


@pytest.mark.parametrize("field", [f for f in FIELDS if spec_of(f).choices], ids=lambda f: f.name)
def test_every_choice_is_accepted_and_nothing_else(field):
    with pytest.raises(ValueError, match=rf"^{field.name} = 'nonsense': must be one of "):
        SimulationParameters(**{field.name: "nonsense"})
    entry = SCHEMA["$defs"]["parameters"]["properties"][field.name]
    assert entry["enum"] == list(spec_of(field).choices)
