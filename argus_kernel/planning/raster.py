"""Cell look-ups and segment checks on one occupancy grid (SPEC §4: "the smoothed path must still lie on
traversable cells"): `Raster`, the padded blocked flags with the ego's own cell cleared, and
`segments_clear`, the exact traversability test of a polyline. See `argus_kernel.rerouting`."""

from __future__ import annotations

import math
from typing import Final

import numpy as np
import numpy.typing as npt

from argus_kernel.planning.arrays import BoolArray, FloatArray, IntArray
from argus_kernel.planning.grid import OccupancyGrid

__all__ = ["MAX_BATCH", "Raster", "segments_clear"]

#: Largest temporary array of one vectorised batch (elements).
MAX_BATCH: Final = 1 << 21


class Raster:
    """Cell look-ups for one grid: ``seg`` holds the blocked flags raveled with a one-cell border of *free*
    cells (clipping any index to [−1, n] lands points outside the grid on the border) and with the cell
    ``allow`` — the ego's own — cleared: the ego already occupies it (module docstring)."""

    __slots__ = ("cell", "limit", "nx", "ny", "origin", "seg", "wp", "x0", "y0")

    def __init__(self, grid: OccupancyGrid, allow: tuple[int, int] | None) -> None:
        ny, nx = grid.blocked.shape
        self.nx, self.ny, self.wp = nx, ny, nx + 2
        self.x0, self.y0 = grid.origin
        self.cell = grid.cell
        self.origin = np.array(grid.origin)
        self.limit = np.array([float(nx), float(ny)])
        padded = np.zeros((ny + 2, nx + 2), dtype=np.bool_)
        padded[1:-1, 1:-1] = grid.blocked
        if allow is not None and 0 <= allow[0] < nx and 0 <= allow[1] < ny:
            padded[allow[1] + 1, allow[0] + 1] = False
        self.seg: BoolArray = padded.reshape(-1)

    def cells(self, p: FloatArray) -> tuple[IntArray, IntArray]:
        """Padded (ix + 1, iy + 1) of the cells of points (..., 2), clipped to the border."""
        f = np.floor((p - self.origin) / self.cell)  # as `OccupancyGrid.index`, bit for bit
        np.maximum(f, -1.0, out=f)
        np.minimum(f, self.limit, out=f)
        f += 1.0
        i = f.astype(np.intp)
        return i[..., 0], i[..., 1]

    def steps(self, extent: float) -> int:
        """The least m ≥ 1 with extent / m ≤ cell: steps of at most one cell per axis."""
        m = max(1, math.ceil(extent / self.cell))
        return m + 1 if extent > m * self.cell else m

    def visible_pairs(self, A: FloatArray, B: FloatArray) -> BoolArray:
        """Conservative line of sight A[i] → B[i] (for shortcutting): each segment is cut into equal steps
        of at most one cell per axis and the whole (≤ 2 × 2) block of cells spanned by the end cells of
        every step must be traversable. A visible segment is clear for `segments_clear` too, and so is
        every sub-segment of it."""
        if A.shape[0] == 0:
            return np.zeros(0, dtype=np.bool_)
        d = B - A
        m = self.steps(float(np.abs(d).max()))
        chunk = max(1, MAX_BATCH // (m + 1))
        if A.shape[0] > chunk:  # bound the memory of one batch
            return np.concatenate([self.visible_pairs(A[k:k + chunk], B[k:k + chunk])
                                   for k in range(0, A.shape[0], chunk)])
        t = np.arange(m + 1) * (1.0 / m)
        q = A[:, None, :] + d[:, None, :] * t[None, :, None]  # (n, m + 1, 2)
        q[:, -1] = B
        qx, qy = self.cells(q)
        rows = qy * self.wp
        b = self.seg
        hit = b[rows + qx]
        bad = hit[:, :-1] | hit[:, 1:] | b[rows[:, :-1] + qx[:, 1:]] | b[rows[:, 1:] + qx[:, :-1]]
        out: BoolArray = ~np.any(bad, axis=1)
        return out

    def _steps_bad(self, q0: FloatArray, q1: FloatArray, ax: IntArray, ay: IntArray, bx: IntArray,
                   by: IntArray) -> BoolArray:
        """Test of short steps q0 → q1 whose cells (ax, ay), (bx, by) differ by ≤ 1 per axis: the step
        touches its two end cells and, if they are diagonal neighbours, the side cell it passes through —
        (bx, ay) if it crosses the column boundary first, (ax, by) if the row boundary first, and both if it
        passes through the shared corner or within rounding of it (conservative; this is A*'s no-corner-
        cutting rule). Arrays of any common shape."""
        b, wp = self.seg, self.wp
        ra, rb = ay * wp, by * wp
        bad: BoolArray = b[ra + ax] | b[rb + bx]
        side_x = b[ra + bx]  # column crossed first (equals an end cell unless the step is diagonal)
        side_y = b[rb + ax]  # row crossed first
        maybe = (side_x | side_y) & (ax != bx) & (ay != by) & ~bad
        if maybe.any():
            k = np.flatnonzero(maybe.reshape(-1))
            a, e = q0.reshape(-1, 2)[k], q1.reshape(-1, 2)[k]
            d = e - a
            cx = self.x0 + (np.maximum(ax.reshape(-1)[k], bx.reshape(-1)[k]) - 1) * self.cell  # shared corner
            cy = self.y0 + (np.maximum(ay.reshape(-1)[k], by.reshape(-1)[k]) - 1) * self.cell
            # sign(t_x − t_y) = sign((u − v)·dx·dy), t_x/t_y the parameters of the column/row crossings
            u_v = (cx - a[:, 0]) * d[:, 1] - (cy - a[:, 1]) * d[:, 0]
            w = u_v * d[:, 0] * d[:, 1]
            w[np.abs(u_v) <= 1e-9 * self.cell * (np.abs(d[:, 0]) + np.abs(d[:, 1]))] = 0.0
            hit = (side_x.reshape(-1)[k] & (w <= 0.0)) | (side_y.reshape(-1)[k] & (w >= 0.0))
            bad.reshape(-1)[k[hit]] = True
        return bad

    def pairs_bad(self, A: FloatArray, B: FloatArray) -> BoolArray:
        """True for each segment A[i] → B[i] that touches a non-traversable cell (`segments_clear`); all
        segments are cut into the same number of steps (the largest needed)."""
        if A.shape[0] == 0:
            return np.zeros(0, dtype=np.bool_)
        d = B - A
        m = self.steps(float(np.abs(d).max()))
        if m == 1:
            ax, ay = self.cells(A)
            bx, by = self.cells(B)
            return self._steps_bad(A, B, ax, ay, bx, by)
        t = np.arange(m + 1) * (1.0 / m)
        q = A[:, None, :] + d[:, None, :] * t[None, :, None]  # (n, m + 1, 2)
        q[:, -1] = B
        qx, qy = self.cells(q)
        sub = self._steps_bad(q[:, :-1], q[:, 1:], qx[:, :-1], qy[:, :-1], qx[:, 1:], qy[:, 1:])
        out: BoolArray = np.any(sub, axis=1)
        return out

    def segments_bad(self, p: FloatArray, ix: IntArray, iy: IntArray) -> BoolArray:
        """`pairs_bad` of the K − 1 consecutive segments of the polyline ``p``; ``ix``, ``iy`` = ``cells(p)``
        (reused for the common case of segments no longer than a cell per axis)."""
        d = np.abs(np.diff(p, axis=0))
        long = np.flatnonzero(np.maximum(d[:, 0], d[:, 1]) > self.cell)
        bad = self._steps_bad(p[:-1], p[1:], ix[:-1], iy[:-1], ix[1:], iy[1:])
        if long.shape[0]:
            bad[long] = self.pairs_bad(p[long], p[long + 1])
        return bad


def segments_clear(grid: OccupancyGrid, points: npt.ArrayLike, *, allow: tuple[int, int] | None = None
                   ) -> BoolArray:
    """For the polyline ``points`` (K, 2): whether each of its K − 1 segments touches traversable cells
    only (cells outside the grid count as traversable; the cell ``allow`` = (ix, iy), the ego's own cell,
    too).

    Each segment is cut into m = ⌈max(|Δx|, |Δy|)/cell⌉ equal steps, so the two ends of a step lie in cells
    differing by at most one index per axis; a step touches its two end cells and, between diagonal
    neighbours, the side cell on its side of their shared corner (both side cells if it passes through the
    corner or within rounding of it). So the test is exact up to the flooring convention on cell edges (a
    point on an edge belongs to the cell above/right of it) and the corner rule, and refining a clear
    polyline keeps it clear (up to those two conventions). A clear path lies in the union of the closed
    traversable cells, which are disjoint from every inflated obstacle (`occupancy_grid`).
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if p.shape[0] < 2:
        return np.ones(0, dtype=np.bool_)
    ras = Raster(grid, allow)
    ix, iy = ras.cells(p)
    out: BoolArray = ~ras.segments_bad(p, ix, iy)
    return out
