"""Snakemake adapter of rule ``phase_diagram_report``: finished shear summaries ->
``docs/phase_diagram.md`` and its regime map."""

from adapter import report_provenance, write_finished_runs_report

COMMAND = ("snakemake --cores all --configfile {configs} "
           "phase_diagram_report")


def _preamble(configfiles, parameters) -> str:
    from analysis.variables import SWEEP_AXES

    excluded = [axis for axis in SWEEP_AXES if axis != "interface_width"]  # ε is fixed here
    return report_provenance(COMMAND, configfiles, parameters, excluded) + (
        " Regimes as classified by `analysis.regimes` (docs/analysis.md); the Keller–Skalak "
        "columns are those of the prolate spheroid of the run's reduced volume "
        "(docs/references.md). θ in degrees, γT the time per half-turn in strain units, times in "
        "τ_κ, wall times in minutes on one core."
    )


def main(smk) -> None:
    write_finished_runs_report(
        smk, "analysis.phase_diagram_report:write_phase_diagram_report",
        title="Regime map: viscosity ratio × capillary number",
        preamble=_preamble(list(smk.params.configfiles), dict(smk.params.parameters)))


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
