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
from usvplan.smoothing import _curvature_bound as _cb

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

    __slots__ = ("_g1", "_lengths", "_packed", "_pieces")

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
        self._g1: dict[float, np.ndarray] = {}
        self._packed: tuple[np.ndarray, np.ndarray] | None = None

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
        ctrl, offsets = self._chain()
        points, curvature = _bz.sample_chain(
            ctrl, offsets, np.asarray(counts, dtype=np.int64), self._g1_flags()
        )
        if not (points != points[0]).any():
            return points[:1], np.zeros(1)  # a curve that is one point (start == goal)
        return points, curvature

    def _chain(self) -> tuple[np.ndarray, np.ndarray]:
        """All control points in one ``(rows, 2)`` array and each piece's row offsets."""
        if self._packed is None:
            sizes = np.array([len(c) for c in self._pieces], dtype=np.int64)
            offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
            self._packed = (np.ascontiguousarray(np.vstack(self._pieces)), offsets)
        return self._packed

    def _g1_flags(self, angle_tol: float = 1e-6) -> np.ndarray:
        """Per joint: whether the unit tangents agree within ``angle_tol`` [rad] (a
        zero-length piece carries no direction and counts as agreeing)."""
        flags = self._g1.get(angle_tol)
        if flags is None:
            tan = _bz.end_tangents(*self._chain())
            a, b = tan[:-1, 2:], tan[1:, :2]  # end of piece i, start of piece i + 1
            zero = ~a.any(axis=1) | ~b.any(axis=1)
            cross = np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
            dot = a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]
            flags = zero | ((cross <= angle_tol) & (dot > 0.0))
            flags.setflags(write=False)
            self._g1[angle_tol] = flags
        return flags

    def joint_classes(self, angle_tol: float = 1e-6, curvature_tol: float = 1e-6) -> list[str]:
        """Continuity class of every joint: ``'C0'``, ``'G1'`` or ``'G2'``.

        G1: the unit tangents agree within ``angle_tol`` [rad]; G2: also the
        signed curvatures agree within ``curvature_tol * (1 + |kappa|)``.
        """
        g1 = self._g1_flags(angle_tol)
        ends = _bz.end_curvatures(*self._chain())
        ka, kb = ends[:-1, 1], ends[1:, 0]
        g2 = np.abs(ka - kb) <= curvature_tol * (1.0 + np.maximum(np.abs(ka), np.abs(kb)))
        return ["G2" if b else "G1" if a else "C0" for a, b in zip(g1, g1 & g2, strict=True)]

    def continuity(self, angle_tol: float = 1e-6, curvature_tol: float = 1e-6) -> str:
        """Weakest joint class of the curve (``'G2'`` for a single piece)."""
        classes = self.joint_classes(angle_tol, curvature_tol)
        for level in ("C0", "G1"):
            if level in classes:
                return level
        return "G2"

    def max_curvature(self, rtol: float = _cb.RTOL) -> float:
        """Certified largest |curvature| [1/units] over the whole curve.

        Not a sample maximum: a bound ``K`` with ``max |kappa| <= K <= max |kappa|
        (1 + rtol)``, proven per piece (the polynomial ``K^2 |B'|^6 - (B' x B'')^2``
        has non-negative Bernstein coefficients on every interval of a subdivision
        of [0, 1]; see :mod:`usvplan.smoothing._curvature_bound`). So it is never
        below the curvature :meth:`sample` reports at any step. ``inf`` if any joint
        is a corner (tangent discontinuity) or a piece's curvature is unbounded
        (its speed vanishes where it turns: coincident control points, a cusp).

        Examples
        --------
        >>> arc = PiecewiseBezier([np.array([[0., 0.], [1., 1.], [2., 0.]])])
        >>> round(arc.max_curvature(), 9)  # y = x - x^2/2: largest at the apex
        1.0
        """
        if not 0.0 < rtol <= 0.1:
            raise ParameterError(f"rtol must be in (0, 0.1], got {rtol!r}")
        if not self._g1_flags().all():
            return math.inf
        return float(_cb.chain_bound(*self._chain(), float(rtol)))
