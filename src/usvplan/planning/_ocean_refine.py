"""The refinement machinery of :mod:`usvplan.planning.ocean`: nested lattices, their
windows (land masks of :func:`usvplan.maps.landtiles.lattice_land`), the corridor
refinement with barrier repair, and the move of an end onto open water."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from scipy import ndimage

from usvplan.errors import InvalidGoal, InvalidStart
from usvplan.geo import wrap_lon

if TYPE_CHECKING:
    from usvplan.planning.ocean import OceanParams

__all__: list[str] = []


class _Lattice:
    """Nested lattices anchored at ``(west, south)``: level ``k`` cells are
    ``dlon / refine**k`` x ``dlat / refine**k`` degrees."""

    def __init__(self, west: float, south: float, dlon: float, dlat: float, params: OceanParams):
        self.west, self.south, self.dlon, self.dlat = west, south, dlon, dlat
        self.p = params

    def size(self, level: int) -> tuple[float, float]:
        f = float(self.p.refine**level)
        return self.dlon / f, self.dlat / f

    def cell(self, level: int, lat: float, lon: float) -> tuple[int, int]:
        dlon, dlat = self.size(level)
        x = ((lon - self.west) % 360.0) / dlon
        return math.floor(x), math.floor((lat - self.south) / dlat)

    def centres(self, level: int, cells: np.ndarray) -> np.ndarray:
        """(lat, lon) rows of the centres of cells (x, y) (lon may exceed 180)."""
        dlon, dlat = self.size(level)
        c = np.asarray(cells, dtype=float) + 0.5
        return np.column_stack([self.south + c[:, 1] * dlat, self.west + c[:, 0] * dlon])


class _Window:
    """One level's grid over cells ``[x0, x0 + nx) x [y0, y0 + ny)``, blocked where
    land (all land above the finest level, any land on it) or outside ``corridor``."""

    def __init__(self, lat: _Lattice, level: int, x0: int, y0: int, corridor: np.ndarray):
        from usvplan.maps.landtiles import lattice_land

        self.lat, self.level, self.x0, self.y0 = lat, level, x0, y0
        dlon, dlat = lat.size(level)
        finest = level == lat.p.levels - 1  # only ever blocks any land
        any_land, all_land = lattice_land(
            lat.west + x0 * dlon, lat.south + y0 * dlat, dlon, dlat, corridor.shape,
            lat.p.provider, all_land=not finest,
        )  # fmt: skip
        self.any_land, self._all_land, self._outside = any_land, all_land, ~corridor
        self.use_rule(finest=finest)

    def use_rule(self, finest: bool) -> None:
        """Block any land and refine no further (``finest``), or only all-land cells."""
        self.finest = finest
        rule = self.any_land if finest or self._all_land is None else self._all_land
        self.blocked = rule | self._outside

    def snap(self, lat: float, lon: float) -> tuple[int, int]:
        """The free cell (window coordinates) nearest the point's cell (``own_cell``
        itself when free): the nearest free cell of a square grown around it, then
        of the square that holds every cell as near as that one."""
        x, y = self.own_cell(np.array([lat, lon]))
        ny, nx = self.blocked.shape
        r = 1
        while True:
            near = _nearest_free(self.blocked, x, y, r)
            if near is not None:
                best = _nearest_free(self.blocked, x, y, math.ceil(near[2]))
                return best[0], best[1]  # type: ignore[index]
            if r > max(nx, ny):
                return x, y  # nothing free: the caller's search fails on it
            r *= 2

    def holds(self, p: np.ndarray) -> bool:
        """Whether the point's own cell is free."""
        x, y = self.own_cell(p)
        return not self.blocked[y, x]

    def reach(self, sa: tuple[int, int], b: np.ndarray, radius: int) -> tuple[int, int] | None:
        """The free cell connected to ``sa`` (4-connected, as A* moves) nearest the
        cell of point ``b`` and within ``radius`` cells of it; ``None`` if none is."""
        bx, by = self.own_cell(b)
        x0, y0 = max(bx - radius, 0), max(by - radius, 0)
        labels, _ = ndimage.label(~self.blocked)
        near = labels[y0 : by + radius + 1, x0 : bx + radius + 1] == labels[sa[1], sa[0]]
        if not near.any():
            return None
        iy, ix = np.nonzero(near)
        k = int(np.argmin((ix + x0 - bx) ** 2 + (iy + y0 - by) ** 2))
        return int(ix[k] + x0), int(iy[k] + y0)

    def own_cell(self, p: np.ndarray) -> tuple[int, int]:
        x, y = self.lat.cell(self.level, float(p[0]), float(p[1]))
        ny, nx = self.blocked.shape
        return min(max(x - self.x0, 0), nx - 1), min(max(y - self.y0, 0), ny - 1)

    def search(self, a: tuple[int, int], b: tuple[int, int]) -> np.ndarray | None:
        from usvplan.maps.grid import GridMap
        from usvplan.planning.api import plan

        if self.blocked[a[1], a[0]] or self.blocked[b[1], b[0]]:
            return None
        if a == b:
            return np.array([a])
        result = plan(GridMap(self.blocked), a, b, planner="astar")
        return np.asarray(result.cells) if result.found else None


