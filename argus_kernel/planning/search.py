"""A* with penalties between two cells of the occupancy grid (paper Algorithm 1 line 14; SPEC §4):
`local_path` (the per-cell costs and the heuristic of one window), `astar` (the search itself, with its
expansion budget), `enclosed` (a cheap disconnection test), and the search windows (`search_window`,
`grow_window`). See `argus_kernel.rerouting`."""

from __future__ import annotations

import heapq
import math
from typing import Final

import numpy as np

from argus_kernel.planning.arrays import FloatArray
from argus_kernel.planning.grid import OccupancyGrid
from argus_kernel.planning.raster import MAX_BATCH, Raster

__all__ = ["MAX_SEARCH_CELLS", "MOVES", "astar", "enclosed", "grow_window", "local_path", "search_window"]

_SQRT2: Final = math.sqrt(2.0)
MAX_SEARCH_CELLS: Final = 512 * 512  # largest A* search region (cells)
# 8-connected moves: direction d has angle d·45°; (dx, dy) in cells.
MOVES: Final = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))


def astar(free: list[bool], step_cost: list[float], heur: list[float], turn: list[float],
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


#: `enclosed` gives up (answers "maybe connected") once a region holds more than this many cells.
_ENCLOSURE_CELLS: Final = 400


def enclosed(free: bytes, wp: int, start: int, goal: int, limit: int) -> bool:
    """Whether the start and the goal cell (flat indices of a padded window with a blocked border, ``wp``
    cells a row, ``free`` one byte per cell) are certainly disconnected for A*'s moves (8-connected, a
    diagonal move needs both side cells free): True iff the region reachable from the start, or the one
    reachable from the goal, has at most ``limit`` cells and does not contain the other. The moves are
    symmetric (a diagonal's side cells are the same both ways), so a path start → goal reversed is one
    goal → start; the other cell is recognised before its own free flag is read (A* leaves the start
    whatever its flag). False means "possibly connected": A* decides."""
    moves = [(dy * wp + dx, dx if (dx and dy) else 0, dy * wp if (dx and dy) else 0) for dx, dy in MOVES]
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


def local_path(ras: Raster, ref: FloatArray, ref_spacing: float, start_pt: FloatArray,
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
    cells. With ``enclosure_check`` (the whole-grid search after the window failed), `enclosed` first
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
    if enclosure_check and enclosed(freegrid.tobytes(), Wp, sy * Wp + sx, gy * Wp + gx, _ENCLOSURE_CELLS):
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
        rows = max(1, MAX_BATCH // max(1, rp.shape[0] * Wp))  # bound the memory of one (P, rows, Wp) cube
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
              cell * (_SQRT2 if (dx and dy) else 1.0)) for d, (dx, dy) in enumerate(MOVES)]
    path, expanded = astar(freegrid.reshape(-1).tolist(), step_cost, heur, turn, moves, sy * Wp + sx, gy * Wp + gx,
                            budget)
    if path is None:
        return None, expanded
    bx, by = ox + (ix0 - 0.5) * cell, oy + (iy0 - 0.5) * cell  # centre of padded window cell (0, 0)
    pts = np.array([(bx + (k % Wp) * cell, by + (k // Wp) * cell) for k in path[1:-1]],
                   dtype=np.float64).reshape(-1, 2)
    return pts, expanded


def grow_window(window: tuple[int, int, int, int], full: tuple[int, int, int, int], nx: int,
          ny: int) -> tuple[int, int, int, int]:
    """The second A* window: the whole grid if it has at most `MAX_SEARCH_CELLS` cells (the default
    80 × 80 grid has 6,400), else ``window`` grown evenly on all sides up to that many cells (fine grids
    with a long perception range would otherwise need gigabytes of Python lists)."""
    if nx * ny <= MAX_SEARCH_CELLS:
        return full
    ix0, iy0, ix1, iy1 = window
    w, h = ix1 - ix0 + 1, iy1 - iy0 + 1
    grow = max(0, int((math.sqrt((w - h) ** 2 + 4 * MAX_SEARCH_CELLS) - (w + h)) / 4))  # (w+2g)(h+2g) ≤ max
    return max(ix0 - grow, 0), max(iy0 - grow, 0), min(ix1 + grow, nx - 1), min(iy1 + grow, ny - 1)


def search_window(dense: FloatArray, a: int, b: int, lateral: float, back: float,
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
