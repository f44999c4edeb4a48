"""Keep the solver's compiled-kernel cache warm: compile once, then every job loads it.

Every job is a new process, and the solver's Numba kernels take 25-30 s to compile cold but ~1 s to
load from Numba's disk cache. :func:`ensure_warm` runs ``vesicle warmup`` once per *solver
fingerprint* (its sources, Numba, Python and the CPU: what Numba keys its cache on) and records a
stamp; under an exclusive file lock, so that concurrent jobs never compile side by side: the first
one compiles, the others wait for it and then load.

The ``warm_cache`` rule calls it (from workflow/rules/common.smk) before any simulation starts;
the ``simulate`` adapter calls it too, which costs a few ``stat`` calls when the stamp is current
and re-warms the cache once when the solver changed after ``warm_cache`` ran (the rule has no
inputs on purpose, see workflow/rules/simulate.smk).
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import importlib.metadata
import importlib.util
import logging
import os
import platform
import shlex
import subprocess
import sys
from pathlib import Path

log = logging.getLogger(__name__)

#: Where the stamps of warm fingerprints and the lock live, relative to the working directory.
STAMP_DIR = Path("results") / ".kernel_cache_stamps"


def solver_fingerprint() -> str:
    """Return a 12-hex digest of what the compiled kernels depend on (no solver import)."""
    digest = hashlib.sha256()
    spec = importlib.util.find_spec("vesiclecore")
    if spec is not None and spec.submodule_search_locations:
        for directory in spec.submodule_search_locations:
            for path in sorted(Path(directory).glob("*.py")):
                stat = path.stat()
                digest.update(f"{path.name}:{stat.st_size}:{stat.st_mtime_ns};".encode())
    try:
        numba = importlib.metadata.version("numba")
    except importlib.metadata.PackageNotFoundError:
        numba = "none"
    digest.update(f"numba={numba};python={sys.version};cpu={cpu_model()};".encode())
    digest.update(f"cache={os.environ.get('NUMBA_CACHE_DIR', '')}".encode())
    return digest.hexdigest()[:12]


def cpu_model() -> str:
    """Return the CPU model name (Numba's cache entries are specific to it)."""
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


@contextlib.contextmanager
def exclusive_lock(path: Path):
    """Hold an exclusive lock on ``path`` (a lock file); without lock support, go on unlocked."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as handle:
        try:
            fcntl.lockf(handle, fcntl.LOCK_EX)
        except OSError as error:  # e.g. a shared filesystem without lock support
            log.warning("cannot lock %s (%s): warming without a lock", path, error)
        try:
            yield
        finally:
            with contextlib.suppress(OSError):
                fcntl.lockf(handle, fcntl.LOCK_UN)


def ensure_warm(
    command: list[str], stream=None, stamp_dir: str | os.PathLike = STAMP_DIR
) -> bool:
    """Run ``command`` (``vesicle warmup``) unless this solver fingerprint is already warm.

    Returns True when it compiled. Raises ``RuntimeError`` when the warm-up fails: the solver
    does not run at all, which no simulation would survive either.
    """
    stamp_dir = Path(stamp_dir)
    stamp = stamp_dir / f"warm-{solver_fingerprint()}"
    if stamp.exists():
        return False
    with exclusive_lock(stamp_dir / "lock"):
        if stamp.exists():  # another job warmed it while this one waited for the lock
            return False
        stream = stream or sys.stderr
        print(f"warming the kernel cache: {shlex.join(command)}", file=stream, flush=True)
        done = subprocess.run(command, stdout=stream, stderr=stream, check=False)
        if done.returncode != 0:
            raise RuntimeError(f"`{shlex.join(command)}` failed with exit code {done.returncode}")
        stamp.touch()
    return True

