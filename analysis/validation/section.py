"""What each validation case hands the report assembler, and how its figure is saved."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from analysis.files import save_figure

__all__ = ["Section", "save_png"]


@dataclass
class Section:
    """One case of the report.

    ``body``: the markdown lines of the case's own section (joined with newlines; an element may
    hold several lines); ``summary_rows``: its rows of the summary table (case, quantity, ours,
    reference, source, rel. error); ``findings``: its sentences for "What agrees and what does
    not"; ``figure``: the figure's file name in the figure directory (None when there is nothing
    to draw) and ``caption``, shown at the end of ``body``.
    """

    body: list[str] = field(default_factory=list)
    summary_rows: list[list[str]] = field(default_factory=list)
    findings: list[str] = field(default_factory=list)
    figure: str | None = None
    caption: str = ""


def save_png(fig, figures_dir: Path, name: str) -> str:
    """Write ``name.png`` (the committed report keeps PNG only) and return its file name."""
    if fig.get_layout_engine() is not None:
        fig.draw_without_rendering()
        fig.set_layout_engine("none")
    save_figure(fig, Path(figures_dir) / name, formats=("png",), dpi=110)
    return f"{name}.png"
