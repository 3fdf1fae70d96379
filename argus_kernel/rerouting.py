"""Waypoint rerouting of the hazard mitigator (paper §Hazard Mitigator, Algorithm 1 "Waypoint Rerouting";
SPEC §4).

`reroute(ego, nav_point, scene, config)` (or `reroute_boxes` on plain arrays) runs Algorithm 1 at one frame:

1. *Dense waypoint generation* (Alg. 1 lines 1–2): `bezier_reference` builds the cubic Bézier reference
   from P0 = ego position to P3 = nav point; `sample_dense` samples it evenly by arc length (0.5 m).
2. *Occupancy map generation* (lines 3–8): `occupancy_grid` rasterises the static obstacles (the scene's
   STATIC actors) and the road boundaries, inflated by half the ego length (SPEC §4), into an ego-centred
   boolean grid (80 × 80 cells of 1 m by default).
3. *Rerouted waypoint generation* (lines 9–18): the dense waypoints are walked; at a non-traversable one,
   A* (8-connected, with the deviation and heading penalties of `KernelConfig`) runs from the last
   rerouted waypoint to the next traversable dense waypoint and its path is appended. No goal or no path:
   the waypoints stop before the blockage and the result says ``blocked`` (SPEC §4).
4. *Smooth* (line 19): each detour, with 10 m of reference before and after it, is shortcut (greedy line
   of sight), resampled and moving-averaged; every smoothed waypoint and segment is re-checked against
   the grid and reverted to the unsmoothed path where it is not traversable (SPEC §4: "the smoothed path
   must still lie on traversable cells"). The reference elsewhere is a Bézier curve, smooth already.

Rerouting is a pure function of its inputs: no state survives a call, so it runs at every 50 ms frame of
a takeover (paper: "At each frame t during the takeover process"). Deterministic: no random numbers; A*
ties are broken by the flat cell index. Typical cost ≈ 0.6–0.9 ms per frame (`benchmarks/rerouting.py`).

Decisions where the paper and SPEC §4 are silent (each documented at its definition):

* Bézier control points (`bezier_reference`): P1 = P0 + (2/3)·s·u0 and P2 = P3 − (2/3)·t·u3 where
  X = P0 + s·u0 = P3 − t·u3 is the intersection of the heading lines (the cubic is the degree-elevated
  quadratic Bézier with control point X). "One third of the chord along each heading" when the lines are
  parallel, X lies behind either point (s ≤ 0 or t ≤ 0), within 5 % of the chord of either, or farther
  than one chord length from either.
* Grid: n = ⌈2·perception_range/cell⌉ cells per side, centred exactly on the ego. Rasterisation
  (`occupancy_grid`, `_mark_boxes`): an obstacle inflated by r is the set of points within r of it; a cell
  is non-traversable iff it *may* meet an inflated obstacle or boundary (conservative lower bounds of the
  cell-to-obstacle distance; exact for axis-aligned boxes and segments).
* Cells outside the grid are "unknown", not obstacles: dense waypoints beyond the perception range pass
  through unchanged, but A* never plans outside the grid and a goal must lie inside it.
* A dense waypoint is traversable iff its cell is and the segment from the previous waypoint touches only
  traversable cells (`segments_clear`), so no segment of the result crosses a non-traversable cell. The
  ego's own cell always counts as traversable: the ego already occupies it, and an ego nearer an obstacle
  than the inflation could otherwise never leave.
* A*: states are cells (not cell × heading); the heading penalty of a step is its turn against the step
  into the current cell (for the first step: against the reference direction); no corner cutting. The
  search first runs in a window around the blockage (sideways margin, 2 cells behind the start and beyond
  the goal); if that fails, on the whole grid (at most 512 × 512 cells), so with the default grid "no
  path" means no path in the grid.
* Static obstacles are the STATIC actors only; vehicles (even stopped ones) and pedestrians are leaders
  of the IDM, not rerouted around.

Runtime imports: standard library and numpy only.
"""

from __future__ import annotations

import functools
import heapq
import math
from bisect import bisect_left, bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from argus_kernel.config import KernelConfig
from argus_kernel.scene import ActorKind, EgoState, NavPoint, Scene

__all__ = [
    "Bezier",
    "OccupancyGrid",
    "Reroute",
    "bezier_reference",
    "clearances",
    "occupancy_grid",
    "reroute",
    "reroute_boxes",
    "sample_dense",
    "segments_clear",
    "smooth",
    "static_obstacles",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]

_SQRT2: Final = math.sqrt(2.0)
_INTERSECTION_LIMIT: Final = 1.0  # X farther than this many chord lengths from P0 or P3: "absurdly far"
_INTERSECTION_MIN: Final = 0.05  # X nearer than this many chord lengths to P0 or P3: a degenerate tangent
_INTERSECTION_FRACTION: Final = 2.0 / 3.0  # P1, P2 at 2/3 of the way to X (degree-elevated quadratic)
_BOUNDARY_PIECE: Final = 8.0  # road-boundary segments are rasterised in pieces of at most this length (m)
_SMOOTH_HALF_WINDOW: Final = 3  # moving average over 2·3 + 1 = 7 waypoints ...
_SMOOTH_PASSES: Final = 3  # ... applied three times (endpoints fixed)
_MAX_SEARCH_CELLS: Final = 512 * 512  # largest A* search region (cells)
#: A* expansions per `reroute` call, over all its searches (bounded work per frame, SPEC §6): a blockage
#: that needs more counts as not bypassable, so the ego stops before it (the safe fallback of SPEC §4).
_MAX_EXPANSIONS: Final = 2000
_MAX_BATCH: Final = 1 << 21  # largest temporary array of one vectorised batch (elements)
_BACK_CELLS: Final = 2  # the first A* window reaches this many cells behind the start / beyond the goal
_SHORTCUT_LEAD: Final = 10.0  # shortcutting of a detour starts/ends this far (m of waypoints) before/after it
_SHORTCUT_REACH: Final = 20.0  # longest shortcut segment (m)
_SHORTCUT_STRIDE: Final = 5.0  # shortcut candidates on the reference: one waypoint per this many metres

