"""pyFFTW plans for the Stokes solver, with FFTW wisdom reused across runs.

FFTW_MEASURE planning costs 0.1–0.6 s per plan cold but ≈ 0.2 ms with imported wisdom
(docs/performance.md), and every job of a sweep is a new process: wisdom is stored in one file per
machine under ``$VESICLE_CACHE_DIR`` (default ``~/.cache/vesicle-sweeps``), written atomically so
concurrent jobs never read a half-written file.
"""

from __future__ import annotations

import logging
import os
import pickle
from pathlib import Path

import numpy as np
import pyfftw

from vesiclecore.io import atomic_path

__all__ = ["make_plans", "cache_directory", "PLANNING_FLAGS"]

log = logging.getLogger(__name__)

PLANNING_FLAGS = {"measure": "FFTW_MEASURE", "estimate": "FFTW_ESTIMATE", "patient": "FFTW_PATIENT"}
_wisdom_loaded = False


def cache_directory() -> Path:
    """Return the directory holding FFTW wisdom (created on demand)."""
    path = Path(os.environ.get("VESICLE_CACHE_DIR", Path.home() / ".cache" / "vesicle-sweeps"))
    path.mkdir(parents=True, exist_ok=True)
    return path


def _wisdom_file() -> Path:
    return cache_directory() / "fftw_wisdom.pickle"


def _load_wisdom() -> None:
    global _wisdom_loaded
    if _wisdom_loaded:
        return
    _wisdom_loaded = True
    path = _wisdom_file()
    if not path.exists():
        return
    try:
        with open(path, "rb") as handle:
            pyfftw.import_wisdom(pickle.load(handle))
    except Exception as error:  # a corrupt cache must never stop a run: plan afresh
        log.warning("ignoring unreadable FFTW wisdom %s (%s)", path, error)


def _save_wisdom() -> None:
    path = _wisdom_file()
    try:
        with atomic_path(path) as tmp, open(tmp, "wb") as handle:
            pickle.dump(pyfftw.export_wisdom(), handle)
    except OSError as error:
        log.warning("could not save FFTW wisdom to %s (%s)", path, error)


def make_plans(real_in: np.ndarray, spectrum: np.ndarray, real_out: np.ndarray, threads: int,
               planning: str = "measure"):
    """Return (forward plans, backward plans, planning) for 3 components.

    Forward plan c: real_in[c] → spectrum[c] (r2c); backward plan c: spectrum[c] → real_out[c]
    (c2r, which destroys spectrum[c]). Planning overwrites the arrays: call before filling them.
    """
    if planning not in PLANNING_FLAGS:
        raise ValueError(
            f"fftw_planning = {planning!r}: must be one of {', '.join(sorted(PLANNING_FLAGS))}"
        )
    _load_wisdom()
    flags = (PLANNING_FLAGS[planning],)
    axes = (0, 1, 2)
    forward = [
        pyfftw.FFTW(real_in[c], spectrum[c], axes=axes, direction="FFTW_FORWARD", flags=flags,
                    threads=threads)
        for c in range(3)
    ]
    backward = [
        pyfftw.FFTW(spectrum[c], real_out[c], axes=axes, direction="FFTW_BACKWARD", flags=flags,
                    threads=threads)
        for c in range(3)
    ]
    if planning != "estimate":
        _save_wisdom()
    return forward, backward, planning
