"""A certified upper bound of |curvature| over a whole Bezier piece (numba kernels).

The bound ``K`` returned by :func:`piece_bound` satisfies, for the piece's
control points as given (real arithmetic on the computed coefficients)::

    max_t |kappa(t)|  <=  K  <=  max_t |kappa(t)| * (1 + rtol)      (or K = inf)

Argument. For a Bezier piece ``B`` of degree ``n >= 2`` the cross product
``C(t) = B'(t) x B''(t)`` (degree ``2n - 3``) and the squared speed
``S(t) = |B'(t)|^2`` (degree ``2n - 2``) are polynomials whose Bernstein
coefficients follow from products of the hodographs' control points. Since
``kappa = C / S^(3/2)``, ``|kappa(t)| <= K`` on [0, 1] exactly when the polynomial

    Q_K(t) = K^2 S(t)^3 - C(t)^2                  (degree 6n - 6)

is ``>= 0`` there. A polynomial is ``>= 0`` on an interval if all its Bernstein
coefficients on that interval are ``>= 0`` (the convex-hull property), and the
coefficients on the halves of an interval come from de Casteljau's split at 1/2.
So the kernel

1. finds a lower bound ``k_lo``: the largest |kappa| at 33 parameters, each local
   maximum refined by golden-section search (values the curve really takes);
2. sets ``K = k_lo (1 + rtol)`` and proves ``Q_K >= 0`` on a partition of [0, 1]
   (geometric around the best parameter, then halving what is not yet proven) whose
   every interval has non-negative coefficients. The control polygon converges
   quadratically to the polynomial, and ``Q_K >= 2 rtol k_lo^2 S^3 > 0`` wherever
   the speed is non-zero, so intervals of about ``sqrt(rtol)`` near the maximum
   suffice and the proof takes a few dozen intervals;
3. if a split point (a coefficient at an interval's end is the polynomial's value
   there) or a local search inside a stubborn interval finds ``|kappa| > K``, that
   value becomes ``k_lo`` and the proof restarts.

A piece whose speed vanishes at a parameter where the curvature does not vanish
with it (control points that coincide, a cusp) has unbounded curvature there:
``Q_K`` is negative arbitrarily close to that parameter for every finite ``K``,
the split depth reaches :data:`MAX_DEPTH` and the bound is ``inf`` (conservative).
Structural zeros stay exact zeros: the coefficients are built from cross and dot
products of the control-point differences, and ``a x a`` is exactly 0 in floating
point, so a straight piece that stops (``P0 == P1``, all points collinear) has
``C == 0`` and gets the bound 0. Rounding of the coefficients (relative 1e-15) is
far below the margin ``rtol`` (1e-10): S is formed on each interval from the piece's
restricted control-point differences, so its rounding is relative to the local
speed (C's coefficients are subdivided from [0, 1]'s). Where rounding still hides
the margin (a near-cusp, speed 1e-7 of the control
polygon's scale) the margin grows 100-fold up to :data:`RTOL_WORST`, then the bound
is ``inf``. The property tests (``tests/smoothing/test_curve.py``) check the bound
against every sample of random chains and, on random pieces of degree 2-7, within
1e-9 of an independent dense maximisation.
"""

from __future__ import annotations

import math

import numpy as np

from usvplan._tiered import tiered
from usvplan.smoothing._bezier import casteljau

__all__ = ["MAX_DEGREE", "MAX_DEPTH", "RTOL", "RTOL_WORST", "chain_bound", "piece_bound"]

#: Relative gap allowed between the bound and the true largest |curvature|.
RTOL = 1e-10
#: Deepest split (interval width 2^-MAX_DEPTH): below it an interval that still
#: cannot be proven is a singularity (vanishing speed), and the bound is inf.
MAX_DEPTH = 64
#: Largest margin tried where rounding hides a smaller one (a near-cusp).
RTOL_WORST = 1e-6
#: Highest degree handled (its Q_K has degree 6n - 6; binomials stay exact).
MAX_DEGREE = 40
#: Restarts with a larger lower bound before giving up (inf, conservative).
_MAX_RESTARTS = 60
#: Intervals proven before giving up (inf, conservative): bounds the work.
_MAX_INTERVALS = 200_000
_GOLDEN = 0.5 * (math.sqrt(5.0) - 1.0)


