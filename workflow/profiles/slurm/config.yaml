# SLURM profile: `snakemake --workflow-profile workflow/profiles/slurm` on the cluster's login node.
# Needs snakemake-executor-plugin-slurm (a dependency of the project). Every job is one sbatch
# submission; the results/ directory and the solver's caches must be on a shared filesystem.

executor: slurm
# At most this many jobs queued or running at once (be kind to the scheduler).
jobs: 100
# Submit at most this many jobs per second.
max-jobs-per-second: 2
keep-going: true
rerun-triggers: [mtime, params, input]
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
# Shared filesystems can show a job's files on the login node only after a while.
latency-wait: 60
# Resubmit a job the cluster lost (node failure); simulations record solver failures themselves.
retries: 1

default-resources:
  # Placeholders: replace with your partition and account (sinfo -s, sacctmgr show assoc user=$USER).
  slurm_partition: "CHANGE_ME_partition"
  slurm_account: "CHANGE_ME_account"
  # Fallbacks for rules without their own estimate; simulate requests the solver's memory
  # estimate as mem_mb and a runtime (minutes) from its grid and end time (config.yaml:
  # resource_model; simulate.max_mem_mb refuses runs no node can hold, docs/workflow.md).
  mem_mb: 2000
  runtime: 30

# Per-rule overrides, e.g. a partition for long simulations:
# set-resources:
#   simulate:
#     slurm_partition: "long"
