"""Exact path checks for the planner tests, independent of the library's geometry.

Everything works in grid coordinates [cells] with exact rational arithmetic
(:class:`fractions.Fraction` of the float inputs), so no tolerance hides a graze.

Rules (the ones the planners document):

* ``no-cut``: a segment may not touch any blocked square, not even at a corner
  (for cell-centre segments this is exactly the no-cut step rule);
* ``cut``: a segment may not meet the interior of a blocked square, nor pass
  through a grid vertex whose two squares on either side of it are both blocked.

The map border counts as blocked: segments must stay inside ``[0, W] x [0, H]``
(under ``no-cut`` they may not touch the border either).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

# paper numbering of neighbours, see SPEC section 3
OFFSETS = {
    1: (-1, 1),
    2: (0, 1),
    3: (1, 1),
    4: (-1, 0),
    5: (1, 0),
    6: (-1, -1),
    7: (0, -1),
    8: (1, -1),
}


def blocked(occ: np.ndarray, x: int, y: int) -> bool:
    h, w = occ.shape
    return not (0 <= x < w and 0 <= y < h) or bool(occ[y, x])


def legal_step(occ: np.ndarray, a, b, corner: str) -> bool:
    """Whether the 8-move a -> b (cells) is allowed under ``corner``."""
    dx, dy = int(b[0]) - int(a[0]), int(b[1]) - int(a[1])
    if max(abs(dx), abs(dy)) != 1 or blocked(occ, *b) or blocked(occ, *a):
        return False
    if dx and dy:
        side1 = blocked(occ, a[0] + dx, a[1])
        side2 = blocked(occ, a[0], a[1] + dy)
        if corner == "no-cut":
            return not (side1 or side2)
        return not (side1 and side2)
    return True


def _interval(p, q, x0, y0, strict: bool):
    """Parameters t in [0, 1] where p + t (q - p) lies in the (open if strict) square."""
    lo, hi = Fraction(0), Fraction(1)
    d = (q[0] - p[0], q[1] - p[1])
    for axis, (low, high) in enumerate(((x0, x0 + 1), (y0, y0 + 1))):
        a, b = p[axis], d[axis]
        if b == 0:
            inside = (low < a < high) if strict else (low <= a <= high)
            if not inside:
                return None
            continue
        t1, t2 = (low - a) / b, (high - a) / b
        if t1 > t2:
            t1, t2 = t2, t1
        lo, hi = max(lo, t1), min(hi, t2)
    if strict:
        return (lo, hi) if lo < hi else None
    return (lo, hi) if lo <= hi else None


def _vertex_squeeze(occ, p, q) -> bool:
    """Whether the segment passes through a vertex between two diagonal blocked squares."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    if dx == 0 or dy == 0:
        return False
    xs = range(int(np.floor(min(p[0], q[0]))), int(np.ceil(max(p[0], q[0]))) + 1)
    for vx in xs:
        t = (vx - p[0]) / dx
        if not 0 <= t <= 1:
            continue
        vy = p[1] + t * dy
        if vy.denominator != 1:
            continue
        vy = int(vy)
        sx, sy = (1 if dx > 0 else -1), (1 if dy > 0 else -1)
        # squares at the vertex, by their lower-left corner: the segment runs from the
        # square behind (-sx, -sy) to the one ahead; the two others flank it
        flank1 = (vx if sx > 0 else vx - 1, vy - 1 if sy > 0 else vy)
        flank2 = (vx - 1 if sx > 0 else vx, vy if sy > 0 else vy - 1)
        if blocked(occ, *flank1) and blocked(occ, *flank2):
            return True
    return False


def segment_clear(occ: np.ndarray, p, q, corner: str) -> bool:
    """Exact test of the segment p -> q (grid coordinates [cells]) against ``occ``."""
    h, w = occ.shape
    p = (Fraction(float(p[0])), Fraction(float(p[1])))
    q = (Fraction(float(q[0])), Fraction(float(q[1])))
    for pt in (p, q):
        if not (0 <= pt[0] <= w and 0 <= pt[1] <= h):
            return False
        if corner == "no-cut" and (pt[0] in (0, w) or pt[1] in (0, h)):
            return False
    x_lo = int(np.floor(min(p[0], q[0]))) - 1
    x_hi = int(np.floor(max(p[0], q[0]))) + 1
    y_lo = int(np.floor(min(p[1], q[1]))) - 1
    y_hi = int(np.floor(max(p[1], q[1]))) + 1
    for y in range(y_lo, y_hi + 1):
        for x in range(x_lo, x_hi + 1):
            if not blocked(occ, x, y):
                continue
            if _interval(p, q, x, y, strict=(corner == "cut")) is not None:
                return False
    return corner == "no-cut" or not _vertex_squeeze(occ, p, q)


def path_clear(occ: np.ndarray, points: np.ndarray, corner: str) -> bool:
    """Every segment of a polyline in grid coordinates is clear."""
    pts = np.asarray(points, dtype=float)
    return all(segment_clear(occ, pts[i], pts[i + 1], corner) for i in range(len(pts) - 1))


def improved_excluded(occ: np.ndarray, p, n) -> bool:
    """SPEC section 3, written out from its table: is the edge p -> n excluded?"""
    dx, dy = int(n[0]) - int(p[0]), int(n[1]) - int(p[1])
    k = next(k for k, off in OFFSETS.items() if off == (dx, dy))

    def b(j: int) -> bool:
        ox, oy = OFFSETS[j]
        return blocked(occ, p[0] + ox, p[1] + oy)

    if b(k):
        return True
    rule_a = {1: (2, 4), 3: (2, 5), 6: (4, 7), 8: (5, 7)}
    if k in rule_a and any(b(j) for j in rule_a[k]):
        return True
    rule_b = {2: (1, 3), 4: (1, 6), 5: (3, 8), 7: (6, 8)}
    if k in rule_b and all(b(j) for j in rule_b[k]):
        return True
    rule_c = {2: [(1, 5), (4, 3)], 5: [(2, 8), (3, 7)], 7: [(5, 6), (8, 4)], 4: [(7, 1), (6, 2)]}
    return k in rule_c and any(b(i) and b(j) for i, j in rule_c[k])
