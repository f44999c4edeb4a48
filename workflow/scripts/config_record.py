"""Snakemake adapter of rule ``config_record``: the sweep's configuration -> ``results/config.yaml``."""

from adapter import setup_logging


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    import yaml

    from vesiclecore.io import atomic_path

    header = ("# The configuration of this sweep as Snakemake ran it: "
              + ", ".join(smk.params.configfiles) + ", validated against "
              "workflow/schemas/config.schema.yaml, with the schema's defaults filled in.\n")
    with atomic_path(smk.output[0]) as tmp:
        with open(tmp, "w", encoding="utf-8") as handle:
            handle.write(header)
            yaml.safe_dump(dict(smk.params.config), handle, sort_keys=False, allow_unicode=True)
    log.info("configuration written to %s", smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
