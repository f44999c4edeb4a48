"""Number formatting and markdown tables of the validation report.

Every formatter shows a missing value (None or NaN) as "—". Angles are passed in rad and shown
in degrees; fractions are shown as percentages.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["number", "percent", "percent2", "rate", "degrees", "wall_time", "listed", "table",
           "yes_no", "verb"]


def number(value, digits: int = 4) -> str:
    """Format a number for a table: integers as such, floats to ``digits`` significant digits."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{value:.{digits}g}"


def percent(value) -> str:
    """A signed fraction as a percentage with one decimal ("+1.2 %")."""
    return "—" if value is None or not math.isfinite(value) else f"{100 * value:+.1f} %"


def percent2(value) -> str:
    """A percentage with two decimals, for drifts of a few tenths of a per cent."""
    if value is None or not math.isfinite(value):
        return "—"
    return "0.00 %" if abs(value) < 5e-5 else f"{100 * value:+.2f} %"


def rate(value) -> str:
    """A signed rate with two decimals (0.00 for |value| < 0.005, never "-0.00")."""
    if value is None or not math.isfinite(value):
        return "—"
    return "0.00" if abs(value) < 0.005 else f"{value:+.2f}"


def degrees(value) -> str:
    """An angle given in rad, shown in degrees with one decimal."""
    return "—" if value is None or not math.isfinite(value) else f"{math.degrees(value):.1f}°"


def wall_time(seconds) -> str:
    """A wall time in whole seconds."""
    return "—" if seconds is None or not math.isfinite(seconds) else f"{seconds:.0f} s"


def listed(values, fmt=number) -> str:
    """The values formatted with ``fmt`` and joined with ", "."""
    return ", ".join(fmt(v) for v in values)


def table(header: list[str], rows: list[list]) -> str:
    """A markdown table (one string, lines joined with newlines)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def yes_no(flag) -> str:
    """A verdict cell: yes, no, or undecided when a value was missing (``flag`` None)."""
    return "undecided (missing values)" if flag is None else ("yes" if flag else "no")


def verb(flag, yes: str, no: str) -> str:
    """``yes`` or ``no`` for a verdict in a sentence; a note when undecided (``flag`` None)."""
    return "(undecided: values missing)" if flag is None else (yes if flag else no)
