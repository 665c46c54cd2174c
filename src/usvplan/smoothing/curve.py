"""Piecewise Bezier curves: evaluation, curvature (paper Eq. 9), length, continuity.

A :class:`PiecewiseBezier` is a chain of Bezier pieces of any degree (a straight
segment is a degree-1 piece) whose consecutive pieces share an end point. Units
are those of the control points (metres for world curves).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from usvplan.errors import ParameterError
from usvplan.smoothing import _bezier as _bz

__all__ = ["PiecewiseBezier", "bezier_curvature", "bezier_derivatives", "bezier_points"]

#: Most samples :meth:`PiecewiseBezier.sample` returns (about 500 MB of points and
#: curvature); a smaller step is an input error, not a reason to exhaust memory.
MAX_SAMPLES = 20_000_000


def bezier_points(ctrl: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points ``B(t)`` (paper Eq. 6) of the Bezier curve with ``(n+1, 2)`` control points.

    Examples
    --------
    >>> bezier_points(np.array([[0., 0.], [1., 2.], [2., 0.]]), np.array([0., .5, 1.])).tolist()
    [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]
    """
    c = np.ascontiguousarray(ctrl, dtype=np.float64)
    return _bz.points(c, np.ascontiguousarray(np.atleast_1d(t), dtype=np.float64))


