"""Process-wide runtime policy: threading layer, OpenMP wait policy, the Numba compile wrapper.

Imported first by the package so that the environment is set before Numba, NumPy's BLAS or pyFFTW
load their thread pools. Two OpenMP runtimes can share the process (pyFFTW's wheel ships its own
libgomp); with the default active wait policy their spinning threads fight for the cores, so the
passive policy is the default here (PERFORMANCE_NOTES.md). Users may override any of these
variables in the environment.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
os.environ.setdefault("NUMBA_THREADING_LAYER", "omp")
# BLAS is only used for the small dot products of GMRES: its own thread pool would spin against
# the kernels' threads (a 10⁵-element dot product took 10 ms instead of 20 µs with it).
for _variable in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import numba  # noqa: E402

__all__ = ["jit", "jit_parallel", "set_threads", "get_threads"]

#: Compile policy shared by all kernels: cached on disk so that every job of a sweep reuses the
#: machine code; fastmath restricted to flags that keep NaN/Inf semantics (blow-up detection relies
#: on NaN propagating).
_FASTMATH = {"nsz", "arcp", "contract", "reassoc"}


def jit(func):
    """Compile a serial kernel (module-level, cached)."""
    return numba.njit(cache=True, fastmath=_FASTMATH, nogil=True)(func)


def jit_parallel(func):
    """Compile a kernel whose outer loop is a ``numba.prange`` (module-level, cached).

    A function must be compiled with one policy only: serial and parallel variants of the same
    Python function would share one cache entry (numba issue #6845).
    """
    return numba.njit(cache=True, fastmath=_FASTMATH, nogil=True, parallel=True)(func)


def set_threads(threads: int) -> None:
    """Set the number of threads the parallel kernels use (≤ NUMBA_NUM_THREADS)."""
    threads = int(threads)
    if threads < 1:
        raise ValueError(f"threads = {threads}: must be an integer >= 1")
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


def get_threads() -> int:
    """Return the number of threads the parallel kernels use."""
    return numba.get_num_threads()
