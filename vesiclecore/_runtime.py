"""The Numba compile wrappers and the kernels' thread count.

The environment they rely on (threading layer, OpenMP wait policy, the kernel cache directory) is
set by :mod:`vesiclecore._environment`, which the package imports before any of its modules.
"""

from __future__ import annotations

import functools
import types

import numba

from vesiclecore import _environment  # noqa: F401  (the policy must precede numba's first use)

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
