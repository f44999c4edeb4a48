"""Helpers of the workflow tests: run Snakemake on the repository's Snakefile in a scratch dir."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
# The adapter scripts are run by Snakemake's script directive, which puts their directory on
# sys.path; the tests of their functions (validation_bisect) import them the same way.
sys.path.insert(0, str(REPO / "workflow" / "scripts"))


def snakemake(
    workdir: Path,
    *args: str,
    configfile: Path | None = None,
    timeout: float = 300,
    env: dict | None = None,
):
    """Run Snakemake on the project's Snakefile with ``workdir`` as working directory."""
    command = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(workdir)]
    if configfile is not None:
        command += ["--configfile", str(configfile)]
    command += list(args)
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, check=False, env=env)


def planned_jobs(output: str) -> dict[str, int]:
    """Parse the 'Job stats' table of a (dry) run into {rule: count}."""
    if "Nothing to be done" in output:
        return {}
    table = output.split("Job stats:", 1)[1]
    counts = {}
    for line in table.splitlines()[3:]:
        match = re.fullmatch(r"(\w+)\s+(\d+)", line.strip())
        if not match:
            break
        counts[match.group(1)] = int(match.group(2))
    counts.pop("total", None)
    return counts


def planned_run_ids(output: str, rule: str = "simulate") -> set[str]:
    """Return the run ids of the planned jobs of ``rule`` in a dry run's job listing."""
    ids = set()
    for block in re.split(r"\n(?=(?:local)?rule \w+:)", output):
        if re.match(rf"(?:local)?rule {rule}:", block.strip()):
            match = re.search(r"wildcards: run_id=(\S+)", block)
            if match:
                ids.add(match.group(1))
    return ids


def write_config(path: Path, config: dict) -> Path:
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def load_config(name: str) -> dict:
    return yaml.safe_load((HERE / name).read_text())


def mark_all_done(workdir: Path, configfile: Path) -> None:
    """Create every output of the DAG as an empty file and record it as up to date (--touch).

    Lets the dry-run tests reason about what a config edit re-plans without running the solver.
    """
    summary = snakemake(workdir, "--summary", configfile=configfile)
    assert summary.returncode == 0, summary.stderr
    for line in summary.stdout.splitlines()[1:]:
        path = workdir / line.split("\t", 1)[0]
        if path.name in ("catalog", "figures"):
            path.mkdir(parents=True, exist_ok=True)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.touch()
    touched = snakemake(workdir, "--touch", "--cores", "1", configfile=configfile)
    assert touched.returncode == 0, touched.stderr


@pytest.fixture
def workdir(tmp_path: Path) -> Path:
    return tmp_path