_DEFAULT_CONFIG: Final = KernelConfig()  # immutable; built once (its validation costs ~40 µs a call)
_MARGIN: Final = 1e-4  # cells added to the inflation in `_mark_boxes` (covers its float32 rounding)
_SIGN_U: Final = np.array([[1.0], [-1.0]])
# 8-connected moves: direction d has angle d·45°; (dx, dy) in cells.
_MOVES: Final = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))


# --------------------------------------------------------------------------------------------------------
# Dense waypoint generation (Algorithm 1, lines 1–2)


@dataclass(frozen=True, slots=True, eq=False)
class Bezier:
    """A cubic Bézier curve B(ζ) = (1−ζ)³P0 + 3(1−ζ)²ζP1 + 3(1−ζ)ζ²P2 + ζ³P3, ζ ∈ [0, 1] (paper §Dense
    Waypoint Generation). ``control`` is the (4, 2) array P0…P3; ``rule`` says how P1/P2 were placed:
    "intersection", "third-chord" or "degenerate" (P0 = P3)."""

    control: FloatArray
    rule: str

    def point(self, zeta: npt.ArrayLike) -> FloatArray:
        """B(ζ) for an array of parameters: shape (..., 2) (power basis, Horner's scheme)."""
        z = np.asarray(zeta, dtype=np.float64)[..., None]
        p0, p1, p2, p3 = self.control
        c1 = 3.0 * (p1 - p0)
        c2 = 3.0 * (p0 - 2.0 * p1 + p2)
        c3 = p3 - p0 + 3.0 * (p1 - p2)
        out: FloatArray = ((c3 * z + c2) * z + c1) * z + p0
        return out

    def derivative(self, zeta: npt.ArrayLike) -> FloatArray:
        """B′(ζ) = 3[(1−ζ)²(P1−P0) + 2(1−ζ)ζ(P2−P1) + ζ²(P3−P2)]: shape (..., 2)."""
        z = np.asarray(zeta, dtype=np.float64)
        w = 1.0 - z
        basis = np.stack([w * w, 2.0 * w * z, z * z], axis=-1)
        out: FloatArray = 3.0 * (basis @ np.diff(self.control, axis=0))
        return out


def bezier_reference(p0: Sequence[float] | FloatArray, h0: float,
                     p3: Sequence[float] | FloatArray, h3: float) -> Bezier:
    """The reference path of Algorithm 1 line 1 (GenerateBézierCurve; SPEC §4): a cubic Bézier with
    P0 = ego position ``p0`` (heading ``h0``) and P3 = nav point ``p3`` (heading ``h3``).

    P1 and P2 lie on the ego's heading line (forwards from P0) and on the nav point's heading line (followed
    *backwards* from P3), towards their intersection X = P0 + s·u0 = P3 − t·u3 (u = (cos h, sin h)):

    * if 0.05·d < s ≤ d and 0.05·d < t ≤ d (d = |P3 − P0|, the chord): P1 = P0 + (2/3)·s·u0,
      P2 = P3 − (2/3)·t·u3.
      This cubic is exactly the quadratic Bézier (P0, X, P3) raised to degree 3: tangent to both heading
      lines, inside the triangle P0 X P3, and close to a circular arc for turns up to ~120° (the paper
      places both at X; the 2/3 rule keeps the tangent directions and bends less sharply at X);
    * otherwise — parallel lines (|u0 × u3| ≤ 1e-9), X behind either point (s ≤ 0 or t ≤ 0, e.g. a lane
      change with converging headings), at one of them (s or t ≤ 0.05·d: the tangent there would nearly
      vanish) or absurdly far (s > d or t > d, e.g. near-parallel lines or a U-turn): P1 = P0 + (d/3)·u0,
      P2 = P3 − (d/3)·u3 ("third-chord");
    * d = 0: all four control points are P0 ("degenerate").

    In every case B(0) = P0, B(1) = P3, B′(0) ∥ +u0 and B′(1) ∥ +u3.
    """
    x0, y0 = float(p0[0]), float(p0[1])
    x3, y3 = float(p3[0]), float(p3[1])
    if not all(math.isfinite(v) for v in (x0, y0, x3, y3, h0, h3)):
        raise ValueError("bezier_reference: positions and headings must be finite")
    c0, s0, c3, s3 = math.cos(h0), math.sin(h0), math.cos(h3), math.sin(h3)
    dx, dy = x3 - x0, y3 - y0
    d = math.hypot(dx, dy)
    if d <= 1e-12:
        return Bezier(np.array([[x0, y0]] * 4, dtype=np.float64), "degenerate")
    # P0 + s u0 = P3 − t u3  ⇔  s u0 + t u3 = (dx, dy); Cramer's rule with det = u0 × u3.
    det = c0 * s3 - s0 * c3
    rule = "third-chord"
    a = b = d / 3.0
    if abs(det) > 1e-9:
        s = (dx * s3 - dy * c3) / det
        t = (c0 * dy - s0 * dx) / det
        lo, hi = _INTERSECTION_MIN * d, _INTERSECTION_LIMIT * d
        if lo < s <= hi and lo < t <= hi:
            rule = "intersection"
            a, b = _INTERSECTION_FRACTION * s, _INTERSECTION_FRACTION * t
    control = np.array([[x0, y0], [x0 + a * c0, y0 + a * s0], [x3 - b * c3, y3 - b * s3], [x3, y3]],
                       dtype=np.float64)
    return Bezier(control, rule)


