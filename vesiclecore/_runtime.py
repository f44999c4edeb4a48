"""The Numba compile wrappers and the kernels' thread count.

The environment they rely on (threading layer, OpenMP wait policy, the kernel cache directory) is
set by :mod:`vesiclecore._environment`, which the package imports before any of its modules.
"""

from __future__ import annotations

import contextlib
import functools
import types

import numba
from numba.core.compiler import CompilerBase, DefaultPassBuilder

from vesiclecore import _environment  # noqa: F401  (the policy must precede numba's first use)

__all__ = ["jit", "jit_inline", "jit_point", "jit_parallel", "set_threads", "get_threads",
           "KERNEL_VARIANTS", "kernel_variant"]

#: The machine-code variants of a grid kernel (:func:`jit_parallel`): ``serial`` (the plain loop
#: nest) and ``threaded`` (Numba's parallel loop nest).
KERNEL_VARIANTS = ("serial", "threaded")
#: The variant every grid kernel runs, when :func:`kernel_variant` forces one (None: each
#: kernel's own choice)
_forced = {"variant": None}

#: Compile policy shared by all kernels: cached on disk so that every job of a sweep reuses the
#: machine code; fastmath restricted to flags that keep NaN/Inf semantics (blow-up detection relies
#: on NaN propagating).
_FASTMATH = {"nsz", "arcp", "contract", "reassoc"}


class _DistinctArraysPipeline(CompilerBase):
    """Numba's nopython pipeline, with the pointer arguments of the compiled function marked
    ``noalias`` (no two array arguments share memory).

    Numba's parallel lowering makes the same assumption for the loop nest of every ``prange``
    kernel (``parfor_lowering``: the gufunc is compiled with the noalias flag unless the kernel's
    own code makes two of its arrays alias), and it is what lets LLVM vectorise a stencil loop
    that writes several arrays: without it the loop needs more run-time overlap checks than
    LLVM will emit. The grid kernels of :func:`jit_parallel` are written for it: every array
    they write is an argument of its own, never also read through another argument.
    """

    def define_pipelines(self):
        self.state.flags.noalias = True
        return [DefaultPassBuilder.define_nopython_pipeline(self.state)]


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

    Two machine-code variants are built from the one Python function: with more than one thread
    the threaded variant runs, with one thread the serial one. The serial loop nest is compiled
    as Numba compiles the threaded one's body: arrays distinct (:class:`_DistinctArraysPipeline`),
    no exceptions from floating-point operations (``error_model="numpy"``: NaN and Inf
    propagate, as the blow-up check expects) and no reference counting (``_nrt=False``: a grid
    kernel allocates nothing). Together these let LLVM vectorise the stencil loops that write
    several arrays, which the plain loop nest did not: the rates kernel and the normal field ran
    2–3× slower serial than threaded on one thread before (docs/performance.md, "Kernel
    variants"). A variant is compiled (and cached) on its first call only, and the serial one
    compiles 2–3× faster than the threaded one. :func:`kernel_variant` forces one variant on
    every kernel, for the comparison of ``vesicle bench``. The threaded variant is compiled from
    a renamed copy of the function so that the two do not share one cache entry (numba issue
    #6845).
    """
    serial = numba.njit(cache=True, fastmath=_FASTMATH, nogil=True, error_model="numpy",
                        _nrt=False, pipeline_class=_DistinctArraysPipeline)(func)
    renamed = types.FunctionType(func.__code__, func.__globals__, func.__name__ + "_threaded",
                                 func.__defaults__, func.__closure__)
    renamed.__qualname__ = func.__qualname__ + "_threaded"
    renamed.__module__ = func.__module__
    renamed.__doc__ = func.__doc__
    threaded = numba.njit(cache=True, fastmath=_FASTMATH, nogil=True, parallel=True)(renamed)

    @functools.wraps(func)
    def kernel(*args):
        forced = _forced["variant"]
        if forced is not None:
            return (serial if forced == "serial" else threaded)(*args)
        if numba.get_num_threads() > 1:
            return threaded(*args)
        return serial(*args)

    kernel.serial = serial
    kernel.threaded = threaded
    kernel.py_func = func
    return kernel


@contextlib.contextmanager
def kernel_variant(name: str):
    """Run every grid kernel of :func:`jit_parallel` as variant ``name`` (one of
    :data:`KERNEL_VARIANTS`) inside the ``with`` block, whatever the thread count."""
    if name not in KERNEL_VARIANTS:
        raise ValueError(f"kernel variant = {name!r}: must be one of {', '.join(KERNEL_VARIANTS)}")
    previous = _forced["variant"]
    _forced["variant"] = name
    try:
        yield
    finally:
        _forced["variant"] = previous


def set_threads(threads: int) -> None:
    """Set the number of threads the parallel kernels use (≤ NUMBA_NUM_THREADS)."""
    threads = int(threads)
    if threads < 1:
        raise ValueError(f"threads = {threads}: must be an integer >= 1")
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


def get_threads() -> int:
    """Return the number of threads the parallel kernels use."""
    return numba.get_num_threads()
