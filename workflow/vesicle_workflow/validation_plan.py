"""Turn a validation config (config/validation.yaml) into the runs and bisections it needs.

``workflow/rules/validate.smk`` calls :func:`build_plan` once at parse time. Nothing here knows
physics beyond the names of the solver parameters: a case is a set of runs (the product of its
axes, the case's ``parameters`` on top of the shared ``parameters``), and a bisection is a base
parameter set plus a bracket in the viscosity ratio. Run ids are those of the sweep workflow
(:func:`.runids.make_run_id`), so the same parameter set requested by two cases is one run.

The tumbling case may set its search per interface width (``width_overrides``: bracket, steps,
parameters, ...), since the threshold moves with ε. Simulated bracket ends (``check_bracket``)
are ordinary runs of the plan (role ``bracket``), so the workflow runs them side by side before
the bisection, which reuses them by run id.
"""

from __future__ import annotations

from collections.abc import Mapping
from itertools import product
from typing import Any

from vesiclecore.config import SimulationParameters
from vesiclecore.io import SWEEP_AXES

from .runids import RunTableError, canonical_parameters, expand_axis, make_run_id

#: The cases of the validation report, in report order (docs/validation.md).
CASES = ("sphere", "equilibrium", "tank_treading", "tumbling", "inextensibility")
#: the solver's defaults of the four sweep axes, which every run id names
AXIS_DEFAULTS = {name: getattr(SimulationParameters, name) for name in SWEEP_AXES}
#: Keys of a case section that are axes (each a number, a list or a range).
CASE_AXES = ("reduced_volume", "capillary_number", "viscosity_ratio", "interface_width",
             "box_length", "initial_shape")
#: Keys of the top level of a validation config.
TOP_KEYS = {"name", "title", "description", "scope", "notes", "report", "figures", "parameters",
            "cases"}
#: Keys a case section may have besides its axes.
CASE_KEYS = {"description", "parameters", "tolerance", "box_scan", "capillary_scan", "branch_scan",
             "bracket", "steps", "check_bracket", "decision_fraction", "max_expansions",
             "expansion_factor", "width_overrides", "catalog"}
#: The case that may read its results from the shape catalog (``catalog``: the directory of
#: ``results/catalog``) instead of running its own; it then takes no axes, parameters or scans.
CATALOG_CASE = "equilibrium"
#: Keys of a case that reads the catalog.
CATALOG_CASE_KEYS = {"description", "tolerance", "catalog"}
#: Keys of the tumbling search that ``width_overrides`` may set for one interface width.
SEARCH_KEYS = ("bracket", "steps", "check_bracket", "decision_fraction", "max_expansions",
               "expansion_factor", "parameters")


#: Extra runs of a case: overrides of its axes and parameters (interface width: the first one).
#: A scan is one mapping of overrides or a list of them (e.g. the oblate branch relaxed longer
#: at low τ than at high τ).
SCANS = ("box_scan", "capillary_scan", "branch_scan")


class ValidationConfigError(ValueError):
    """A validation config that cannot be turned into runs; the message names the key."""


def _axis(case: str, name: str, spec: Any) -> list:
    if name == "initial_shape":
        values = spec if isinstance(spec, (list, tuple)) else [spec]
        if not values or not all(isinstance(v, str) for v in values):
            raise ValidationConfigError(f"cases.{case}.initial_shape: {spec!r} is not a name or a "
                                        "list of names")
        return list(values)
    if spec is None:
        return [None]
    try:
        return expand_axis(name, spec)
    except (RunTableError, TypeError, ValueError, KeyError) as error:
        raise ValidationConfigError(f"cases.{case}.{name}: {error}") from None


def _runs_of(case: str, section: Mapping, shared: Mapping, role: str,
             override: Mapping | None = None) -> list[dict]:
    """Return the parameter sets of the product of a case's axes.

    ``override`` replaces axes (keys of CASE_AXES) and fixed parameters (any other key).
    """
    override = dict(override or {})
    axes = {k: section[k] for k in CASE_AXES if k in section}
    axes.update({k: v for k, v in override.items() if k in CASE_AXES})
    fixed = {k: v for k, v in override.items() if k not in CASE_AXES}
    names = list(axes)
    values = [_axis(case, k, axes[k]) for k in names]
    runs = []
    for combo in product(*values):
        params = dict(AXIS_DEFAULTS)
        params.update(shared)
        params.update(section.get("parameters") or {})
        params.update(fixed)
        params.update({k: v for k, v in zip(names, combo, strict=True) if v is not None})
        runs.append({"case": case, "role": role, "parameters": canonical_parameters(params)})
    return runs


def _scan_specs(spec: Any) -> list:
    """The override mappings of a scan entry: none, one mapping, or a list of them."""
    if not spec:
        return []
    return list(spec) if isinstance(spec, (list, tuple)) else [spec]


