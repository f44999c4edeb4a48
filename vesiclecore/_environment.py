"""Process-wide environment policy, set before Numba, NumPy's BLAS or pyFFTW load.

Imported by the package's ``__init__`` and free of Numba, so that the parameter contract
(:mod:`vesiclecore.config`, :mod:`vesiclecore.shapes`, :mod:`vesiclecore.grid`) can be imported by
the workflow while it plans a sweep without loading the compiler. Two OpenMP runtimes can share
the process (pyFFTW's wheel ships its own libgomp); with the default active wait policy their
spinning threads fight for the cores, so the passive policy is the default here
(docs/performance.md). Users may override any of these variables in the environment.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
os.environ.setdefault("NUMBA_THREADING_LAYER", "omp")
# BLAS is only used for the small dot products of GMRES: its own thread pool would spin against
# the kernels' threads (a 10⁵-element dot product took 10 ms instead of 20 µs with it).
for _variable in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")



def _source_digest() -> str:
    """Hash of the package's Python sources (the kernels and every helper they inline)."""
    digest = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _key_kernel_cache() -> None:
    """Point Numba's on-disk cache at a directory named after the package's source digest.

    Numba invalidates a cached kernel when its own source file changes, not when a helper it
    inlines from another module does (``grad_at`` of operators.py is compiled into the kernels of
    geometry.py, forces.py, model.py, stokes.py): stale machine code would then be loaded, slow or
    wrong. Keying the directory on all sources makes every edit start a fresh cache. The base is
    ``$NUMBA_CACHE_DIR`` when set (the workflow sets one for all jobs), else
    ``$VESICLE_CACHE_DIR/numba`` (default ``~/.cache/vesicle-sweeps/numba``); processes started by
    this one inherit the keyed directory. Left alone when the directory cannot be written.
    """
    keyed_name = f"kernels-{_source_digest()}"
    base = os.environ.get("NUMBA_CACHE_DIR")
    if base and Path(base).name == keyed_name:
        return
    if not base:
        base = Path(os.environ.get("VESICLE_CACHE_DIR", Path.home() / ".cache" / "vesicle-sweeps"))
        base = str(base / "numba")
    directory = Path(base) / keyed_name
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError:
        return
    if os.access(directory, os.W_OK):
        os.environ["NUMBA_CACHE_DIR"] = str(directory)
        numba_config = sys.modules.get("numba.core.config")
        if numba_config is not None:  # numba was imported first: its config has been read
            numba_config.CACHE_DIR = str(directory)


_key_kernel_cache()
