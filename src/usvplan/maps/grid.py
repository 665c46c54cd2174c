"""The occupancy grid every planner, smoother and controller works on.

Conventions (SPEC section 1): a cell is addressed ``(x, y)`` = (column, row),
0-based, ``y`` up. ``occupancy[y, x]`` is ``True`` where the cell is blocked. Cell
``(x, y)`` covers the square ``[x, x+1) x [y, y+1)`` scaled by ``resolution`` and
shifted by ``origin`` (the world position, in metres, of the lower-left corner of
cell ``(0, 0)``); its centre is ``origin + (x + 0.5, y + 0.5) * resolution``.
Cells outside the map are obstacles.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple, TypeVar

import numpy as np

from usvplan.errors import MapFormatError, OutOfBounds, ParameterError
from usvplan.maps import _distance

__all__ = ["GridMap", "MapView", "as_gridmap"]

_T = TypeVar("_T")


class MapView(NamedTuple):
    """The arrays numba kernels read from a :class:`GridMap` (one argument, not seven).

    ``left``/``right`` are the per-row nearest-obstacle tables of
    :func:`usvplan.maps._distance.row_neighbour_tables` (what
    :func:`~usvplan.maps._distance.clearance_at` scans); ``field`` is
    :attr:`GridMap.clearance_field` in *cells* (C-contiguous); ``origin_x``,
    ``origin_y`` [m] and ``resolution`` [m/cell] convert world points to grid units.
    """

    occupancy: np.ndarray
    left: np.ndarray
    right: np.ndarray
    field: np.ndarray
    origin_x: float
    origin_y: float
    resolution: float


class GridMap:
    """Immutable boolean occupancy grid with resolution [m/cell] and origin [m].

    Parameters
    ----------
    occupancy : array_like of bool, shape (H, W)
        ``True`` = blocked; row index is ``y`` (row 0 at the bottom).
    resolution : float
        Side of a cell in metres (the paper's maps use 1.0).
    origin : (float, float)
        World coordinates [m] of the lower-left corner of cell ``(0, 0)``.

    Examples
    --------
    >>> import numpy as np
    >>> occ = np.zeros((3, 4), dtype=bool); occ[1, 2] = True
    >>> g = GridMap(occ, resolution=0.5, origin=(10.0, 20.0))
    >>> g.width, g.height
    (4, 3)
    >>> g.is_free((2, 1)), g.is_free((0, 0)), g.is_free((-1, 0))
    (False, True, False)
    >>> g.cell_to_world([[0, 0], [3, 2]]).tolist()
    [[10.25, 20.25], [11.75, 21.25]]
    >>> g.world_to_cell([[10.26, 20.9]]).tolist()
    [[0, 1]]
    >>> float(g.clearance_field[1, 0])  # half a cell (0.5 * 0.5 m) to the map's border
    0.25
    >>> float(g.clearance_field[1, 1])  # from (1, 1) to the square of (2, 1)
    0.25
    """

    __slots__ = ("__dict__", "_occ", "_origin", "_resolution")

    def __init__(
        self,
        occupancy: np.ndarray | Sequence[Sequence[bool]],
        resolution: float = 1.0,
        origin: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        occ = np.asarray(occupancy)
        if occ.ndim != 2:
            raise MapFormatError(f"occupancy must be 2-D, got shape {occ.shape}")
        if occ.shape[0] == 0 or occ.shape[1] == 0:
            raise MapFormatError(f"empty map: shape {occ.shape}")
        if occ.dtype != bool:
            if not np.issubdtype(occ.dtype, np.number) or not np.isin(occ, (0, 1)).all():
                raise MapFormatError("occupancy must be boolean (or 0/1)")
            occ = occ.astype(bool)
        try:
            res = float(resolution)
            ox, oy = (float(v) for v in origin)
        except (TypeError, ValueError) as exc:
            raise MapFormatError(f"bad resolution or origin: {exc}") from None
        if not math.isfinite(res) or res <= 0.0:
            raise MapFormatError(f"resolution must be a finite number > 0, got {resolution!r}")
        if not (math.isfinite(ox) and math.isfinite(oy)):
            raise MapFormatError(f"origin must be finite, got {origin!r}")
        far = (ox + occ.shape[1] * res, oy + occ.shape[0] * res)
        if not (math.isfinite(far[0]) and math.isfinite(far[1])):
            raise MapFormatError(
                f"the map's extent overflows: origin {origin!r} + size x resolution {resolution!r}"
            )
        occ = np.array(occ, dtype=bool, order="C", copy=True)
        occ.setflags(write=False)
        self._occ = occ
        self._resolution = res
        self._origin = (ox, oy)

    # -- basic properties -------------------------------------------------
    @property
    def occupancy(self) -> np.ndarray:
        """Read-only ``(H, W)`` bool array, ``True`` = blocked, row = y."""
        return self._occ

    @property
    def resolution(self) -> float:
        """Cell side [m]."""
        return self._resolution

    @property
    def origin(self) -> tuple[float, float]:
        """World position [m] of the lower-left corner of cell (0, 0)."""
        return self._origin

    @property
    def width(self) -> int:
        """Number of columns (cells along x)."""
        return int(self._occ.shape[1])

    @property
    def height(self) -> int:
        """Number of rows (cells along y)."""
        return int(self._occ.shape[0])

    @property
    def shape(self) -> tuple[int, int]:
        """``(height, width)``, as the occupancy array."""
        return (self.height, self.width)

    @property
    def free_fraction(self) -> float:
        """Fraction of cells that are free."""
        return float(1.0 - self._occ.mean())

    def __repr__(self) -> str:
        return (
            f"GridMap({self.width}x{self.height}, resolution={self._resolution:g}, "
            f"origin=({self._origin[0]:g}, {self._origin[1]:g}), free={self.free_fraction:.3f})"
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GridMap):
            return NotImplemented
        return (
            self._resolution == other._resolution
            and self._origin == other._origin
            and np.array_equal(self._occ, other._occ)
        )

    def __hash__(self) -> int:
        return hash((self._occ.shape, self._occ.tobytes(), self._resolution, self._origin))

    # -- cells and coordinates ---------------------------------------------
    def in_bounds(self, cells: np.ndarray | Sequence) -> np.ndarray | bool:
        """Whether integer cells ``(x, y)`` (shape ``(2,)`` or ``(N, 2)``) are inside."""
        c = np.asarray(cells)
        inside = (c[..., 0] >= 0) & (c[..., 0] < self.width) & (c[..., 1] >= 0)
        inside &= c[..., 1] < self.height
        return bool(inside) if inside.ndim == 0 else inside

    def is_free(self, cell: Sequence[int] | np.ndarray) -> bool:
        """Whether cell ``(x, y)`` is inside the map and not blocked.

        Raises :class:`OutOfBounds` for indices that are not integers (``2.5``,
        NaN): no such cell exists, and truncating ``-0.5`` to ``0`` would be wrong.
        """
        x, y = _cell_indices(cell, "cell")
        if not (0 <= x < self.width and 0 <= y < self.height):
            return False
        return not bool(self._occ[y, x])

    def check_cell(self, cell: Sequence[int] | np.ndarray, what: str = "cell") -> tuple[int, int]:
        """Return ``cell`` as an int tuple; :class:`OutOfBounds` if outside or not integral."""
        x, y = _cell_indices(cell, what)
        if not (0 <= x < self.width and 0 <= y < self.height):
            raise OutOfBounds(f"{what} ({x}, {y}) is outside the {self.width}x{self.height} map")
        return x, y

    def cell_to_world(self, cells: np.ndarray | Sequence) -> np.ndarray:
        """World coordinates [m] of cell centres; ``(N, 2)`` in, ``(N, 2)`` out."""
        c = np.asarray(cells, dtype=float)
        return np.asarray(self._origin) + (c + 0.5) * self._resolution

    def world_to_cell(self, points: np.ndarray | Sequence) -> np.ndarray:
        """Integer cells ``(x, y)`` containing world points [m] (may be outside the map).

        Cell ``k`` is the half-open interval ``[k, k+1)`` (SPEC section 1), so a point
        on a cell boundary belongs to the cell above/right of it. A grid coordinate
        within 1e-9 cells of an integer counts as that integer, so that a boundary
        computed in floating point (``origin + k * resolution``) maps to ``k`` and not,
        by rounding, to ``k - 1``.

        Raises
        ------
        OutOfBounds
            A coordinate is NaN or infinite (no cell contains it).

        Examples
        --------
        >>> g = GridMap([[False] * 4], resolution=0.1, origin=(0.1, -0.3))
        >>> g.world_to_cell([[0.3, -0.3], [0.2999, -0.2001], [0.0, -0.31]]).tolist()
        [[2, 0], [1, 0], [-1, -1]]
        """
        q = self.world_to_grid(points)
        if not np.isfinite(q).all():
            raise OutOfBounds(f"world point(s) with NaN or infinite coordinates: {points!r}")
        nearest = np.rint(q)
        q = np.where(np.abs(q - nearest) <= 1e-9 * np.maximum(1.0, np.abs(nearest)), nearest, q)
        limit = float(2**62)  # far outside any map, and still an int64
        return np.clip(np.floor(q), -limit, limit).astype(np.int64)

    def world_to_grid(self, points: np.ndarray | Sequence) -> np.ndarray:
        """Continuous grid coordinates [cells] of world points [m]."""
        p = np.asarray(points, dtype=float)
        return (p - np.asarray(self._origin)) / self._resolution

    def grid_to_world(self, coords: np.ndarray | Sequence) -> np.ndarray:
        """World coordinates [m] of continuous grid coordinates [cells]."""
        c = np.asarray(coords, dtype=float)
        return np.asarray(self._origin) + c * self._resolution

    # -- distances ------------------------------------------------------------
    @functools.cached_property
    def clearance_field(self) -> np.ndarray:
        """``(H, W)`` exact distance [m] from each cell centre to the nearest obstacle square.

        Computed once, exactly, in O(H W) time and one float64 array of memory
        (a separable transform, see :mod:`usvplan.maps._distance`; 4000 x 4000
        cells take about 1 s) and cached; 0 on obstacle cells; the map border
        counts as obstacle.
        """
        field = _distance.centre_clearance_field(self._occ) * self._resolution
        field.setflags(write=False)
        return field

    @functools.cached_property
    def row_tables(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-row nearest-obstacle tables ``(left, right)`` that the clearance kernels scan
        (:func:`usvplan.maps._distance.row_neighbour_tables`; built once, cached)."""
        return _distance.row_neighbour_tables(self._occ)

    @functools.cached_property
    def kernel_view(self) -> MapView:
        """The map's arrays as one :class:`MapView` for numba kernels (built once, cached).

        >>> import numpy as np
        >>> v = GridMap(np.zeros((2, 3), bool), resolution=0.5).kernel_view
        >>> v.field.shape, v.resolution
        ((2, 3), 0.5)
        """
        left, right = self.row_tables
        field = np.ascontiguousarray(self.clearance_field / self._resolution)
        ox, oy = self._origin
        return MapView(self._occ, left, right, field, float(ox), float(oy), self._resolution)

    def derived(self, key: str, build: Callable[[GridMap], _T]) -> _T:
        """``build(self)``, computed once per map and ``key`` and cached with it.

        For tables another package derives from the (immutable) occupancy, e.g. the
        jump-point tables of :mod:`usvplan.planning.jps`.

        >>> import numpy as np
        >>> g = GridMap(np.zeros((2, 2), bool))
        >>> g.derived("free", lambda m: int((~m.occupancy).sum())), g.derived("free", len)
        (4, 4)
        """
        cache: dict[str, Any] = self.__dict__.setdefault("_derived", {})
        if key not in cache:
            cache[key] = build(self)
        return cache[key]

    def clearance(self, points: np.ndarray | Sequence, cap: float = math.inf) -> np.ndarray:
        """Exact distance [m] from world points to the nearest obstacle square.

        Parameters
        ----------
        points : array_like, shape (2,) or (N, 2)
            World coordinates [m].
        cap : float
            Distances above ``cap`` [m] are returned as ``cap`` (faster far from land).

        Returns
        -------
        numpy.ndarray
            Shape ``()`` or ``(N,)``; 0 inside obstacles, outside the map and at NaN
            points (no unknown position is reported as safe).

        Examples
        --------
        >>> import numpy as np
        >>> g = GridMap(np.array([[False, False, True]]))
        >>> g.clearance([[0.5, 0.5], [1.75, 0.5], [2.5, 0.5]]).tolist()
        [0.5, 0.25, 0.0]
        """
        p = self.world_to_grid(points)
        single = p.ndim == 1
        p = np.ascontiguousarray(np.atleast_2d(p), dtype=np.float64)
        left, right = self.row_tables
        cap_cells = cap / self._resolution if math.isfinite(cap) else 1e300
        out = _distance.point_clearance(left, right, p, cap_cells) * self._resolution
        return out[0] if single else out

    # -- derived maps -----------------------------------------------------------
    def inflate(self, radius: float) -> GridMap:
        """Block every cell whose centre is closer than ``radius`` [m] to an obstacle.

        The map border counts as an obstacle. ``radius <= 0`` returns an equal map.

        Examples
        --------
        >>> import numpy as np
        >>> occ = np.zeros((1, 5), dtype=bool); occ[0, 2] = True
        >>> GridMap(occ).inflate(0.6).occupancy.astype(int).tolist()
        [[1, 1, 1, 1, 1]]
        >>> GridMap(occ).inflate(0.5).occupancy.astype(int).tolist()
        [[0, 0, 1, 0, 0]]
        """
        try:
            radius = float(radius)
        except (TypeError, ValueError):
            raise ParameterError(f"inflation radius must be a number [m], got {radius!r}") from None
        if not math.isfinite(radius):
            raise ParameterError(f"inflation radius must be finite [m], got {radius}")
        if radius <= 0.0:
            return self
        return GridMap(self.clearance_field < radius, self._resolution, self._origin)

    def with_occupancy(self, occupancy: np.ndarray) -> GridMap:
        """A map with the same resolution and origin and new occupancy."""
        return GridMap(occupancy, self._resolution, self._origin)

    def free_regions(self) -> tuple[np.ndarray, int]:
        """Label the connected free regions (4-connected, i.e. moves without corner cutting).

        Returns ``(labels, count)``; ``labels`` is ``(H, W)`` int, 0 on obstacles.
        """
        from scipy import ndimage  # here: importing it costs a CLI run ~0.1 s

        labels, count = ndimage.label(~self._occ)
        return labels, int(count)


def _cell_indices(cell: Sequence[int] | np.ndarray, what: str) -> tuple[int, int]:
    """``(x, y)`` as Python ints; :class:`OutOfBounds` for non-integral or non-finite values."""
    try:
        x, y = (float(v) for v in (cell[0], cell[1]))
    except (TypeError, ValueError, IndexError):
        raise OutOfBounds(f"{what} must be two integer cell indices, got {cell!r}") from None
    if not (x.is_integer() and y.is_integer()):
        raise OutOfBounds(f"{what} must be two integer cell indices, got {cell!r}")
    return int(x), int(y)


def as_gridmap(grid: GridMap | np.ndarray | Sequence[Sequence[bool]]) -> GridMap:
    """Accept a :class:`GridMap` or a boolean array (resolution 1, origin 0)."""
    if isinstance(grid, GridMap):
        return grid
    return GridMap(np.asarray(grid))
