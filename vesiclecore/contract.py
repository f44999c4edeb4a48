"""The parameter contract: what each simulation parameter is, in one place.

Every field of :class:`vesiclecore.config.SimulationParameters` is declared with :func:`parameter`,
which attaches its unit, its group, a one-line description and its bounds or choices to the
dataclass field. From that one declaration come

- the generic checks of the constructor (:func:`check_field`: type, bounds, choices, nullability,
  with messages that name the parameter, its value and what is allowed),
- the parameter section of the workflow's JSON schema (:func:`parameter_schema`; the committed
  ``workflow/schemas/config.schema.yaml`` holds it verbatim and a test keeps the two equal),
- the help of every ``vesicle run`` option (:func:`option_help`),
- the parameter table of docs/interfaces.md (:func:`parameter_table`, also kept equal by a test).

``python -m vesiclecore.config schema`` and ``python -m vesiclecore.config table`` print the
generated schema section (YAML) and table (markdown). Units follow docs/physics.md: lengths in R,
viscosities in η_out, energies in κ, times in τ_κ = η_out R³/κ. Free of Numba, like
:mod:`vesiclecore.config`.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import dataclass
from typing import Any

__all__ = ["GROUPS", "ParameterSpec", "parameter", "spec_of", "check_field", "parameter_schema",
           "parameter_table", "option_help", "is_number", "integer_parameter_names",
           "contract_main"]

#: the groups of parameters, in the order the docs and the help list them
GROUPS = ("shape", "membrane", "flow", "discretisation", "integrator", "run control")


@dataclass(frozen=True)
class ParameterSpec:
    """What a parameter is: its unit (``"1"`` when dimensionless, ``""`` for names and flags),
    group, description, bounds (inclusive ``minimum``/``maximum``, strict ``exclusive_*``),
    ``choices`` of a name, ``even`` for an even integer, and ``hint``, appended to a refusal."""

    unit: str
    group: str
    description: str
    minimum: float | None = None
    exclusive_minimum: float | None = None
    maximum: float | None = None
    exclusive_maximum: float | None = None
    choices: tuple[str, ...] | None = None
    even: bool = False
    hint: str = ""
    in_sweep_config: bool = True


def parameter(default, unit: str, group: str, description: str, **bounds):
    """Declare a field of SimulationParameters with its default and its :class:`ParameterSpec`."""
    if group not in GROUPS:
        raise ValueError(f"group = {group!r}: must be one of {', '.join(GROUPS)}")
    spec = ParameterSpec(unit=unit, group=group, description=description, **bounds)
    return dataclasses.field(default=default, metadata={"spec": spec})


def spec_of(field: dataclasses.Field) -> ParameterSpec:
    return field.metadata["spec"]


def is_number(value) -> bool:
    """True for a finite int or float; a bool (YAML's true/false) is not a number here."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _kind(field: dataclasses.Field) -> tuple[str, bool]:
    """(base type, nullable) from the field's annotation, e.g. ("float", True) for float | None."""
    text = str(field.type)
    nullable = text.endswith("| None")
    return text.removesuffix("| None").strip(), nullable


def integer_parameter_names(parameters_class) -> tuple[str, ...]:
    """Names of the integer-valued fields of ``parameters_class`` (SimulationParameters): a
    sweep config's ``2`` of one of them stays the integer 2, any other number is a float."""
    return tuple(f.name for f in dataclasses.fields(parameters_class) if _kind(f)[0] == "int")


def _number(value: float) -> str:
    return f"{value:g}"


def _range_text(spec: ParameterSpec) -> str:
    """The allowed range in interval notation: (0, 1], >= 0, > 0, [8, 512], …"""
    low = (("(", spec.exclusive_minimum) if spec.exclusive_minimum is not None
           else ("[", spec.minimum) if spec.minimum is not None else None)
    high = ((")", spec.exclusive_maximum) if spec.exclusive_maximum is not None
            else ("]", spec.maximum) if spec.maximum is not None else None)
    if low and high:
        return f"{low[0]}{_number(low[1])}, {_number(high[1])}{high[0]}"
    if low:
        return f"{'>' if low[0] == '(' else '>='} {_number(low[1])}"
    if high:
        return f"{'<' if high[0] == ')' else '<='} {_number(high[1])}"
    return ""


def _in_range(spec: ParameterSpec, value: float) -> bool:
    return not ((spec.minimum is not None and value < spec.minimum)
                or (spec.exclusive_minimum is not None and value <= spec.exclusive_minimum)
                or (spec.maximum is not None and value > spec.maximum)
                or (spec.exclusive_maximum is not None and value >= spec.exclusive_maximum))


def _refuse(name: str, value, allowed: str, spec: ParameterSpec):
    hint = f" ({spec.hint})" if spec.hint else ""
    raise ValueError(f"{name} = {value!r}: must be {allowed}{hint}")


def check_field(field: dataclasses.Field, value) -> None:
    """Refuse a value outside the field's declared type, bounds or choices (ValueError)."""
    spec = spec_of(field)
    kind, nullable = _kind(field)
    name = field.name
    if value is None:
        if not nullable:
            _refuse(name, value, "a finite number" if kind in ("float", "int") else
                    f"given (null is not allowed for {name})", spec)
        return
    if spec.choices is not None:
        if value not in spec.choices:
            _refuse(name, value, f"one of {', '.join(spec.choices)}", spec)
        return
    if kind == "bool":
        if not isinstance(value, bool):
            _refuse(name, value, "true or false", spec)
        return
    if kind == "int":
        if not isinstance(value, int) or isinstance(value, bool) or not _in_range(spec, value) or (
                spec.even and value % 2):
            allowed = "an even integer" if spec.even else "an integer"
            interval = _range_text(spec)
            _refuse(name, value, f"{allowed} in {interval}" if interval.startswith(("[", "("))
                    else f"{allowed} {interval}", spec)
        return
    if kind == "float":
        if not is_number(value):
            _refuse(name, value, "a finite number", spec)
        if not _in_range(spec, value):
            interval = _range_text(spec)
            _refuse(name, value, f"in {interval}" if interval.startswith(("[", "(")) else interval,
                    spec)
        return
    if kind == "str" and not isinstance(value, str):
        _refuse(name, value, "a text (a path)", spec)
    # other kinds (the axis-ratio pair) are checked by SimulationParameters itself


# ------------------------------------------------------------------------------ generated texts
def _described(spec: ParameterSpec) -> str:
    unit = spec.unit if spec.unit not in ("", "1") else ""
    return f"{spec.description}{f' [{unit}]' if unit else ''}"


def parameter_schema(parameters_class) -> dict[str, Any]:
    """The JSON-schema section ``$defs/parameters`` of workflow/schemas/config.schema.yaml, for
    the declared fields of ``parameters_class`` (SimulationParameters)."""
    properties = {}
    for field in dataclasses.fields(parameters_class):
        spec = spec_of(field)
        if not spec.in_sweep_config:
            continue
        kind, nullable = _kind(field)
        entry: dict[str, Any] = {"description": _described(spec)}
        if spec.choices is not None:
            entry["enum"] = list(spec.choices)
        elif kind.startswith("tuple"):
            entry.update({"type": ["array", "null"] if nullable else "array", "minItems": 2,
                          "maxItems": 2, "items": {"type": "number", "exclusiveMinimum": 0}})
        else:
            base = {"float": "number", "int": "integer", "bool": "boolean", "str": "string"}[kind]
            entry["type"] = [base, "null"] if nullable else base
        for key, schema_key in (("minimum", "minimum"), ("exclusive_minimum", "exclusiveMinimum"),
                                ("maximum", "maximum"), ("exclusive_maximum", "exclusiveMaximum")):
            bound = getattr(spec, key)
            if bound is not None:
                entry[schema_key] = int(bound) if float(bound).is_integer() else bound
        if spec.even:
            entry["multipleOf"] = 2
        properties[field.name] = entry
    return {"description": "Solver parameters (docs/interfaces.md), same names as in the run "
                           "files; generated by `python -m vesiclecore.config schema`.",
            "type": "object", "additionalProperties": False, "properties": properties}


def _type_text(field: dataclasses.Field) -> str:
    spec = spec_of(field)
    kind, nullable = _kind(field)
    if spec.choices is not None:
        text = " \\| ".join(f"`{c}`" for c in spec.choices)
    elif kind.startswith("tuple"):
        text = "[b/a, c/a]"
    else:
        interval = _range_text(spec)
        if interval.startswith(("[", "(")):
            text = f"{kind} {'even ' if spec.even else ''}in {interval}"
        else:
            text = f"{kind} {interval}" if interval else kind
    return text + (" or null" if nullable else "")


def _default_text(field: dataclasses.Field) -> str:
    value = field.default
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f"`{value}`"
    return f"{value:g}" if isinstance(value, float) else str(value)


def parameter_table(parameters_class) -> str:
    """The markdown table of docs/interfaces.md, "Simulation parameters", grouped."""
    lines = ["| name | type | default | unit | meaning |", "|---|---|---|---|---|"]
    fields = sorted(dataclasses.fields(parameters_class),
                    key=lambda f: GROUPS.index(spec_of(f).group))
    group = None
    for field in fields:
        spec = spec_of(field)
        if spec.group != group:
            group = spec.group
            lines.append(f"| **{group}** | | | | |")
        unit = spec.unit
        lines.append(f"| `{field.name}` | {_type_text(field)} | {_default_text(field)} | {unit} "
                     f"| {spec.description} |")
    return "\n".join(lines) + "\n"


def option_help(field: dataclasses.Field) -> str:
    """The help of the ``vesicle run`` option of a parameter (argparse: % doubled)."""
    spec = spec_of(field)
    unit = f" [{spec.unit}]" if spec.unit not in ("", "1") else ""
    allowed = _type_text(field).replace(" \\| ", ", ").replace("`", "")
    default = _default_text(field).strip("`")
    return f"{spec.description}{unit}; {allowed}; default {default}".replace("%", "%%")


def contract_main(parameters_class, argv: list[str]) -> int:
    """``python -m vesiclecore.config schema|table``: print the generated schema section (YAML,
    for workflow/schemas/config.schema.yaml) or the parameter table (for docs/interfaces.md)."""
    import yaml

    if argv == ["schema"]:
        print(yaml.safe_dump({"parameters": parameter_schema(parameters_class)},
                             sort_keys=False, allow_unicode=True, width=100), end="")
        return 0
    if argv == ["table"]:
        print(parameter_table(parameters_class), end="")
        return 0
    print("usage: python -m vesiclecore.config schema|table", file=sys.stderr)
    return 2
