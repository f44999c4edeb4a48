"""The kernel-cache warm-up: once per solver fingerprint, never twice side by side."""

from __future__ import annotations

import subprocess
import sys

from vesicle_workflow import warmup


def counting_command(counter, seconds=0.5):
    """A command that takes a while and counts its runs (stands for `vesicle warmup`)."""
    code = (
        f"import pathlib, time; p = pathlib.Path({str(counter)!r}); time.sleep({seconds!r}); "
        "p.write_text(str(int(p.read_text()) + 1) if p.exists() else '1')"
    )
    return [sys.executable, "-c", code]


def test_warms_once_per_fingerprint(tmp_path):
    counter = tmp_path / "runs"
    log = open(tmp_path / "log", "w")
    assert warmup.ensure_warm(counting_command(counter, 0), log, tmp_path / "stamps") is True
    assert warmup.ensure_warm(counting_command(counter, 0), log, tmp_path / "stamps") is False
    assert counter.read_text() == "1"
    assert (tmp_path / "stamps" / f"warm-{warmup.solver_fingerprint()}").exists()


def test_concurrent_jobs_wait_for_one_warm_up(tmp_path):
    # Jobs are processes (the lock is a POSIX record lock, held per process).
    counter = tmp_path / "runs"
    script = "import sys; from vesicle_workflow import warmup; print(warmup.ensure_warm(%r, sys.stderr, %r))"
    script = script % (counting_command(counter), str(tmp_path / "stamps"))
    jobs = [
        subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True) for _ in range(4)
    ]
    results = sorted(job.communicate()[0].strip() for job in jobs)
    assert counter.read_text() == "1"
    assert results == ["False", "False", "False", "True"]


def test_failed_warm_up_raises_and_leaves_no_stamp(tmp_path):
    import pytest

    with pytest.raises(RuntimeError, match="exit code 3"):
        warmup.ensure_warm(
            [sys.executable, "-c", "raise SystemExit(3)"], open(tmp_path / "l", "w"), tmp_path / "stamps"
        )
    assert not list((tmp_path / "stamps").glob("warm-*"))


def test_fingerprint_is_stable_and_short():
    assert warmup.solver_fingerprint() == warmup.solver_fingerprint()
    assert len(warmup.solver_fingerprint()) == 12
