# vesicle-sweeps: parameter studies of 3D vesicle dynamics (phase-field model of Biben, Kassner &
# Misbah 2005). The sweeps are data in config/config.yaml (validated against
# workflow/schemas/config.schema.yaml); this file only wires the rules together.
#
#   snakemake --cores 2                                        # the default sweep, locally
#   snakemake --cores all --configfile config/other.yaml       # another sweep
#   snakemake --workflow-profile workflow/profiles/default ... # a long sweep (docs/workflow.md, "Profiles")
#   snakemake --workflow-profile workflow/profiles/slurm       # on a SLURM cluster
#
# See docs/workflow.md.

# A sweep config is complete in itself: a --configfile replaces the default one instead of being
# merged into it, because merging would add the default sweeps to every other sweep. Cluster jobs
# receive the same --configfiles, so they rebuild the same run table.
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyze.smk"
include: "workflow/rules/aggregate.smk"


rule all:
    """The sweep dataset, its figures and the equilibrium shape catalog."""
    input:
        final_targets(),
    default_target: True

include: "workflow/rules/validate.smk"

include: "workflow/rules/bench.smk"
