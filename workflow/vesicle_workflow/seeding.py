"""Seeding between sweeps: the order sweeps are planned in and the seed run of each seeded run.

A sweep with ``seed_from`` starts each of its runs from the final state of one run of the seed
sweep: the run that has the same values of the ``seed_match`` keys (by default DEFAULT_SEED_MATCH).
The seed must be computed on the same grid with the same interface width (SEED_PARAMETERS).
"""

from __future__ import annotations

from collections.abc import Mapping

from .runids import RunTableError

#: Parameters a seed run must share with the run it seeds: those that define the grid (the seeded
#: run is computed on the seed's grid) and the interface width (the solver refuses a seed of
#: another width).
SEED_PARAMETERS = ("grid_points", "box_length", "width_to_spacing", "interface_width")
#: Keys of the default ``seed_match``: the seed is the run of the seed sweep with these values.
DEFAULT_SEED_MATCH = ("reduced_volume", "interface_width")


def seed_order(sweeps: Mapping[str, Mapping]) -> list[str]:
    """Order sweep names so that every sweep comes after the one it seeds from.

    Raises RunTableError for a ``seed_from`` that names no sweep and for sweeps that seed from
    each other in a cycle.
    """
    order: list[str] = []
    visiting: list[str] = []

    def visit(name: str) -> None:
        if name in order:
            return
        if name in visiting:
            cycle = " -> ".join([*visiting[visiting.index(name) :], name])
            raise RunTableError(f"sweeps seed from each other in a cycle: {cycle}")
        seed = sweeps[name].get("seed_from")
        if seed is not None:
            if seed not in sweeps:
                raise RunTableError(
                    f"sweeps.{name}.seed_from = {seed!r}: no such sweep (known: {sorted(sweeps)})"
                )
            visiting.append(name)
            visit(seed)
            visiting.pop()
        order.append(name)

    for name in sweeps:
        visit(name)
    return order


def find_seed(name: str, sweep: Mapping, params: Mapping, seed_rows: list[dict]) -> dict:
    """Return the row of the seed sweep's runs (``seed_rows``) that seeds the run ``params`` of
    sweep ``name``; refuse none, several, or one on another grid or interface width."""
    match = tuple(sweep.get("seed_match") or DEFAULT_SEED_MATCH)
    candidates = [r for r in seed_rows if all(r["parameters"].get(k) == params.get(k) for k in match)]
    where = ", ".join(f"{k} = {params.get(k)}" for k in match)
    if not candidates:
        raise RunTableError(
            f"sweeps.{name}: no run of seed sweep {sweep['seed_from']!r} has {where}; "
            f"add that point to {sweep['seed_from']!r} or change seed_match"
        )
    if len(candidates) > 1:
        raise RunTableError(
            f"sweeps.{name}: {len(candidates)} runs of seed sweep {sweep['seed_from']!r} have "
            f"{where}; add the parameter that tells them apart to seed_match"
        )
    seed = candidates[0]
    for key in SEED_PARAMETERS:
        if seed["parameters"].get(key) != params.get(key):
            raise RunTableError(
                f"sweeps.{name}: {key} = {params.get(key)} differs from its seed sweep "
                f"{sweep['seed_from']!r} ({seed['parameters'].get(key)}); "
                "a seed must be on the same grid with the same interface width"
            )
    return seed
