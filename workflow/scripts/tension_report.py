"""Snakemake adapter of rule ``tension_report``: the shear runs' files ->
``docs/tension_extension.md``."""

from adapter import report_provenance, setup_logging

COMMAND = "snakemake --cores all --configfile {configs} tension_report"


def main(smk) -> None:
    setup_logging(smk.log[0])
    from analysis.tension_hold import write_tension_report
    from analysis.variables import SWEEP_AXES

    preamble = report_provenance(COMMAND, list(smk.params.configfiles),
                                 dict(smk.params.parameters), excluded=SWEEP_AXES) + (
        " Each run's figures come from its time series (`analysis.tension_hold`): the area "
        "drift is the least-squares slope of A/A(0) − 1 against the strain γt over the second "
        "half of the run, the stretch the largest |∇_s·v| on the φ = 0 surface over that half "
        "(divided by γ) as the run's source reads it (the stencil of Appendix C, or the flow's "
        "exact gradient where the source's gradient is spectral), τ_meas its range over the whole "
        "run. The flow's exact stretch is evaluated at each run's final state "
        "(`vesiclecore.diagnostics.membrane_stretches`); both targets must hold in both "
        "readings. Wall times on one core.")
    write_tension_report(dict(smk.params.run_files), smk.output.report,
                         title="Does the membrane's tension hold under shear?", preamble=preamble)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