def _nearest_free(blocked: np.ndarray, x: int, y: int, r: int):
    """``(x, y, distance)`` of the free cell nearest ``(x, y)`` within ``r`` cells
    (a square), or ``None``."""
    x0, y0 = max(x - r, 0), max(y - r, 0)
    iy, ix = np.nonzero(~blocked[y0 : y + r + 1, x0 : x + r + 1])
    if not len(ix):
        return None
    d2 = (ix + x0 - x) ** 2 + (iy + y0 - y) ** 2
    k = int(np.argmin(d2))
    return int(ix[k] + x0), int(iy[k] + y0), math.sqrt(float(d2[k]))


def _corridor(cells: np.ndarray, margin: int, refine: int) -> tuple[int, int, np.ndarray]:
    """Origin and mask (one level finer) of the cells within ``margin`` of ``cells``."""
    lo = cells.min(axis=0) - margin
    hi = cells.max(axis=0) + margin + 1
    mask = np.zeros((hi[1] - lo[1], hi[0] - lo[0]), dtype=bool)
    mask[cells[:, 1] - lo[1], cells[:, 0] - lo[0]] = True
    mask = ndimage.binary_dilation(mask, np.ones((2 * margin + 1,) * 2, dtype=bool))
    fine = np.repeat(np.repeat(mask, refine, axis=0), refine, axis=1)
    return int(lo[0]) * refine, int(lo[1]) * refine, fine


