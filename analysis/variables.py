"""Names, long names, units and symbols of the analysis variables (docs/analysis.md, CF-1.10).

One table used by the summary and sweep writers (attributes) and by the figures (axis labels), so
that a label always matches the metadata in the files. Units: lengths in R, times in
τ_κ = η_out R³/κ, energies in κ, angles in rad (figures show degrees); in the files every such
quantity has units "1" and names its scale in ``nondimensional_unit``
(:func:`vesiclecore.provenance.unit_attributes`). The global attributes of summary and sweep files (units
convention, scales, provenance) are made here too.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from vesiclecore.io import SWEEP_AXES, utc_now
from vesiclecore.provenance import (
    config_hash,
    provenance_attributes,
    scale_attributes,
    unit_attributes,
)

__all__ = [
    "SWEEP_AXES",  # the four sweep axes (vesiclecore.io), in the order of the sweep dimensions
    "REGIMES",
    "REGIME_CODES",
    "SHAPE_CLASSES",
    "METADATA",
    "attributes",
    "regime_attributes",
    "coordinate_encoding",
    "summary_global_attributes",
    "sweep_global_attributes",
    "SUMMARY_VARIABLES",
    "STRING_VARIABLES",
]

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
SHAPE_CLASSES = ("sphere", "prolate", "oblate", "stomatocyte", "pinched", "other")

#: name -> (long_name, unit, symbol as matplotlib mathtext). Unit "1": a pure number, "rad", or a
#: product of the scales R, kappa, eta_out, tau_kappa (:func:`vesiclecore.provenance.unit_attributes`);
#: "": no unit (strings, flags).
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
    "wall_time": ("wall-clock time of the simulation, all segments of a resumed run", "s", ""),
    "final_bending_energy": ("final bending energy", "kappa", r"E_b"),
    "final_reduced_volume": ("final reduced volume of the phi = 0 surface", "1", r"\tau_m"),
    "reduced_volume_deviation": ("largest deviation of the measured reduced volume from the "
                                 "nominal one over the run", "1", r"\max|\tau_m - \tau|"),
    "reduced_bending_energy": ("bending energy over that of a sphere", "1", r"E_b/8\pi\kappa"),
    "asphericity": ("asphericity of the gyration tensor", "1", r"A"),
    "convexity": ("volume over convex-hull volume of the phi = 0 surface", "1", r"V/V_\mathrm{hull}"),
    "semi_axes": ("principal semi-axes of the gyration ellipsoid", "R", r"a_i"),
    "shape_class": ("equilibrium shape class", "", ""),
    "status": ("run status", "", ""),
    "regime_reason": ("why the run got its regime", "", ""),
    "run_id": ("run identifier", "", ""),
    "config_hash": ("sha256 of the run's canonical parameters (vesiclecore.provenance.config_hash)", "", ""),
}


def attributes(name: str) -> dict:
    """Return the CF attributes (long_name, units and nondimensional_unit, symbol) of a known
    variable."""
    long_name, unit, symbol = METADATA[name]
    attrs = {"long_name": long_name}
    if unit == "s":  # wall-clock seconds: a physical unit, not a scale of the model
        attrs["units"] = "s"
    elif unit:
        attrs.update(unit_attributes(unit))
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
    "wall_time",
    "final_bending_energy",
    "final_reduced_volume",
    "reduced_volume_deviation",
    "asphericity",
)

#: String variables of a summary point.
STRING_VARIABLES = ("shape_class", "status", "regime_reason", "run_id", "config_hash")

#: The program of each kind of file (global attribute ``source``).
_SOURCES = {
    "summary": "analysis.summary: regime, shape and settled values of one vesicle run",
    "sweep": "analysis.sweep: the per-run summaries of a parameter sweep, combined",
}


def coordinate_encoding(ds) -> dict:
    """The netCDF encoding that keeps ``_FillValue`` off the coordinates of ``ds`` (CF §2.5.1:
    coordinate variables have no missing values); merge it into the writer's encoding."""
    return {name: {"_FillValue": None} for name in ds.coords if ds[name].dtype.kind in "fiu"}


def _file_attributes(kind: str, title: str, history: str) -> dict:
    """Conventions, title, units convention and scales, provenance and history of a file."""
    return {"Conventions": "CF-1.10", "title": title, **scale_attributes(),
            **provenance_attributes(_SOURCES[kind]), "history": f"{utc_now()}: {history}"}


def summary_global_attributes(run_attributes: Mapping[str, object], run_file) -> dict:
    """The global provenance attributes of the summary of one run.

    ``run_attributes`` are the run file's global attributes (empty when it could not be read),
    ``run_file`` its path. Besides those of every file (:func:`_file_attributes`): ``run_id`` and
    ``config_hash`` of the run when its file has them, ``run_software_version`` and
    ``run_git_commit`` (the solver's, where the summary's own are ``software_version`` and
    ``git_commit``) and ``source_file``.
    """
    attrs = _file_attributes("summary", "vesicle-sweeps: summary of one run",
                             f"analysis.summary.summarize_run of {run_file}")
    for key, name in (("run_id", "run_id"), ("config_hash", "config_hash"),
                      ("software_version", "run_software_version"),
                      ("git_commit", "run_git_commit")):
        if key in run_attributes:
            attrs[name] = str(run_attributes[key])
    attrs["source_file"] = str(run_file)
    return attrs


def sweep_global_attributes(snakemake_version: str | None = None,
                            config: Mapping[str, object] | None = None) -> dict:
    """The global attributes of a sweep file (set them as its whole ``attrs``).

    Those of every file (Conventions, title, the units convention and scales, ``source``,
    ``references``, ``software_version``, ``git_commit``, ``history``), plus
    ``snakemake_version`` when the workflow gives it and ``config_hash``, the sha256 of the
    canonical sweep ``config`` (:func:`vesiclecore.provenance.config_hash`), when given. The runs' own ids
    and config hashes are the variables ``run_id`` and ``config_hash``.
    """
    run_by = f", run by Snakemake {snakemake_version}" if snakemake_version else ""
    attrs = _file_attributes("sweep", "vesicle-sweeps: sweep dataset",
                             f"analysis.sweep.write_sweep{run_by}")
    if snakemake_version:
        attrs["snakemake_version"] = str(snakemake_version)
    if config is not None:
        attrs["config_hash"] = config_hash(config)
    return attrs