def sample_dense(curve: Bezier, spacing: float = 0.5) -> FloatArray:
    """Dense waypoints of Algorithm 1 line 2 (Sampling): (K, 2) points of ``curve`` from B(0) to B(1)
    inclusive, evenly spaced by arc length at L/⌈L/spacing⌉ ≤ ``spacing`` (L the curve length).

    The arc length is tabulated on a fine, uniform ζ grid (≥ 4 samples per output interval); the output
    parameters are interpolated in that table and evaluated on the curve, so every point lies exactly on
    the curve and the arc-length spacing is even up to the table's error (consecutive points are at most
    ``spacing``·(1 + 1e-3) apart; closer only where the curve itself folds back, e.g. at a cusp of a
    U-turn reference). A degenerate curve gives one point.
    """
    if not (spacing > 0.0 and math.isfinite(spacing)):
        raise ValueError(f"sample_dense: spacing must be > 0 and finite, got {spacing!r}")
    ctrl = curve.control
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = ctrl.tolist()
    hull = math.hypot(x1 - x0, y1 - y0) + math.hypot(x2 - x1, y2 - y1) + math.hypot(x3 - x2, y3 - y2)
    if hull <= 1e-12:  # control polygon length ≥ curve length
        return ctrl[:1].copy()
    n_fine = max(32, 4 * math.ceil(hull / spacing)) + 1
    zeta = np.arange(n_fine) * (1.0 / (n_fine - 1))
    zeta[-1] = 1.0
    pts = curve.point(zeta)
    d = np.diff(pts, axis=0)
    cum = np.empty(n_fine)
    cum[0] = 0.0
    np.cumsum(np.hypot(d[:, 0], d[:, 1]), out=cum[1:])
    length = float(cum[-1])
    m = max(1, math.ceil(length / spacing - 1e-9))
    out = curve.point(np.interp(np.arange(m + 1) * (length / m), cum, zeta))
    out[0] = ctrl[0]
    out[-1] = ctrl[3]
    return out


# --------------------------------------------------------------------------------------------------------
# Occupancy map generation (Algorithm 1, lines 3–8)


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


# --------------------------------------------------------------------------------------------------------
# Path checks and smoothing


