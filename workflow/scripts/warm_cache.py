"""Snakemake adapter of rule ``warm_cache``: fill the solver's compiled-kernel cache once.

``vesicle warmup`` compiles every Numba kernel of the solver on a tiny grid and caches it, so that
the simulations, started in parallel afterwards, load machine code instead of compiling it side by
side. A failure here means the solver does not run at all, and stops the workflow (unlike a failed
simulation, which is a recorded outcome).
"""

import shlex
import subprocess
import sys

from adapter import setup_logging
from simulate import solver_command


def main(smk) -> None:
    log = setup_logging(smk.log[0])
    command = [*solver_command(smk.config["simulate"]["command"]), "warmup"]
    log.info("warming the kernel cache: %s", shlex.join(command))
    sys.stderr.flush()
    done = subprocess.run(command, stdout=sys.stderr, stderr=sys.stderr, check=False)
    if done.returncode != 0:
        raise SystemExit(f"`{shlex.join(command)}` failed (exit {done.returncode}); see the log")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821  (injected by Snakemake's script directive)
