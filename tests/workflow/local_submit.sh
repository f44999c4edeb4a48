#!/usr/bin/env bash
# Submit command for the cluster-generic executor in the tests: plays the part of `sbatch` on
# this machine. Starts the job script as an independent background process (its own session, no
# terminal, no inherited stdin), records the submission, and prints a job id at once, as a batch
# scheduler does. Snakemake then learns the job's end from the job script's marker files.
set -euo pipefail
jobscript="$1"
log_dir="${SUBMIT_LOG_DIR:?set by the test}"
mkdir -p "$log_dir"
id="$(date +%s%N)-$$"
setsid bash "$jobscript" > "$log_dir/$id.out" 2>&1 < /dev/null &
echo "$id $(basename "$jobscript")" >> "$log_dir/submissions.txt"
echo "$id"
