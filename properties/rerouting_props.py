"""Hypothesis properties of the waypoint rerouting (paper Algorithm 1 "Waypoint Rerouting"; SPEC §4).

Layouts: a straight two-lane road (ego lane centred on the local x axis, boundaries at random offsets,
as two-point or sampled polylines), 0–5 random static boxes, a random nav point ahead, the whole scene
rotated and translated at random (so nothing relies on axis-aligned or small coordinates).
`dead_end_layouts` add a wall across the full road width between the ego and the nav point.

Properties (each checked independently of the rerouting code's own grid tests where possible):

* `test_reroute_waypoints_on_traversable_cells`: every waypoint lies on a traversable cell of the returned
  grid, outside the grid, or in the ego's own cell; and every waypoint and every point of every segment
  (sampled every 5 cm) outside the ego's cell keeps more than the inflation from every obstacle box and
  every boundary segment (plain point-to-box / point-to-segment distances).
* `test_reroute_starts_at_the_ego`: ``waypoints[0]`` is the ego position, bit for bit; an unblocked result
  ends at the nav point.
* `test_reroute_no_path_stops_before_blockage`: on dead-end layouts the result is blocked, ``blockage`` is a
  reference point reference[j], the waypoints end exactly at reference[j − 1], and no waypoint passes
  the wall (all stay on the ego's side of it; their clearance is checked as above).

Import in your own suite: `from properties.rerouting_props import road_layouts, dead_end_layouts, run_layout`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from argus_kernel.config import KernelConfig
from argus_kernel.rerouting import Reroute, reroute
from argus_kernel.scene import Actor, ActorKind, EgoState, NavPoint, Scene

__all__ = [
    "Layout",
    "dead_end_layouts",
    "obstacle_clearance",
    "road_layouts",
    "run_layout",
    "test_reroute_no_path_stops_before_blockage",
    "test_reroute_starts_at_the_ego",
    "test_reroute_waypoints_on_traversable_cells",
]


CONFIG = KernelConfig.paper()  # SPEC §4's grid (1 m cells, half-ego-length inflation), as the properties state it


@dataclass(frozen=True)
class Layout:
    """A scene in world coordinates plus what the checks need: the static boxes (N, 5), the boundary
    polylines and, for a dead end, the index of the wall in ``boxes``."""

    ego: EgoState
    nav: NavPoint
    scene: Scene
    boxes: np.ndarray
    boundaries: tuple[np.ndarray, ...]
    wall: int | None


def _transform(points: np.ndarray, phi: float, tx: float, ty: float) -> np.ndarray:
    c, s = math.cos(phi), math.sin(phi)
    out = np.empty_like(points)
    out[..., 0] = c * points[..., 0] - s * points[..., 1] + tx
    out[..., 1] = s * points[..., 0] + c * points[..., 1] + ty
    return out


@st.composite
def _road(draw: st.DrawFn) -> dict[str, float]:
    return {
        "right": draw(st.floats(3.5, 6.5)),  # boundary offsets from the ego lane centre line
        "left": draw(st.floats(6.0, 10.0)),
        "step": draw(st.sampled_from([0.0, 1.7, 2.0, 5.0])),  # polyline sampling (0: two points)
        "phi": draw(st.floats(-math.pi, math.pi)),
        "tx": draw(st.floats(-1000.0, 1000.0)),
        "ty": draw(st.floats(-1000.0, 1000.0)),
        "ego_heading": draw(st.floats(-0.3, 0.3)),
        "ego_y": draw(st.floats(-0.8, 0.8)),
        "ego_length": draw(st.floats(3.5, 6.0)),
    }


def _boundary_lines(road: dict[str, float]) -> list[np.ndarray]:
    step = road["step"]
    xs = np.array([-70.0, 70.0]) if step == 0.0 else np.arange(-70.0, 70.0 + 1e-9, step)
    return [np.column_stack([xs, np.full_like(xs, -road["right"])]),
            np.column_stack([xs, np.full_like(xs, road["left"])])]


@st.composite
def _box(draw: st.DrawFn, road: dict[str, float]) -> tuple[float, float, float, float, float]:
    return (draw(st.floats(3.0, 36.0)), draw(st.floats(-road["right"], road["left"])),
            draw(st.floats(-math.pi, math.pi)), draw(st.floats(0.3, 6.0)), draw(st.floats(0.3, 3.0)))


def _build(road: dict[str, float], local_boxes: list[tuple[float, float, float, float, float]],
           nav_local: tuple[float, float, float], wall: int | None) -> Layout:
    phi, tx, ty = road["phi"], road["tx"], road["ty"]
    lines = tuple(_transform(b, phi, tx, ty) for b in _boundary_lines(road))
    boxes = np.array(local_boxes, dtype=np.float64).reshape(-1, 5)
    if boxes.shape[0]:
        boxes[:, :2] = _transform(boxes[:, :2], phi, tx, ty)
        boxes[:, 2] += phi
    ex, ey = _transform(np.array([0.0, road["ego_y"]]), phi, tx, ty)
    ego = EgoState(float(ex), float(ey), road["ego_heading"] + phi, 8.0, road["ego_length"], 2.1)
    nx, ny = _transform(np.array(nav_local[:2]), phi, tx, ty)
    nav = NavPoint(float(nx), float(ny), nav_local[2] + phi)
    actors = [Actor(i, ActorKind.STATIC, float(b[0]), float(b[1]), float(b[2]), 0.0, float(b[3]), float(b[4]))
              for i, b in enumerate(boxes)]
    actors.append(Actor("moving", ActorKind.VEHICLE, ex + 3.0, ey, phi, 5.0, 4.9, 2.1))  # ignored: not static
    scene = Scene(actors, (), lines)
    return Layout(ego, nav, scene, boxes, lines, wall)


@st.composite
def road_layouts(draw: st.DrawFn) -> Layout:
    """Random obstacle layouts on a straight road (module docstring)."""
    road = draw(_road())
    boxes = draw(st.lists(_box(road), max_size=5))
    nav = (draw(st.floats(8.0, 37.0)), draw(st.sampled_from([0.0, 3.5])) + draw(st.floats(-0.5, 0.5)),
           draw(st.floats(-0.3, 0.3)))
    return _build(road, boxes, nav, None)


@st.composite
def dead_end_layouts(draw: st.DrawFn) -> Layout:
    """A wall across the whole road (boundary to boundary and beyond) between the ego and the nav point,
    plus up to two random boxes."""
    road = draw(_road())
    r = 0.5 * road["ego_length"]
    x_wall = draw(st.floats(r + 6.0, 28.0))
    thick = draw(st.floats(0.3, 2.0))
    tilt = draw(st.floats(-0.2, 0.2))
    span = road["left"] + road["right"]
    length = span / math.cos(tilt) + 2.0 * r + 4.0
    wall = (x_wall, 0.5 * (road["left"] - road["right"]), math.pi / 2 + tilt, length, thick)
    extra = draw(st.lists(_box(road), max_size=2))
    nav = (x_wall + draw(st.floats(r + 3.0, 9.0)), draw(st.floats(-0.5, 4.0)), draw(st.floats(-0.3, 0.3)))
    return _build(road, [wall, *extra], nav, 0)


def run_layout(layout: Layout) -> Reroute:
    """`reroute` on the layout's ego, nav point and scene with the suite's configuration."""
    return reroute(layout.ego, layout.nav, layout.scene, CONFIG)


def _box_distance(p: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Distances (P, N) from points (P, 2) to oriented boxes (N, 5)."""
    if boxes.shape[0] == 0:
        return np.full((p.shape[0], 0), np.inf)
    d = p[:, None, :] - boxes[None, :, :2]
    c, s = np.cos(boxes[:, 2]), np.sin(boxes[:, 2])
    u = np.abs(d[..., 0] * c + d[..., 1] * s) - 0.5 * boxes[:, 3]
    v = np.abs(-d[..., 0] * s + d[..., 1] * c) - 0.5 * boxes[:, 4]
    out: np.ndarray = np.hypot(np.maximum(u, 0.0), np.maximum(v, 0.0))
    return out


