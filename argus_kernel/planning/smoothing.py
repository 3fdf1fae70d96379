"""Smooth (paper Algorithm 1 line 19; SPEC §4): greedy line-of-sight shortcutting of a detour (`shortcut`),
resampling (`densify`), moving averages with the re-check against the grid (`smooth`, `smooth_checked`).
See `argus_kernel.rerouting`."""

from __future__ import annotations

from typing import Final

import numpy as np
import numpy.typing as npt

from argus_kernel.planning.arrays import FloatArray
from argus_kernel.planning.grid import OccupancyGrid
from argus_kernel.planning.raster import Raster

__all__ = ["SMOOTH_HALF_WINDOW", "SMOOTH_PASSES", "corners", "densify", "shortcut", "smooth", "smooth_checked"]

SMOOTH_HALF_WINDOW: Final = 3  # moving average over 2·3 + 1 = 7 waypoints ...
SMOOTH_PASSES: Final = 3  # ... applied three times (endpoints fixed)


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


def smooth_checked(ras: Raster, waypoints: FloatArray, half_window: int, passes: int) -> FloatArray:
    """`smooth` on a `Raster` the caller has built already (the driver reuses one per frame)."""
    if waypoints.shape[0] < 3 or passes <= 0 or half_window <= 0:
        return waypoints.copy()
    kernel = _KERNEL if (half_window, passes) == (SMOOTH_HALF_WINDOW, SMOOTH_PASSES) else \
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
           half_window: int = SMOOTH_HALF_WINDOW, passes: int = SMOOTH_PASSES) -> FloatArray:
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
    return smooth_checked(Raster(grid, allow), w, half_window, passes)


_KERNEL: Final = _smoothing_kernel(SMOOTH_HALF_WINDOW, SMOOTH_PASSES)


def densify(poly: FloatArray, spacing: float) -> FloatArray:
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


def shortcut(ras: Raster, P: FloatArray, cand: list[int], reach: float) -> list[int]:
    """Greedy line-of-sight shortcutting (part of Smooth, Algorithm 1 line 19) through the candidate
    indices ``cand`` (increasing) of the clear path P: from P[cand[0]], jump to the farthest candidate
    P[j] within ``reach`` whose straight segment is visible (`Raster.visible_pairs`), else to the next candidate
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


def corners(P: FloatArray) -> list[bool]:
    """Whether the path turns at each point of P (the directions to and from it differ: a non-zero cross
    product of the two steps); False at both ends."""
    out = [False] * P.shape[0]
    if P.shape[0] >= 3:
        d = np.diff(P, axis=0)
        cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
        out[1:-1] = (cross != 0.0).tolist()
    return out
