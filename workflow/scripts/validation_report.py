"""Snakemake adapter of rule ``validation_report``: build docs/validation.md and its figures."""

from adapter import read_json, setup_logging

from analysis.validation import build_report


def main(smk) -> None:
    setup_logging(smk.log[0])
    bisections = [read_json(path) for path in smk.input.bisections]
    build_report(
        smk.params.validation_config,
        smk.params.plan,
        runs_dir=smk.params.runs_dir,
        bisections=bisections,
        report_path=smk.output.report,
        figures_dir=smk.output.figures,
        notes=smk.params.validation_config.get("notes"),
    )


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
