"""docs/phase_diagram.md: the regime map of a λ × C_κ sweep, from the runs that have finished.

:func:`write_phase_diagram_report` combines the summaries that exist (a map of many long runs is
computed over several sessions: the report shows what ran and lists what is left), draws the
regime map λ × C_κ with the Keller–Skalak and small-deformation thresholds
(:func:`analysis.phase_diagram.plot_regime_map`) and writes the table of
:func:`analysis.regime_table.regime_table`. The workflow's ``phase_diagram_report`` rule calls it
(docs/workflow.md).
"""

from __future__ import annotations

import logging
import os
from collections import Counter
from pathlib import Path

from analysis.phase_diagram import plot_regime_map
from analysis.regime_table import regime_table, regime_table_markdown
from analysis.sweep import combine_summaries

__all__ = ["write_phase_diagram_report"]

log = logging.getLogger(__name__)


def _planned_text(missing: list[dict]) -> str:
    if not missing:
        return "Every run of the config has finished.\n"
    lines = [f"{len(missing)} run(s) of the config have not finished yet (λ, C_κ):",
             ", ".join(f"({run['viscosity_ratio']:g}, {run['capillary_number']:g})"
                       for run in missing) + "."]
    return "\n".join(lines) + "\n"


def write_phase_diagram_report(summaries: dict[str, dict], report_path, figure_directory,
                               title: str, preamble: str = "") -> Path:
    """Write the report for the runs of ``summaries`` whose summary file exists.

    Parameters
    ----------
    summaries : summary path → the run's sweep coordinates (``viscosity_ratio``,
        ``capillary_number``, ...), for every shear run of the config.
    report_path : the Markdown file to write (docs/phase_diagram.md).
    figure_directory : where the regime map goes (PNG and SVG); linked relative to the report.
    title, preamble : the report's heading and the text under it (what the config is, how to run).
    """
    report_path = Path(report_path)
    figure_directory = Path(figure_directory)
    figure_directory.mkdir(parents=True, exist_ok=True)
    present = [path for path in summaries if Path(path).exists()]
    missing = sorted((coords for path, coords in summaries.items() if not Path(path).exists()),
                     key=lambda run: (run["capillary_number"], run["viscosity_ratio"]))
    sections = [f"# {title}\n", preamble.strip() + "\n" if preamble else ""]
    if present:
        sweep = combine_summaries(present)
        table = regime_table(sweep)
        counts = Counter(table["regime"])
        paths = plot_regime_map(sweep, "capillary_number", "viscosity_ratio",
                                figure_directory / "regime_map")
        image = Path(os.path.relpath(paths[0], report_path.parent))
        sections += [
            "## Regime map\n",
            f"![regimes over λ and C_κ]({image.as_posix()})\n",
            ", ".join(f"{count} {name.replace('_', '-')}" for name, count in
                      sorted(counts.items())) + f" of {len(table)} finished run(s).\n",
            "## Runs\n",
            regime_table_markdown(table),
        ]
    else:
        sections.append("No run of the config has finished yet.\n")
    sections += ["## Not yet run\n", _planned_text(missing)]
    report_path.parent.mkdir(parents=True, exist_ok=True)
    report_path.write_text("\n".join(section for section in sections if section))
    log.info("wrote %s (%d of %d runs)", report_path, len(present), len(summaries))
    return report_path