def check_config(vconfig: Mapping) -> None:
    """Raise ValidationConfigError naming the first unknown or malformed key."""
    if not isinstance(vconfig, Mapping):
        raise ValidationConfigError("the validation config must be a mapping")
    unknown = sorted(set(vconfig) - TOP_KEYS)
    if unknown:
        raise ValidationConfigError(f"unknown top-level keys {unknown} (allowed: {sorted(TOP_KEYS)})")
    for key in ("name", "report", "figures"):
        if not isinstance(vconfig.get(key), str) or not vconfig[key]:
            raise ValidationConfigError(f"{key}: a non-empty string is required")
    cases = vconfig.get("cases") or {}
    if not isinstance(cases, Mapping) or not cases:
        raise ValidationConfigError("cases: at least one case is required")
    for case, section in cases.items():
        if case not in CASES:
            raise ValidationConfigError(f"cases.{case}: unknown case (allowed: {list(CASES)})")
        extra = sorted(set(section) - CASE_KEYS - set(CASE_AXES))
        if extra:
            raise ValidationConfigError(f"cases.{case}: unknown keys {extra}")
        if "catalog" in section:
            _check_catalog_case(case, section)
        for scan in SCANS:
            for index, spec in enumerate(_scan_specs(section.get(scan))):
                if not isinstance(spec, Mapping):
                    raise ValidationConfigError(
                        f"cases.{case}.{scan}[{index}]: {spec!r} is not a mapping of overrides")
    tumbling = cases.get("tumbling")
    if tumbling is not None:
        _check_search("cases.tumbling", tumbling)
        overrides = tumbling.get("width_overrides") or {}
        if not isinstance(overrides, Mapping):
            raise ValidationConfigError("cases.tumbling.width_overrides: a mapping from an "
                                        "interface width to search settings is required")
        widths = _axis("tumbling", "interface_width", tumbling.get("interface_width"))
        for width, override in overrides.items():
            where = f"cases.tumbling.width_overrides.{width}"
            if _matching_width(width, widths) is None:
                raise ValidationConfigError(f"{where}: not one of the case's interface widths "
                                            f"{widths}")
            if not isinstance(override, Mapping):
                raise ValidationConfigError(f"{where}: a mapping of search settings is required")
            extra = sorted(set(override) - set(SEARCH_KEYS))
            if extra:
                raise ValidationConfigError(f"{where}: unknown keys {extra} (allowed: "
                                            f"{list(SEARCH_KEYS)})")
            _check_search(where, _merged_search(tumbling, override))


def _check_catalog_case(case: str, section: Mapping) -> None:
    """Raise ValidationConfigError unless a case that names a ``catalog`` may read one: the
    equilibrium case, with a directory name and nothing that would plan runs of its own."""
    where = f"cases.{case}.catalog"
    if case != CATALOG_CASE:
        raise ValidationConfigError(f"{where}: only the {CATALOG_CASE} case can read the shape "
                                    "catalog")
    if not isinstance(section["catalog"], str) or not section["catalog"]:
        raise ValidationConfigError(f"{where}: {section['catalog']!r} must be the catalog's "
                                    "directory (e.g. results/catalog)")
    extra = sorted(set(section) - CATALOG_CASE_KEYS)
    if extra:
        raise ValidationConfigError(
            f"cases.{case}: keys {extra} plan runs, but a case that reads the catalog runs "
            f"nothing (allowed with catalog: {sorted(CATALOG_CASE_KEYS)}); the catalog's runs "
            "are set in config/catalog.yaml")
    tolerance = section.get("tolerance", 0.01)
    if (not isinstance(tolerance, (int, float)) or isinstance(tolerance, bool)
            or not 0.0 < float(tolerance) < 1.0):
        raise ValidationConfigError(f"cases.{case}.tolerance: {tolerance!r} must be a number "
                                    "in (0, 1)")


def catalog_files(vconfig: Mapping) -> list[str]:
    """The catalog files the report reads (``<catalog>/catalog.csv``, the table
    ``analysis.catalog.CATALOG_TABLE``, named here so that planning imports no analysis code),
    none when no case reads the catalog."""
    section = (vconfig.get("cases") or {}).get(CATALOG_CASE) or {}
    return [f"{section['catalog'].rstrip('/')}/catalog.csv"] if "catalog" in section else []


def _matching_width(width: Any, widths: list) -> float | None:
    """The case width equal to ``width`` (to 1e-9), or None; a non-number matches nothing."""
    try:
        value = float(width)
    except (TypeError, ValueError):
        return None
    for candidate in widths:
        if candidate is not None and abs(float(candidate) - value) <= 1e-9:
            return float(candidate)
    return None


def _merged_search(section: Mapping, override: Mapping) -> dict:
    """The tumbling section with one width's overrides on top (``parameters`` merged key by key)."""
    merged = {**section, **{k: v for k, v in override.items() if k != "parameters"}}
    merged["parameters"] = {**(section.get("parameters") or {}),
                            **(override.get("parameters") or {})}
    return merged