def bezier_derivatives(ctrl: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives ``B'(t)``, ``B''(t)``, each ``(len(t), 2)``."""
    c = np.ascontiguousarray(ctrl, dtype=np.float64)
    return _bz.derivatives(c, np.ascontiguousarray(np.atleast_1d(t), dtype=np.float64))


def bezier_curvature(ctrl: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Signed curvature (paper Eq. 9) at parameters ``t``; positive = turning left.

    ``(B'_x B''_y - B'_y B''_x) / (B'_x^2 + B'_y^2)^(3/2)`` with the true
    derivatives. Where the speed vanishes (coincident control points) the
    limit from inside the curve is used.

    Examples
    --------
    >>> c = np.array([[0., 0.], [1., 1.], [2., 0.]])  # parabola y = x - x^2/2
    >>> bezier_curvature(c, np.array([0.5])).round(6).tolist()  # y'' = -1 at the apex
    [-1.0]
    """
    c = np.ascontiguousarray(ctrl, dtype=np.float64)
    return _bz.curvature(c, np.ascontiguousarray(np.atleast_1d(t), dtype=np.float64))


def _end_tangent(ctrl: np.ndarray, at_end: bool) -> tuple[float, float]:
    """Unit tangent at t=0 or t=1 (first non-degenerate control-point difference)."""
    m = len(ctrl)
    order = range(m - 1, -1, -1) if at_end else range(m)
    first = None
    for k in order:
        x, y = float(ctrl[k, 0]), float(ctrl[k, 1])
        if first is None:
            first = (x, y)
            scale = 1e-12 * (1.0 + max(abs(x), abs(y)))
            continue
        vx, vy = x - first[0], y - first[1]
        n = math.hypot(vx, vy)
        if n > scale:
            return (-vx / n, -vy / n) if at_end else (vx / n, vy / n)
    return (0.0, 0.0)


class PiecewiseBezier:
    """A chain of Bezier pieces, each an ``(n+1, 2)`` array of control points.

    Parameters
    ----------
    pieces : sequence of array_like
        Control points of each piece; piece ``i`` must end where piece ``i+1``
        starts (within 1e-9 of the coordinates' scale).

    Examples
    --------
    >>> c = PiecewiseBezier.from_polyline(np.array([[0., 0.], [3., 0.], [3., 4.]]))
    >>> c.length(), c.continuity()
    (7.0, 'C0')
    >>> line, arc = np.array([[0., 0.], [1., 0.]]), np.array([[1., 0.], [2., 0.], [3., 1.]])
    >>> q = PiecewiseBezier([line, arc])  # same tangent at (1, 0), curvature jumps
    >>> q.continuity()
    'G1'
    """

    __slots__ = ("_g1", "_lengths", "_pieces")

    def __init__(self, pieces: Sequence[np.ndarray]) -> None:
        out = []
        for i, piece in enumerate(pieces):
            c = np.array(piece, dtype=float)
            if c.ndim != 2 or c.shape[1] != 2 or len(c) < 2:
                raise ParameterError(f"piece {i}: control points must be (n+1, 2), n >= 1")
            if not np.isfinite(c).all():
                raise ParameterError(f"piece {i}: non-finite control point")
            if out:
                scale = 1.0 + float(np.abs(c).max())
                if np.abs(out[-1][-1] - c[0]).max() > 1e-9 * scale:
                    raise ParameterError(f"piece {i} does not start where piece {i - 1} ends")
                c[0] = out[-1][-1]
            c.setflags(write=False)
            out.append(c)
        if not out:
            raise ParameterError("a curve needs at least one piece")
        self._pieces = tuple(out)
        self._lengths: np.ndarray | None = None
        self._g1: dict[float, list[bool]] = {}

    @classmethod
    def from_polyline(cls, points: np.ndarray) -> PiecewiseBezier:
        """Straight segments through ``points`` (a single point gives a zero-length piece)."""
        p = np.asarray(points, dtype=float)
        if len(p) == 1:
            p = np.vstack([p, p])
        return cls([p[i : i + 2] for i in range(len(p) - 1)])

    @property
    def pieces(self) -> tuple[np.ndarray, ...]:
        """Control points of every piece (read-only arrays)."""
        return self._pieces

    @property
    def start(self) -> np.ndarray:
        """First point."""
        return self._pieces[0][0].copy()

    @property
    def end(self) -> np.ndarray:
        """Last point."""
        return self._pieces[-1][-1].copy()

    def piece_lengths(self) -> np.ndarray:
        """Arc length of each piece (exact for segments, Gauss-Legendre otherwise)."""
        if self._lengths is None:
            lengths = np.array([_bz.arc_length(c) for c in self._pieces])
            lengths.setflags(write=False)
            self._lengths = lengths
        return self._lengths

    def length(self) -> float:
        """Total arc length."""
        return float(self.piece_lengths().sum())

    def sample(self, step: float) -> tuple[np.ndarray, np.ndarray]:
        """Dense points and signed curvature, at most ``step`` apart along each piece.

        Parameters
        ----------
        step : float
            Largest parameter-uniform spacing, in the units of the curve (arc length
            per sample is at most about ``step``).

        Returns
        -------
        points : (K, 2) ndarray
            First = start, last = end; shared joints appear once; a single point
            when the whole curve is one point.
        curvature : (K,) ndarray
            Signed curvature (Eq. 9); at a joint the larger-magnitude side's value;
            ``nan`` at a joint whose tangent turns (a corner: infinite curvature).
        """
        if not step > 0.0:
            raise ParameterError(f"sample step must be > 0, got {step!r}")
        lengths = self.piece_lengths()
        counts = [max(2, math.ceil(length / step) + 1) for length in lengths]
        if sum(counts) > MAX_SAMPLES:
            raise ParameterError(
                f"sample step {step!r} gives {sum(counts)} samples over a length of "
                f"{float(lengths.sum()):.6g} (at most {MAX_SAMPLES}): use a larger step"
            )
        pts_parts: list[np.ndarray] = []
        k_parts: list[np.ndarray] = []
        for i, c in enumerate(self._pieces):
            n = counts[i]
            t = np.linspace(0.0, 1.0, n)
            pts = _bz.points(c, t)
            kap = np.zeros(n) if len(c) == 2 else _bz.curvature(c, t)
            if i > 0:
                prev = k_parts[-1][-1]
                if not self._g1_joint(i - 1):
                    kap[0] = np.nan
                elif np.isfinite(prev) and abs(prev) > abs(kap[0]):
                    kap[0] = prev
                pts_parts[-1] = pts_parts[-1][:-1]
                k_parts[-1] = k_parts[-1][:-1]
            pts_parts.append(pts)
            k_parts.append(kap)
        points, curvature = np.vstack(pts_parts), np.concatenate(k_parts)
        if not (points != points[0]).any():
            return points[:1], np.zeros(1)  # a curve that is one point (start == goal)
        return points, curvature

    def _g1_joint(self, i: int, angle_tol: float = 1e-6) -> bool:
        flags = self._g1.get(angle_tol)
        if flags is None:
            flags = [self._tangent_continuous(k, angle_tol) for k in range(len(self._pieces) - 1)]
            self._g1[angle_tol] = flags
        return flags[i]

    def _tangent_continuous(self, i: int, angle_tol: float) -> bool:
        ax, ay = _end_tangent(self._pieces[i], at_end=True)
        bx, by = _end_tangent(self._pieces[i + 1], at_end=False)
        if (ax == 0.0 and ay == 0.0) or (bx == 0.0 and by == 0.0):
            return True  # a zero-length piece carries no direction
        return abs(ax * by - ay * bx) <= angle_tol and ax * bx + ay * by > 0.0

    def joint_classes(self, angle_tol: float = 1e-6, curvature_tol: float = 1e-6) -> list[str]:
        """Continuity class of every joint: ``'C0'``, ``'G1'`` or ``'G2'``.

        G1: the unit tangents agree within ``angle_tol`` [rad]; G2: also the
        signed curvatures agree within ``curvature_tol * (1 + |kappa|)``.
        """
        out = []
        for i in range(len(self._pieces) - 1):
            if not self._g1_joint(i, angle_tol):
                out.append("C0")
                continue
            ka = self._end_curvature(self._pieces[i], at_end=True)
            kb = self._end_curvature(self._pieces[i + 1], at_end=False)
            ok = abs(ka - kb) <= curvature_tol * (1.0 + max(abs(ka), abs(kb)))
            out.append("G2" if ok else "G1")
        return out

    @staticmethod
    def _end_curvature(c: np.ndarray, at_end: bool) -> float:
        if len(c) == 2:
            return 0.0
        return float(bezier_curvature(c, np.array([1.0 if at_end else 0.0]))[0])

    def continuity(self, angle_tol: float = 1e-6, curvature_tol: float = 1e-6) -> str:
        """Weakest joint class of the curve (``'G2'`` for a single piece)."""
        classes = self.joint_classes(angle_tol, curvature_tol)
        for level in ("C0", "G1"):
            if level in classes:
                return level
        return "G2"

    def max_curvature(self, samples_per_piece: int = 257) -> float:
        """Largest |curvature| [1/units] over ``samples_per_piece`` samples per piece.

        ``inf`` if any joint is a corner (tangent discontinuity).
        """
        best = 0.0
        t = np.linspace(0.0, 1.0, max(3, int(samples_per_piece)))
        for i, c in enumerate(self._pieces):
            if i > 0 and not self._g1_joint(i - 1):
                return math.inf
            if len(c) > 2:
                best = max(best, float(np.abs(_bz.curvature(c, t)).max()))
        return best
