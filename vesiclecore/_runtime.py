"""Process-wide runtime policy: threading layer, OpenMP wait policy, the Numba compile wrapper.

Imported first by the package so that the environment is set before Numba, NumPy's BLAS or pyFFTW
load their thread pools. Two OpenMP runtimes can share the process (pyFFTW's wheel ships its own
libgomp); with the default active wait policy their spinning threads fight for the cores, so the
passive policy is the default here (PERFORMANCE_NOTES.md). Users may override any of these
variables in the environment.
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
import types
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

import numba  # noqa: E402

__all__ = ["jit", "jit_inline", "jit_point", "jit_parallel", "set_threads", "get_threads"]

#: Compile policy shared by all kernels: cached on disk so that every job of a sweep reuses the
#: machine code; fastmath restricted to flags that keep NaN/Inf semantics (blow-up detection relies
#: on NaN propagating).
_FASTMATH = {"nsz", "arcp", "contract", "reassoc"}


def jit(func):
    """Compile a serial kernel (module-level, cached)."""
    return numba.njit(cache=True, fastmath=_FASTMATH, nogil=True)(func)


def jit_inline(func):
    """Compile a small point-wise helper that is inlined into the kernels calling it.

    Inlining at Numba's IR level (``inline="always"``) removes the call and the tuple packing per
    grid point that the separately compiled helper costs inside the stencil loops.
    """
    return numba.njit(inline="always", fastmath=_FASTMATH, nogil=True)(func)


def jit_point(func):
    """Compile the per-point body of a periodic stencil kernel for the row loop of the kernels.

    Returns ``(inlined, called)``. The kernels run each x row as its interior ``k = 1 … N−2``
    with the neighbours ``k ± 1`` written as affine indices, which LLVM vectorises, through the
    inlined body, and the two periodic ends ``k = 0`` and ``k = N−1`` (neighbours wrapped through
    the index tables) through the separately compiled one, so the body's machine code appears
    twice instead of three times. With the wrapped neighbour tables inside the row loop the
    compiler emits gathers and the kernels ran 2.5–3× slower (measured on the Laplacian and the
    curvature kernel at 64³).
    """
    inlined = numba.njit(inline="always", fastmath=_FASTMATH, nogil=True)(func)
    called = numba.njit(cache=True, fastmath=_FASTMATH, nogil=True)(func)
    return inlined, called


def jit_parallel(func):
    """Compile a grid kernel whose outer loop is a ``numba.prange``, serial and threaded.

    Two machine-code variants are built from the one Python function and chosen per call by the
    current thread count: with one thread the serial variant is 2–2.5× faster than the threaded
    one (the parallel transform of the loop nest costs vectorisation), so the threaded variant is
    only used when threads are asked for. The threaded variant is compiled from a renamed copy of
    the function so that the two do not share one cache entry (numba issue #6845).
    """
    serial = numba.njit(cache=True, fastmath=_FASTMATH, nogil=True)(func)
    renamed = types.FunctionType(func.__code__, func.__globals__, func.__name__ + "_threaded",
                                 func.__defaults__, func.__closure__)
    renamed.__qualname__ = func.__qualname__ + "_threaded"
    renamed.__module__ = func.__module__
    renamed.__doc__ = func.__doc__
    threaded = numba.njit(cache=True, fastmath=_FASTMATH, nogil=True, parallel=True)(renamed)

    @functools.wraps(func)
    def kernel(*args):
        if numba.get_num_threads() > 1:
            return threaded(*args)
        return serial(*args)

    kernel.serial = serial
    kernel.threaded = threaded
    kernel.py_func = func
    return kernel


def set_threads(threads: int) -> None:
    """Set the number of threads the parallel kernels use (≤ NUMBA_NUM_THREADS)."""
    threads = int(threads)
    if threads < 1:
        raise ValueError(f"threads = {threads}: must be an integer >= 1")
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


def get_threads() -> int:
    """Return the number of threads the parallel kernels use."""
    return numba.get_num_threads()
