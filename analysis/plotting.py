"""Figure helpers: headless figures, labels from variable attributes, PNG + SVG output.

Figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas directly, never through
``pyplot``: no global state, no display needed, and a user's interactive backend is left alone.
Labels come from the ``long_name``, ``symbol`` and ``units`` attributes (analysis.variables), so a
figure always says what the files say. Angles (units ``rad``) are displayed in degrees.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from analysis import files
from analysis.variables import METADATA

__all__ = [
    "new_figure",
    "blank_figure",
    "save_figure",
    "axis_label",
    "symbol",
    "display_factor",
    "REGIME_STYLE",
    "VECTOR_FORMAT",
]

#: The vector format written next to every PNG.
VECTOR_FORMAT = "svg"

#: Colour and marker per regime, shared by every figure.
REGIME_STYLE = {
    "failed": ("#7f7f7f", "x"),
    "equilibrium": ("#2ca02c", "o"),
    "tank_treading": ("#1f77b4", "s"),
    "tumbling": ("#d62728", "^"),
    "vacillating_breathing": ("#9467bd", "D"),
    "undetermined": ("#bcbd22", "P"),
}

_UNIT_TEXT = {"1": "", "rad": "deg", "tau_kappa": r"$\tau_\kappa$", "kappa": r"$\kappa$",
              "R": "$R$"}


def new_figure(nrows: int = 1, ncols: int = 1, width_per_panel: float = 4.2,
               height_per_panel: float = 3.4, **subplot_kw):
    """Return (figure, flat list of axes) on an Agg canvas."""
    fig = Figure(figsize=(width_per_panel * ncols, height_per_panel * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, subplot_kw=subplot_kw)
    return fig, list(np.asarray(axes).ravel())


def blank_figure(width: float, height: float):
    """Return an empty figure (inches) on an Agg canvas, for custom subplot layouts."""
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig, path_stem, dpi: int = 150, formats=None) -> list:
    """Write ``path_stem.png`` and ``path_stem.svg`` (or the ``formats`` given) atomically;
    return the paths.

    The constrained layout is computed once and then frozen, so that the two formats share it
    (and the layout is not solved twice).
    """
    if fig.get_layout_engine() is not None:
        fig.draw_without_rendering()
        fig.set_layout_engine("none")
    return files.save_figure(fig, path_stem, formats=formats or ("png", VECTOR_FORMAT), dpi=dpi)


def _attr(da, key: str, name: str) -> str:
    if key == "units" and "nondimensional_unit" in da.attrs:  # units "1": the scale is shown
        return str(da.attrs["nondimensional_unit"])
    if key in da.attrs:
        return str(da.attrs[key])
    entry = METADATA.get(name)
    if entry is None:
        return ""
    return {"long_name": entry[0], "units": entry[1], "symbol": entry[2]}[key]


def symbol(da) -> str:
    """Return the mathtext symbol of a variable ($…$), or its name when it has none."""
    name = str(da.name)
    sym = _attr(da, "symbol", name)
    return f"${sym}$" if sym else name


def display_factor(da) -> float:
    """Return the factor from stored to displayed units (rad → deg, otherwise 1)."""
    return 180.0 / math.pi if _attr(da, "units", str(da.name)) == "rad" else 1.0


def axis_label(da, prefix: str = "") -> str:
    """Return ``"long name, $symbol$ (units)"`` for an axis, from the variable's attributes."""
    name = str(da.name)
    long_name = _attr(da, "long_name", name) or name.replace("_", " ")
    sym = _attr(da, "symbol", name)
    units = _attr(da, "units", name)
    text = prefix + long_name
    if sym:
        text += f", ${sym}$"
    unit_text = _UNIT_TEXT.get(units, units)
    if unit_text:
        text += f" ({unit_text})"
    return text