class _Planner:
    """The refinement below the coarse path. Every point it outputs is on water in
    a cell free of any land (a clean cell's centre, a centre of a cell of a level
    that blocks any land, or an end of the route), so each piece can start exactly
    where the previous one ended: a piece's start never moves. Its goal is either
    fixed (a clean cell's centre, the route's goal) or *movable* (a cell centre where
    a long run is cut into pieces, which may be on land): it moves to the nearest
    free cell, and when that is cut off from the start, to the nearest cell reached
    from the start within one parent cell (the next piece starts where it ends)."""

    def __init__(self, lattice: _Lattice):
        self.lat = lattice
        self.p = lattice.p
        self.cells = [0] * self.p.levels

    def window(self, level: int, x0: int, y0: int, corridor: np.ndarray) -> _Window:
        self.cells[level] += corridor.size
        return _Window(self.lat, level, x0, y0, corridor)

    def refine(self, w: _Window, path: np.ndarray, a: np.ndarray, b: np.ndarray,
               b_moves: bool) -> np.ndarray:  # fmt: skip
        """(lat, lon) points of window ``w``'s cell path, its unclean runs replanned
        finer; ``a``, ``b`` are the exact ends (points, kept when on water). Where a
        finer level finds no way (an isthmus thinner than this level's cells), the
        cell it names is blocked here and the path searched again, up to
        ``max_repairs`` times."""
        for _ in range(self.p.max_repairs):
            try:
                return self._refine_once(w, path, a, b, b_moves)
            except _Barrier as barrier:
                w.blocked[barrier.y - w.y0, barrier.x - w.x0] = True
                ends = {tuple(path[0]), tuple(path[-1])}
                ny, nx = w.blocked.shape
                for x, y in barrier.solid - np.array([w.x0, w.y0]):
                    if 0 <= x < nx and 0 <= y < ny and (x, y) not in ends:
                        w.blocked[y, x] = True  # no free cell inside: closed below
                found = w.search((int(path[0, 0]), int(path[0, 1])),
                                 (int(path[-1, 0]), int(path[-1, 1])))  # fmt: skip
                if found is None:
                    raise _NoPath from None
                path = found
        raise _NoPath

    def _refine_once(self, w: _Window, path: np.ndarray, a: np.ndarray, b: np.ndarray,
                     b_moves: bool) -> np.ndarray:  # fmt: skip
        pts = self.lat.centres(w.level, path + np.array([w.x0, w.y0]))
        if w.finest:
            return pts
        land = np.pad(w.any_land, 1)  # unclean: land in the cell or a neighbour
        unclean = np.zeros(len(path), dtype=bool)
        for dx in (0, 1, 2):
            for dy in (0, 1, 2):
                unclean |= land[path[:, 1] + dy, path[:, 0] + dx]
        # an end in its own clean cell is on water and sees the next centre: keep it
        if not unclean[0] and tuple(path[0]) == w.own_cell(a):
            pts[0] = a
        b_here = tuple(path[-1]) == w.own_cell(b)  # else b moved off its cell here
        if not unclean[-1] and b_here:
            pts[-1] = b
        out: list[np.ndarray] = []
        i, n, prev_end = 0, len(path), -1
        while i < n:
            if not unclean[i]:
                out.append(pts[i : i + 1])
                i += 1
                continue
            j = i
            while j + 1 < n and unclean[j + 1]:
                j += 1
            lo, hi = max(i - 1, 0), min(j + 1, n - 1)  # clean cells on both sides
            if lo == prev_end:  # the previous run ended on this clean cell
                start = out[-1][-1]
            else:
                start = a if lo == 0 else pts[lo]
                if lo == i - 1:
                    out.pop()  # the run's start cell is replanned with it
            for k in range(lo, hi, self.p.max_run):
                end_k = min(k + self.p.max_run, hi)
                last = end_k == n - 1
                goal = b if last and b_here else pts[end_k]
                moves = bool(unclean[end_k]) and (b_moves or not last)
                piece = self.deeper(w, path[k : end_k + 1], start, goal, moves)
                out.append(piece)
                start = piece[-1]
            i, prev_end = hi + 1, hi
        return np.concatenate(out)

    def deeper(self, w: _Window, cells: np.ndarray, a: np.ndarray, b: np.ndarray,
               b_moves: bool) -> np.ndarray:  # fmt: skip
        """Plan from point ``a`` to ``b`` one level below ``w``, near ``cells``
        (window ``w``'s coordinates); raises :class:`_Barrier` naming the cell of
        ``w`` to block when no way is found."""
        cells = cells + np.array([w.x0, w.y0])
        ends = np.array([self.lat.cell(w.level, *a), self.lat.cell(w.level, *b)])
        around = np.vstack([cells, ends])  # the corridor always holds both ends
        for margin in (self.p.margin, 4 * self.p.margin):
            x0, y0, corridor = _corridor(around, margin, self.p.refine)
            fine = self.window(w.level + 1, x0, y0, corridor)
            if fine.level == self.p.levels - 2:  # the finest level only where needed:
                fine.use_rule(finest=True)  # first a way through cells free of any land,
                # from the start itself and to the goal itself unless it may move
                if fine.holds(a) and (b_moves or fine.holds(b)):
                    path = self._search(fine, a, b, b_moves)
                    if path is not None:
                        return self.refine(fine, path, a, b, b_moves)
                fine.use_rule(finest=False)
            path = self._search(fine, a, b, b_moves)
            if path is not None:
                try:
                    return self.refine(fine, path, a, b, b_moves)
                except _NoPath:
                    pass
        raise _barrier(fine, fine.own_cell(a), cells, self.p.refine)

    def _search(self, fine: _Window, a: np.ndarray, b: np.ndarray,
                b_moves: bool) -> np.ndarray | None:  # fmt: skip
        """Cell path from ``a``'s own cell to ``b``'s (to the nearest free cell when
        ``b_moves``, or the nearest reached from ``a`` within a parent cell)."""
        sa = fine.own_cell(a)
        if not fine.holds(a):
            return None
        path = fine.search(sa, fine.snap(*b) if b_moves else fine.own_cell(b))
        if path is None and b_moves and (sb := fine.reach(sa, b, self.p.refine)) is not None:
            path = fine.search(sa, sb)
        return path


