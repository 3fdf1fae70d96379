"""Physical plausibility, stated once (docs/specification.md §6 revision 2 "declared ranges").

Every numeric field of a `Frame` has a valid range here; a finite value outside it is an input error, like a
non-finite one (`scene.Frame.problems`). The ranges also bound the kernel's work per frame (counts of
actors, signals, waypoints, boundary vertices; the nav point's distance), so no input can make one step
arbitrarily long. ``max_speed`` is `KernelConfig.max_speed` (speeds of the ego, of actors, desired speeds
and the speed limit). docs/kernel.md lists the same table.

Standard library and numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from argus_kernel.columns import ActorColumn as Col

__all__ = ["LIMITS", "Limits", "count_errors", "range_errors"]


@dataclass(frozen=True)
class Limits:
    """The declared ranges (units: m, m/s, counts)."""

    coordinate: float = 1e6  # |x|, |y| of every position (1,000 km)
    size_max: float = 50.0  # length and width of the ego and of every actor (a 50 m articulated truck at most)
    nav_distance: float = 5_000.0  # the nav point's distance from the ego
    waypoints: int = 1_000  # waypoints of the ADS trajectory
    path_length: float = 5_000.0  # arc length of the ADS trajectory
    actors: int = 256
    stop_signals: int = 64
    boundaries: int = 64  # road boundary polylines
    boundary_vertices: int = 20_000  # vertices over all boundaries


LIMITS = Limits()


def count_errors(frame: object, lim: Limits = LIMITS) -> list[str]:
    """The declared counts a frame exceeds (waypoints, actors, stop signals, boundaries, boundary vertices),
    read from lengths and shapes alone: O(1) in the size of the input, plus one shape per boundary when
    their number is in range (docs/specification.md §6 "bounded work"). A frame that exceeds a count is
    rejected on its counts; nothing reads its contents. [] when every count is in range or a count cannot be
    read (the full check then reports the frame)."""
    try:
        ads, scene = getattr(frame, "ads", None), getattr(frame, "scene", None)
        out: list[str] = []
        wps = getattr(ads, "waypoints", None)
        if isinstance(wps, np.ndarray) and wps.ndim >= 1 and wps.shape[0] > lim.waypoints:
            out.append(f"frame.ads.waypoints: at most {lim.waypoints} waypoints, got {wps.shape[0]}")
        speed = getattr(ads, "speed", None)
        if isinstance(speed, np.ndarray) and speed.size > lim.waypoints:
            out.append(f"frame.ads.speed: at most {lim.waypoints} speeds, got {speed.size}")
        for name, limit, what in (("actors", lim.actors, "actors"), ("stop_signals", lim.stop_signals, "")):
            items = getattr(scene, name, None)
            if isinstance(items, tuple) and len(items) > limit:
                out.append(f"frame.scene.{name}: at most {limit}{' ' + what if what else ''}, got {len(items)}")
        bounds = getattr(scene, "road_boundaries", None)
        if isinstance(bounds, tuple):
            if len(bounds) > lim.boundaries:
                out.append(f"frame.scene.road_boundaries: at most {lim.boundaries} polylines, got {len(bounds)}")
            else:
                vertices = sum(int(b.shape[0]) for b in bounds if isinstance(b, np.ndarray) and b.ndim >= 1)
                if vertices > lim.boundary_vertices:
                    out.append(f"frame.scene.road_boundaries: at most {lim.boundary_vertices} vertices, "
                               f"got {vertices}")
        return out
    except Exception:  # fail-safe: a hostile object; `Frame.problems` names it
        return []


def range_errors(ego: object, waypoints: np.ndarray, speeds: np.ndarray, table: np.ndarray | None,
                 n_actors: int, n_signals: int, boundaries: tuple[np.ndarray, ...], nav: object,
                 speed_limit: float, max_speed: float, lim: Limits = LIMITS) -> list[str]:
    """The declared-range violations of one frame's finite values (non-finite ones are reported by
    `Frame.problems`). ``table``: the actors' (x, y, heading, speed, length, width) or None."""
    out: list[str] = []

    def fin(v: object) -> float:
        return v if isinstance(v, float) and math.isfinite(v) else math.nan

    ex, ey, ev = fin(getattr(ego, "x", None)), fin(getattr(ego, "y", None)), fin(getattr(ego, "speed", None))
    if max(abs(ex), abs(ey)) > lim.coordinate:
        out.append(f"frame.ego: coordinates beyond {lim.coordinate:g} m are absurd, got ({ex!r}, {ey!r})")
    if ev > max_speed:
        out.append(f"frame.ego.speed: above v_max = {max_speed:g} m/s, got {ev!r}")
    for name in ("length", "width"):
        v = fin(getattr(ego, name, None))
        if v > lim.size_max:
            out.append(f"frame.ego.{name}: above {lim.size_max:g} m, got {v!r}")
    if fin(speed_limit) > max_speed:
        out.append(f"frame.scene.speed_limit: above v_max = {max_speed:g} m/s, got {speed_limit!r}")
    if n_actors > lim.actors:
        out.append(f"frame.scene.actors: at most {lim.actors} actors, got {n_actors}")
    if n_signals > lim.stop_signals:
        out.append(f"frame.scene.stop_signals: at most {lim.stop_signals}, got {n_signals}")
    if table is not None and table.shape[0]:
        with np.errstate(invalid="ignore"):
            top = np.abs(table).max(axis=0)  # one pass; NaN columns fall through to the exact checks
        if (top[Col.X] <= lim.coordinate and top[Col.Y] <= lim.coordinate and top[Col.SPEED] <= max_speed
                and top[Col.LENGTH] <= lim.size_max and top[Col.WIDTH] <= lim.size_max):
            bad_xy = bad_v = bad_size = np.zeros(0, dtype=np.intp)
        else:
            with np.errstate(invalid="ignore"):
                bad_xy = np.flatnonzero(np.nanmax(np.abs(table[:, Col.X:Col.Y + 1]), axis=1, initial=0.0)
                                        > lim.coordinate)
                bad_v = np.flatnonzero(table[:, Col.SPEED] > max_speed)
                bad_size = np.flatnonzero(np.nanmax(table[:, Col.LENGTH:Col.WIDTH + 1], axis=1, initial=0.0)
                                          > lim.size_max)
        for j in bad_xy.tolist()[:8]:
            out.append(f"frame.scene.actors[{j}]: coordinates beyond {lim.coordinate:g} m are absurd")
        for j in bad_v.tolist()[:8]:
            out.append(f"frame.scene.actors[{j}].speed: above v_max = {max_speed:g} m/s, "
                       f"got {float(table[j, Col.SPEED])!r}")
        for j in bad_size.tolist()[:8]:
            out.append(f"frame.scene.actors[{j}]: length or width above {lim.size_max:g} m")
    k = waypoints.shape[0] if waypoints.ndim == 2 else 0
    if k > lim.waypoints:
        out.append(f"frame.ads.waypoints: at most {lim.waypoints} waypoints, got {k}")
    elif k and np.isfinite(waypoints).all():
        lo, hi = waypoints.min(axis=0), waypoints.max(axis=0)
        span = math.hypot(float(hi[0] - lo[0]), float(hi[1] - lo[1]))
        near = math.isfinite(ex) and math.isfinite(ey) and \
            math.hypot(ex - float(waypoints[0, 0]), ey - float(waypoints[0, 1])) <= span
        if max(abs(float(lo.min())), abs(float(hi.max()))) > lim.coordinate:
            out.append(f"frame.ads.waypoints: coordinates beyond {lim.coordinate:g} m are absurd")
        elif near and (k + 1) * span <= lim.path_length:
            pass  # every segment is at most the bounding box's diagonal: the path is short enough
        else:
            start = [ex if math.isfinite(ex) else waypoints[0, 0], ey if math.isfinite(ey) else waypoints[0, 1]]
            pts = np.vstack([start, waypoints])
            length = float(np.hypot(*np.diff(pts, axis=0).T).sum())
            if length > lim.path_length:
                out.append(f"frame.ads.waypoints: path length above {lim.path_length:g} m, got {length:.1f} m")
    if speeds.size and np.isfinite(speeds).all() and float(speeds.max()) > max_speed:
        out.append(f"frame.ads.speed: above v_max = {max_speed:g} m/s, got {float(speeds.max())!r}")
    if len(boundaries) > lim.boundaries:
        out.append(f"frame.scene.road_boundaries: at most {lim.boundaries} polylines, got {len(boundaries)}")
    vertices = sum(int(b.shape[0]) for b in boundaries if isinstance(b, np.ndarray) and b.ndim == 2)
    if vertices > lim.boundary_vertices:
        out.append(f"frame.scene.road_boundaries: at most {lim.boundary_vertices} vertices, got {vertices}")
    for j, b in enumerate(boundaries):
        if isinstance(b, np.ndarray) and b.size and np.isfinite(b).all() and float(np.abs(b).max()) > lim.coordinate:
            out.append(f"frame.scene.road_boundaries[{j}]: coordinates beyond {lim.coordinate:g} m are absurd")
    nx, ny = fin(getattr(nav, "x", None)), fin(getattr(nav, "y", None))
    if math.isfinite(nx) and math.isfinite(ny) and math.isfinite(ex) and math.isfinite(ey) \
            and math.hypot(nx - ex, ny - ey) > lim.nav_distance:
        out.append(f"frame.nav_point: farther than {lim.nav_distance:g} m from the ego, got "
                   f"{math.hypot(nx - ex, ny - ey):.1f} m")
    return out
