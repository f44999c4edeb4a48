"""Names, long names, units and symbols of the analysis variables (DATA_MODEL.md, CF-1.10).

One table used by the summary writer (attributes) and by the figures (axis labels), so that a
label always matches the metadata in the files. Units: lengths in R, times in τ_κ = η_out R³/κ,
energies in κ, angles in rad (figures show degrees).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "SWEEP_AXES",
    "REGIMES",
    "REGIME_CODES",
    "SHAPE_CLASSES",
    "METADATA",
    "attributes",
    "regime_attributes",
    "SUMMARY_VARIABLES",
    "STRING_VARIABLES",
]

#: The four sweep axes, in the order of the sweep dataset's dimensions.
SWEEP_AXES = ("reduced_volume", "capillary_number", "viscosity_ratio", "interface_width")

#: Regime names; the position is the int8 code stored in ``regime`` (CF flag_values).
REGIMES = (
    "failed",
    "equilibrium",
    "tank_treading",
    "tumbling",
    "vacillating_breathing",
    "undetermined",
)
REGIME_CODES = {name: code for code, name in enumerate(REGIMES)}

#: Equilibrium shape classes (``shape_class``); the empty string marks "not determined".
SHAPE_CLASSES = ("sphere", "prolate", "oblate", "stomatocyte", "other")

#: name -> (long_name, units, symbol as matplotlib mathtext). Units "1": dimensionless.
METADATA = {
    "reduced_volume": ("reduced volume", "1", r"\tau"),
    "capillary_number": ("capillary number", "1", r"C_\kappa"),
    "viscosity_ratio": ("viscosity ratio", "1", r"\lambda"),
    "interface_width": ("interface width", "R", r"\epsilon"),
    "regime": ("dynamical regime", "", ""),
    "inclination_angle": ("steady inclination angle", "rad", r"\theta"),
    "inclination_angle_std": ("standard deviation of the inclination angle", "rad", r"\sigma_\theta"),
    "tumbling_period": ("tumbling period (time per half-turn)", "tau_kappa", r"T"),
    "oscillation_amplitude": ("amplitude of the inclination-angle oscillation", "rad",
                              r"\Delta\theta"),
    "oscillation_period": ("period of the inclination-angle oscillation", "tau_kappa", r"T_\theta"),
    "shape_oscillation_amplitude": ("amplitude of the oscillation of the longest semi-axis", "R",
                                    r"\Delta a_1"),
    "shape_oscillation_period": ("period of the oscillation of the longest semi-axis",
                                 "tau_kappa", r"T_a"),
    "settled_start_time": ("start of the settled window", "tau_kappa", r"t_s"),
    "end_time": ("last time sample of the run", "tau_kappa", r"t_\mathrm{end}"),
    "final_bending_energy": ("final bending energy", "kappa", r"E_b"),
    "final_reduced_volume": ("final reduced volume of the phi = 0 surface", "1", r"\tau_m"),
    "reduced_bending_energy": ("bending energy over that of a sphere", "1", r"E_b/8\pi\kappa"),
    "asphericity": ("asphericity of the gyration tensor", "1", r"A"),
    "convexity": ("volume over convex-hull volume of the phi = 0 surface", "1", r"V/V_\mathrm{hull}"),
    "semi_axes": ("principal semi-axes of the gyration ellipsoid", "R", r"a_i"),
    "shape_class": ("equilibrium shape class", "", ""),
    "status": ("run status", "", ""),
    "regime_reason": ("why the run got its regime", "", ""),
    "run_id": ("run identifier", "", ""),
}


def attributes(name: str) -> dict:
    """Return the CF attributes (long_name, units, symbol) of a known variable."""
    long_name, units, symbol = METADATA[name]
    attrs = {"long_name": long_name}
    if units:
        attrs["units"] = units
    if symbol:
        attrs["symbol"] = symbol
    return attrs


def regime_attributes() -> dict:
    """Return the CF flag attributes of ``regime`` (int8 codes 0..5)."""
    attrs = attributes("regime")
    attrs["flag_values"] = np.arange(len(REGIMES), dtype=np.int8)
    attrs["flag_meanings"] = " ".join(REGIMES)
    return attrs


#: Float variables of a summary point, in file order.
SUMMARY_VARIABLES = (
    "inclination_angle",
    "inclination_angle_std",
    "tumbling_period",
    "oscillation_amplitude",
    "oscillation_period",
    "shape_oscillation_amplitude",
    "shape_oscillation_period",
    "settled_start_time",
    "end_time",
    "final_bending_energy",
    "final_reduced_volume",
    "asphericity",
)

#: String variables of a summary point.
STRING_VARIABLES = ("shape_class", "status", "regime_reason", "run_id")