@tiered(cache=True)
def _pascal(n: int) -> np.ndarray:
    """Binomial coefficients ``C(a, b)`` for ``a, b <= n`` as float64."""
    out = np.zeros((n + 1, n + 1))
    for a in range(n + 1):
        out[a, 0] = 1.0
        for b in range(1, a + 1):
            out[a, b] = out[a - 1, b - 1] + out[a - 1, b]
    return out


@tiered(cache=True)
def _product(f: np.ndarray, g: np.ndarray, binom: np.ndarray) -> np.ndarray:
    """Bernstein coefficients of the product of two scalar Bernstein polynomials."""
    p, q = f.shape[0] - 1, g.shape[0] - 1
    out = np.zeros(p + q + 1)
    for i in range(p + 1):
        for j in range(q + 1):
            out[i + j] += binom[p, i] * binom[q, j] / binom[p + q, i + j] * f[i] * g[j]
    return out


@tiered(cache=True)
def _elevate(f: np.ndarray, degree: int, binom: np.ndarray) -> np.ndarray:
    """The same polynomial written in the Bernstein basis of a higher ``degree``."""
    return _product(f, np.ones(degree - (f.shape[0] - 1) + 1), binom)


@tiered(cache=True)
def _cross_and_speed(dxy: np.ndarray, binom: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bernstein coefficients of ``C = B' x B''`` and ``S = |B'|^2`` of the piece with
    control-point differences ``D_i = dxy[i]`` (``n`` rows, degree ``n``).

    ``B' = n sum_i D_i b_{i,n-1}`` and ``B'' = n (n-1) sum_j (D_{j+1} - D_j) b_{j,n-2}``;
    cross and dot products of the ``D`` are formed first, so ``D_i x D_i`` and
    products with a zero ``D`` are exact zeros.
    """
    n = dxy.shape[0]
    m = n - 1
    dx = dxy[:, 0]
    dy = dxy[:, 1]
    cross = np.zeros(2 * n - 2)
    for i in range(n):
        for j in range(m):
            x_next = dx[i] * dy[j + 1] - dy[i] * dx[j + 1]
            x_here = dx[i] * dy[j] - dy[i] * dx[j]
            w = binom[m, i] * binom[m - 1, j] / binom[2 * m - 1, i + j]
            cross[i + j] += w * (x_next - x_here)
    speed = np.zeros(2 * n - 1)
    for i in range(n):
        for j in range(n):
            w = binom[m, i] * binom[m, j] / binom[2 * m, i + j]
            speed[i + j] += w * (dx[i] * dx[j] + dy[i] * dy[j])
    return cross * (n * n * m), speed * (n * n)


@tiered(cache=True)
def _split(f: np.ndarray, left: np.ndarray, right: np.ndarray) -> None:
    """De Casteljau at 1/2 of Bernstein coefficients, the rows of ``f`` (any columns):
    the halves' coefficients go to ``left`` and ``right``, shaped like ``f``."""
    d = f.shape[0] - 1
    work = f.copy()
    left[0] = work[0]
    right[d] = work[d]
    for r in range(1, d + 1):
        for k in range(d - r + 1):
            for col in range(f.shape[1]):
                work[k, col] = 0.5 * (work[k, col] + work[k + 1, col])
        left[r] = work[0]
        right[d - r] = work[d - r]


@tiered(cache=True)
def _abs_kappa(hodo: np.ndarray, t: float, work: np.ndarray) -> float:
    """|curvature| at ``t`` (0 where the speed vanishes): de Casteljau on the first
    and second hodographs (rows ``:n`` and ``n:`` of ``hodo``), as the sampler does,
    which is better conditioned than evaluating ``C`` and ``S`` near a cusp.
    ``work`` is scratch space shaped like ``hodo``."""
    n = (hodo.shape[0] + 1) // 2
    vx, vy = casteljau(hodo, 0, n, t, work)
    ax, ay = casteljau(hodo, n, hodo.shape[0], t, work)
    s2 = vx * vx + vy * vy
    return abs(vx * ay - vy * ax) / s2**1.5 if s2 > 0.0 else 0.0


@tiered(cache=True)
def _hodographs(c: np.ndarray) -> np.ndarray:
    """First (``n`` rows) then second (``n - 1`` rows) hodograph control points."""
    n = c.shape[0] - 1
    out = np.empty((2 * n - 1, 2))
    for k in range(n):
        out[k, 0] = n * (c[k + 1, 0] - c[k, 0])
        out[k, 1] = n * (c[k + 1, 1] - c[k, 1])
    for k in range(n - 1):
        out[n + k, 0] = (n - 1) * (out[k + 1, 0] - out[k, 0])
        out[n + k, 1] = (n - 1) * (out[k + 1, 1] - out[k, 1])
    return out


@tiered(cache=True)
def _golden_max(hodo: np.ndarray, a: float, b: float) -> tuple[float, float]:
    """Largest |curvature| found by golden-section search on [a, b] and where (a
    value the piece takes, so a lower bound of its maximum). 50 steps shrink the
    bracket 1e10-fold; near a maximum the value's error is quadratic in the
    parameter's."""
    work = np.empty_like(hodo)
    fa, fb = _abs_kappa(hodo, a, work), _abs_kappa(hodo, b, work)
    best, where = (fa, a) if fa >= fb else (fb, b)
    x1 = b - _GOLDEN * (b - a)
    x2 = a + _GOLDEN * (b - a)
    f1 = _abs_kappa(hodo, x1, work)
    f2 = _abs_kappa(hodo, x2, work)
    for _ in range(50):
        if f1 > f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - _GOLDEN * (b - a)
            f1 = _abs_kappa(hodo, x1, work)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + _GOLDEN * (b - a)
            f2 = _abs_kappa(hodo, x2, work)
    if f1 > best:
        best, where = f1, x1
    if f2 > best:
        best, where = f2, x2
    return best, where


@tiered(cache=True)
def _lower_bound(hodo: np.ndarray) -> tuple[float, float]:
    """Largest |curvature| over 33 parameters, every local maximum refined; and where."""
    n = 33
    vals = np.empty(n)
    work = np.empty_like(hodo)
    for j in range(n):
        vals[j] = _abs_kappa(hodo, j / (n - 1), work)
    j_best = int(np.argmax(vals))
    best, where = vals[j_best], j_best / (n - 1)
    for j in range(n):
        left = vals[j - 1] if j > 0 else -1.0
        right = vals[j + 1] if j < n - 1 else -1.0
        if vals[j] >= left and vals[j] >= right:
            a = max(0.0, (j - 1) / (n - 1))
            b = min(1.0, (j + 1) / (n - 1))
            value, t = _golden_max(hodo, a, b)
            if value > best:
                best, where = value, t
    return best, where


@tiered(cache=True)
def _q_coefficients(
    cross: np.ndarray, speed: np.ndarray, big_k: float, binom: np.ndarray
) -> np.ndarray:
    """Bernstein coefficients of ``Q_K = K^2 S^3 - C^2`` on the interval where
    ``cross`` and ``speed`` are the coefficients of C and S (formed per interval, so
    the rounding is relative to the local size of S and C, not to [0, 1]'s)."""
    degree = 3 * (speed.shape[0] - 1)
    s3 = _product(_product(speed, speed, binom), speed, binom)
    c2 = _elevate(_product(cross, cross, binom), degree, binom)
    return big_k * big_k * s3 - c2


@tiered(cache=True)
def _restrict(f: np.ndarray, a: float, b: float) -> np.ndarray:
    """Control points of the Bezier polygon ``f`` restricted to [a, b] (de Casteljau:
    the part before ``b``, then its part after ``a / b``)."""
    d = f.shape[0] - 1
    work = f.copy()
    left = np.empty_like(f)
    left[0] = work[0]
    for r in range(1, d + 1):
        for k in range(d - r + 1):
            work[k] = (1.0 - b) * work[k] + b * work[k + 1]
        left[r] = work[0]
    u = a / b if b > 0.0 else 0.0
    right = np.empty_like(f)
    work = left.copy()
    right[d] = work[d]
    for r in range(1, d + 1):
        for k in range(d - r + 1):
            work[k] = (1.0 - u) * work[k] + u * work[k + 1]
        right[d - r] = work[d - r]
    return right


#: Half-width of the first interval around the best parameter and the growth of the
#: next ones: the proof needs intervals of about sqrt(rtol) there (the control polygon
#: converges quadratically), larger ones farther away.
_FIRST_HALF_WIDTH = 4e-6
_GROWTH = 4.0


@tiered(cache=True)
def _initial_partition(t_best: float) -> np.ndarray:
    """Breakpoints of [0, 1]: ``t_best +- w 4^j``, geometric away from ``t_best``."""
    points = [0.0, 1.0]
    w = _FIRST_HALF_WIDTH
    while w < 1.0:
        for p in (t_best - w, t_best + w):
            if 0.0 < p < 1.0:
                points.append(p)
        w *= _GROWTH
    out = np.array(points)
    out.sort()
    return out


@tiered(cache=True)
def _prove(
    diffs: np.ndarray,
    cross: np.ndarray,
    hodo: np.ndarray,
    big_k: float,
    t_best: float,
    binom: np.ndarray,
) -> tuple[int, float, float]:
    """Try to prove ``Q_K >= 0`` on [0, 1].

    [0, 1] is first cut geometrically around ``t_best`` (where the largest value is
    expected), then every interval not yet proven is halved. Each interval carries
    C's Bernstein coefficients there (de Casteljau on those of [0, 1]) and the
    piece's control-point differences restricted to it (de Casteljau on the
    hodograph), whose dot products give S there: S's rounding is then relative to
    the local speed, not to the control polygon's (a near-cusp has a speed 1e-6 of
    it). C is not re-formed locally: on a short interval the restricted differences
    nearly coincide and their cross products would be rounding noise.

    Returns ``(0, _, _)`` when proven, ``(1, value, t)`` when a larger |curvature|
    was found (restart with it), ``(2, _, _)`` when unprovable (a singularity or
    the work limit).
    """
    n = diffs.shape[0]
    nc = cross.shape[0]
    cuts = _initial_partition(t_best)
    size = cuts.shape[0] + MAX_DEPTH + 2
    stack = np.empty((size, n, 2))
    stack_c = np.empty((size, nc))
    lo = np.empty(size)
    wide = np.empty(size)
    depth = np.empty(size, dtype=np.int64)
    top = 0
    for i in range(cuts.shape[0] - 2, -1, -1):  # pushed in reverse: popped left to right
        stack[top] = _restrict(diffs, cuts[i], cuts[i + 1])
        stack_c[top] = _restrict(cross.reshape(nc, 1), cuts[i], cuts[i + 1])[:, 0]
        lo[top] = cuts[i]
        wide[top] = cuts[i + 1] - cuts[i]
        depth[top] = 0
        top += 1
    seen = 0
    left, right = np.empty((n, 2)), np.empty((n, 2))
    left_c, right_c = np.empty(nc), np.empty(nc)
    while top > 0:
        top -= 1
        f = stack[top].copy()
        c = stack_c[top].copy()
        a = lo[top]
        width = wide[top]
        level = depth[top]
        seen += 1
        if seen > _MAX_INTERVALS:
            return 2, 0.0, 0.0
        _, speed = _cross_and_speed(f, binom)
        s_min = speed.min()
        if s_min > 0.0 and np.abs(c).max() <= big_k * s_min**1.5:
            continue  # proven on [a, a + width] by |C| <= max|c|, S >= min s (cheap)
        q = _q_coefficients(c, speed, big_k, binom)
        if q.min() >= 0.0:
            continue  # proven on [a, a + width]
        if q[0] < 0.0 or q[-1] < 0.0 or (level >= 12 and level % 6 == 0):
            # |kappa| > K at an end of the interval, or a stubborn interval: look
            # for a larger value around it (a rounding-level negative end is not one)
            found, t = _golden_max(hodo, max(0.0, a - width), min(1.0, a + 2.0 * width))
            if found > big_k:
                return 1, found, t
        if level >= MAX_DEPTH:
            return 2, 0.0, 0.0
        _split(f, left, right)
        _split(c.reshape(nc, 1), left_c.reshape(nc, 1), right_c.reshape(nc, 1))  # views
        stack[top], stack_c[top] = right, right_c
        lo[top] = a + 0.5 * width
        wide[top] = 0.5 * width
        depth[top] = level + 1
        stack[top + 1], stack_c[top + 1] = left, left_c
        lo[top + 1] = a
        wide[top + 1] = 0.5 * width
        depth[top + 1] = level + 1
        top += 2
    return 0, 0.0, 0.0


@tiered(cache=True)
def piece_bound(c: np.ndarray, rtol: float, ceiling: float = 0.0) -> float:
    """Certified bound of |curvature| over the piece with ``(n+1, 2)`` control
    points ``c`` (module docstring); 0 for a segment, ``inf`` if unbounded.

    The margin starts at ``rtol`` and grows 100-fold (up to :data:`RTOL_WORST`)
    where the coefficients' rounding hides it; past that the bound is ``inf``.
    With ``ceiling > 0`` (the largest bound of a curve's pieces so far), a piece
    proven to stay at or below it returns ``ceiling`` itself: a chain's largest
    bound needs no tight bound of the pieces below it, and the proof at a ceiling
    well above the piece's maximum takes a few intervals instead of the ~sqrt(rtol)
    ones a tight bound needs.
    """
    n = c.shape[0] - 1
    if n < 2:
        return 0.0
    if n > MAX_DEGREE:
        return math.inf
    binom = _pascal(6 * n)
    diffs = np.empty((n, 2))
    for i in range(n):
        diffs[i, 0] = c[i + 1, 0] - c[i, 0]
        diffs[i, 1] = c[i + 1, 1] - c[i, 1]
    cross, _ = _cross_and_speed(diffs, binom)
    if not (cross != 0.0).any():
        return 0.0  # straight (possibly stopping) piece: B' x B'' vanishes identically
    hodo = _hodographs(c)
    k_lo, t_best = _lower_bound(hodo)
    if k_lo < ceiling:
        # from [0, 1] whole (t_best -1: no cuts round the maximum), halved where needed
        status, found, t = _prove(diffs, cross, hodo, ceiling, -1.0, binom)
        if status == 0:
            return ceiling
        if status == 1:  # larger than the ceiling after all: bound it tightly
            k_lo, t_best = found, t
    margin = rtol
    for _ in range(_MAX_RESTARTS):
        big_k = k_lo * (1.0 + margin)
        status, found, t = _prove(diffs, cross, hodo, big_k, t_best, binom)
        if status == 0:
            return big_k
        if status == 2:
            if margin >= RTOL_WORST:
                return math.inf
            margin = min(RTOL_WORST, 100.0 * margin)
        else:
            k_lo, t_best = found, t
    return math.inf


@tiered(cache=True)
def chain_bound(ctrl: np.ndarray, offsets: np.ndarray, rtol: float) -> float:
    """Largest :func:`piece_bound` over the pieces of a packed chain."""
    best = 0.0
    for i in range(offsets.shape[0] - 1):
        best = max(best, piece_bound(ctrl[offsets[i] : offsets[i + 1]], rtol, best))
        if best == math.inf:
            break
    return best
