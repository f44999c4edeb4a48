"""Test-session settings shared by all test packages.

Kernels are compiled once per machine into Numba's on-disk cache (``cache=True``), so later test
sessions and the workflow's subprocesses reuse them. Tests run single-threaded: on a shared 2-core
machine a 2-thread run can collapse when another process holds a core (docs/performance.md,
"Machine facts behind the design").
"""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