def _check_search(where: str, tumbling: Mapping) -> None:
    """Raise ValidationConfigError for a malformed bracket, step count or widening setting."""
    bracket = tumbling.get("bracket")
    if (not isinstance(bracket, (list, tuple)) or len(bracket) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in bracket)
            or not 0 < float(bracket[0]) < float(bracket[1])):
        raise ValidationConfigError(
            f"{where}.bracket: {bracket!r} must be [low, high] with 0 < low < high")
    steps = tumbling.get("steps")
    if not isinstance(steps, int) or isinstance(steps, bool) or not 1 <= steps <= 20:
        raise ValidationConfigError(f"{where}.steps: {steps!r} must be an int in [1, 20]")
    expansions = tumbling.get("max_expansions", 0)
    if not isinstance(expansions, int) or isinstance(expansions, bool) or not 0 <= expansions <= 5:
        raise ValidationConfigError(
            f"{where}.max_expansions: {expansions!r} must be an int in [0, 5]")
    if expansions and not tumbling.get("check_bracket", False):
        raise ValidationConfigError(
            f"{where}.max_expansions: widening the bracket needs check_bracket: true")
    factor = tumbling.get("expansion_factor", 2.0)
    if (not isinstance(factor, (int, float)) or isinstance(factor, bool)
            or not 1.0 < float(factor) <= 10.0):
        raise ValidationConfigError(
            f"{where}.expansion_factor: {factor!r} must be a number in (1, 10]")
    fraction = tumbling.get("decision_fraction", 0.5)
    if (not isinstance(fraction, (int, float)) or isinstance(fraction, bool)
            or not 0.0 < float(fraction) < 1.0):
        raise ValidationConfigError(
            f"{where}.decision_fraction: {fraction!r} must be a number in (0, 1)")
    if not isinstance(tumbling.get("parameters") or {}, Mapping):
        raise ValidationConfigError(f"{where}.parameters: a mapping of solver parameters is "
                                    "required")


def build_plan(vconfig: Mapping) -> dict:
    """Return ``{"runs": {run_id: {...}}, "bisections": {name: {...}}}`` of a validation config.

    Each run records its parameters and the (case, role) pairs that use it; each bisection its
    base parameters (viscosity ratio left out), bracket, number of steps and whether the bracket
    ends are simulated first.
    """
    check_config(vconfig)
    shared = dict(vconfig.get("parameters") or {})
    runs: dict[str, dict] = {}

    def add(items: list[dict]) -> None:
        for item in items:
            run_id = make_run_id(item["parameters"])
            entry = runs.setdefault(run_id, {"parameters": item["parameters"], "uses": []})
            use = [item["case"], item["role"]]
            if use not in entry["uses"]:
                entry["uses"].append(use)

    bisections: dict[str, dict] = {}
    for case, section in vconfig["cases"].items():
        if case == "tumbling":
            overrides = section.get("width_overrides") or {}
            widths = _axis(case, "interface_width", section.get("interface_width"))
            for width in widths:
                override = next((o for w, o in overrides.items()
                                 if _matching_width(w, [width]) is not None), {})
                search = _merged_search(section, override)
                axes = {"viscosity_ratio": None}
                if width is not None:
                    axes["interface_width"] = width
                for item in _runs_of(case, search, shared, "base", override=axes):
                    p = dict(item["parameters"])
                    p.pop("viscosity_ratio", None)
                    name = (f"tau{p['reduced_volume']:g}-Ck{p['capillary_number']:g}"
                            f"-eps{p['interface_width']:g}")
                    bracket = [float(v) for v in search["bracket"]]
                    check_bracket = bool(search.get("check_bracket", False))
                    ends = ([{"case": case, "role": "bracket",
                              "parameters": canonical_parameters({**p, "viscosity_ratio": v})}
                             for v in bracket] if check_bracket else [])
                    add(ends)
                    bisections[name] = {
                        "parameters": p,
                        "bracket": bracket,
                        "steps": int(search["steps"]),
                        "check_bracket": check_bracket,
                        "decision_fraction": float(search.get("decision_fraction", 0.5)),
                        "max_expansions": int(search.get("max_expansions", 0)),
                        "expansion_factor": float(search.get("expansion_factor", 2.0)),
                        "bracket_runs": [make_run_id(e["parameters"]) for e in ends],
                    }
            continue
        if "catalog" in section:  # read from the shape catalog, nothing to run
            continue
        add(_runs_of(case, section, shared, "main"))
        first_width = _axis(case, "interface_width", section.get("interface_width"))[0]
        for scan in SCANS:
            for spec in _scan_specs(section.get(scan)):
                override = dict(spec)
                override.setdefault("interface_width", first_width)
                add(_runs_of(case, section, shared, scan, override=override))
    return {"runs": runs, "bisections": bisections}
