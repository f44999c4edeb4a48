"""Snakemake adapter of rule ``warm_cache``: fill the solver's compiled-kernel cache once.

Runs the solver CLI on one tiny case per code path of the sweep (rule params), in a scratch
directory, so that the Numba kernels every simulation needs are compiled and cached before the
simulations start in parallel. A failure here is an installation problem (the solver does not
start at all) and stops the workflow, unlike a failed simulation.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

from adapter import setup_logging, write_yaml
from simulate import solver_command

#: The smallest grid the solver's kernels run on; compiled code does not depend on the size.
TINY = {"grid_points": 16, "box_length": 4.0, "interface_width": 0.4, "reduced_volume": 0.9}


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    prefix = solver_command(smk.config["simulate"]["command"])
    with tempfile.TemporaryDirectory(prefix="warm_cache-") as scratch:
        for number, case in enumerate(smk.params.cases):
            config = Path(scratch) / f"case{number}.yaml"
            write_yaml(config, {**TINY, **case, "end_time": 0.002, "output_interval": 0.001})
            command = [
                *prefix,
                "run",
                "--config",
                str(config),
                "--output",
                str(Path(scratch) / f"case{number}.nc"),
                "--threads",
                "1",
            ]
            log.info("warming %s: %s", case, shlex.join(command))
            sys.stderr.flush()
            done = subprocess.run(command, stdout=sys.stderr, stderr=sys.stderr, check=False)
            if done.returncode != 0:
                raise SystemExit(f"the solver failed on the warm-up case {case}; see the log above")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