def _barrier(fine: _Window, sa: tuple[int, int], cells: np.ndarray, refine: int) -> _Barrier:
    """The first interior cell of ``cells`` (one level above ``fine``) holding no
    free fine cell connected to ``sa``: where the way is cut."""
    if fine.blocked[sa[1], sa[0]]:
        raise _NoPath
    labels, _ = ndimage.label(~fine.blocked)  # 4-connected, as A* moves
    reach = labels == labels[sa[1], sa[0]]
    coarse = _any_cells(reach, refine)
    ox, oy = fine.x0 // refine, fine.y0 // refine
    if len(cells) < 3 or not reach.any():
        raise _NoPath
    # parent cells of the corridor with no free fine cell at all (a shoal of rocks a
    # parent cell wide, open to the parent's all-land rule): blocked with the barrier
    # at once, rather than found one repair at a time
    inside = ~_any_cells(fine._outside, refine)
    iy, ix = np.nonzero(inside & ~_any_cells(~fine.blocked, refine))
    solid = np.column_stack([ix + ox, iy + oy])
    for x, y in cells[1:-1]:
        if not coarse[y - oy, x - ox]:
            return _Barrier(int(x), int(y), solid)
    x, y = cells[-2]
    return _Barrier(int(x), int(y), solid)


def _any_cells(fine: np.ndarray, refine: int) -> np.ndarray:
    """Parent cells (``refine`` x ``refine`` blocks) holding a true fine cell."""
    ny, nx = fine.shape
    pad = np.zeros(((ny + refine - 1) // refine * refine, (nx + refine - 1) // refine * refine),
                   dtype=bool)  # fmt: skip
    pad[:ny, :nx] = fine
    return pad.reshape(pad.shape[0] // refine, refine, -1, refine).any(axis=(1, 3))


class _NoPath(Exception):
    pass


class _Barrier(Exception):
    """The parent cell ``(x, y)`` where the way is cut, and ``solid`` (k, 2) parent
    cells with no free cell below them."""

    def __init__(self, x: int, y: int, solid: np.ndarray):
        super().__init__(x, y)
        self.x, self.y, self.solid = x, y, solid


def _open_water(lattice: _Lattice, point: np.ndarray, name: str) -> np.ndarray:
    """``point`` itself when its cell of the finest level is free of land and in open
    water, else the centre of the nearest such cell: *open* is a component of free
    cells (4-connected, as A* moves) that reaches the rim of a window of
    ``2 port_cells + 1`` cells around the point, then of one 3 times wider; searched
    at the finest level first, then one level coarser until found. A cell free of
    land at a coarser level holds only cells free of land below, so every level of
    the route keeps the moved point in a free cell."""
    p = lattice.p
    h, finest = p.port_cells, p.levels - 1
    cos = max(math.cos(math.radians(float(point[0]))), 1e-3)
    for level in range(finest, 0 if finest else -1, -1):
        for half in (h, 3 * h):  # a wider window at this level before a coarser one
            found = _nearest_open(lattice, level, point, half, cos)
            if found is not None:
                return found
    far = 3 * h * lattice.size(level)[1] * 111.2
    error = InvalidStart if name == "start" else InvalidGoal
    raise error(f"{name}: no open water within {far:.0f} km of {point[0]:g}, {point[1]:g} (lat, "
                "lon), the end cannot be reached")  # fmt: skip


def _nearest_open(lattice: _Lattice, level: int, point: np.ndarray, h: int,
                  cos: float) -> np.ndarray | None:  # fmt: skip
    """The nearest open water of :func:`_open_water` in a window of ``2 h + 1`` cells
    of ``level`` (the point itself at the finest level), or ``None``."""
    from usvplan.maps.landtiles import lattice_land

    dlon, dlat = lattice.size(level)
    cx, cy = lattice.cell(level, float(point[0]), float(point[1]))
    any_land, _ = lattice_land(
        lattice.west + (cx - h) * dlon, lattice.south + (cy - h) * dlat, dlon, dlat,
        (2 * h + 1, 2 * h + 1), lattice.p.provider,
    )  # fmt: skip
    labels, _ = ndimage.label(~any_land)
    rim = np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
    open_water = np.isin(labels, rim[rim > 0])
    if level == lattice.p.levels - 1 and open_water[h, h]:
        return point
    if not open_water.any():
        return None
    _, (iy, ix) = ndimage.distance_transform_edt(  # nearest in metres: cells are
        ~open_water, sampling=(1.0, cos * dlon / dlat), return_indices=True
    )  # dlat x dlon cos(lat)
    lat, lon = lattice.centres(level, np.array([[cx - h + ix[h, h], cy - h + iy[h, h]]]))[0]
    return np.array([lat, float(wrap_lon(lon))])
