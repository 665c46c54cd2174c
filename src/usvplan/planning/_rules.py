"""Successor rules of the 8-connected grid planners as 256-entry lookup tables.

The neighbours of the expanded node P are numbered as in the paper's Figure 4
(SPEC section 3), with y up; bit ``k - 1`` of a mask stands for neighbour ``k``::

    1 2 3
    4 P 5
    6 7 8

For every pattern of blocked neighbours (an 8-bit mask) a table gives the mask of
the successors P may generate. Three rule sets exist:

``cut``
    a diagonal is refused only when both orthogonal cells it passes are blocked.
``no-cut``
    a diagonal is refused when either of them is blocked (Moving AI rule;
    it equals the paper's rule (a), "dangerous node").
``improved``
    rules (a), (b) and (c) of SPEC section 3 (the paper's improvement 1).

Examples
--------
>>> t = successor_tables()
>>> blocked_up = 1 << (2 - 1)  # neighbour 2 (up) blocked
>>> sorted(neighbours_of(t[NO_CUT, blocked_up]))  # rule (a): 1 and 3 go with it
[4, 5, 6, 7, 8]
>>> sorted(neighbours_of(t[CUT, blocked_up]))
[1, 3, 4, 5, 6, 7, 8]
>>> narrow = (1 << 0) | (1 << 2)  # neighbours 1 and 3 blocked: rule (b) drops 2
>>> sorted(neighbours_of(t[IMPROVED, narrow]))
[4, 5, 6, 7, 8]
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "COST",
    "CUT",
    "DX",
    "DY",
    "IMPROVED",
    "NO_CUT",
    "RULE_CODES",
    "neighbours_of",
    "successor_tables",
]

#: Offsets (dx, dy) of the paper's neighbours 1..8 (index k - 1), y up.
DX = np.array([-1, 0, 1, -1, 1, -1, 0, 1], dtype=np.int64)
DY = np.array([1, 1, 1, 0, 0, -1, -1, -1], dtype=np.int64)
#: Step cost [cells] towards each neighbour: 1 straight, sqrt(2) diagonal.
COST = np.where((DX != 0) & (DY != 0), math.sqrt(2.0), 1.0)

CUT, NO_CUT, IMPROVED = 0, 1, 2
#: Rule name (the ``corner`` parameter, plus ``improved``) -> table row.
RULE_CODES = {"cut": CUT, "no-cut": NO_CUT, "improved": IMPROVED}

# The two orthogonal neighbours flanking each diagonal (paper numbering).
_DIAGONAL_SIDES = {1: (2, 4), 3: (2, 5), 6: (4, 7), 8: (5, 7)}
# Rule (a)/(b): each orthogonal neighbour and its two flanking diagonals.
_ORTHOGONAL_FLANKS = {2: (1, 3), 4: (1, 6), 5: (3, 8), 7: (6, 8)}
# Rule (c), Table 2: orthogonal neighbour -> pairs of obstacles that exclude it.
_TABLE2 = {2: ((1, 5), (4, 3)), 5: ((2, 8), (3, 7)), 7: ((5, 6), (8, 4)), 4: ((7, 1), (6, 2))}


def neighbours_of(mask: int) -> list[int]:
    """Paper numbers (1..8) of the neighbours set in ``mask``."""
    return [k for k in range(1, 9) if int(mask) >> (k - 1) & 1]


def _allowed(blocked: set[int], rule: int) -> set[int]:
    allowed = set(range(1, 9)) - blocked
    for diagonal, sides in _DIAGONAL_SIDES.items():
        hits = sum(side in blocked for side in sides)
        if (rule == CUT and hits == 2) or (rule != CUT and hits >= 1):
            allowed.discard(diagonal)  # corner rule; for IMPROVED this is rule (a)
    if rule == IMPROVED:
        for orth, flanks in _ORTHOGONAL_FLANKS.items():
            if all(f in blocked for f in flanks):
                allowed.discard(orth)  # rule (b): narrow passage
        for orth, pairs in _TABLE2.items():
            if any(a in blocked and b in blocked for a, b in pairs):
                allowed.discard(orth)  # rule (c): obstacles two nodes apart
    return allowed


def successor_tables() -> np.ndarray:
    """``(3, 256)`` uint8: ``table[rule, blocked_mask]`` = mask of allowed successors."""
    table = np.zeros((3, 256), dtype=np.uint8)
    for rule in (CUT, NO_CUT, IMPROVED):
        for mask in range(256):
            allowed = _allowed(set(neighbours_of(mask)), rule)
            table[rule, mask] = sum(1 << (k - 1) for k in allowed)
    return table
