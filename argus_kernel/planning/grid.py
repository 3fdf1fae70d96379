"""The occupancy map of the rerouting (paper Algorithm 1 lines 3–8, InitOccupancyMap, ExpandOccupancy, Mark;
SPEC §4): static obstacles and road boundaries, inflated, rasterised into an ego-centred boolean grid in one
numpy batch (`occupancy_grid`). See `argus_kernel.rerouting` for the whole algorithm."""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from argus_kernel.planning.arrays import BoolArray, FloatArray, IntArray

__all__ = ["OccupancyGrid", "occupancy_grid"]

_SQRT2: Final = math.sqrt(2.0)
_BOUNDARY_PIECE: Final = 8.0  # road-boundary segments are rasterised in pieces of at most this length (m)
_MARGIN: Final = 1e-4  # cells added to the inflation in `_mark_boxes` (covers its float32 rounding)
_SIGN_U: Final = np.array([[1.0], [-1.0]])


@dataclass(frozen=True, slots=True, eq=False)
class OccupancyGrid:
    """The binary occupancy map of Algorithm 1 (lines 3–8; SPEC §4).

    ``blocked[iy, ix]`` is True for a non-traversable cell; cell (ix, iy) is the square
    [x0 + ix·cell, x0 + (ix+1)·cell) × [y0 + iy·cell, y0 + (iy+1)·cell) with ``origin`` = (x0, y0) its
    lower-left corner. A point's cell is found by flooring; points outside the grid are "unknown" and
    count as traversable for `free` (A* never plans outside the grid).
    """

    blocked: BoolArray
    origin: tuple[float, float]
    cell: float

    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx)."""
        ny, nx = self.blocked.shape
        return int(ny), int(nx)

    def index(self, points: npt.ArrayLike) -> tuple[IntArray, IntArray, BoolArray]:
        """(ix, iy, inside) of the cells holding ``points`` (shape (..., 2)); ix/iy are unclipped."""
        p = np.asarray(points, dtype=np.float64)
        ix = np.floor((p[..., 0] - self.origin[0]) / self.cell).astype(np.intp)
        iy = np.floor((p[..., 1] - self.origin[1]) / self.cell).astype(np.intp)
        ny, nx = self.blocked.shape
        inside: BoolArray = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        return ix, iy, inside

    def free(self, points: npt.ArrayLike) -> BoolArray:
        """True where a point lies on a traversable cell or outside the grid."""
        ix, iy, inside = self.index(points)
        ny, nx = self.blocked.shape
        hit = self.blocked[np.clip(iy, 0, ny - 1), np.clip(ix, 0, nx - 1)]
        out: BoolArray = ~(hit & inside)
        return out

    def centers(self) -> tuple[FloatArray, FloatArray]:
        """(xs, ys): the cell-centre coordinates along x (nx,) and along y (ny,)."""
        ny, nx = self.blocked.shape
        xs: FloatArray = self.origin[0] + (np.arange(nx, dtype=np.float64) + 0.5) * self.cell
        ys: FloatArray = self.origin[1] + (np.arange(ny, dtype=np.float64) + 0.5) * self.cell
        return xs, ys


_CX, _CY, _COS, _SIN, _HL, _HW, _R = range(7)  # columns of the box table of `_mark_boxes`


def _mark_boxes(flat: BoolArray, n: int, x0: float, y0: float, cell: float, T: FloatArray, n_rule2: int) -> None:
    """Mark in ``flat`` (the raveled n × n grid with lower-left corner (x0, y0)) every cell that may
    intersect box ⊕ disk(r), for the N boxes of the table ``T`` (N, 7) = (cx, cy, cos θ, sin θ, half
    length, half width, r) in one batch.

    For a cell with centre p and any point q of the cell (q = p + δ, |δx|, |δy| ≤ h = cell/2), in the box
    frame |q_u| ≥ |p_u| − e and |q_v| ≥ |p_v| − e with e = h(|cos θ| + |sin θ|) (the support of the
    half-cell square on the box axes), and |q − p| ≤ h√2. Hence two lower bounds of dist(cell, box):

        L1 = hypot(max(|p_u| − hl − e, 0), max(|p_v| − hw − e, 0))     (exact for axis-aligned boxes)
        L2 = hypot(max(|p_u| − hl, 0), max(|p_v| − hw, 0)) − h√2          (centre distance − half diagonal)

    A cell is marked iff L1 ≤ r (and, for the first ``n_rule2`` boxes — the obstacles — also L2 ≤ r; L2
    only tightens the corner regions of rotated boxes, and is skipped for boundary pieces, whose joints
    overlap anyway). So every cell that meets an inflated box is marked (conservative), and a marked
    cell's centre lies within r + h√2 of its box (within r + e√2 ≤ r + 2h = r + cell by L1 alone). Each box
    is evaluated on a window of W × H cells covering its inflated bounding box (W, H: the largest over the
    batch, shifted to lie inside the grid), so one set of (2, N, H, W) array operations
    serves all boxes. The window arithmetic runs in float32 in cell units, with r grown by 1e-4 cells so
    that rounding can only add marks (the rule is exact up to that 0.1 mm at 1 m cells).
    """
    acs = np.abs(T[:, _COS:_SIN + 1])
    ext = T[:, _HL:_HL + 1] * acs + T[:, _HW:_HW + 1] * acs[:, ::-1]  # half extents of the bounding box
    ext += T[:, _R:_R + 1]
    rel = (T[:, _CX:_CY + 1] - (x0, y0)) * (1.0 / cell)  # box centres in cell units from the corner
    ext *= 1.0 / cell
    ext += 2.0 * _MARGIN  # every cell meeting the bounding box grown by the margin (ties included)
    lo = np.floor(rel - ext)
    hi = np.floor(rel + ext)
    keep = (hi >= 0.0) & (lo < n)
    if not keep.all():
        rows: BoolArray = np.all(keep, axis=1)
        n_rule2 = int(np.count_nonzero(rows[:n_rule2]))
        T, acs, rel, lo, hi = T[rows], acs[rows], rel[rows], lo[rows], hi[rows]
        if T.shape[0] == 0:
            return
    W, H = np.minimum((hi - lo).max(axis=0) + 1.0, n).astype(np.intp).tolist()
    i0 = np.minimum(np.maximum(lo, 0.0), (n - W, n - H))
    cells0 = (i0 - rel + 0.5).astype(np.float32)  # window's first cell centre from the box centre (cells)
    px = cells0[:, :1] + np.arange(W, dtype=np.float32)  # (N, W) x offsets of the window's cell centres
    py = cells0[:, 1:] + np.arange(H, dtype=np.float32)  # (N, H) y offsets (cells)
    # box-frame coordinates of every window cell centre: P[0] = p·u, P[1] = p·v, shape (2, N, H, W), in
    # float32 (rounding ≲ 1e-5 cells, covered by the 1e-4-cell margin added to the inflation below)
    cs = T[:, _COS:_SIN + 1].T.astype(np.float32)
    cu = (cs * _SIGN_U)[:, :, None, None]  # (cos, −sin)
    cv = cs[::-1, :, None, None]  # (sin, cos)
    P = px[None, :, None, :] * cu + py[None, :, :, None] * cv
    np.abs(P, out=P)
    e = 0.5 * (acs[:, 0] + acs[:, 1])  # support of the half-cell square on the box axes (cells)
    P -= ((T[:, _HL:_HW + 1] * (1.0 / cell) + e[:, None]).T[:, :, None, None]).astype(np.float32)
    r = T[:, _R] * (1.0 / cell) + _MARGIN
    if n_rule2:
        k = n_rule2
        Q = P[:, :k] + e[None, :k, None, None].astype(np.float32)  # |p_u| − hl, |p_v| − hw
        np.maximum(Q, 0.0, out=Q)
        Q *= Q
        reach = r[:k] + 0.5 * _SQRT2
        near = Q[0] + Q[1] <= (reach * reach).astype(np.float32)[:, None, None]
    np.maximum(P, 0.0, out=P)
    P *= P
    mark = P[0] + P[1] <= (r * r).astype(np.float32)[:, None, None]
    if n_rule2:
        mark[:n_rule2] &= near
    base = i0[:, 1] * n + i0[:, 0]  # flat index of each window's first cell
    offsets = np.arange(H, dtype=np.intp)[:, None] * n + np.arange(W, dtype=np.intp)
    cells = base.astype(np.intp)[:, None, None] + offsets
    flat[cells[mark]] = True


def _boundary_pieces(boundaries: Sequence[npt.ArrayLike], r: float) -> FloatArray:
    """`_boundary_table`, memoised on the exact content of the polylines (their float64 bytes) and ``r``:
    road boundaries usually stay the same arrays from frame to frame (a map, a simulator's lane shapes), so
    the table is built once (a pure function, so the memo cannot change a result; at most 16 tables per
    process, `_cached_table`; read-only)."""
    key = []
    for b in boundaries:
        p = np.asarray(b)
        if p.dtype != np.float64:
            return _boundary_table(boundaries, r)
        key.append((p.shape, p.tobytes()))
    return _cached_table(tuple(key), float(r))


@functools.lru_cache(maxsize=16)
def _cached_table(key: tuple[tuple[tuple[int, ...], bytes], ...], r: float) -> FloatArray:
    polylines = [np.frombuffer(raw, dtype=np.float64).reshape(shape) for shape, raw in key]
    table = _boundary_table(polylines, r)
    table.flags.writeable = False
    return table


def _boundary_table(boundaries: Sequence[npt.ArrayLike], r: float) -> FloatArray:
    """Road-boundary segments as zero-width boxes (a `_mark_boxes` table with inflation ``r``), cut into
    pieces of at most `_BOUNDARY_PIECE` m (bounded rasterisation windows; `_mark_boxes` drops the pieces
    whose window misses the grid). Runs of collinear segments (direction cross products within 1e-12
    relative, e.g. a straight kerb sampled every 2 m) are first merged into one segment."""
    segs = []
    for b in boundaries:
        p = np.asarray(b, dtype=np.float64).reshape(-1, 2)
        if p.shape[0] >= 2:
            segs.append(np.concatenate((p[:-1], p[1:]), axis=1))
    if not segs:
        return np.zeros((0, 7))
    S = np.concatenate(segs, axis=0) if len(segs) > 1 else segs[0]
    if not np.isfinite(S).all():
        raise ValueError("road boundaries must be finite")
    if S.shape[0] > len(segs):  # merge runs of exactly collinear, same-direction segments into one
        d = S[:, 2:] - S[:, :2]
        cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
        dot = (d[:-1] * d[1:]).sum(axis=1)
        new_run = np.ones(S.shape[0], dtype=np.bool_)
        scale = np.abs(d).sum(axis=1)
        new_run[1:] = (np.abs(cross) > 1e-12 * scale[:-1] * scale[1:]) | (dot <= 0.0)
        new_run[np.cumsum([g.shape[0] for g in segs[:-1]], dtype=np.intp)] = True  # never across polylines
        if not new_run.all():
            starts = np.flatnonzero(new_run)
            ends = np.empty_like(starts)
            ends[:-1] = starts[1:] - 1
            ends[-1] = S.shape[0] - 1
            S = np.concatenate((S[starts, :2], S[ends, 2:]), axis=1)
    a, d = S[:, :2], S[:, 2:] - S[:, :2]
    length = np.hypot(d[:, 0], d[:, 1])
    count = np.ceil(length * (1.0 / _BOUNDARY_PIECE))
    np.maximum(count, 1.0, out=count)
    T = np.empty((count.shape[0], 7)) if count.shape[0] == 0 or float(count.max()) <= 1.0 else None
    if T is None:
        ci = count.astype(np.intp)
        seg = np.repeat(np.arange(ci.shape[0]), ci)
        frac = (np.arange(seg.shape[0]) - np.repeat(np.cumsum(ci) - ci, ci) + 0.5) / count[seg]
        a, d, length, count = a[seg], d[seg], length[seg], count[seg]
        T = np.empty((seg.shape[0], 7))
    else:
        frac = np.full(count.shape[0], 0.5)
    T[:, _CX:_CY + 1] = a + frac[:, None] * d
    pos = length > 0.0
    T[:, _COS:_SIN + 1] = d / np.where(pos, length, 1.0)[:, None]
    T[~pos, _COS] = 1.0
    T[:, _HL] = 0.5 * length / count
    T[:, _HW] = 0.0
    T[:, _R] = r
    return T


def occupancy_grid(center: Sequence[float] | FloatArray, obstacles: npt.ArrayLike,
                   boundaries: Sequence[npt.ArrayLike], *, inflation: float,
                   boundary_inflation: float | None = None, cell: float = 1.0,
                   half_range: float = 40.0) -> OccupancyGrid:
    """The occupancy map of Algorithm 1 lines 3–8 (InitOccupancyMap, ExpandOccupancy, Mark; SPEC §4).

    A square of half-side ``half_range`` centred on ``center`` (the ego position), n = ⌈2·half_range/cell⌉
    cells per side (80 × 80 with the defaults), origin = center − n·cell/2. ``obstacles`` are oriented
    boxes (N, 5) = (x, y, heading, length, width); ``boundaries`` are polylines (K, 2). Each is inflated
    by ``inflation`` (obstacles) / ``boundary_inflation`` (boundaries; default ``inflation``), i.e. replaced
    by its Minkowski sum with a disk — the points within that distance of it.

    Rasterisation rule: a cell is non-traversable iff it *may* intersect an inflated obstacle or boundary:
    it is marked when lower bounds of the distance between the cell square and the obstacle are ≤ the
    inflation (see `_mark_boxes`; a boundary segment is a zero-width box). So every cell that overlaps an
    inflated obstacle or boundary is marked (the paper: "each cell that overlaps with the obstacles or road
    boundaries"; conservative), and a marked cell's centre is within inflation + half a cell diagonal of an
    obstacle (inflation + one cell of a boundary segment; for axis-aligned boxes and segments the rule is
    exact: marked iff the cell square meets the inflated shape). Fully vectorised: obstacles and boundary
    pieces are rasterised in one numpy batch.
    """
    if not (cell > 0.0 and half_range > 0.0 and inflation >= 0.0):
        raise ValueError("occupancy_grid: cell and half_range must be > 0, inflation ≥ 0")
    r_b = inflation if boundary_inflation is None else boundary_inflation
    if not r_b >= 0.0:
        raise ValueError("occupancy_grid: boundary_inflation must be ≥ 0")
    n = max(1, math.ceil(2.0 * half_range / cell - 1e-9))
    x0 = float(center[0]) - 0.5 * n * cell
    y0 = float(center[1]) - 0.5 * n * cell
    blocked = np.zeros((n, n), dtype=np.bool_)
    boxes = np.asarray(obstacles, dtype=np.float64).reshape(-1, 5)
    n_obs = boxes.shape[0]
    T = np.empty((n_obs, 7))
    T[:, _CX:_CY + 1] = boxes[:, :2]
    T[:, _COS] = np.cos(boxes[:, 2])
    T[:, _SIN] = np.sin(boxes[:, 2])
    T[:, _HL:_HW + 1] = 0.5 * boxes[:, 3:5]
    T[:, _R] = inflation
    if boundaries:
        pieces = _boundary_pieces(boundaries, r_b)
        T = np.concatenate((T, pieces)) if n_obs else pieces
    if T.shape[0]:
        _mark_boxes(blocked.reshape(-1), n, x0, y0, cell, T, n_obs)
    return OccupancyGrid(blocked, (x0, y0), cell)