class _Raster:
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
        chunk = max(1, _MAX_BATCH // (m + 1))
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
    ras = _Raster(grid, allow)
    ix, iy = ras.cells(p)
    out: BoolArray = ~ras.segments_bad(p, ix, iy)
    return out


def _smoothing_kernel(half_window: int, passes: int) -> FloatArray:
    """``passes`` box filters of width 2·``half_window`` + 1 convolved into one kernel."""
    box = np.full(2 * half_window + 1, 1.0 / (2 * half_window + 1))
    kernel = np.ones(1)
    for _ in range(passes):
        kernel = np.convolve(kernel, box)
    return kernel


def _filter(p: FloatArray, kernel: FloatArray) -> FloatArray:
    """``p`` (K, 2) convolved with the symmetric ``kernel`` after point reflection about both endpoints
    (p[−i] = 2·p[0] − p[i]): the endpoints stay fixed and straight lines stay straight."""
    k = p.shape[0]
    m = min(kernel.shape[0] // 2, k - 1)
    kern = kernel if m == kernel.shape[0] // 2 else _renormalised(kernel, m)
    ext = np.concatenate((2.0 * p[0] - p[m:0:-1], p, 2.0 * p[-1] - p[-2:-m - 2:-1]))
    out = np.empty_like(p)
    out[:, 0] = np.convolve(ext[:, 0], kern, mode="valid")
    out[:, 1] = np.convolve(ext[:, 1], kern, mode="valid")
    return out


def _renormalised(kernel: FloatArray, m: int) -> FloatArray:
    c = kernel.shape[0] // 2
    out: FloatArray = kernel[c - m:c + m + 1] / kernel[c - m:c + m + 1].sum()
    return out


def _smooth(ras: _Raster, waypoints: FloatArray, half_window: int, passes: int) -> FloatArray:
    if waypoints.shape[0] < 3 or passes <= 0 or half_window <= 0:
        return waypoints.copy()
    kernel = _KERNEL if (half_window, passes) == (_SMOOTH_HALF_WINDOW, _SMOOTH_PASSES) else \
        _smoothing_kernel(half_window, passes)
    s = _filter(waypoints, kernel)
    s[0], s[-1] = waypoints[0], waypoints[-1]
    reverted = np.zeros(waypoints.shape[0], dtype=np.bool_)
    for _ in range(waypoints.shape[0]):
        ix, iy = ras.cells(s)
        bad = np.flatnonzero(ras.segments_bad(s, ix, iy))  # a segment's cells include its end points' cells
        if bad.shape[0] == 0:
            break
        fresh = np.zeros(waypoints.shape[0], dtype=np.bool_)
        fresh[bad] = True
        fresh[bad + 1] = True
        fresh &= ~reverted
        if not fresh.any():
            break  # only unsmoothed segments left: nothing more smoothing can undo
        reverted |= fresh
        s[fresh] = waypoints[fresh]
    return s


def smooth(grid: OccupancyGrid, waypoints: npt.ArrayLike, *, allow: tuple[int, int] | None = None,
           half_window: int = _SMOOTH_HALF_WINDOW, passes: int = _SMOOTH_PASSES) -> FloatArray:
    """Smooth (Algorithm 1 line 19) and re-check against the grid (SPEC §4: "the smoothed path must still
    lie on traversable cells").

    ``passes`` centred moving averages over 2·``half_window`` + 1 waypoints, applied as one convolution,
    with the path extended by point reflection about its endpoints (so the first and last waypoints stay
    fixed and straight stretches stay straight; for a path shorter than the kernel the kernel is cut).
    Then, repeatedly, both ends of every segment that touches a non-traversable cell (`segments_clear`,
    with ``allow``; a segment's cells include those of its end points) are replaced by their unsmoothed
    originals, until all segments are clear. If the unsmoothed path is clear (as `reroute` builds it), the
    loop ends at the latest when everything is reverted; a smoothed point is kept only where it and both
    its segments are traversable.
    """
    w = np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)
    return _smooth(_Raster(grid, allow), w, half_window, passes)


_KERNEL: Final = _smoothing_kernel(_SMOOTH_HALF_WINDOW, _SMOOTH_PASSES)


# --------------------------------------------------------------------------------------------------------
# A* with penalties (Algorithm 1 line 14)


def _astar(free: list[bool], step_cost: list[float], heur: list[float], turn: list[float],
           moves: list[tuple[int, int, int, int, float]], start: int, goal: int,
           budget: int) -> tuple[list[int] | None, int]:
    """A* over flat cell indices of a grid padded with a blocked border (no bounds checks).

    ``free``: traversable flags; ``step_cost[k]``: the deviation penalty of entering k; ``heur[k]``: an
    admissible, consistent estimate of the cost from k to the goal; ``turn[8·p + d]``: the heading penalty of
    a step in direction d after a step in direction p (p = 8: the start's reference direction); ``moves``:
    (d, flat offset, x offset, y-row offset, length) per direction — a diagonal move needs both side cells
    free (no corner cutting). States are cells (lazy deletion; ties broken by the cell index). At most
    ``budget`` cells are expanded (bounded work per frame, `_MAX_EXPANSIONS`): a search that would need
    more ends as if there were no path, so the caller stops before the blockage. Returns the cell sequence
    start … goal (or None) and the number of expanded cells.
    """
    n = len(free)
    inf = math.inf
    g = [inf] * n
    parent = [-1] * n
    arrived = [8] * n
    closed = bytearray(n)
    g[start] = 0.0
    heap: list[tuple[float, int]] = [(heur[start], start)]
    pop, push = heapq.heappop, heapq.heappush
    expanded = 0
    while heap:
        _, k = pop(heap)
        if closed[k]:
            continue
        if k == goal:
            path = [k]
            while k != start:
                k = parent[k]
                path.append(k)
            path.reverse()
            return path, expanded
        if expanded >= budget:
            return None, expanded
        closed[k] = 1
        expanded += 1
        gk = g[k]
        row = 8 * arrived[k]
        for d, off, ox, oy, length in moves:
            nk = k + off
            if closed[nk] or not free[nk]:
                continue
            if ox and not (free[k + ox] and free[k + oy]):
                continue
            ng = gk + length + step_cost[nk] + turn[row + d]
            if ng < g[nk]:
                g[nk] = ng
                parent[nk] = k
                arrived[nk] = d
                push(heap, (ng + heur[nk], nk))
    return None, expanded


#: `_enclosed` gives up (answers "maybe connected") once a region holds more than this many cells.
_ENCLOSURE_CELLS: Final = 400


def _enclosed(free: bytes, wp: int, start: int, goal: int, limit: int) -> bool:
    """Whether the start and the goal cell (flat indices of a padded window with a blocked border, ``wp``
    cells a row, ``free`` one byte per cell) are certainly disconnected for A*'s moves (8-connected, a
    diagonal move needs both side cells free): True iff the region reachable from the start, or the one
    reachable from the goal, has at most ``limit`` cells and does not contain the other. The moves are
    symmetric (a diagonal's side cells are the same both ways), so a path start → goal reversed is one
    goal → start; the other cell is recognised before its own free flag is read (A* leaves the start
    whatever its flag). False means "possibly connected": A* decides."""
    moves = [(dy * wp + dx, dx if (dx and dy) else 0, dy * wp if (dx and dy) else 0) for dx, dy in _MOVES]
    for src, dst in ((start, goal), (goal, start)):
        seen = {src}
        todo = [src]
        escaped = False
        while todo and not escaped:
            k = todo.pop()
            for off, ox, oy in moves:
                nk = k + off
                if nk in seen or (ox and not (free[k + ox] and free[k + oy])):
                    continue
                if nk == dst or len(seen) >= limit:
                    escaped = True
                    break
                if free[nk]:
                    seen.add(nk)
                    todo.append(nk)
        if not escaped:
            return True
    return False


_ANGLES: Final = tuple(math.pi / 4.0 * d for d in range(8))
_TURN: Final = tuple(abs(math.remainder(_ANGLES[d] - _ANGLES[p], 2.0 * math.pi)) for p in range(8) for d in range(8))


def _local_path(ras: _Raster, ref: FloatArray, ref_spacing: float, start_pt: FloatArray,
                start_cell: tuple[int, int], goal_cell: tuple[int, int], ref_heading: float,
                window: tuple[int, int, int, int], dev_reach: float, w_dev: float,
                w_head: float, w_right: float = 0.0,
                budget: int = 1 << 62, enclosure_check: bool = False) -> tuple[FloatArray | None, int]:
    """A* (Algorithm 1 line 14) from ``start_cell`` to ``goal_cell`` inside ``window`` = (ix0, iy0, ix1, iy1)
    (inclusive cell ranges).

    Step cost (SPEC §4; `KernelConfig.astar_*` docs): length (m) + w_dev · dev(entered cell) + w_head ·
    |heading change| (rad, a multiple of 45° between steps; the first step is measured against the
    reference direction ``ref_heading``) + w_right · cell for a cell more than 0.5 m right of the line
    through the start along ``ref_heading`` (overtake on the left; 0 in the paper preset). dev = distance
    of the cell centre to the nearest of the dense reference points (``ref_spacing`` apart) thinned to
    about one per half cell … cell — at most half a
    cell more than the distance to the reference polyline; of a reference longer than 64 such points only
    those within ``dev_reach`` of the window count (exact wherever dev ≤ ``dev_reach``); evaluated in
    float32 (a penalty, not a safety margin).
    Heuristic: Euclidean distance to the goal cell's centre (admissible: an 8-connected path between
    centres is at least that long) plus the lower bound w_dev · Σ_{j ≥ 1} max(0, dev − √2·j·cell) of the
    deviation penalties still to pay (dev is a distance to a fixed point set, hence 1-Lipschitz, and a step
    moves at most √2·cell). Both parts are admissible and consistent, so no cell is expanded twice; since
    states are cells, not (cell, heading), the heading penalty makes the result near-optimal rather than
    optimal.
    Returns the cell centres strictly between the start and the goal cell (possibly none), or None if no
    path exists in the window or none was found within ``budget`` expansions, and the number of expanded
    cells. With ``enclosure_check`` (the whole-grid search after the window failed), `_enclosed` first
    tells cheaply whether the start or the goal lies in a small region of its own; then there is no path,
    and none of the per-cell costs of the window are computed (same result, far less work).
    """
    ix0, iy0, ix1, iy1 = window
    cell = ras.cell
    W, H = ix1 - ix0 + 1, iy1 - iy0 + 1
    Wp, Hp = W + 2, H + 2
    freegrid = np.zeros((Hp, Wp), dtype=np.bool_)
    blocked = ras.seg.reshape(ras.ny + 2, ras.wp)  # the ego's own cell is traversable
    np.logical_not(blocked[iy0 + 1:iy1 + 2, ix0 + 1:ix1 + 2], out=freegrid[1:-1, 1:-1])
    sx, sy = start_cell[0] - ix0 + 1, start_cell[1] - iy0 + 1
    gx, gy = goal_cell[0] - ix0 + 1, goal_cell[1] - iy0 + 1
    if enclosure_check and _enclosed(freegrid.tobytes(), Wp, sy * Wp + sx, gy * Wp + gx, _ENCLOSURE_CELLS):
        return None, 0  # no path: A* would exhaust the start's side without reaching the goal
    # cell centres of the padded window relative to the start point (well-conditioned squared distances)
    ox, oy = ras.x0, ras.y0
    xs = (ox - start_pt[0]) + (np.arange(ix0 - 1, ix1 + 2) + 0.5) * cell
    ys = (oy - start_pt[1]) + (np.arange(iy0 - 1, iy1 + 2) + 0.5) * cell
    gcx, gcy = float(xs[gx]), float(ys[gy])
    dist = np.hypot((xs - gcx)[None, :], (ys - gcy)[:, None]).reshape(-1)
    if w_dev > 0.0:
        rp = ref[::max(1, int(cell / ref_spacing))] - start_pt  # reference points about cell/2 … cell apart
        if rp.shape[0] > 64:
            sel = ((rp[:, 0] >= xs[0] - dev_reach) & (rp[:, 0] <= xs[-1] + dev_reach)
                   & (rp[:, 1] >= ys[0] - dev_reach) & (rp[:, 1] <= ys[-1] + dev_reach))
            rp = rp[sel]
        xs32, rp32 = xs.astype(np.float32), rp.astype(np.float32)
        X = xs32[None, :] - rp32[:, :1]
        X *= X  # (P, Wp)
        Y = ys.astype(np.float32)[None, :] - rp32[:, 1:]
        Y *= Y  # (P, Hp)
        rows = max(1, _MAX_BATCH // max(1, rp.shape[0] * Wp))  # bound the memory of one (P, rows, Wp) cube
        dev = np.concatenate([np.minimum.reduce(Y[:, k:k + rows, None] + X[:, None, :], axis=0).reshape(-1)
                              for k in range(0, Hp, rows)])
        dev = np.sqrt(dev).astype(np.float64)
        q = np.maximum(np.ceil(dev * (1.0 / (_SQRT2 * cell))) - 1.0, 0.0)  # #{j ≥ 1 : √2·j·cell < dev}
        heur = (dist + w_dev * (q * dev - (0.5 * _SQRT2 * cell) * q * (q + 1.0))).tolist()
        costs = w_dev * dev
    else:
        heur = dist.tolist()
        costs = np.zeros(Hp * Wp)
    if w_right > 0.0:  # overtake on the left: cells more than half a lane-width-metre right of the start line
        ch, sh = math.cos(ref_heading), math.sin(ref_heading)
        lateral = (ch * ys[:, None] - sh * xs[None, :]).reshape(-1)
        costs = costs + w_right * cell * (lateral < -0.5)
    step_cost = costs.tolist()
    turn = [w_head * t for t in _TURN]
    turn += [w_head * abs(math.remainder(a - ref_heading, 2.0 * math.pi)) for a in _ANGLES]
    moves = [(d, dy * Wp + dx, dx if (dx and dy) else 0, dy * Wp if (dx and dy) else 0,
              cell * (_SQRT2 if (dx and dy) else 1.0)) for d, (dx, dy) in enumerate(_MOVES)]
    path, expanded = _astar(freegrid.reshape(-1).tolist(), step_cost, heur, turn, moves, sy * Wp + sx, gy * Wp + gx,
                            budget)
    if path is None:
        return None, expanded
    bx, by = ox + (ix0 - 0.5) * cell, oy + (iy0 - 0.5) * cell  # centre of padded window cell (0, 0)
    pts = np.array([(bx + (k % Wp) * cell, by + (k // Wp) * cell) for k in path[1:-1]],
                   dtype=np.float64).reshape(-1, 2)
    return pts, expanded


def _grow(window: tuple[int, int, int, int], full: tuple[int, int, int, int], nx: int,
          ny: int) -> tuple[int, int, int, int]:
    """The second A* window: the whole grid if it has at most `_MAX_SEARCH_CELLS` cells (the default
    80 × 80 grid has 6,400), else ``window`` grown evenly on all sides up to that many cells (fine grids
    with a long perception range would otherwise need gigabytes of Python lists)."""
    if nx * ny <= _MAX_SEARCH_CELLS:
        return full
    ix0, iy0, ix1, iy1 = window
    w, h = ix1 - ix0 + 1, iy1 - iy0 + 1
    grow = max(0, int((math.sqrt((w - h) ** 2 + 4 * _MAX_SEARCH_CELLS) - (w + h)) / 4))  # (w+2g)(h+2g) ≤ max
    return max(ix0 - grow, 0), max(iy0 - grow, 0), min(ix1 + grow, nx - 1), min(iy1 + grow, ny - 1)


def _search_window(dense: FloatArray, a: int, b: int, lateral: float, back: float,
                   grid: OccupancyGrid) -> tuple[int, int, int, int]:
    """The first A* window of a blockage between dense[a] (start) and dense[b] (goal), as inclusive cell
    ranges (ix0, iy0, ix1, iy1) clipped to the grid: the bounding box of dense[a..b] shifted by ±``lateral``
    across the local reference direction, of dense[a] moved ``back`` against it and of dense[b] moved
    ``back`` along it. Detours around an obstacle go sideways, not backwards, so this keeps A* from
    exploring the free road behind the start; if no path exists in the window, the whole grid is searched."""
    seg = dense[a:b + 1]
    i = np.arange(a, b + 1)
    d = dense[np.minimum(i + 1, dense.shape[0] - 1)] - dense[np.maximum(i - 1, 0)]  # central differences
    u = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)[:, None]
    nrm = np.column_stack((-u[:, 1], u[:, 0])) * lateral
    pts = np.concatenate((seg + nrm, seg - nrm, (seg[0] - back * u[0])[None], (seg[-1] + back * u[-1])[None]))
    lo = np.floor((pts.min(axis=0) - grid.origin) / grid.cell).astype(np.intp).tolist()
    hi = np.floor((pts.max(axis=0) - grid.origin) / grid.cell).astype(np.intp).tolist()
    ny, nx = grid.blocked.shape
    return max(lo[0], 0), max(lo[1], 0), min(hi[0], nx - 1), min(hi[1], ny - 1)


def _densify(poly: FloatArray, spacing: float) -> FloatArray:
    """The polyline (K ≥ 1 points) with every segment longer than ``spacing`` cut into ⌈length/spacing⌉
    equal pieces; all original points are kept (in place, so they stay bit-identical)."""
    if poly.shape[0] < 2:
        return poly.copy()
    d = np.diff(poly, axis=0)
    m = np.maximum(1.0, np.ceil(np.hypot(d[:, 0], d[:, 1]) / spacing - 1e-6)).astype(np.intp)
    if int(m.max()) == 1:
        return poly.copy()
    seg = np.repeat(np.arange(m.shape[0]), m)
    ends = np.cumsum(m)
    k = np.arange(seg.shape[0]) - (ends - m)[seg]
    out = np.empty((seg.shape[0] + 1, 2))
    out[:-1] = poly[:-1][seg] + d[seg] * (k / m[seg])[:, None]
    out[ends - m] = poly[:-1]
    out[-1] = poly[-1]
    return out


def _shortcut(ras: _Raster, P: FloatArray, cand: list[int], reach: float) -> list[int]:
    """Greedy line-of-sight shortcutting (part of Smooth, Algorithm 1 line 19) through the candidate
    indices ``cand`` (increasing) of the clear path P: from P[cand[0]], jump to the farthest candidate
    P[j] within ``reach`` whose straight segment is visible (`_Raster.visible_pairs`), else to the next candidate
    — along the path itself if even that segment is not visible; repeat until cand[−1]. The visibility of
    all candidate pairs is evaluated in one batch. Returns the kept indices."""
    n = len(cand)
    pts = P[np.array(cand, dtype=np.intp)]
    ia, ib = _PAIRS[n] if n < len(_PAIRS) else np.triu_indices(n, 1)
    d = pts[ib] - pts[ia]
    near = np.flatnonzero(np.hypot(d[:, 0], d[:, 1]) <= reach)
    vis = np.zeros((n, n), dtype=np.bool_)
    vis[ia[near], ib[near]] = ras.visible_pairs(pts[ia[near]], pts[ib[near]])
    rows = vis.tolist()
    keep = [cand[0]]
    pos = 0
    while pos < n - 1:
        row = rows[pos]
        nxt = pos + 1
        for j in range(n - 1, pos + 1, -1):
            if row[j]:
                nxt = j
                break
        if nxt == pos + 1 and not row[nxt]:
            keep.extend(range(cand[pos] + 1, cand[nxt]))  # keep the path itself up to the next candidate
        keep.append(cand[nxt])
        pos = nxt
    return keep


_PAIRS: Final = [np.triu_indices(k, 1) for k in range(64)]


def _corners(P: FloatArray) -> list[bool]:
    """Whether the path turns at each point of P (the directions to and from it differ: a non-zero cross
    product of the two steps); False at both ends."""
    out = [False] * P.shape[0]
    if P.shape[0] >= 3:
        d = np.diff(P, axis=0)
        cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
        out[1:-1] = (cross != 0.0).tolist()
    return out


# --------------------------------------------------------------------------------------------------------
# Rerouted waypoint generation (Algorithm 1, lines 9–20)


@dataclass(frozen=True, slots=True, eq=False)
class Reroute:
    """The result of `reroute` (Algorithm 1 output RW; SPEC §4).

    ``waypoints`` (K, 2): the smoothed rerouted waypoints, starting at the ego position. ``blocked``: some
    blockage of the reference could not be bypassed (no traversable goal after it, or A* found no path);
    then ``waypoints`` end at the last reference waypoint before that blockage and ``blockage`` is the
    first blocked reference point of it (else None). ``reference``: the dense reference waypoints
    (``reference[0]`` is the ego position). ``grid``: the occupancy map. ``detours``: bypassed blockages;
    ``expansions``: A* cells expanded in all searches.
    """

    waypoints: FloatArray
    blocked: bool
    blockage: tuple[float, float] | None
    reference: FloatArray
    grid: OccupancyGrid
    detours: int = 0
    expansions: int = 0


def static_obstacles(scene: Scene) -> FloatArray:
    """The static obstacles SO of Algorithm 1 as boxes (N, 5) = (x, y, heading, length, width): the scene's
    actors of kind ``ActorKind.STATIC`` (SPEC §4). Moving or stopped vehicles and pedestrians are not
    rerouted around; the mitigator's leaders handle them."""
    rows = [(a.x, a.y, a.heading, a.length, a.width) for a in scene.actors if a.kind is ActorKind.STATIC]
    return np.array(rows, dtype=np.float64).reshape(-1, 5)


def clearances(position: Sequence[float], obstacles: npt.ArrayLike,
               boundaries: Sequence[npt.ArrayLike]) -> tuple[float, float]:
    """(distance from ``position`` to the nearest obstacle box, to the nearest road-boundary segment); inf
    when there is none. Boxes (N, 5) as in `occupancy_grid`, boundaries polylines (K, 2)."""
    px, py = float(position[0]), float(position[1])
    d_obs = d_bnd = math.inf
    boxes = np.asarray(obstacles, dtype=np.float64).reshape(-1, 5)
    if boxes.shape[0]:
        dx, dy = px - boxes[:, 0], py - boxes[:, 1]
        c, s = np.cos(boxes[:, 2]), np.sin(boxes[:, 2])
        u = np.maximum(np.abs(dx * c + dy * s) - 0.5 * boxes[:, 3], 0.0)
        v = np.maximum(np.abs(-dx * s + dy * c) - 0.5 * boxes[:, 4], 0.0)
        d_obs = float(np.hypot(u, v).min())
    segs = [np.concatenate((p[:-1], p[1:]), axis=1) for p in
            (np.asarray(b, dtype=np.float64).reshape(-1, 2) for b in boundaries) if p.shape[0] >= 2]
    if segs:
        S = np.concatenate(segs, axis=0)
        a, d = S[:, :2], S[:, 2:] - S[:, :2]
        dd = np.maximum((d * d).sum(axis=1), 1e-300)
        t = np.clip(((px - a[:, 0]) * d[:, 0] + (py - a[:, 1]) * d[:, 1]) / dd, 0.0, 1.0)
        d_bnd = float(np.hypot(a[:, 0] + t * d[:, 0] - px, a[:, 1] + t * d[:, 1] - py).min())
    return d_obs, d_bnd


#: With `KernelConfig.reroute_clearance_cap`, an inflation is capped at the ego's clearance minus this many
#: cells: a marked cell's centre lies within inflation + one cell of what marked it (`occupancy_grid`), and
#: the ego's position within half a cell diagonal of its cell's centre, so its cell and the cells beside it
#: along the obstacle stay free.
_CLEARANCE_CELLS: Final = 1.5


def reroute(ego: EgoState, nav_point: NavPoint, scene: Scene, config: KernelConfig | None = None, *,
            spacing: float = 0.5, inflation: float | None = None,
            boundary_inflation: float | None = None, search: bool = True) -> Reroute:
    """Algorithm 1 (Waypoint Rerouting) at one frame, on a scene: the static obstacles are the scene's
    STATIC actors (`static_obstacles`) and the road boundaries are ``scene.road_boundaries``. See
    `reroute_boxes` for the parameters."""
    return reroute_boxes((ego.x, ego.y), ego.heading, ego.length, (nav_point.x, nav_point.y, nav_point.heading),
                         static_obstacles(scene), scene.road_boundaries, config, spacing=spacing,
                         inflation=inflation, boundary_inflation=boundary_inflation, search=search)


def reroute_boxes(position: Sequence[float], heading: float, ego_length: float, nav: Sequence[float],
                  obstacles: npt.ArrayLike, boundaries: Sequence[npt.ArrayLike],
                  config: KernelConfig | None = None, *, spacing: float = 0.5, inflation: float | None = None,
                  boundary_inflation: float | None = None, search: bool = True) -> Reroute:
    """Algorithm 1 (Waypoint Rerouting; SPEC §4) from the ego ``position``/``heading``/``ego_length``, the nav
    point ``nav`` = (x, y, heading), static obstacle boxes (N, 5) and road-boundary polylines (K, 2).

    * Lines 1–2: reference = `bezier_reference` (ego → nav point), dense = `sample_dense` (``spacing``).
    * Lines 3–8: `occupancy_grid` centred on the ego, ``config.grid_cell``/``config.perception_range``,
      obstacles inflated by ``inflation`` and boundaries by ``boundary_inflation`` (both default to half
      the ego length, SPEC §4).
    * Lines 9–18: RW = [ego]; walk the dense waypoints; a waypoint is traversable iff its cell is (or it is
      outside the grid) and the segment from the previous one is clear (`segments_clear`). On a
      non-traversable waypoint: start = the last waypoint of RW (line 12), goal = the next dense waypoint on
      a traversable cell inside the grid (line 13, FindNextTraversableCell; the waypoints in between are
      dropped), A* between their cells with penalties (line 14; `_local_path`; first in `_search_window`,
      then on the whole grid), the cell centres of the path and the goal appended (line 15), and the walk
      resumes after the goal.
    * No goal or no A* path: RW is kept up to the blockage, ``blocked`` is set and ``blockage`` is the first
      blocked dense waypoint of that blockage (SPEC §4: the obstacle then acts as a leader and the ego
      stops before it); the waypoints end exactly at the dense waypoint before it.
    * Line 19: each detour with `_SHORTCUT_LEAD` m of waypoints before and after it is shortcut
      (`_shortcut`: candidates are the reference waypoints every `_SHORTCUT_STRIDE` m and the corners of
      the A* path), resampled to ``spacing`` and smoothed with the re-check (`smooth`). Without a detour
      the waypoints are the dense reference itself.

    ``search=False`` stops after line 8: the dense reference as the waypoints and the grid, no A* and no
    blockage (the RQ4 ablation "w/o rerouting", `KernelConfig.mitigator_rerouting`).

    ``config`` defaults to ``KernelConfig()`` (grid_cell, perception_range, astar_deviation_weight,
    astar_heading_weight). Raises ``ValueError`` for non-finite inputs or a non-positive ego length.
    """
    cfg = config if config is not None else _DEFAULT_CONFIG
    px, py = float(position[0]), float(position[1])
    nx_, ny_, nh = float(nav[0]), float(nav[1]), float(nav[2])
    if not all(math.isfinite(v) for v in (px, py, heading, ego_length, nx_, ny_, nh)) or ego_length <= 0.0:
        raise ValueError("reroute: ego and nav point must be finite, ego length > 0")
    r_obs = 0.5 * ego_length if inflation is None else float(inflation)
    r_bnd = 0.5 * ego_length if boundary_inflation is None else float(boundary_inflation)
    boxes = np.asarray(obstacles, dtype=np.float64).reshape(-1, 5)
    if not (np.isfinite(boxes).all() and (boxes[:, 3:5] >= 0.0).all()):
        raise ValueError("reroute: obstacle boxes must be finite with sizes ≥ 0")
    if cfg.reroute_clearance_cap:  # never ask for more clearance than the ego has now (KernelConfig doc)
        d_obs, d_bnd = clearances((px, py), boxes, boundaries)
        r_obs = min(r_obs, max(0.0, d_obs - _CLEARANCE_CELLS * cfg.grid_cell))
        r_bnd = min(r_bnd, max(0.0, d_bnd - _CLEARANCE_CELLS * cfg.grid_cell))

    # Lines 1–2: dense waypoint generation.
    dense = sample_dense(bezier_reference((px, py), heading, (nx_, ny_), nh), spacing)
    # Lines 3–8: occupancy map generation.
    grid = occupancy_grid((px, py), boxes, boundaries, inflation=r_obs, boundary_inflation=r_bnd,
                          cell=cfg.grid_cell, half_range=cfg.perception_range)
    if not search:
        return Reroute(dense.copy(), False, None, dense, grid)
    ny, nx = grid.blocked.shape
    ego_cell = (math.floor((px - grid.origin[0]) / grid.cell), math.floor((py - grid.origin[1]) / grid.cell))
    K = dense.shape[0]
    if K < 2:
        return Reroute(dense.copy(), False, None, dense, grid)
    ras = _Raster(grid, ego_cell)

    # Lines 9–18: rerouted waypoint generation. dix/diy: padded cell indices of the dense waypoints.
    dix, diy = ras.cells(dense)
    cell_free = ~ras.seg[diy * ras.wp + dix]
    inside = (dix >= 1) & (dix <= nx) & (diy >= 1) & (diy <= ny)
    step_bad = ~cell_free[1:] | ras.segments_bad(dense, dix, diy)
    bad = (np.flatnonzero(step_bad) + 1).tolist()  # dense indices j ≥ 1 that cannot simply be appended
    if not bad:  # the reference is traversable: it is smooth already (a Bézier curve)
        return Reroute(dense.copy(), False, None, dense, grid)
    pieces: list[FloatArray] = [dense[:1]]
    n_rw = 1  # len(RW)
    spans: list[tuple[int, int]] = []  # RW index ranges of the detours (start … goal)
    blocked, blockage = False, None
    expansions = 0
    goals = np.flatnonzero(cell_free & inside).tolist()  # FindNextTraversableCell candidates
    dix_l, diy_l = (dix - 1).tolist(), (diy - 1).tolist()
    margin = math.ceil((2.0 * max(r_obs, r_bnd) + 3.0) / grid.cell)
    full = (0, 0, nx - 1, ny - 1)
    i = 1  # next dense index to process; RW's last point is dense[i − 1]
    while i < K:
        b = bisect_left(bad, i)
        j = bad[b] if b < len(bad) else K
        if j > i:
            pieces.append(dense[i:j])
            n_rw += j - i
        if j >= K:
            break
        # Line 12: start = the last waypoint of RW (= dense[j − 1]);
        # line 13: goal = the next dense waypoint on a traversable cell inside the grid.
        gpos = bisect_right(goals, j)
        k = goals[gpos] if gpos < len(goals) else -1
        local: FloatArray | None = None
        if k > 0 and bool(inside[j - 1]):
            start_cell = (dix_l[j - 1], diy_l[j - 1])
            goal_cell = (dix_l[k], diy_l[k])
            ref_heading = math.atan2(dense[j, 1] - dense[j - 1, 1], dense[j, 0] - dense[j - 1, 0])
            window = _search_window(dense, j - 1, k, margin * grid.cell, _BACK_CELLS * grid.cell, grid)
            wins = (window,) if window == full else (window, _grow(window, full, nx, ny))
            for n_win, win in enumerate(wins):
                if expansions >= _MAX_EXPANSIONS:
                    break
                local, n_exp = _local_path(ras, dense, spacing, dense[j - 1], start_cell, goal_cell, ref_heading,
                                           win, margin * grid.cell, cfg.astar_deviation_weight,
                                           cfg.astar_heading_weight, cfg.astar_right_weight,
                                           _MAX_EXPANSIONS - expansions, enclosure_check=n_win > 0)
                expansions += n_exp
                if local is not None:
                    break
        if local is None:
            blocked, blockage = True, (float(dense[j, 0]), float(dense[j, 1]))
            break
        # Line 15: append the local path (the cell centres, then the goal waypoint).
        pieces.append(local)
        pieces.append(dense[k:k + 1])
        spans.append((n_rw - 1, n_rw + local.shape[0]))
        n_rw += local.shape[0] + 1
        i = k + 1
    rw = np.concatenate(pieces)
    # Line 19: Smooth the detours, each with a lead-in/out of `_SHORTCUT_LEAD` m (the reference stretches
    # between them are a Bézier, smooth already): shortcut, resample, moving average, re-check.
    lead = math.ceil(_SHORTCUT_LEAD / spacing)
    merged: list[list[int]] = []
    for lo, hi in spans:
        lo, hi = max(lo - lead, 0), min(hi + lead, n_rw - 1)
        if merged and lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    out: list[FloatArray] = []
    prev = 0
    stride = max(1, math.ceil(_SHORTCUT_STRIDE / spacing))
    local_set = {k for lo, hi in spans for k in range(lo + 1, hi)}
    corner = _corners(rw) if merged else []
    for lo, hi in merged:
        if lo > prev:
            out.append(rw[prev:lo])
        # candidates: every `stride`-th reference waypoint and the corners of the A* cell paths
        cand = [k for k in range(lo, hi + 1)
                if k in (lo, hi) or (k not in local_set and (k - lo) % stride == 0)
                or (k in local_set and corner[k])]
        part = _densify(rw[_shortcut(ras, rw, cand, _SHORTCUT_REACH)], spacing)
        out.append(_smooth(ras, part, _SMOOTH_HALF_WINDOW, _SMOOTH_PASSES))
        prev = hi + 1
    if prev < n_rw:
        out.append(rw[prev:])
    return Reroute(np.concatenate(out), blocked, blockage, dense, grid, len(spans), expansions)
