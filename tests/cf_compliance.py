"""The IOOS compliance checker's CF-1.10 test of a file, as the tests of run, summary and sweep
files use it: the score and the high-priority failures.

The checker is an optional test dependency (the ``test`` extra, with cf-units and the UDUNITS-2
library its wheels bring); :func:`cf_check` skips the calling test when it cannot be imported.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass

import pytest

CHECKER = "cf:1.10"

#: High-priority messages that are the checker's guesses from a dimension's name, not CF rules: a
#: dimension named ``time`` is taken for calendar time and asked for standard_name = time, which
#: needs "<unit> since <epoch>" units; the files' time is a number in τ_κ (CF does not reserve the
#: name, it identifies time by units, axis or standard_name).
NAME_GUESSES = (re.compile(r"Coordinate variable 'time' should have standard_name='time'"),)


@dataclass(frozen=True)
class CfReport:
    scored: int
    possible: int
    high_failures: list[str]
    errors: dict[str, str]

    @property
    def score(self) -> str:
        return f"{self.scored}/{self.possible}"


def cf_check(path, skip_checks=()) -> CfReport:
    """Run the checker's CF-1.10 suite on the netCDF file ``path`` (``skip_checks``: names of
    check methods left out); return its score, the messages of failed high-priority checks other
    than :data:`NAME_GUESSES`, and the checks that raised (name → exception)."""
    pytest.importorskip("compliance_checker", reason="compliance-checker is not installed (the "
                        "test extra: pip install -e '.[test]')")
    from compliance_checker.base import BaseCheck
    from compliance_checker.suite import CheckSuite

    suite = CheckSuite()
    with warnings.catch_warnings():  # the checker's plugins announce their own deprecations
        warnings.simplefilter("ignore", DeprecationWarning)
        suite.load_all_available_checkers()
    dataset = suite.load_dataset(str(path))
    try:
        groups, errors = suite.run_all(dataset, [CHECKER], skip_checks=list(skip_checks))[CHECKER]
        summary = suite.build_structure(CHECKER, groups, str(path), BaseCheck.LOW)
    finally:
        dataset.close()
    failures = []
    for result in summary["high_priorities"]:
        if result.value[0] < result.value[1]:
            messages = result.msgs or [f"{result.name}: failed without a message"]
            failures += [m for m in messages if not any(g.search(m) for g in NAME_GUESSES)]
    return CfReport(summary["scored_points"], summary["possible_points"], failures,
                    {name: repr(error) for name, (error, _traceback) in errors.items()})