def _segment_distance(p: np.ndarray, lines: tuple[np.ndarray, ...]) -> np.ndarray:
    """Distances (P,) from points to the nearest segment of any polyline."""
    best = np.full(p.shape[0], np.inf)
    for line in lines:
        a, b = line[:-1], line[1:]
        ab = b - a
        t = np.clip(((p[:, None, :] - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
        q = a + t[..., None] * ab
        best = np.minimum(best, np.hypot(*(p[:, None, :] - q).transpose(2, 0, 1)).min(axis=1))
    return best


def obstacle_clearance(layout: Layout, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distance to the nearest obstacle box, distance to the nearest boundary segment) per point."""
    d_box = _box_distance(points, layout.boxes)
    return (d_box.min(axis=1) if d_box.shape[1] else np.full(points.shape[0], np.inf),
            _segment_distance(points, layout.boundaries))


def _outside_ego_cell(result: Reroute, layout: Layout, points: np.ndarray) -> np.ndarray:
    grid = result.grid
    ix, iy, _ = grid.index(points)
    ex, ey, _ = grid.index(np.array([layout.ego.x, layout.ego.y]))
    out: np.ndarray = (ix != ex) | (iy != ey)
    return out


def check_on_traversable(layout: Layout, result: Reroute) -> None:
    """The assertions of `test_reroute_waypoints_on_traversable_cells`."""
    wp = result.waypoints
    grid = result.grid
    assert wp.ndim == 2 and wp.shape[1] == 2 and wp.shape[0] >= 1
    assert np.isfinite(wp).all()
    away = _outside_ego_cell(result, layout, wp)
    assert (grid.free(wp) | ~away).all(), "a waypoint lies on a non-traversable cell"
    r = 0.5 * layout.ego.length
    # points of every segment every 5 cm (the segment ends included)
    if wp.shape[0] >= 2:
        seg = np.diff(wp, axis=0)
        n = np.maximum(1, np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / 0.05)).astype(int)
        idx = np.repeat(np.arange(seg.shape[0]), n + 1)
        t = np.concatenate([np.linspace(0.0, 1.0, k + 1) for k in n])
        samples = wp[:-1][idx] + seg[idx] * t[:, None]
    else:
        samples = wp
    keep = _outside_ego_cell(result, layout, samples)
    _, _, inside = grid.index(samples)
    samples = samples[keep & inside]
    assert grid.free(samples).all(), "a segment crosses a non-traversable cell"
    d_box, d_line = obstacle_clearance(layout, samples)
    assert (d_box > r - 1e-9).all(), f"path within {d_box.min():.3f} m < {r:.3f} m of an obstacle"
    assert (d_line > r - 1e-9).all(), f"path within {d_line.min():.3f} m < {r:.3f} m of a road boundary"


@given(layout=road_layouts())
def test_reroute_waypoints_on_traversable_cells(layout: Layout) -> None:
    """Every rerouted waypoint lies on a traversable cell of the occupancy grid (SPEC §4)."""
    check_on_traversable(layout, run_layout(layout))


@given(layout=road_layouts())
def test_reroute_starts_at_the_ego(layout: Layout) -> None:
    """The reroute starts at the ego and ends at the nav point, or stops just before the blockage."""
    result = run_layout(layout)
    assert result.waypoints[0, 0] == layout.ego.x and result.waypoints[0, 1] == layout.ego.y
    assert result.reference[0, 0] == layout.ego.x and result.reference[0, 1] == layout.ego.y
    if not result.blocked:
        assert result.blockage is None
        assert result.waypoints[-1, 0] == layout.nav.x and result.waypoints[-1, 1] == layout.nav.y
    else:
        _check_stops_before(result)


def _check_stops_before(result: Reroute) -> None:
    assert result.blockage is not None
    ref = result.reference
    hits = np.flatnonzero((ref[:, 0] == result.blockage[0]) & (ref[:, 1] == result.blockage[1]))
    assert hits.shape[0] >= 1 and hits[0] >= 1, "blockage is not a reference point after the ego"
    j = int(hits[0])
    assert (result.waypoints[-1] == ref[j - 1]).all(), "the waypoints do not end just before the blockage"


@given(layout=dead_end_layouts())
def test_reroute_no_path_stops_before_blockage(layout: Layout) -> None:
    """A wall across the whole road blocks the route, and the waypoints end just before the blockage."""
    result = run_layout(layout)
    assert result.blocked, "a wall across the whole road must block the route"
    _check_stops_before(result)
    check_on_traversable(layout, result)
    assert layout.wall is not None
    x, y, h = layout.boxes[layout.wall, :3]
    across = -math.sin(h), math.cos(h)  # the wall's thickness axis
    side = (result.waypoints - (x, y)) @ np.array(across)
    ego_side = math.copysign(1.0, (layout.ego.x - x) * across[0] + (layout.ego.y - y) * across[1])
    assert (side * ego_side > 0.0).all(), "a waypoint passes the wall"
