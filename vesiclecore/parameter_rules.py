"""The rules that join several solver parameters, checked when a parameter set is made.

Each field is checked on its own against its declaration (:mod:`vesiclecore.contract`); what
only a combination can get wrong — a solver that cannot take a viscosity contrast, an initial
shape that needs its axis ratios, an option that needs another, a step beyond the run — is
checked here, before any computation, with a message that names every parameter involved and
what is allowed.
"""

from __future__ import annotations

from vesiclecore.contract import is_number

__all__ = ["check_parameter_combinations"]


def _shown(value) -> str:
    """A parameter value as a message shows it: lists as lists, everything else by repr."""
    return repr(list(value)) if isinstance(value, tuple) else repr(value)


def check_parameter_combinations(p) -> None:
    """Raise ValueError for the first rule that the parameters ``p`` (a
    :class:`vesiclecore.config.SimulationParameters`) break."""
    if p.stokes_solver == "direct" and p.viscosity_ratio != 1.0:
        raise ValueError(
            f"stokes_solver = 'direct' with viscosity_ratio = {p.viscosity_ratio!r}: the "
            "direct solve needs viscosity_ratio = 1; use 'relaxation' or 'auto'"
        )
    ratios = p.initial_axis_ratios
    if ratios is not None and not (isinstance(ratios, tuple | list) and len(ratios) == 2
                                   and all(is_number(r) for r in ratios)):
        raise ValueError(
            f"initial_axis_ratios = {_shown(ratios)}: must be a pair of numbers [b/a, c/a]"
        )
    if p.initial_shape == "ellipsoid":
        if ratios is None:
            raise ValueError(
                "initial_axis_ratios = None: initial_shape = 'ellipsoid' needs [b/a, c/a]"
            )
        b_a, c_a = ratios
        if not (0.0 < c_a <= b_a <= 1.0) or c_a == 1.0:
            raise ValueError(
                f"initial_axis_ratios = {list(ratios)!r}: need 0 < c/a <= b/a <= 1, not both 1"
            )
    if p.initial_shape == "discocyte" and p.reduced_volume >= 1.0:
        raise ValueError(
            f"reduced_volume = {p.reduced_volume!r}: initial_shape = 'discocyte' needs a "
            "reduced volume below 1"
        )
    if p.constraint_surface == "level_set" and p.area_relaxation_time is None:
        raise ValueError(
            "constraint_surface = 'level_set' with area_relaxation_time = None: holding the "
            "φ = 0 surface's area needs the area constraint; set area_relaxation_time "
            "(e.g. 0.02) or use constraint_surface = 'diffuse'"
        )
    if p.tension_extension_strain is not None and p.capillary_number <= 0.0:
        raise ValueError(
            f"tension_extension_strain = {p.tension_extension_strain!r} with "
            f"capillary_number = {p.capillary_number!r}: the extension's time is a strain "
            "over the shear rate, so it needs capillary_number > 0; set "
            "tension_extension_strain = null for runs without shear"
        )
    if p.time_step_control == "adaptive" and p.time_integrator != "rkc2":
        raise ValueError(
            f"time_step_control = 'adaptive' with time_integrator = {p.time_integrator!r}: "
            "the adaptive step uses RKC2's error estimate; set time_integrator = 'rkc2' or "
            "time_step_control = 'fixed'"
        )
    if p.time_step is not None:
        if p.time_step > p.end_time:
            raise ValueError(
                f"time_step = {p.time_step!r}: must not exceed end_time = {p.end_time!r}"
            )
