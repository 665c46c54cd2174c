"""The paper's adaptive Bezier smoothing (section 2.4, SPEC section 5) — "improvement 3".

The optimised nodes ``n_1 .. n_m`` are grouped ``{n1, n2, n3}, {n3, n4, n5}, ...``;
with an even count the last two nodes form a straight segment. Each group
``{a, b, c}`` becomes one quadratic Bezier from ``a`` to ``c``:

* find the nearest obstacle point ``P_D`` to ``b`` (nearest point of an obstacle
  square, the map border included);
* if ``|b - P_D| > 1.5`` cells the control points are ``a, b, c``;
* otherwise the middle control point is ``P_C = 2/3 b + 1/3 P_d`` with the mirror
  point ``P_d = 2 b - P_D`` (Eq. 10-12), i.e. ``P_C = b + (b - P_D) / 3``.

Curvature follows Eq. 9 with the true derivatives. The curve is only C0 where
groups meet (a kink at ``n3, n5, ...``), as in the paper.

Validation (SPEC section 5): every group's curve must keep a certified
clearance ``>= robot_radius + margin``. A violating group is repaired by
shrinking it towards its corner ``b`` (a homothety of its control points about
``b`` by 1/2, 1/4, ..., joined to ``a`` and ``c`` by straight pieces, so that it
tends to the polyline ``a b c``); after ``max_repairs`` halvings the corner is
left sharp (the polyline). A curve is never returned in collision unless the
input polyline itself is.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import numpy as np

from usvplan.maps.grid import GridMap, as_gridmap
from usvplan.params import Params, param
from usvplan.smoothing._geometry import nearest_obstacle_point
from usvplan.smoothing.base import SmoothResult, as_polyline, piece_keeps_clearance
from usvplan.smoothing.curve import PiecewiseBezier

__all__ = ["BezierPaper", "BezierPaperParams", "paper_control_point", "paper_groups"]


@dataclasses.dataclass(frozen=True)
class BezierPaperParams(Params):
    """Parameters of the paper's Bezier smoothing."""

    near_obstacle_cells: float = param(
        1.5, unit="cells", low=0.0, doc="obstacle distance from b below which P_C is shifted"
    )
    robot_radius: float = param(0.1, unit="m", low=0.0, doc="USV radius (paper: 0.1 cells)")
    margin: float = param(0.0, unit="m", low=0.0, doc="extra clearance required beyond the radius")
    max_repairs: int = param(6, low=0, doc="halvings of a violating group before leaving it sharp")
    sample_step: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="output sample spacing (None: 0.1 cells)"
    )


def paper_groups(m: int) -> list[tuple[int, ...]]:
    """Index groups of the paper's node extraction for ``m`` nodes.

    Examples
    --------
    >>> paper_groups(5)
    [(0, 1, 2), (2, 3, 4)]
    >>> paper_groups(6)
    [(0, 1, 2), (2, 3, 4), (4, 5)]
    >>> paper_groups(2)
    [(0, 1)]
    """
    groups: list[tuple[int, ...]] = []
    i = 0
    while i + 2 <= m - 1:
        groups.append((i, i + 1, i + 2))
        i += 2
    if i < m - 1:
        groups.append((i, i + 1))
    return groups


def paper_control_point(
    b: np.ndarray, grid: GridMap, near_obstacle_cells: float = 1.5
) -> tuple[np.ndarray, np.ndarray | None]:
    """Middle control point of a group whose middle node is ``b`` [m] (Eq. 10-12).

    Returns ``(P_C, P_D)``; ``P_D`` is ``None`` when no obstacle lies within
    ``near_obstacle_cells`` (then ``P_C = b``).

    Examples
    --------
    >>> occ = np.zeros((5, 5), dtype=bool); occ[2, 3] = True   # square [3,4] x [2,3]
    >>> g = GridMap(occ)
    >>> pc, pd = paper_control_point(np.array([2.5, 2.5]), g)
    >>> pd.tolist(), pc.round(4).tolist()   # P_D = (3, 2.5); P_C = b + (b - P_D)/3
    ([3.0, 2.5], [2.3333, 2.5])
    >>> paper_control_point(np.array([4.5, 4.5]), GridMap(np.zeros((9, 9), bool)))[1] is None
    True
    """
    q = grid.world_to_grid(np.asarray(b, dtype=float))
    found = nearest_obstacle_point(grid.occupancy, q[0], q[1], near_obstacle_cells)
    if not np.isfinite(found[2]) or found[2] > near_obstacle_cells:
        return np.asarray(b, dtype=float).copy(), None
    p_d = grid.grid_to_world(found[:2])
    mirror = 2.0 * np.asarray(b, dtype=float) - p_d  # Eq. 10-11
    return (2.0 / 3.0) * np.asarray(b, dtype=float) + mirror / 3.0, p_d  # Eq. 12


def _shrunk(a: np.ndarray, pc: np.ndarray, b: np.ndarray, c: np.ndarray, lam: float) -> list:
    """Group curve scaled about ``b`` by ``lam``, joined to a and c by segments."""
    if lam >= 1.0:
        return [np.array([a, pc, c])]
    a2 = b + lam * (a - b)
    c2 = b + lam * (c - b)
    p2 = b + lam * (pc - b)
    return [np.array([a, a2]), np.array([a2, p2, c2]), np.array([c2, c])]


class BezierPaper:
    """Smoother ``bezier_paper``: the paper's grouped quadratic Bezier curves."""

    name: ClassVar[str] = "bezier_paper"
    Params = BezierPaperParams

    def __init__(self, params: BezierPaperParams | None = None) -> None:
        self.params = params or BezierPaperParams()

    def smooth(self, polyline: np.ndarray, grid: GridMap | np.ndarray) -> SmoothResult:
        """Smooth the (pruned) world polyline [m]; see the module docstring."""
        g = as_gridmap(grid)
        p = self.params
        nodes = as_polyline(polyline)
        need = p.robot_radius + p.margin
        step = p.sample_step or 0.1 * g.resolution
        pieces: list[np.ndarray] = []
        groups: list[dict[str, Any]] = []
        if len(nodes) == 1:
            pieces.append(np.array([nodes[0], nodes[0]]))
        for grp in paper_groups(len(nodes)):
            if len(grp) == 2:
                pieces.append(nodes[list(grp)])
                groups.append({"nodes": list(grp), "kind": "segment"})
                continue
            a, b, c = nodes[list(grp)]
            pc, pd = paper_control_point(b, g, p.near_obstacle_cells)
            lam, chosen = 1.0, None
            for _ in range(p.max_repairs + 1):
                cand = _shrunk(a, pc, b, c, lam)
                if all(piece_keeps_clearance(g, k, need) for k in cand):
                    chosen = cand
                    break
                lam *= 0.5
            if chosen is None:
                chosen, lam = [np.array([a, b]), np.array([b, c])], 0.0
            pieces.extend(chosen)
            groups.append(
                {
                    "nodes": list(grp),
                    "kind": "quadratic",
                    "shifted": pd is not None,
                    "control": pc.tolist(),
                    "scale": lam,
                }
            )
        curve = PiecewiseBezier(pieces)
        points, curvature = curve.sample(step)
        info = {
            "groups": groups,
            "clearance_certified": all(piece_keeps_clearance(g, c, need) for c in curve.pieces),
            "repaired": sum(1 for x in groups if 0.0 < x.get("scale", 1.0) < 1.0),
            "sharp": sum(1 for x in groups if x.get("scale", 1.0) == 0.0),
            "required_clearance": need,
        }
        return SmoothResult(curve, points, curvature, nodes, info)
