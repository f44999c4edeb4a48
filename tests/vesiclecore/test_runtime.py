"""The kernel cache is keyed on the package sources, so an edited helper never loads stale code."""

import os
import subprocess
import sys
from pathlib import Path

from vesiclecore import _environment


def _cache_dir_seen_by_a_new_process(env):
    code = "import vesiclecore, numba; print(numba.config.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    return Path(out.stdout.strip())


def test_kernel_cache_directory_is_keyed_on_the_sources(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    seen = _cache_dir_seen_by_a_new_process(env)
    assert seen == tmp_path / f"kernels-{_environment._source_digest()}"
    # a process started by that one keeps the keyed directory (no second level)
    assert _cache_dir_seen_by_a_new_process(dict(env, NUMBA_CACHE_DIR=str(seen))) == seen


def test_source_digest_changes_with_any_source(tmp_path, monkeypatch):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "operators.py").write_text("def grad_at(): return 1\n")
    (package / "_environment.py").write_text("")
    monkeypatch.setattr(_environment, "__file__", str(package / "_environment.py"))
    before = _environment._source_digest()
    (package / "operators.py").write_text("def grad_at(): return 2\n")
    assert _environment._source_digest() != before
