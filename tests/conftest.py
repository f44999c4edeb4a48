"""Test-session settings shared by all test packages.

Kernels are compiled once per machine into Numba's on-disk cache (``cache=True``), so later test
sessions and the workflow's subprocesses reuse them. Tests run single-threaded: on a shared 2-core
machine a 2-thread run can collapse when another process holds a core (docs/performance.md,
"Machine facts behind the design").

When the suite runs in several worker processes (pytest-xdist), the kernels are compiled once, by
``vesicle warmup`` in one process, before the first test that may run them: otherwise every worker
and every solver subprocess started before the cache is filled compiles the same kernels side by
side (25-30 s each on an idle core). With empty caches this still compiles everything from scratch,
it only does so once; the warm-up's lock and stamp live in the session's own temporary directory,
so nothing of an earlier session is trusted.

The session's order (``pytest_collection_modifyitems``) is what xdist hands out
(pyproject.toml: ``--dist loadgroup --no-loadscope-reorder``): first the real sweep of
tests/workflow/test_sweep.py, the longest test, whose worker compiles the kernels; then the tests
that never run the solver (the workflow's planning, dry runs and stand-in solvers), which the
other workers run meanwhile; then the rest.
"""

import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

TESTS = Path(__file__).resolve().parent
#: The workflow's tests plan, dry-run and run stand-in solvers; only the real sweep runs the solver.
WORKFLOW_TESTS = TESTS / "workflow"
SWEEP_TESTS = WORKFLOW_TESTS / "test_sweep.py"


def _may_run_the_solver(path) -> bool:
    """Whether the tests of the module at ``path`` may run compiled kernels (here or in a child)."""
    path = Path(path).resolve()
    return path == SWEEP_TESTS or not path.is_relative_to(WORKFLOW_TESTS)


def pytest_collection_modifyitems(items):
    """The sweep first, then the tests that never run the solver, then the rest (stable)."""
    def rank(item):
        if Path(item.path).resolve() == SWEEP_TESTS:
            return 0
        return 2 if _may_run_the_solver(item.path) else 1

    items.sort(key=rank)


@pytest.fixture(scope="session")
def compiled_kernels(tmp_path_factory):
    """Compile the solver's kernels into the session's cache once, for all workers.

    Only where it pays: in a session of several workers whose collected tests import the solver.
    The first worker runs ``vesicle warmup`` under the lock of vesicle_workflow.warmup, the others
    wait for it and then load the kernels from the cache; so do the solver subprocesses the tests
    start. A failing warm-up is not an error of the session: each test then compiles what it
    needs and fails on its own.
    """
    if int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")) < 2:
        return
    if "vesiclecore.simulation" not in sys.modules:  # no collected test module uses the solver
        return
    from vesicle_workflow.warmup import ensure_warm

    session_dir = tmp_path_factory.getbasetemp().parent  # shared by the session's workers
    with open(session_dir / "kernel-warmup.log", "a") as log:
        try:
            ensure_warm([sys.executable, "-m", "vesiclecore.cli", "warmup"], log,
                        session_dir / "kernel-cache-stamps")
        except RuntimeError as error:
            print(f"kernel warm-up failed, the tests compile what they need: {error}", file=log)


@pytest.fixture(scope="module", autouse=True)
def _kernels_before_the_solver(request):
    """Before the module fixtures and tests of a module that may run the solver: the kernels."""
    if _may_run_the_solver(request.path):
        request.getfixturevalue("compiled_kernels")
