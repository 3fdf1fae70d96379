"""Leading-actor augmentation (paper §Hazard Mitigator "Leading Actor Augmentation"; SPEC §4).

Leaders of the ego along its (rerouted) path:

* the nearest vehicle ahead whose box reaches into the path corridor (the path widened by half the ego
  width on each side);
* every actor the monitor predicts to collide with the ego within the horizon (its colliders), except a
  static collider outside the corridor of the (rerouted) path: it cannot move into the path, and the
  rerouting already avoids it (without this the ego stops beside the obstacle it is bypassing); and,
  with ``clear_side_colliders`` only, except a crossing or oncoming vehicle that has already reached the
  ego's side (braking would hold the ego in its path) or, when the caller passes ``can_stop``, whose band
  the ego can no longer stop before (braking would end inside it; issue 15, docs/mitigator.md);
* every static obstacle in the corridor;
* every active stop-signal region in the corridor: a virtual static leader standing at the stop line, with
  standstill gap `stop_line_gap` so that the ego stops inside the region;
* when rerouting found no path, the blockage itself (a virtual static leader).

For each leader: the net gap along the path (path distance to the leader's projection minus the ego's
half length and the leader's half extent along the path; never below 0) and its speed along the path
(speed · cos of its heading relative to the path there). Runtime: standard library and numpy.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from argus_kernel.scene import Actor, ActorKind, EgoState, StopSignal

__all__ = ["Leader", "PathFrame", "corridor_gap_bound", "find_leaders"]

_BLOCK = 32  # segments per block of the pruned projection (`PathFrame._project_pruned`)
_PRUNE_AT = 24_000  # points × segments above which pruning pays for its fixed cost (measured: ~0.2 ms)


@dataclass(frozen=True)
class Leader:
    """One leading actor: what the IDM needs (SPEC §4) and why it leads."""

    id: int | str
    kind: str  # "vehicle" | "pedestrian" | "static" | "stop_sign" | "red_light" | "blockage"
    gap: float  # net gap along the path (m), ≥ 0
    speed: float  # leader speed along the path (m/s), ≥ 0
    reason: str  # "corridor" | "collider" | "signal" | "blockage"
    #: False for a predicted collider that crosses or comes head-on (heading ≥ 60° off the path) and is not
    #: in the corridor now: braking for it is the monitor's and the gate's business, not a longitudinal
    #: leader's (the composed-safety switch and G0 are about longitudinal leaders)
    along: bool = True
    #: True for a predicted collider moving towards the ego along the path (its velocity component along
    #: the path is negative; `speed` is then 0): an oncoming car in or drifting into the ego's path
    oncoming: bool = False


class PathFrame:
    """Arc-length coordinates along a polyline path that starts at the ego."""

    def __init__(self, points: np.ndarray) -> None:
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if pts.shape[0] < 2:
            step = np.array([[1e-3, 0.0]])
            pts = np.vstack([pts, pts + step]) if pts.shape[0] == 1 else np.array([[0.0, 0.0], [1e-3, 0.0]])
        seg = np.diff(pts, axis=0)
        length = np.hypot(seg[:, 0], seg[:, 1])
        keep = length > 1e-9
        if not keep.any():
            keep[0] = True
            seg[0] = (1e-3, 0.0)
            length[0] = 1e-3
        self.start = pts[:-1][keep]
        self.seg = seg[keep]
        self.len = length[keep]
        self.s0 = np.concatenate([[0.0], np.cumsum(self.len)[:-1]])
        self.total = float(self.s0[-1] + self.len[-1])
        self.dir = self.seg / self.len[:, None]

    def project(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s along the path, lateral distance, path heading) of points: the nearest segment (the first of
        equally near ones).

        Points beyond the path's end are projected on the extension of the last segment (s > total). With
        many points on a long path the search is pruned by blocks of `_BLOCK` segments (`_project_pruned`),
        with bit-identical results."""
        xs, ys = np.asarray(x, dtype=float).reshape(-1), np.asarray(y, dtype=float).reshape(-1)
        if self.len.shape[0] > 2 * _BLOCK and xs.shape[0] * self.len.shape[0] > _PRUNE_AT:
            return self._project_pruned(xs, ys)
        return self._project_all(xs, ys)

    def _segment_distance(self, px: np.ndarray, py: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(clamped projection uc, distance) of offsets (px, py) from the starts of segments ``k``, elementwise
        (the first segment extends backwards, the last one forwards)."""
        dx_, dy_ = self.dir[k, 0], self.dir[k, 1]
        u = px * dx_ + py * dy_
        last = self.len.shape[0] - 1
        lo = np.where(k == 0, -np.inf, 0.0)
        hi = np.where(k == last, np.inf, self.len[k])
        uc = np.clip(u, lo, hi)
        return uc, np.hypot(px - uc * dx_, py - uc * dy_)

    def _project_pruned(self, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`project` on a long path: a segment block whose bounding box is farther from a point than some
        path vertex cannot hold its nearest segment (with a margin far above rounding), so only the other
        blocks are searched, elementwise with the same arithmetic as `_project_all`."""
        n = self.len.shape[0]
        nb = -(-n // _BLOCK)
        ends = self.start + self.seg
        pad = nb * _BLOCK - n
        lo = np.minimum(self.start, ends)
        hi = np.maximum(self.start, ends)
        lo = np.vstack([lo, np.repeat(lo[-1:], pad, axis=0)]).reshape(nb, _BLOCK, 2).min(axis=1)
        hi = np.vstack([hi, np.repeat(hi[-1:], pad, axis=0)]).reshape(nb, _BLOCK, 2).max(axis=1)
        gx = np.maximum(np.maximum(lo[None, :, 0] - xs[:, None], xs[:, None] - hi[None, :, 0]), 0.0)
        gy = np.maximum(np.maximum(lo[None, :, 1] - ys[:, None], ys[:, None] - hi[None, :, 1]), 0.0)
        lower = np.hypot(gx, gy)
        lower[:, 0] = 0.0  # the first and last segments extend to infinity: their blocks are always searched
        lower[:, -1] = 0.0
        first = self.start[::_BLOCK]  # one vertex per block: an upper bound on the nearest distance
        upper = np.hypot(xs[:, None] - first[None, :, 0], ys[:, None] - first[None, :, 1]).min(axis=1)
        keep = lower <= upper[:, None] * (1.0 + 1e-9) + 1e-6
        pi, bi = np.nonzero(keep)  # row-major: points ascending, blocks ascending within a point
        p = np.repeat(pi, _BLOCK)
        k = (bi[:, None] * _BLOCK + np.arange(_BLOCK)[None, :]).reshape(-1)
        valid = k < n
        p, k = p[valid], k[valid]
        px = xs[p] - self.start[k, 0]
        py = ys[p] - self.start[k, 1]
        uc, d = self._segment_distance(px, py, k)
        starts = np.flatnonzero(np.r_[True, p[1:] != p[:-1]])
        best = np.minimum.reduceat(d, starts)
        hit = np.flatnonzero(d == best[np.searchsorted(starts, np.arange(p.shape[0]), side="right") - 1])
        _, at = np.unique(p[hit], return_index=True)
        sel = hit[at]  # the first nearest segment of every point
        kk = k[sel]
        heading = np.arctan2(self.dir[kk, 1], self.dir[kk, 0])
        return self.s0[kk] + uc[sel], d[sel], heading

    def _project_all(self, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`project` against every segment (vectorised over points × segments)."""
        x, y = xs, ys
        px = np.asarray(x, dtype=float)[:, None] - self.start[None, :, 0]
        py = np.asarray(y, dtype=float)[:, None] - self.start[None, :, 1]
        u = px * self.dir[None, :, 0] + py * self.dir[None, :, 1]
        hi = np.broadcast_to(self.len[None, :], u.shape).copy()
        hi[:, -1] = np.inf  # extend the last segment
        lo = np.zeros_like(u)
        lo[:, 0] = -np.inf  # and the first one backwards (points behind the ego)
        uc = np.clip(u, lo, hi)
        dx = px - uc * self.dir[None, :, 0]
        dy = py - uc * self.dir[None, :, 1]
        d = np.hypot(dx, dy)
        k = np.argmin(d, axis=1)
        rows = np.arange(len(k))
        heading = np.arctan2(self.dir[k, 1], self.dir[k, 0])
        return self.s0[k] + uc[rows, k], d[rows, k], heading


_KIND_NAME: dict[ActorKind | str, str] = {ActorKind.VEHICLE: "vehicle", ActorKind.PEDESTRIAN: "pedestrian",
                                          ActorKind.STATIC: "static"}


def _extent_along(length: float, width: float, rel: float) -> float:
    """Half extent of a box along a direction at relative angle `rel` to its heading."""
    return 0.5 * (abs(math.cos(rel)) * length + abs(math.sin(rel)) * width)


def _at_side(actor: Actor, rel: float, near_edge: float, half_l: float,
             can_stop: Callable[[float], bool] | None = None) -> bool:
    """A vehicle crossing the path or coming head-on (heading at least 60° off the path) whose near edge
    along the path (``near_edge``, from the ego's centre) is already behind the ego's front bumper: the ego
    occupies the band the actor will sweep, and stopping keeps it there; only driving on clears it.
    With ``can_stop`` (net gap → whether the ego can still stop before it, the envelope's Φ_safe with the
    actor standing there), also a crossing one (heading within 30° of square to the path; not head-on, whose
    band comes to the ego whether it stops or not) whose band the ego can no longer stop before: braking
    would end in it."""
    if actor.kind is not ActorKind.VEHICLE or math.cos(rel) > 0.5:
        return False
    if near_edge < half_l:
        return True
    return can_stop is not None and abs(math.cos(rel)) <= 0.5 and not can_stop(near_edge - half_l)


def find_leaders(ego: EgoState, path: np.ndarray, actors: tuple[Actor, ...], colliders: tuple[int | str, ...],
                 signals: tuple[StopSignal, ...], active_signal_ids: tuple[int | str, ...],
                 blockage: tuple[float, float] | None, *, stop_region_size: float,
                 clear_side_colliders: bool = False, cache: dict[str, Any] | None = None,
                 can_stop: Callable[[float], bool] | None = None) -> list[Leader]:
    """The leaders of SPEC §4 for the ego following `path` (see module docstring). With
    ``clear_side_colliders`` (`KernelConfig.mitigator_clear_side_colliders`), a colliding vehicle that
    crosses or comes head-on and has already reached the ego's side, or (with ``can_stop``) whose band the
    ego can no longer stop before, is not a leader (`_at_side`).
    ``cache``: a dict the caller keeps for calls with the same ego, path and actors (only ``colliders``
    differ): the path frame and the actors' projections are computed once."""
    cache = {} if cache is None else cache
    frame = cache.get("frame")
    if frame is None:
        frame = cache["frame"] = PathFrame(path)
    half_w = 0.5 * ego.width
    half_l = 0.5 * ego.length
    leaders: list[Leader] = []
    collider_set = set(colliders)
    if actors:
        if "actors" not in cache:
            xs = np.array([a.x for a in actors])
            ys = np.array([a.y for a in actors])
            s, lat, ph = frame.project(xs, ys)
            # an actor farther from the path than half the ego width plus its half extent across the path
            # (`_extent_along` at rel + π/2, here vectorised with a 1e-9 allowance for rounding, so the
            # screen only drops actors the exact test below would put outside the corridor) leads nothing,
            # unless it is a collider
            lengths = np.array([a.length for a in actors])
            widths = np.array([a.width for a in actors])
            rel_np = np.array([a.heading for a in actors]) - ph
            across_np = 0.5 * (np.abs(np.sin(rel_np)) * lengths + np.abs(np.cos(rel_np)) * widths)
            maybe = (lat <= (across_np + half_w) * (1.0 + 1e-9) + 1e-9).tolist()
            cache["actors"] = (maybe, s.tolist(), lat.tolist(), ph.tolist())
        maybe, s_l, lat_l, ph_l = cache["actors"]
        nearest_vehicle: Leader | None = None
        for j, a in enumerate(actors):
            if not maybe[j] and a.id not in collider_set:
                continue
            sj, latj = s_l[j], lat_l[j]
            rel = a.heading - ph_l[j]
            along = _extent_along(a.length, a.width, rel)
            across = _extent_along(a.length, a.width, rel + math.pi / 2)
            in_corridor = latj <= half_w + across and sj + along > 0.0
            gap = max(0.0, sj - half_l - along)
            speed = max(0.0, a.speed * math.cos(rel)) if a.kind is not ActorKind.STATIC else 0.0
            kind = _KIND_NAME.get(a.kind, "vehicle")
            if a.id in collider_set and clear_side_colliders and _at_side(a, rel, sj - along, half_l, can_stop):
                continue
            if a.id in collider_set and not (kind == "static" and not in_corridor):
                if sj + along <= 0.0:  # behind the ego along the path: use the direct distance
                    gap = max(0.0, math.hypot(a.x - ego.x, a.y - ego.y) - half_l - max(a.length, a.width) / 2)
                leaders.append(Leader(a.id, kind, gap, speed, "collider",
                                      kind == "static" or in_corridor or math.cos(rel) > 0.5,
                                      a.kind is not ActorKind.STATIC and a.speed * math.cos(rel) < 0.0))
            elif in_corridor and kind == "static":
                leaders.append(Leader(a.id, kind, gap, 0.0, "corridor"))
            elif in_corridor and (nearest_vehicle is None or gap < nearest_vehicle.gap):
                nearest_vehicle = Leader(a.id, kind, gap, speed, "corridor")
        if nearest_vehicle is not None:
            leaders.append(nearest_vehicle)
    active = set(active_signal_ids)
    sigs = [g for g in signals if g.id in active]
    if sigs:
        s, lat, _ = frame.project(np.array([g.x for g in sigs]), np.array([g.y for g in sigs]))
        for j, g in enumerate(sigs):
            if float(lat[j]) <= 0.5 * stop_region_size + half_w and float(s[j]) > 0.0:
                kind = "stop_sign" if g.kind.name == "STOP_SIGN" else "red_light"  # type: ignore[union-attr]
                leaders.append(Leader(g.id, kind, max(0.0, float(s[j]) - half_l), 0.0, "signal"))
    if blockage is not None:
        s, _, _ = frame.project(np.array([blockage[0]]), np.array([blockage[1]]))
        leaders.append(Leader("blockage", "blockage", max(0.0, float(s[0]) - half_l), 0.0, "blockage"))
    return leaders


def corridor_gap_bound(ego: EgoState, path: list[list[float]], actors: list[list[float]]) -> float:
    """A lower bound on the net gap of every leader `find_leaders` can find along ``path`` other than a
    predicted collider or a stop line (a corridor vehicle or a static obstacle); ``actors``: rows (x, y,
    heading, speed, length, width). +inf without actors. A screen that needs no projection
    (docs/kernel.md "composed safety"); standard library only, as it runs every frame on few points.

    Per actor the larger of two bounds: (1) the arc length to its projection is at least its distance from
    the ego minus its distance from the path, which a corridor leader keeps within half the ego width plus
    its half diagonal; (2) an actor outside the path's bounding box (in the ego's frame, with a stub behind
    the first point, where `find_leaders` still counts an actor as ahead), widened by half the ego width
    plus an upper bound of its extent across the path (Lipschitz in the angle between its heading and the
    path's headings), is farther from the path than the corridor allows, unless it projects beyond the
    path's end, at an arc length ≥ the path's length. Rounding: every bound is loosened by 1e-9 (relative
    and absolute), so the screen errs towards the full search."""
    half_l, half_w = 0.5 * ego.length, 0.5 * ego.width
    ex, ey = ego.x, ego.y
    c, s = math.cos(ego.heading), math.sin(ego.heading)
    local = [((x - ex) * c + (y - ey) * s, -(x - ex) * s + (y - ey) * c) for x, y in path]
    headings: list[float] = []
    total = 0.0
    first: tuple[float, float] | None = None
    for (x0, y0), (x1, y1) in itertools.pairwise(local):
        d = math.hypot(x1 - x0, y1 - y0)
        if d > 1e-9:
            total += d
            headings.append(math.atan2(y1 - y0, x1 - x0))
            if first is None:
                first = ((x1 - x0) / d, (y1 - y0) / d)
    box: tuple[float, float, float, float] | None = None
    h_mid = spread = 0.0
    if first is not None:
        h_lo = h_hi = headings[0]
        prev = headings[0]
        for h in headings[1:]:  # unwrap, so the spread is the angle actually swept
            h = prev + math.remainder(h - prev, 2.0 * math.pi)
            prev = h
            h_lo, h_hi = min(h_lo, h), max(h_hi, h)
        h_mid, spread = 0.5 * (h_lo + h_hi), 0.5 * (h_hi - h_lo)
        stub = max(0.5 * math.hypot(row[4], row[5]) for row in actors) if actors else 0.0
        xs = [p[0] for p in local] + [local[0][0] - stub * first[0]]
        ys = [p[1] for p in local] + [local[0][1] - stub * first[1]]
        box = (min(xs), max(xs), min(ys), max(ys))
    least = math.inf
    for x, y, heading, _speed, length, width in actors:
        half_diag = 0.5 * math.hypot(length, width)
        dx, dy = x - ex, y - ey
        bound = math.hypot(dx, dy) - (half_diag * (1.0 + 1e-9) + half_w + 1e-9) - half_l - half_diag
        if box is not None and bound < least:
            rel = heading - ego.heading - h_mid
            across = min(half_diag, 0.5 * (abs(math.sin(rel)) * length + abs(math.cos(rel)) * width)
                         + half_diag * spread)
            widen = (half_w + across) * (1.0 + 1e-9) + 1e-9
            ax, ay = dx * c + dy * s, -dx * s + dy * c
            if ax < box[0] - widen or ax > box[1] + widen or ay < box[2] - widen or ay > box[3] + widen:
                bound = max(bound, total * (1.0 - 1e-9) - half_l - half_diag)
        least = min(least, bound)
    return max(least - 1e-9, 0.0) if least != math.inf else math.inf
