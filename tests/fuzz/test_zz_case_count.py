"""The fuzz suite reached its number of cases (runs last: pytest orders files by name)."""

from __future__ import annotations

import pytest
from _promises import CASES, MIN_CASES

KINDS = (
    "ros yaml values", "movingai header", "image header", "npy header", "map load options",
    "plan numbers", "bench scen", "ais csv", "traffic options", "scenario yaml values",
    "output is the input", "output not a regular file", "output folder refused", "output sets",
    "issue kinds (subprocess)", "python api edges", "input not a regular file",
    "subprocess sweep", "interrupt (subprocess)", "input bounds",
)  # fmt: skip


def test_at_least_min_cases_ran():
    missing = [k for k in KINDS if k not in CASES]
    if missing:
        pytest.skip(f"only part of tests/fuzz was run (no cases of {', '.join(missing)})")
    total = sum(CASES.values())
    print(f"fuzz: {total} cases, {dict(CASES)}")
    assert total >= MIN_CASES, f"{total} fuzz cases, fewer than {MIN_CASES}"
