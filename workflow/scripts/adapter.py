"""Shared plumbing of the workflow scripts: logging to the job's log file and atomic records.

The scripts are thin adapters (docs/contributing.md): parameters in through Snakemake's
``params``, one library call, outputs written. This module holds what they have in common and
knows no physics.
"""

from __future__ import annotations

import json
import logging
import os
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml


def setup_logging(log_path: str | os.PathLike) -> logging.Logger:
    """Send logging records, warnings and stray stderr output of the job to its log file."""
    path = Path(log_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    stream = open(path, "a", buffering=1)  # noqa: SIM115  (lives as long as the job)
    sys.stderr = stream
    logging.basicConfig(
        stream=stream,
        level=logging.INFO,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        force=True,
    )
    logging.captureWarnings(True)
    return logging.getLogger("workflow")


def write_atomic(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename (readers never see half)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_yaml(path: str | os.PathLike, data: Mapping[str, Any]) -> None:
    """Write a mapping as block-style YAML, keys in the given order."""
    write_atomic(path, yaml.safe_dump(dict(data), sort_keys=False, default_flow_style=False))


def write_json(path: str | os.PathLike, data: Mapping[str, Any]) -> None:
    write_atomic(path, json.dumps(dict(data), indent=2) + "\n")


def read_json(path: str | os.PathLike) -> dict[str, Any]:
    with open(path) as handle:
        return json.load(handle)
