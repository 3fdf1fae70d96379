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

import math
from bisect import bisect_left, bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from argus_kernel.config import KernelConfig
from argus_kernel.planning.arrays import FloatArray
from argus_kernel.planning.grid import OccupancyGrid, occupancy_grid
from argus_kernel.planning.raster import Raster, segments_clear
from argus_kernel.planning.reference import Bezier, bezier_reference, sample_dense
from argus_kernel.planning.search import grow_window, local_path, search_window
from argus_kernel.planning.smoothing import (
    SMOOTH_HALF_WINDOW,
    SMOOTH_PASSES,
    corners,
    densify,
    shortcut,
    smooth,
    smooth_checked,
)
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

#: A* expansions per `reroute` call, over all its searches (bounded work per frame, SPEC §6): a blockage
#: that needs more counts as not bypassable, so the ego stops before it (the safe fallback of SPEC §4).
_MAX_EXPANSIONS: Final = 2000
_BACK_CELLS: Final = 2  # the first A* window reaches this many cells behind the start / beyond the goal
_SHORTCUT_LEAD: Final = 10.0  # shortcutting of a detour starts/ends this far (m of waypoints) before/after it
_SHORTCUT_REACH: Final = 20.0  # longest shortcut segment (m)
_SHORTCUT_STRIDE: Final = 5.0  # shortcut candidates on the reference: one waypoint per this many metres

_DEFAULT_CONFIG: Final = KernelConfig()  # immutable; built once (its validation costs ~40 µs a call)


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
      dropped), A* between their cells with penalties (line 14; `local_path`; first in `search_window`,
      then on the whole grid), the cell centres of the path and the goal appended (line 15), and the walk
      resumes after the goal.
    * No goal or no A* path: RW is kept up to the blockage, ``blocked`` is set and ``blockage`` is the first
      blocked dense waypoint of that blockage (SPEC §4: the obstacle then acts as a leader and the ego
      stops before it); the waypoints end exactly at the dense waypoint before it.
    * Line 19: each detour with `_SHORTCUT_LEAD` m of waypoints before and after it is shortcut
      (`shortcut`: candidates are the reference waypoints every `_SHORTCUT_STRIDE` m and the corners of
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
    ras = Raster(grid, ego_cell)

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
            window = search_window(dense, j - 1, k, margin * grid.cell, _BACK_CELLS * grid.cell, grid)
            wins = (window,) if window == full else (window, grow_window(window, full, nx, ny))
            for n_win, win in enumerate(wins):
                if expansions >= _MAX_EXPANSIONS:
                    break
                local, n_exp = local_path(ras, dense, spacing, dense[j - 1], start_cell, goal_cell, ref_heading,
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
    corner = corners(rw) if merged else []
    for lo, hi in merged:
        if lo > prev:
            out.append(rw[prev:lo])
        # candidates: every `stride`-th reference waypoint and the corners of the A* cell paths
        cand = [k for k in range(lo, hi + 1)
                if k in (lo, hi) or (k not in local_set and (k - lo) % stride == 0)
                or (k in local_set and corner[k])]
        part = densify(rw[shortcut(ras, rw, cand, _SHORTCUT_REACH)], spacing)
        out.append(smooth_checked(ras, part, SMOOTH_HALF_WINDOW, SMOOTH_PASSES))
        prev = hi + 1
    if prev < n_rw:
        out.append(rw[prev:])
    return Reroute(np.concatenate(out), blocked, blockage, dense, grid, len(spans), expansions)
