"""Snakemake adapter of rule ``threshold_report``: finished shear summaries ->
``docs/threshold.md`` and its figures."""

from adapter import report_provenance, write_finished_runs_report

COMMAND = "snakemake --cores all --configfile {configs} threshold_report"


def _preamble(configfiles, parameters) -> str:
    from analysis.variables import SWEEP_AXES

    return report_provenance(COMMAND, configfiles, parameters, excluded=SWEEP_AXES) + (
        " λ_c of each width comes from the settled tank-treading angles (`analysis.threshold`): "
        "the Keller–Skalak form B(λ) = r + (1 − r²)/(r[1 + f2(λ − 1)]) fitted to B = 1/cos 2θ, "
        "where B = 1; its uncertainty is the largest distance to the near-threshold roots of "
        "θ²(λ) (the line through the two largest λ, the parabola through the three largest). The "
        "bounds are what the verdicts alone prove: the largest λ that tank-treads at θ > 0 and "
        "the smallest that tumbles, swings or settles at θ ≤ 0. The limit ε → 0 is a line in ε "
        "weighted by those uncertainties, of λ_c and, beside it, of the coupling "
        "1/(λ_c − 1) = r f2; both are linear in ε to first order, and where they differ, the "
        "difference is the extrapolation's systematic error. Keller–Skalak: the rigid prolate "
        "spheroid of the same "
        "τ (docs/references.md). Wall times on one core."
    )


def main(smk) -> None:
    write_finished_runs_report(
        smk, "analysis.threshold_report:write_threshold_report",
        title="The tumbling threshold and its sharp-interface limit",
        preamble=_preamble(list(smk.params.configfiles), dict(smk.params.parameters)))


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
