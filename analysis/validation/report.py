"""The report assembler: measure the configured cases, and write the markdown with its figures.

Each case module returns its :class:`~analysis.validation.section.Section`; this module puts
them together in the order of docs/validation.md: provenance, scope, the summary table, the
findings ("What agrees and what does not"), the sections 1–5 with their figures, and the
interpretation. The prose around them is in ``templates/report.md``.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from pathlib import Path

from analysis.files import atomic_path
from analysis.validation import text
from analysis.validation.equilibrium import equilibrium_results, equilibrium_section
from analysis.validation.equilibrium_catalog import (
    catalog_equilibrium_results,
    catalog_equilibrium_section,
)
from analysis.validation.inextensibility import (
    inextensibility_results,
    inextensibility_section,
    runs_at_rest,
)
from analysis.validation.prose import render
from analysis.validation.section import Section
from analysis.validation.sphere import sphere_results, sphere_section
from analysis.validation.tank_treading import tank_treading_results, tank_treading_section
from analysis.validation.tumbling import tumbling_results, tumbling_section

__all__ = ["build_report"]

log = logging.getLogger("analysis.validation")


def _sections(vconfig: Mapping, plan: Mapping, runs_dir, bisections, figures_dir: Path
              ) -> list[Section]:
    """Measure every configured case, then draw and write its section, in the report's order."""
    cases = vconfig["cases"]
    sphere = sphere_results(plan, runs_dir) if "sphere" in cases else None
    from_catalog = "catalog" in (cases.get("equilibrium") or {})
    equilibrium = None
    if from_catalog:
        catalog = catalog_equilibrium_results(cases["equilibrium"]["catalog"],
                                              float(cases["equilibrium"].get("tolerance", 0.01)))
    elif "equilibrium" in cases:
        equilibrium = equilibrium_results(plan, runs_dir,
                                          float(cases["equilibrium"].get("tolerance", 0.03)))
    tank = tank_treading_results(plan, runs_dir) if "tank_treading" in cases else None
    tumbling = tumbling_results(bisections) if "tumbling" in cases else []
    inext = inextensibility_results(plan, runs_dir) if "inextensibility" in cases else None
    sections = []
    if sphere is not None:
        sections.append(sphere_section(sphere, figures_dir))
    if from_catalog:
        sections.append(catalog_equilibrium_section(catalog, figures_dir))
    elif equilibrium is not None:
        sections.append(equilibrium_section(equilibrium, figures_dir))
    if tank is not None:
        sections.append(tank_treading_section(tank, figures_dir))
    if tumbling:
        sections.append(tumbling_section(tumbling, figures_dir))
    if inext is not None:
        sections.append(inextensibility_section(inext, runs_at_rest(sphere, equilibrium),
                                                figures_dir))
    return sections


def build_report(vconfig: Mapping, plan: Mapping, runs_dir, bisections, report_path,
                 figures_dir, notes: str | None = None) -> Path:
    """Measure every case, draw the figures and write the markdown report; return its path.

    Parameters
    ----------
    vconfig : the validation config (config/validation.yaml layout).
    plan : ``validation_plan.build_plan(vconfig)``: runs (parameters, uses) and bisections.
    runs_dir : directory with ``runs/<run_id>.nc`` (results/validation/<name>).
    bisections : the bisection records written by the ``validation_bisect`` rule.
    report_path : the markdown file to write; figures_dir : its figure directory (created).
    notes : optional markdown appended as a last section ("Interpretation"); the config's
        ``scope`` (markdown) becomes a section after the provenance.
    """
    report_path = Path(report_path)
    figures_dir = Path(figures_dir)
    figures_dir.mkdir(parents=True, exist_ok=True)
    link = Path(figures_dir.name) if figures_dir.parent == report_path.parent else figures_dir
    name = vconfig["name"]
    lines = [render("report", "provenance", title=vconfig.get("title", name), name=name,
                    description=vconfig.get("description", "").strip()), ""]
    if vconfig.get("scope"):
        lines += [render("report", "scope", scope=str(vconfig["scope"]).strip()), ""]
    body, summary_rows, findings = [], [], []
    for section in _sections(vconfig, plan, runs_dir, bisections, figures_dir):
        body += section.body
        if section.figure:
            body += ["", f"![{section.caption}]({(link / section.figure).as_posix()})", ""]
        summary_rows += section.summary_rows
        findings += section.findings
    lines += [render("report", "summary"), "",
              text.table(["case", "quantity", "ours", "reference", "source", "rel. error"],
                         summary_rows), "",
              render("report", "findings"), ""]
    lines += [f"- {finding}" for finding in findings]
    lines += [""] + body
    if notes:
        lines += ["", render("report", "interpretation", notes=notes.strip())]
    with atomic_path(report_path) as tmp:
        Path(tmp).write_text("\n".join(lines) + "\n")
    log.info("validation report written to %s", report_path)
    return report_path
