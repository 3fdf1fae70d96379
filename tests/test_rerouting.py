"""Waypoint rerouting (paper Algorithm 1; SPEC §4): hand-built scenes, the Bézier reference, the grid,
and the hypothesis properties of `properties/rerouting_props.py` (collected from the import below)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from argus_kernel.properties.rerouting_props import (  # noqa: F401  (collected by pytest)
    test_reroute_no_path_stops_before_blockage,
    test_reroute_starts_at_the_ego,
    test_reroute_waypoints_on_traversable_cells,
)
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, box

from argus_kernel.config import KernelConfig
from argus_kernel.rerouting import (
    OccupancyGrid,
    Reroute,
    bezier_reference,
    occupancy_grid,
    reroute,
    reroute_boxes,
    sample_dense,
    segments_clear,
    smooth,
    static_obstacles,
)
from argus_kernel.scene import Actor, ActorKind, EgoState, NavPoint, Scene

EGO = EgoState(0.0, 0.0, 0.0, 8.0)  # 4.9 m × 2.1 m: inflation r = 2.45 m
R = 0.5 * EGO.length
# A straight two-lane road: lanes centred at y = 0 (ego) and y = 3.5, kerbs 2.5 m beyond the lane edges.
KERBS = (np.array([[-60.0, -4.25], [60.0, -4.25]]), np.array([[-60.0, 7.75], [60.0, 7.75]]))

#: Algorithm 1 as SPEC §4 states it (1 m cells, half-ego-length inflation): the paper preset; the
#: road-ready options are tested in tests/test_mitigator_extensions.py
PAPER = KernelConfig.paper()


def static(i: int, x: float, y: float, heading: float, length: float, width: float) -> Actor:
    return Actor(i, ActorKind.STATIC, x, y, heading, 0.0, length, width)


def polygon(x: float, y: float, heading: float, length: float, width: float) -> shapely.Polygon:
    c, s = math.cos(heading), math.sin(heading)
    return shapely.Polygon([(x + c * a - s * b, y + s * a + c * b)
                            for a, b in ((length / 2, width / 2), (-length / 2, width / 2),
                                         (-length / 2, -width / 2), (length / 2, -width / 2))])


def ego_cell(result: Reroute, ego: EgoState) -> tuple[int, int]:
    ix, iy, _ = result.grid.index(np.array([ego.x, ego.y]))
    return int(ix), int(iy)


def assert_on_traversable(result: Reroute, ego: EgoState) -> None:
    """Every waypoint on a traversable cell (the ego's own cell excepted), every segment clear."""
    wp = result.waypoints
    ix, iy, _ = result.grid.index(wp)
    ex, ey = ego_cell(result, ego)
    assert (result.grid.free(wp) | ((ix == ex) & (iy == ey))).all()
    assert segments_clear(result.grid, wp, allow=(ex, ey)).all()


def assert_clearance(wp: np.ndarray, shapes: list[shapely.Geometry], r: float) -> None:
    path = LineString(wp)
    for shape in shapes:
        assert path.distance(shape) > r, (path.distance(shape), r)


# --------------------------------------------------------------------------------------------------------
# Hand-built scenes


def test_construction_zone_needs_a_lane_change_and_returns() -> None:
    parked = (20.0, 0.0, 0.0, 4.9, 2.1)
    scene = Scene([static(1, *parked)], (), KERBS)
    nav = NavPoint(35.0, 0.0, 0.0)
    r = reroute(EGO, nav, scene, PAPER)
    assert not r.blocked and r.blockage is None and r.detours == 1
    wp = r.waypoints
    assert tuple(wp[0]) == (0.0, 0.0) and tuple(wp[-1]) == (35.0, 0.0)
    # the reference runs straight through the parked car; the path leaves the ego lane (|y| ≤ 1.75) …
    assert np.abs(r.reference[:, 1]).max() < 1e-9
    beside = wp[np.abs(wp[:, 0] - parked[0]) <= 2.45]
    assert beside[:, 1].min() > 1.75 + 1.0
    # … and comes back: monotone in x, on the lane centre line at the nav point
    assert (np.diff(wp[:, 0]) > 0.0).all()
    # it never touches an inflated cell, and keeps more than r from the car and the kerbs
    assert_on_traversable(r, EGO)
    assert_clearance(wp, [polygon(*parked), *(LineString(k) for k in KERBS)], R)
    # drivable: no segment turns by more than 30° against the previous one
    d = np.diff(wp, axis=0)
    turn = np.abs(np.diff(np.unwrap(np.arctan2(d[:, 1], d[:, 0]))))
    assert turn.max() < math.radians(30.0)
    # spacing stays about the reference's 0.5 m
    step = np.hypot(d[:, 0], d[:, 1])
    assert step.max() <= 0.75 and step.min() > 0.05


def test_obstacle_on_a_curve() -> None:
    # left-hand bend of radius 40 m around (0, 40); ego lane centre on radius 40, kerbs at 45.25 and 31.25
    rc = 40.0
    ang = np.linspace(-0.3, math.pi / 2 + 0.3, 80)

    def arc(radius: float) -> np.ndarray:
        return np.column_stack([radius * np.sin(ang), rc - radius * np.cos(ang)])

    kerbs = (arc(rc + 5.25), arc(rc - 8.75))
    th = 0.45  # a barrier in the ego lane, ~18 m along the bend
    barrier = (rc * math.sin(th), rc - rc * math.cos(th), th, 3.0, 1.2)
    tn = 0.85
    nav = NavPoint(rc * math.sin(tn), rc - rc * math.cos(tn), tn)
    scene = Scene([static(7, *barrier)], (), kerbs)
    r = reroute(EGO, nav, scene, PAPER)
    assert not r.blocked and r.detours == 1
    assert tuple(r.waypoints[-1]) == (nav.x, nav.y)
    assert_on_traversable(r, EGO)
    assert_clearance(r.waypoints, [polygon(*barrier), *(LineString(k) for k in kerbs)], R)
    # the reference crosses the inflated barrier, the path passes it on the inside of the bend
    assert Point(*barrier[:2]).distance(LineString(r.reference)) < 1.0
    radius = np.hypot(r.waypoints[:, 0], r.waypoints[:, 1] - rc)
    near = np.hypot(r.waypoints[:, 0] - barrier[0], r.waypoints[:, 1] - barrier[1]) < 5.0
    assert radius[near].max() < rc - 1.5


def test_dead_end_is_blocked_and_stops_before_the_blockage() -> None:
    wall = (20.0, 1.75, math.pi / 2, 16.0, 1.0)  # across the whole road, kerb to kerb and beyond
    scene = Scene([static(3, *wall)], (), KERBS)
    r = reroute(EGO, NavPoint(35.0, 0.0, 0.0), scene, PAPER)
    assert r.blocked and r.blockage is not None and r.detours == 0
    face = wall[0] - 0.5 * wall[4]  # x = 19.5
    assert (r.waypoints[:, 0] < face - R).all()
    # the waypoints are the reference up to the point just before the blockage
    j = int(np.flatnonzero((r.reference == r.blockage).all(axis=1))[0])
    assert r.waypoints.shape == (j, 2) and np.abs(r.waypoints - r.reference[:j]).max() < 1e-9
    assert np.array_equal(r.waypoints[-1], r.reference[j - 1])
    # the blockage is the first reference point on a blocked cell: near the inflated wall
    bx, by = r.blockage
    assert r.grid.free(np.array([r.reference[j - 1]]))[0] and not r.grid.free(np.array([[bx, by]]))[0]
    d = polygon(*wall).distance(Point(bx, by))
    assert R - 0.5 < d <= R + math.sqrt(2.0) * 1.0
    assert_on_traversable(r, EGO)


def test_dead_end_blocked_by_a_second_obstacle_after_a_detour() -> None:
    scene = Scene([static(1, 12.0, 0.0, 0.0, 4.9, 2.1), static(2, 30.0, 1.75, math.pi / 2, 16.0, 1.0)], (), KERBS)
    r = reroute(EGO, NavPoint(38.0, 0.0, 0.0), scene, PAPER)
    assert r.blocked and r.detours == 1
    assert (r.waypoints[:, 0] < 29.5 - R).all()
    j = int(np.flatnonzero((r.reference == r.blockage).all(axis=1))[0])
    assert np.array_equal(r.waypoints[-1], r.reference[j - 1])
    assert_on_traversable(r, EGO)


def test_free_road_keeps_the_reference() -> None:
    r = reroute(EGO, NavPoint(30.0, 3.5, 0.0), Scene((), (), KERBS), PAPER)
    assert not r.blocked and r.detours == 0 and r.expansions == 0
    assert np.array_equal(r.waypoints, r.reference)  # a traversable reference is kept as it is


def test_ego_on_an_inflated_cell_can_leave_it() -> None:
    ego = EgoState(0.0, -2.5, 0.0, 3.0)  # 1.75 m from the kerb, less than r = 2.45 m
    r = reroute(ego, NavPoint(30.0, 0.0, 0.0), Scene((), (), KERBS), PAPER)
    ex, ey = ego_cell(r, ego)
    assert r.grid.blocked[ey, ex]
    assert not r.blocked and r.detours >= 1
    assert tuple(r.waypoints[0]) == (ego.x, ego.y) and tuple(r.waypoints[-1]) == (30.0, 0.0)
    assert_on_traversable(r, ego)


def test_nav_point_beyond_the_perception_range() -> None:
    nav = NavPoint(60.0, 0.0, 0.0)  # the grid ends at x = 40
    r = reroute(EGO, nav, Scene([static(1, 20.0, 0.0, 0.0, 4.9, 2.1)], (), KERBS), PAPER)
    assert not r.blocked and tuple(r.waypoints[-1]) == (60.0, 0.0)
    _, _, inside = r.grid.index(r.waypoints)
    assert not inside.all()
    assert_on_traversable(r, EGO)


def test_reroute_is_stateless_and_deterministic() -> None:
    scene = Scene([static(1, 20.0, 0.0, 0.1, 4.9, 2.1), static(2, 8.0, 5.0, 0.0, 2.0, 2.0)], (), KERBS)
    nav = NavPoint(35.0, 0.0, 0.0)
    first = reroute(EGO, nav, scene, PAPER)
    reroute(EGO, NavPoint(30.0, 3.5, 0.0), Scene((), (), KERBS), PAPER)  # another frame in between
    again = reroute(EGO, nav, scene, PAPER)
    assert np.array_equal(first.waypoints, again.waypoints)
    assert np.array_equal(first.grid.blocked, again.grid.blocked)
    assert (first.blocked, first.blockage, first.detours, first.expansions) == \
        (again.blocked, again.blockage, again.detours, again.expansions)


def test_only_static_actors_are_obstacles() -> None:
    scene = Scene([Actor(1, ActorKind.VEHICLE, 20.0, 0.0, 0.0, 0.0, 4.9, 2.1),
                   Actor(2, ActorKind.PEDESTRIAN, 10.0, 0.0, 0.0, 1.0, 0.5, 0.5),
                   static(3, 5.0, 30.0, 0.2, 2.0, 1.0)])
    boxes = static_obstacles(scene)
    assert boxes.shape == (1, 5) and tuple(boxes[0]) == (5.0, 30.0, 0.2, 2.0, 1.0)
    r = reroute(EGO, NavPoint(35.0, 0.0, 0.0), scene, PAPER)
    assert r.detours == 0 and not r.blocked  # the stopped vehicle is a leader, not rerouted around


def test_inflation_overrides_and_config_grid() -> None:
    cfg = KernelConfig(grid_cell=0.5, perception_range=20.0)
    r = reroute_boxes((0.0, 0.0), 0.0, 4.9, (15.0, 0.0, 0.0), [(8.0, 0.0, 0.0, 2.0, 1.0)], KERBS, cfg,
                      inflation=1.5, boundary_inflation=1.05)
    assert r.grid.blocked.shape == (80, 80) and r.grid.cell == 0.5 and r.grid.origin == (-20.0, -20.0)
    assert not r.blocked and r.detours == 1
    assert_clearance(r.waypoints, [polygon(8.0, 0.0, 0.0, 2.0, 1.0)], 1.5)
    assert_clearance(r.waypoints, [LineString(k) for k in KERBS], 1.05)


def test_invalid_inputs_raise() -> None:
    with pytest.raises(ValueError):
        reroute_boxes((math.nan, 0.0), 0.0, 4.9, (10.0, 0.0, 0.0), [], [])
    with pytest.raises(ValueError):
        reroute_boxes((0.0, 0.0), 0.0, 4.9, (10.0, 0.0, 0.0), [(1.0, 2.0, math.inf, 1.0, 1.0)], [])
    with pytest.raises(ValueError):
        sample_dense(bezier_reference((0, 0), 0.0, (1, 0), 0.0), 0.0)


def test_degenerate_nav_point_at_the_ego() -> None:
    r = reroute(EGO, NavPoint(0.0, 0.0, 1.0), Scene(), PAPER)
    assert r.waypoints.shape == (1, 2) and not r.blocked


# --------------------------------------------------------------------------------------------------------
# Bézier reference and dense sampling


def _unit(h: float) -> np.ndarray:
    return np.array([math.cos(h), math.sin(h)])


@pytest.mark.parametrize(("p3", "h0", "h3", "rule"), [
    ((35.0, 3.5), 0.0, 0.0, "third-chord"),  # parallel: lane change
    ((20.0, 20.0), 0.0, math.pi / 2, "intersection"),  # 90° left turn
    ((30.0, 2.0), 0.0, 0.3, "intersection"),
    ((35.0, 3.5), 0.0, -0.05, "third-chord"),  # converging headings: X behind the nav point
    ((35.0, 3.5), 0.0, 0.01, "third-chord"),  # X absurdly far (≈ 350 m)
    ((5.0, 5.0), 0.0, math.radians(170.0), "third-chord"),  # nearly a U-turn
    ((-10.0, 0.0), 0.3, 0.3, "third-chord"),  # nav point behind the ego
    ((1.0, 0.0), 0.0, -1.0, "third-chord"),  # X at the nav point: its tangent would vanish
])
def test_bezier_endpoints_tangents_and_rule(p3: tuple[float, float], h0: float, h3: float, rule: str) -> None:
    p0 = (1.0, -2.0)
    p3w = (p0[0] + p3[0], p0[1] + p3[1])
    b = bezier_reference(p0, h0, p3w, h3)
    assert b.rule == rule
    np.testing.assert_allclose(b.point(0.0), p0, atol=1e-12)
    np.testing.assert_allclose(b.point(1.0), p3w, atol=1e-12)
    for zeta, h in ((0.0, h0), (1.0, h3)):
        t = b.derivative(zeta)
        u = _unit(h)
        assert abs(t[0] * u[1] - t[1] * u[0]) < 1e-9 * np.linalg.norm(t)  # parallel …
        assert t @ u > 0.0  # … and pointing forwards
    P = b.control
    chord = math.dist(p0, p3w)
    if rule == "third-chord":
        np.testing.assert_allclose(P[1], np.array(p0) + chord / 3 * _unit(h0), atol=1e-12)
        np.testing.assert_allclose(P[2], np.array(p3w) - chord / 3 * _unit(h3), atol=1e-12)
    else:  # P1 and P2 on the heading lines, 2/3 of the way towards their intersection X
        s = (P[1] - P[0]) @ _unit(h0) * 1.5
        t = (P[3] - P[2]) @ _unit(h3) * 1.5
        x1 = P[0] + s * _unit(h0)
        x2 = P[3] - t * _unit(h3)
        np.testing.assert_allclose(x1, x2, atol=1e-9)
        assert 0.05 * chord < s <= chord and 0.05 * chord < t <= chord


@given(x=st.floats(-50, 50), y=st.floats(-50, 50), h0=st.floats(-4, 4), h3=st.floats(-4, 4))
def test_bezier_endpoint_and_tangent_properties(x: float, y: float, h0: float, h3: float) -> None:
    b = bezier_reference((1.0, 2.0), h0, (1.0 + x, 2.0 + y), h3)
    if b.rule == "degenerate":
        return
    np.testing.assert_allclose(b.point(0.0), (1.0, 2.0), atol=1e-9)
    np.testing.assert_allclose(b.point(1.0), (1.0 + x, 2.0 + y), atol=1e-9)
    for zeta, h in ((0.0, h0), (1.0, h3)):
        t = b.derivative(zeta)
        u = _unit(h)
        assert abs(t[0] * u[1] - t[1] * u[0]) <= 1e-9 * (1.0 + np.linalg.norm(t)) and t @ u > 0.0
    pts = sample_dense(b, 0.5)
    assert tuple(pts[0]) == (1.0, 2.0) and tuple(pts[-1]) == (1.0 + x, 2.0 + y)
    step = np.hypot(*np.diff(pts, axis=0).T)
    assert step.max() <= 0.5 * (1.0 + 1e-3)


def test_bezier_turn_is_close_to_the_arc() -> None:
    b = bezier_reference((0.0, 0.0), 0.0, (20.0, 20.0), math.pi / 2)
    pts = b.point(np.linspace(0.0, 1.0, 101))
    radius = np.hypot(pts[:, 0], pts[:, 1] - 20.0)
    assert np.abs(radius - 20.0).max() < 0.1 * 20.0


def test_sample_dense_spacing_and_endpoints() -> None:
    b = bezier_reference((0.0, 0.0), 0.0, (20.0, 20.0), math.pi / 2)
    pts = sample_dense(b, 0.5)
    assert tuple(pts[0]) == (0.0, 0.0) and tuple(pts[-1]) == (20.0, 20.0)
    step = np.hypot(*np.diff(pts, axis=0).T)
    assert step.max() <= 0.5 + 1e-9
    assert step.max() / step.min() < 1.01  # even by arc length
    fine = b.point(np.linspace(0.0, 1.0, 20001))
    gap = np.hypot(pts[:, None, 0] - fine[None, :, 0], pts[:, None, 1] - fine[None, :, 1]).min(axis=1)
    assert gap.max() < 2e-3  # on the curve
    straight = sample_dense(bezier_reference((0.0, 0.0), 0.0, (10.0, 0.0), 0.0), 0.5)
    assert straight.shape == (21, 2)
    np.testing.assert_allclose(straight[:, 0], np.arange(21) * 0.5, atol=1e-9)


# --------------------------------------------------------------------------------------------------------
# Occupancy grid


def cell_polygons(g: OccupancyGrid) -> list[tuple[int, int, shapely.Polygon]]:
    (x0, y0), c = g.origin, g.cell
    ny, nx = g.blocked.shape
    return [(ix, iy, box(x0 + ix * c, y0 + iy * c, x0 + (ix + 1) * c, y0 + (iy + 1) * c))
            for iy in range(ny) for ix in range(nx)]


def test_grid_geometry() -> None:
    g = occupancy_grid((3.0, -4.0), np.zeros((0, 5)), [], inflation=2.45)
    assert g.blocked.shape == (80, 80) and g.origin == (-37.0, -44.0) and g.cell == 1.0
    assert not g.blocked.any()
    xs, ys = g.centers()
    assert xs[0] == -36.5 and ys[-1] == 35.5
    g2 = occupancy_grid((0.0, 0.0), np.zeros((0, 5)), [], inflation=1.0, cell=0.3, half_range=10.0)
    assert g2.blocked.shape == (67, 67)  # ⌈20 / 0.3⌉ cells, still centred on the ego
    assert abs(g2.origin[0] + 0.5 * 67 * 0.3) < 1e-12


@pytest.mark.parametrize("heading", [0.0, 0.3, math.pi / 4, 2.0])
def test_grid_marks_every_cell_that_meets_the_inflated_obstacle(heading: float) -> None:
    obstacle = (7.3, -2.2, heading, 4.9, 2.1)
    r = 2.45
    g = occupancy_grid((0.0, 0.0), [obstacle], [], inflation=r)
    poly = polygon(*obstacle)
    inflated = poly.buffer(r, quad_segs=64)  # inscribed polygon of the rounded box: a subset of it
    for ix, iy, cell in cell_polygons(g):
        if abs(ix - 47) > 12 or abs(iy - 38) > 12:
            assert not g.blocked[iy, ix]
            continue
        d = cell.distance(poly)
        if cell.intersects(inflated):
            assert g.blocked[iy, ix]  # conservative: every overlapping cell is marked
        if g.blocked[iy, ix]:
            assert Point(cell.centroid).distance(poly) <= r + math.sqrt(0.5) + 1e-9  # tight
        if heading == 0.0:
            assert g.blocked[iy, ix] == (d <= r)  # axis-aligned: exact
    cx, cy, _ = g.index(np.array([obstacle[:2]]))
    assert g.blocked[cy[0], cx[0]]


def test_grid_marks_the_road_boundaries() -> None:
    kerb = np.array([[-50.0, -8.0], [-10.0, -8.0], [10.0, -5.0], [60.0, 20.0]])
    r = 2.45
    g = occupancy_grid((0.0, 0.0), np.zeros((0, 5)), [kerb], inflation=r)
    line = LineString(kerb)
    inflated = line.buffer(r, quad_segs=64)
    for ix, iy, cell in cell_polygons(g):
        if cell.intersects(inflated):
            assert g.blocked[iy, ix]
        if g.blocked[iy, ix]:
            assert Point(cell.centroid).distance(line) <= r + 1.0 + 1e-9
    assert g.blocked.sum() > 100
    # a boundary far outside the grid marks nothing; a single-point "polyline" is ignored
    far = occupancy_grid((0.0, 0.0), np.zeros((0, 5)), [np.array([[100.0, -100.0], [100.0, 100.0]]),
                                                          np.array([[0.0, 0.0]])], inflation=r)
    assert not far.blocked.any()


# --------------------------------------------------------------------------------------------------------
# Segment checks and smoothing


def test_segments_clear_is_exact_at_cell_corners() -> None:
    blocked = np.zeros((4, 4), dtype=np.bool_)
    blocked[0, 1] = True  # cell (ix=1, iy=0): the right-hand side cell of the diagonal (0, 0) → (1, 1)
    g = OccupancyGrid(blocked, (0.0, 0.0), 1.0)
    assert segments_clear(g, np.array([[0.5, 0.6], [1.5, 1.5]])).all()  # crosses y = 1 first: via (0, 1)
    assert not segments_clear(g, np.array([[0.6, 0.5], [1.5, 1.5]])).all()  # crosses x = 1 first: via (1, 0)
    assert not segments_clear(g, np.array([[0.5, 0.5], [1.5, 1.5]])).all()  # through the corner: both sides
    long = np.array([[0.5, 3.5], [3.5, 3.5], [3.5, 0.5], [2.5, 0.5]])
    assert segments_clear(g, long).all()
    assert not segments_clear(g, np.array([[3.5, 0.5], [0.5, 0.5]]))[0]
    assert segments_clear(g, np.array([[0.5, 0.9], [3.5, 2.5]])).all()  # long and shallow: passes above
    assert not segments_clear(g, np.array([[0.5, 0.5], [3.5, 1.2]])).all()
    # outside the grid counts as traversable
    assert segments_clear(g, np.array([[-5.0, -5.0], [-1.0, 10.0]])).all()


def test_smooth_keeps_endpoints_and_reverts_into_free_cells() -> None:
    blocked = np.zeros((10, 10), dtype=np.bool_)
    blocked[0:5, 5] = True
    g = OccupancyGrid(blocked, (0.0, 0.0), 1.0)
    path = np.array([[0.5, 0.5]] + [[4.5, 0.5 + 0.5 * k] for k in range(11)] + [[5.5, 5.5], [6.5, 5.5]]
                    + [[6.5, 5.5 - 0.5 * k] for k in range(1, 10)])
    assert segments_clear(g, path).all()
    out = smooth(g, path)
    assert out.shape == path.shape
    assert tuple(out[0]) == tuple(path[0]) and tuple(out[-1]) == tuple(path[-1])
    assert g.free(out).all() and segments_clear(g, out).all()
    assert not np.array_equal(out, path)  # something was smoothed


