"""The table of a regime sweep: one row per shear run, with its regime, its settled numbers and
the Keller–Skalak prediction for the prolate spheroid of the same reduced volume.

:func:`regime_table` builds it from the sweep dataset (analysis.sweep, one entry per run along
``run``); :func:`regime_table_markdown` renders it for docs/phase_diagram.md
(:mod:`analysis.phase_diagram_report`). Angles in degrees, times in τ_κ, wall times in minutes;
γT is the tumbling period (per half-turn) in strain units, C_κ · T (docs/references.md).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import xarray as xr

from analysis import theory
from analysis.sweep import regime_names

__all__ = ["regime_table", "regime_table_markdown"]

#: the columns of :func:`regime_table`, in order, with their Markdown headers
COLUMNS = {
    "viscosity_ratio": "λ",
    "capillary_number": "C_κ",
    "reduced_volume": "τ",
    "interface_width": "ε",
    "regime": "regime",
    "theta_degrees": "θ (°)",
    "keller_skalak_theta_degrees": "θ Keller–Skalak (°)",
    "strain_period": "γT",
    "keller_skalak_strain_period": "γT Keller–Skalak",
    "oscillation_amplitude_degrees": "swing Δθ (°)",
    "oscillation_strain_period": "swing γT_θ",
    "shape_oscillation_amplitude": "breathing Δa₁ (R)",
    "settled_start_time": "settled from t (τ_κ)",
    "end_time": "end t (τ_κ)",
    "final_reduced_volume": "τ measured at the end",
    "wall_minutes": "wall (min)",
}


def _keller_skalak(reduced_volume: float, viscosity_ratio: float) -> tuple[float, float]:
    """(θ in degrees or NaN, γT or NaN) of the prolate spheroid of this τ at this λ."""
    if not 0.0 < reduced_volume < 1.0:
        return math.nan, math.nan
    return (math.degrees(theory.keller_skalak_prolate_angle(reduced_volume, viscosity_ratio)),
            theory.keller_skalak_prolate_tumbling_period(reduced_volume, viscosity_ratio))


def regime_table(sweep: xr.Dataset) -> pd.DataFrame:
    """One row per run with C_κ > 0, sorted by (τ, ε, C_κ, λ); the columns of :data:`COLUMNS`.

    θ is given for tank-treading runs (the settled mean), γT for tumbling ones, the swing's
    amplitude and period (strain units) and the long semi-axis's amplitude for swinging
    (vacillating-breathing) ones; every run is listed, failed and undetermined ones included.
    """
    names = regime_names(sweep).values
    rows = []
    for index in range(sweep.sizes["run"]):
        point = sweep.isel(run=index)
        capillary = float(point["capillary_number"])
        if capillary <= 0.0:
            continue
        tau = float(point["reduced_volume"])
        ratio = float(point["viscosity_ratio"])
        regime = str(names[index])
        theta = float(point["inclination_angle"])
        period = float(point["tumbling_period"])
        swinging = regime == "vacillating_breathing"
        swing = float(point["oscillation_amplitude"])
        ks_theta, ks_period = _keller_skalak(tau, ratio)
        wall = float(point["wall_time"]) if "wall_time" in point else math.nan
        rows.append({
            "viscosity_ratio": ratio,
            "capillary_number": capillary,
            "reduced_volume": tau,
            "interface_width": float(point["interface_width"]),
            "regime": regime,
            "theta_degrees": math.degrees(theta) if regime == "tank_treading" else math.nan,
            "keller_skalak_theta_degrees": ks_theta,
            "strain_period": capillary * period if regime == "tumbling" else math.nan,
            "keller_skalak_strain_period": ks_period,
            "oscillation_amplitude_degrees": math.degrees(swing) if swinging else math.nan,
            "oscillation_strain_period": capillary * float(point["oscillation_period"])
            if swinging else math.nan,
            "shape_oscillation_amplitude": float(point["shape_oscillation_amplitude"])
            if swinging else math.nan,
            "settled_start_time": float(point["settled_start_time"]),
            "end_time": float(point["end_time"]),
            "final_reduced_volume": float(point["final_reduced_volume"]),
            "wall_minutes": wall / 60.0,
        })
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    return table.sort_values(["reduced_volume", "interface_width", "capillary_number",
                              "viscosity_ratio"], ignore_index=True)


def _cell(value) -> str:
    if isinstance(value, str):
        return value.replace("_", "-")
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "–"
    return f"{value:.4g}"


def regime_table_markdown(table: pd.DataFrame) -> str:
    """The table as a Markdown pipe table (NaN shown as –, regimes with hyphens)."""
    lines = ["| " + " | ".join(COLUMNS[name] for name in table.columns) + " |",
             "|" + "---|" * len(table.columns)]
    for _, row in table.iterrows():
        lines.append("| " + " | ".join(_cell(row[name]) for name in table.columns) + " |")
    return "\n".join(lines) + "\n"
