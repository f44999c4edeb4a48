#!/usr/bin/env bash
# Install the project (solver, analysis and the workflow's library) into the freshly created conda
# environment.
# VESICLE_SWEEPS_ROOT is set by workflow/rules/common.smk to the directory of the Snakefile.
set -euo pipefail
python -m pip install --no-deps "${VESICLE_SWEEPS_ROOT:?set by workflow/rules/common.smk}"
