"""Short messages for a config that violates its schema: one line per violation, key first.

Snakemake's own ``validate`` reports the same violations with the whole sub-schema printed, and its
default-filling validator fails with a Python error when a key holds a value of another type;
``workflow/rules/common.smk`` therefore lists these lines first and stops on any of them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any


def config_errors(config: Mapping[str, Any], schema_path: str) -> list[str]:
    """Return one short line per schema violation of ``config``: the key path, then the problem.

    The lines name the offending key first (``sweeps.shear.grid.reduced_volume[1]: 1.2 is greater
    than the maximum of 1``), and for a ``oneOf`` the branch that fits the value's type. A NaN or
    infinity (YAML ``.nan``, ``.inf``) passes every bound of a JSON schema, so these are listed
    first by their key (``parameters.end_time: nan is not a finite number``). ``schema_path`` is
    the YAML file of the JSON schema (workflow/schemas/config.schema.yaml).
    """
    import jsonschema
    import yaml

    with open(schema_path) as handle:
        schema = yaml.safe_load(handle)
    validator = jsonschema.Draft202012Validator(schema)
    lines = [f"{_key_path(path)}: {value!r} is not a finite number" for path, value in _non_finite(config)]
    for error in sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.path))):
        best = jsonschema.exceptions.best_match([error])
        lines.append(f"{_key_path(best.absolute_path) or '(top level)'}: {best.message}")
    return lines


def _non_finite(value: Any, path: tuple = ()) -> Iterable[tuple[tuple, float]]:
    """Yield (key path, value) of every NaN or infinite float in a nested config."""
    if isinstance(value, float) and not math.isfinite(value):
        yield path, value
    elif isinstance(value, Mapping):
        for key, item in value.items():
            yield from _non_finite(item, (*path, key))
    elif isinstance(value, (list, tuple)):
        for index, item in enumerate(value):
            yield from _non_finite(item, (*path, index))


def _key_path(path: Iterable[Any]) -> str:
    """Join a key path as a dotted name with list indices in brackets (``a.b[1].c``)."""
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text
