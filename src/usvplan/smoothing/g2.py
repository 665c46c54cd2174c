"""G2-continuous corner blending with cubic Bezier pairs (our default smoother).

Every interior corner ``w`` of the (pruned) polyline is replaced by two cubic
Bezier pieces in the style of Yang & Sukkarieh ("An analytical
continuous-curvature path-smoothing algorithm", IEEE T-RO 26(3), 2010). With
``u1``, ``u2`` the unit vectors from ``w`` along its two legs and ``d`` the blend
length taken from each leg:

* ``B0 = w + d u1``, ``B1 = B0 - g u1``, ``B2 = B1 - h u1`` (``g = c2 c3 d``,
  ``h = c3 d``, ``c2 = 0.4 (sqrt 6 - 1)``, ``c3 = (c2 + 4) / (c1 + 6)``,
  ``c1 = 7.2364``), the mirror ``E0 .. E2`` on the other leg, and
  ``B3 = E3 = (B2 + E2) / 2`` on the bisector.

``B0, B1, B2`` are collinear with the leg, so the curvature is 0 where the blend
meets the straight legs; the two cubics are mirror images meeting on the
bisector with a common tangent and equal curvature. The whole path is
therefore G2 (curvature-continuous). Curvature scales as ``1/d`` for a fixed
turn, so the smallest ``d`` meeting ``|kappa| <= 1/R_min`` follows from the
curvature of the unit blend.

Choice of ``d``: a corner may use up to the whole of an end leg and half of
the slack of a leg shared with the next corner (after both corners' R_min
minima); optionally at most ``max_blend``. A second pass lets a corner grow
into what a neighbour left unused (a neighbour shrunk by clearance, or sharp).
Larger blends are smoother and shorter. Validation: each blend must keep a certified clearance
``>= robot_radius + margin`` (see
:func:`~usvplan.smoothing._geometry.bezier_keeps_clearance`, sphere tracing in
numba); a violating blend is
shrunk (``d *= shrink``) until it passes, and a corner whose blend would be
shorter than ``min_blend_cells`` is left sharp. ``info`` reports corners whose
R_min could not be met (legs too short, or clearance forced a smaller blend),
sharp corners, and ``clearance_certified``: every piece, the straight legs
included, proven to keep ``robot_radius + margin`` (false only when the input
polyline itself comes closer).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar, NamedTuple

import numpy as np

from usvplan._tiered import tiered
from usvplan.maps.grid import GridMap, as_gridmap
from usvplan.params import Params, param
from usvplan.smoothing._geometry import bezier_keeps_clearance
from usvplan.smoothing.base import SmoothResult, as_polyline, piece_keeps_clearance
from usvplan.smoothing.curve import PiecewiseBezier

__all__ = ["G2Params", "G2Smoother", "blend_controls", "unit_blend_curvature"]

C1 = 7.2364
C2 = 0.4 * (math.sqrt(6.0) - 1.0)
C3 = (C2 + 4.0) / (C1 + 6.0)


@dataclasses.dataclass(frozen=True)
class G2Params(Params):
    """Parameters of the G2 corner-blending smoother."""

    r_min: float | None = param(
        None,
        unit="m",
        low=0.0,
        low_open=True,
        doc="minimum turning radius v/omega_max (None: free)",
    )
    robot_radius: float = param(0.1, unit="m", low=0.0, doc="USV radius (paper: 0.1 cells)")
    margin: float = param(0.2, unit="m", low=0.0, doc="extra clearance required beyond the radius")
    max_blend: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="largest blend length d per leg (None: legs)"
    )
    shrink: float = param(0.7, low=0.05, high=0.95, doc="factor applied to d on a violation")
    min_blend_cells: float = param(
        1e-3, unit="cells", low=0.0, low_open=True, doc="below this d the corner is left sharp"
    )
    max_turn_deg: float = param(
        175.0, unit="deg", low=0.0, high=180.0, high_open=True, doc="sharper turns stay sharp"
    )
    sample_step: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="output sample spacing (None: 0.1 cells)"
    )


def blend_controls(
    corner: np.ndarray, u1: np.ndarray, u2: np.ndarray, d: float
) -> tuple[np.ndarray, np.ndarray]:
    """Control points of the two cubics blending a corner, both in travel order.

    ``u1`` points from the corner back along the incoming leg, ``u2`` forward
    along the outgoing leg. Returns ``(first, second)``, each ``(4, 2)``: the first
    runs ``B0 -> B3``, the second ``E3 -> E0``.

    Examples
    --------
    >>> b, e = blend_controls(np.zeros(2), np.array([-1.0, 0.0]), np.array([0.0, 1.0]), 1.0)
    >>> b[0].tolist(), e[-1].tolist(), bool(np.allclose(b[-1], e[0]))
    ([-1.0, 0.0], [0.0, 1.0], True)
    """
    w = np.asarray(corner, dtype=float)
    g = C2 * C3 * d
    h = C3 * d
    b0 = w + d * u1
    b1 = b0 - g * u1
    b2 = b1 - h * u1
    e0 = w + d * u2
    e1 = e0 - g * u2
    e2 = e1 - h * u2
    mid = 0.5 * (b2 + e2)
    return np.array([b0, b1, b2, mid]), np.array([mid, e2, e1, e0])


def unit_blend_curvature(turn: float) -> float:
    """Largest |curvature| [1/unit] of the blend with ``d = 1`` for a heading change ``turn`` [rad].

    Yang & Sukkarieh's closed form ``c4 sin(beta) / cos(beta)^2`` with
    ``beta = turn / 2`` and ``c4 = (c2 + 4)^2 / (54 c3)``; the blend's curvature
    scales as ``1/d``. The tests check that Eq. 9 sampled densely along the
    blend never exceeds it (it is reached at the junction up to the rounding of
    ``c1``, within 0.1 %).

    Examples
    --------
    >>> round(unit_blend_curvature(math.pi / 2), 4)
    1.5876
    """
    beta = 0.5 * turn
    c4 = (C2 + 4.0) ** 2 / (54.0 * C3)
    return c4 * math.sin(beta) / math.cos(beta) ** 2


class _Corner(NamedTuple):
    """A corner for :func:`_largest_clear_blend`, in cells: the node and the unit
    vectors back along the incoming leg and forward along the outgoing one."""

    wx: float
    wy: float
    u1x: float
    u1y: float
    u2x: float
    u2y: float


@tiered(cache=True)
def _largest_clear_blend(
    left: np.ndarray, right: np.ndarray, corner: _Corner, d: float, need: float,
    shrink: float, d_min: float,
) -> float:  # fmt: skip
    """Largest ``d = d0 * shrink^k >= d_min`` [cells] whose blend keeps clearance ``need``.

    Everything in cells; returns -1 when no such blend exists (leave the corner sharp).
    """
    wx, wy, u1x, u1y, u2x, u2y = corner
    first = np.empty((4, 2))
    second = np.empty((4, 2))
    while d >= d_min:
        g = C2 * C3 * d
        h = C3 * d
        for k, (ux, uy) in enumerate(((u1x, u1y), (u2x, u2y))):
            c = first if k == 0 else second
            # travel order: first = B0 B1 B2 B3, second = E3 E2 E1 E0
            j0, j1, j2 = (0, 1, 2) if k == 0 else (3, 2, 1)
            c[j0, 0] = wx + d * ux
            c[j0, 1] = wy + d * uy
            c[j1, 0] = c[j0, 0] - g * ux
            c[j1, 1] = c[j0, 1] - g * uy
            c[j2, 0] = c[j1, 0] - h * ux
            c[j2, 1] = c[j1, 1] - h * uy
        mx = 0.5 * (first[2, 0] + second[1, 0])
        my = 0.5 * (first[2, 1] + second[1, 1])
        first[3, 0] = mx
        first[3, 1] = my
        second[0, 0] = mx
        second[0, 1] = my
        if bezier_keeps_clearance(left, right, first, need, 1e-3) and bezier_keeps_clearance(
            left, right, second, need, 1e-3
        ):
            return d
        d *= shrink
    return -1.0


class G2Smoother:
    """Smoother ``g2``: curvature-continuous, R_min-aware, clearance-checked."""

    name: ClassVar[str] = "g2"
    Params = G2Params

    def __init__(self, params: G2Params | None = None) -> None:
        self.params = params or G2Params()

    def smooth(self, polyline: np.ndarray, grid: GridMap | np.ndarray) -> SmoothResult:
        """Blend every corner of the world polyline [m]; see the module docstring."""
        g = as_gridmap(grid)
        p = self.params
        nodes = as_polyline(polyline)
        step = p.sample_step or 0.1 * g.resolution
        need = p.robot_radius + p.margin
        n = len(nodes)
        if n < 3:
            return _result(PiecewiseBezier.from_polyline(nodes), nodes, [], g, need, step)
        legs = np.diff(nodes, axis=0)
        leg_len = np.hypot(legs[:, 0], legs[:, 1])
        dirs = legs / leg_len[:, None]
        turns = np.zeros(n)
        for i in range(1, n - 1):
            cross = dirs[i - 1, 0] * dirs[i, 1] - dirs[i - 1, 1] * dirs[i, 0]
            turns[i] = math.atan2(abs(cross), float(dirs[i - 1] @ dirs[i]))
        blendable = (turns > 1e-9) & (turns <= math.radians(p.max_turn_deg))
        blendable[0] = blendable[-1] = False
        k_unit = np.zeros(n)  # curvature of each corner's blend of size 1 m
        for i in np.flatnonzero(blendable):
            k_unit[i] = unit_blend_curvature(turns[i])
        cap = self._leg_shares(blendable, k_unit, leg_len)
        ds = self._blend_sizes(g, nodes, dirs, blendable, cap, leg_len, need)
        pieces: list[np.ndarray] = []
        corners: list[dict[str, Any]] = []
        cursor = nodes[0]
        for i in range(1, n - 1):
            d = float(ds[i])
            chosen = blend_controls(nodes[i], -dirs[i - 1], dirs[i], d) if d > 0.0 else None
            if not blendable[i] or chosen is None:
                if blendable[i] or turns[i] > 1e-9:
                    corners.append({"node": i, "d": 0.0, "sharp": True, "r_min_ok": False})
                pieces.append(np.array([cursor, nodes[i]]))
                cursor = nodes[i]
                continue
            first, second = chosen
            if np.hypot(*(first[0] - cursor)) > 1e-12 * (1.0 + np.abs(cursor).max()):
                pieces.append(np.array([cursor, first[0]]))
            else:
                first[0] = cursor
            pieces.extend((first, second))
            cursor = second[-1]
            kappa = k_unit[i] / d
            r_min_ok = p.r_min is None or kappa <= 1.0 / p.r_min * (1 + 1e-6)
            corners.append(
                {"node": i, "d": d, "sharp": False, "kappa_max": kappa, "r_min_ok": r_min_ok}
            )
        if np.hypot(*(nodes[-1] - cursor)) > 0.0:
            pieces.append(np.array([cursor, nodes[-1]]))
        else:
            last = pieces[-1].copy()
            last[-1] = nodes[-1]
            pieces[-1] = last
        return _result(PiecewiseBezier(pieces), nodes, corners, g, need, step)

    def _leg_shares(
        self, blendable: np.ndarray, k_unit: np.ndarray, leg_len: np.ndarray
    ) -> np.ndarray:
        """How far [m] along each of its legs a corner's blend may reach: the whole leg,
        or its share of a leg it shares with a blended neighbour (the R_min lower bounds
        first, the slack halved), at most ``max_blend``."""
        p, n = self.params, len(blendable)
        d_min = np.zeros(n)  # the R_min lower bounds
        if p.r_min is not None:
            d_min[blendable] = k_unit[blendable] * p.r_min * (1.0 + 1e-9)
        cap = np.full(n, np.inf)
        for i in np.flatnonzero(blendable):
            for leg, other in ((i - 1, i - 1), (i, i + 1)):
                if blendable[other] and 0 < other < n - 1:
                    slack = leg_len[leg] - d_min[i] - d_min[other]
                    pair = d_min[i] + d_min[other]
                    if slack >= 0:
                        share = d_min[i] + 0.5 * slack
                    else:
                        share = leg_len[leg] * (d_min[i] / pair if pair > 0 else 0.5)
                else:
                    share = leg_len[leg]
                cap[i] = min(cap[i], share)
        if p.max_blend is not None:
            cap = np.minimum(cap, max(p.max_blend, 0.0))
        return cap

    def _blend_sizes(self, g: GridMap, nodes: np.ndarray, dirs: np.ndarray,
                     blendable: np.ndarray, cap: np.ndarray, leg_len: np.ndarray,
                     need: float) -> np.ndarray:  # fmt: skip
        """Each corner's blend size ``d`` [m] (0: sharp), in two passes: the largest clear
        blend within its share, then a corner whose neighbour used less than its share
        (clearance, sharp) grows into the leftover, in order, never overlapping."""
        p, res = self.params, g.resolution
        left, right = g.row_tables
        min_d = p.min_blend_cells * res

        def search(i: int, d0: float) -> float:
            wq = g.world_to_grid(nodes[i])
            u1, u2 = -dirs[i - 1], dirs[i]
            corner = _Corner(float(wq[0]), float(wq[1]), u1[0], u1[1], u2[0], u2[1])
            return res * _largest_clear_blend(
                left, right, corner, d0 / res, need / res, p.shrink, min_d / res
            )

        ds = np.zeros(len(nodes))
        for i in np.flatnonzero(blendable):
            ds[i] = max(search(i, float(cap[i])), 0.0)
        for i in np.flatnonzero(blendable):
            if ds[i] <= 0.0 or ds[i] < cap[i] * (1.0 - 1e-9):
                continue  # sharp, or limited by clearance: a larger blend fails too
            room = min(leg_len[i - 1] - ds[i - 1], leg_len[i] - ds[i + 1])
            if p.max_blend is not None:
                room = min(room, p.max_blend)
            if room > ds[i] * (1.0 + 1e-6):
                ds[i] = max(ds[i], search(i, room))
        return ds


def _result(curve: PiecewiseBezier, nodes: np.ndarray, corners: list[dict[str, Any]],
            g: GridMap, need: float, step: float) -> SmoothResult:  # fmt: skip
    """The smoothed path sampled every ``step`` [m], its clearance ``need`` [m] certified."""
    pts, kap = curve.sample(step)
    info = {
        "corners": corners,
        "clearance_certified": all(piece_keeps_clearance(g, c, need) for c in curve.pieces),
        "sharp": sum(c["sharp"] for c in corners),
        "r_min_violations": sum(not c["r_min_ok"] for c in corners),
        "required_clearance": need,
    }
    return SmoothResult(curve, pts, kap, nodes, info)
