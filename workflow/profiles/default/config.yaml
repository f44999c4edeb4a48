# Default profile for local runs: `snakemake --workflow-profile workflow/profiles/default`.
# (Snakemake picks a workflow profile up by itself only from profiles/default next to the Snakefile
# or in the working directory; a link profiles/default -> workflow/profiles/default makes plain
# `snakemake` use this one.)

# All cores of this machine; each simulation takes simulate.threads of them (config.yaml).
cores: all
# A failed job must not stop the independent ones (simulations record their own failures and
# exit 0, so this matters for infrastructure failures such as a full disk).
keep-going: true
# Re-run a job when its inputs are newer (mtime), its set of inputs changed (input) or its
# parameters changed (params). Not on `code` or `software-env`: editing an adapter's comments or
# reinstalling a package must not silently re-run hours of simulations; use --forcerun for that.
rerun-triggers: [mtime, params, input]
# Jobs interrupted by a crash of Snakemake itself are re-run instead of refusing to start.
rerun-incomplete: true
printshellcmds: true
# Progress without the full job listing of every simulation.
show-failed-logs: true
