"""The rule the session applies to the fuzz case count (``conftest.pytest_sessionfinish``)."""

from __future__ import annotations

import collections

from _promises import KINDS, MIN_CASES, case_count_shortfall


def test_the_shortfall_is_reported_only_when_every_kind_ran():
    few = collections.Counter({k: 1 for k in KINDS})
    assert case_count_shortfall(few) == f"{len(KINDS)} fuzz cases, fewer than {MIN_CASES}"
    part = collections.Counter({KINDS[0]: 5})  # only part of tests/fuzz was run
    assert case_count_shortfall(part) == ""
    enough = collections.Counter({k: MIN_CASES for k in KINDS})
    assert case_count_shortfall(enough) == ""
