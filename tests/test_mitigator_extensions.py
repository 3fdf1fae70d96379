"""The mitigator's options beyond the paper (issue 6 evaluation; off in the paper preset): path colliders
and swept static leaders (`HazardMitigator.path_colliders`), the A* right-side weight
(`KernelConfig.astar_right_weight`), the tighter obstacle inflation, and the RQ4 ablation switches."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from argus_kernel.config import KernelConfig
from argus_kernel.mitigator import HazardMitigator
from argus_kernel.monitor import HazardMonitor
from argus_kernel.rerouting import reroute
from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory

CFG = KernelConfig.paper().replace(mitigator_path_colliders=True, grid_cell=0.5)


def _frame(actors: list[Actor], ads_y: float = 0.0, nav: tuple[float, float] = (35.0, 0.0), v: float = 5.0) -> Frame:
    ego = EgoState(0.0, 0.0, 0.0, v)
    plan = Trajectory([(2.0 * (k + 1), ads_y) for k in range(15)], v)
    return Frame(0, ego, plan, Scene(tuple(actors), (), (), 13.9), NavPoint(nav[0], nav[1], 0.0))


def _check(actors: list[Actor], waypoints: np.ndarray, v_intent: float = 5.0) -> tuple[tuple[object, ...], list]:
    frame = _frame(actors)
    result = HazardMonitor(CFG).evaluate(frame)
    moving, swept = HazardMitigator(CFG).path_colliders(frame, waypoints, result, v_intent)
    return moving, list(swept)


STRAIGHT = np.array([[float(x), 0.0] for x in range(0, 40, 2)])
LEFT = np.array([[float(x), 3.5 * min(1.0, max(0.0, (x - 4) / 16))] for x in range(0, 40, 2)])


def test_a_static_box_the_ego_would_brush_becomes_a_swept_leader() -> None:
    clear = Actor("cone", ActorKind.STATIC, 10.0, 1.95, 0.0, 0.0, 1.0, 1.0)  # edge at 1.45 > 1.05 + 0.15
    brush = Actor("cone", ActorKind.STATIC, 10.0, 1.6, 0.0, 0.0, 1.0, 1.0)  # edge at 1.10 < 1.20
    assert _check([clear], STRAIGHT)[1] == []
    (lead,) = _check([brush], STRAIGHT)[1]
    assert lead.id == "cone" and lead.reason == "swept" and lead.speed == 0.0
    assert lead.gap == pytest.approx(10.0 - 0.5 - 2.45 - 0.15, abs=0.4)  # driven before the touching pose


def test_a_car_in_the_target_lane_is_a_path_collider_but_a_follower_is_not() -> None:
    target = Actor("left", ActorKind.VEHICLE, -4.0, 3.5, 0.0, 9.0, 4.6, 1.9)  # coming up in the left lane
    follower = Actor("behind", ActorKind.VEHICLE, -9.0, 0.0, 0.0, 6.0, 4.6, 1.9)
    assert _check([target, follower], LEFT)[0] == ("left",)
    assert _check([target, follower], STRAIGHT)[0] == ()  # staying in lane: nobody is in the way


def test_path_colliders_make_the_mitigator_yield_and_the_paper_preset_does_not() -> None:
    target = Actor("left", ActorKind.VEHICLE, -4.0, 3.5, 0.0, 9.0, 4.6, 1.9)
    parked = Actor("parked", ActorKind.STATIC, 14.0, 0.0, 0.0, 0.0, 4.5, 2.0)
    frame = _frame([target, parked], nav=(40.0, 0.0))
    bounds = (np.array([[-50.0, -1.75], [90.0, -1.75]]), np.array([[-50.0, 5.25], [90.0, 5.25]]))
    frame = Frame(0, frame.ego, frame.ads, Scene(frame.scene.actors, (), bounds, 13.9), frame.nav_point)
    res = HazardMonitor(CFG).evaluate(frame)
    cfg = CFG.replace(road_boundary_inflation=1.2, obstacle_inflation=1.3)
    with_check = HazardMitigator(cfg).plan(frame, res)
    paper = HazardMitigator(cfg.replace(mitigator_path_colliders=False)).plan(frame, res)
    assert any(lead.id == "left" for lead in with_check.leaders)
    assert with_check.speed < paper.speed


def test_right_weight_sends_the_detour_left_of_an_obstacle_offset_to_the_left() -> None:
    """An obstacle 0.4 m left of the reference: the symmetric A* passes it on the right (shorter); with
    the right-side weight the detour passes it on the left."""
    ego = EgoState(0.0, 0.0, 0.0, 5.0)
    scene = Scene((Actor("box", ActorKind.STATIC, 15.0, 0.4, 0.0, 0.0, 2.0, 2.0),), (), (), 13.9)
    nav = NavPoint(35.0, 0.0, 0.0)
    cfg = KernelConfig.paper().replace(grid_cell=0.5)
    near = lambda rr: rr.waypoints[np.abs(rr.waypoints[:, 0] - 15.0) < 1.0, 1]  # noqa: E731
    sym = reroute(ego, nav, scene, cfg, inflation=1.3)
    right = reroute(ego, nav, scene, cfg.replace(astar_right_weight=2.0), inflation=1.3)
    assert not sym.blocked and not right.blocked
    assert float(np.mean(near(sym))) < 0.0 < float(np.mean(near(right)))


def test_obstacle_inflation_none_is_the_spec_half_ego_length() -> None:
    ego = EgoState(0.0, 0.0, 0.0, 5.0)
    scene = Scene((Actor("box", ActorKind.STATIC, 15.0, 0.0, 0.0, 0.0, 2.0, 2.0),), (), (), 13.9)
    nav = NavPoint(35.0, 0.0, 0.0)
    a = reroute(ego, nav, scene, KernelConfig.paper(), inflation=None)
    b = reroute(ego, nav, scene, KernelConfig.paper(), inflation=2.45)
    assert np.array_equal(a.grid.blocked, b.grid.blocked)


def test_ablation_switches_change_the_plan() -> None:
    parked = Actor("parked", ActorKind.STATIC, 14.0, 0.0, 0.0, 0.0, 4.5, 2.0)
    frame = _frame([parked], nav=(40.0, 0.0))
    res = HazardMonitor(KernelConfig.paper()).evaluate(frame)
    base = KernelConfig.paper().replace(obstacle_inflation=1.3)
    full = HazardMitigator(base).plan(frame, res)
    no_rr = HazardMitigator(base.replace(mitigator_rerouting=False)).plan(frame, res)
    idm = HazardMitigator(base.replace(mitigator_rerouting=False, mitigator_augmentation=False)).plan(frame, res)
    assert float(np.max(np.abs(full.trajectory.waypoints[:, 1]))) > 1.0  # detours around the car
    assert float(np.max(np.abs(no_rr.trajectory.waypoints[:, 1]))) < 0.1  # the Bézier through it
    assert any(lead.id == "parked" for lead in no_rr.leaders)  # augmentation still makes it a leader
    assert not idm.leaders and idm.speed > no_rr.speed  # IDM-only: no leader at all, drives on


def test_swept_leader_at_gap_zero_when_only_the_margin_touches_and_none_when_already_overlapping() -> None:
    """A static box within the swept margin of the ego's current pose: stop (gap 0) instead of driving on
    along it; a box the ego's own box already overlaps: no swept leader (stopping cannot undo a contact)."""
    margin_only = Actor("van", ActorKind.STATIC, 0.0, 1.05 + 0.5 + 0.1, 0.0, 0.0, 6.0, 1.0)  # 0.1 m beside
    overlapping = Actor("van", ActorKind.STATIC, 0.0, 1.05 + 0.5 - 0.1, 0.0, 0.0, 6.0, 1.0)
    (lead,) = _check([margin_only], STRAIGHT)[1]
    assert lead.reason == "swept" and lead.gap == 0.0
    assert _check([overlapping], STRAIGHT)[1] == []


# ---------------------------------------------------- crossing colliders at the ego's side (issue 6)

def _leader_ids(actor: Actor, *, clear: bool, can_stop: Any = None) -> list[object]:
    from argus_kernel.leaders import find_leaders
    ego = EgoState(0.0, 0.0, 0.0, 1.0)
    path = np.array([[float(x), 0.0] for x in range(0, 30)])
    return [lead.id for lead in find_leaders(ego, path, (actor,), (actor.id,), (), (), None, stop_region_size=3.0,
                                             clear_side_colliders=clear, can_stop=can_stop)]


def test_Fc_R2_a_crossing_collider_the_ego_can_no_longer_stop_before_is_answered_not_led() -> None:
    """Issue 15 (`leaders._at_side` with ``can_stop``, passed by the mitigator with collider_response): a
    car crossing 7.05 − 2.45 = 4.6 m ahead is a leader while the ego can still stop before its band, and
    is left to the collider response once it cannot; a head-on car is never dropped for that reason (it
    closes whether the ego stops or not)."""
    ahead = Actor("crosser", ActorKind.VEHICLE, 8.0, 6.0, -np.pi / 2, 9.0, 4.6, 1.9)
    head_on = Actor("oncoming", ActorKind.VEHICLE, 12.0, 0.5, np.pi, 9.0, 4.6, 1.9)
    seen: list[float] = []

    def cannot(gap: float) -> bool:
        seen.append(gap)
        return False

    assert _leader_ids(ahead, clear=True, can_stop=lambda gap: True) == ["crosser"]
    assert _leader_ids(ahead, clear=True, can_stop=cannot) == []
    assert seen and abs(seen[0] - (8.0 - 0.95 - 2.45)) < 1e-9  # the net gap to the band's near edge
    assert _leader_ids(ahead, clear=False, can_stop=cannot) == ["crosser"]  # only with clear_side_colliders
    assert _leader_ids(head_on, clear=True, can_stop=cannot) == ["oncoming"]


def test_a_crossing_collider_at_the_ego_side_is_not_a_leader_with_clear_side_colliders() -> None:
    """A car crossing from the left whose band along the path starts behind the ego's front bumper
    (here it will hit the ego's rear half): braking holds the ego in its path, so with the option it is
    not a leader; the paper's rule (SPEC §4) keeps it."""
    side = Actor("crosser", ActorKind.VEHICLE, -1.0, 6.0, -np.pi / 2, 9.0, 4.6, 1.9)
    assert _leader_ids(side, clear=False) == ["crosser"]
    assert _leader_ids(side, clear=True) == []


def test_clear_side_colliders_keeps_crossers_ahead_and_same_direction_colliders() -> None:
    ahead = Actor("crosser", ActorKind.VEHICLE, 8.0, 6.0, -np.pi / 2, 9.0, 4.6, 1.9)  # near edge 7.05 > 2.45
    cut_in = Actor("cutter", ActorKind.VEHICLE, 1.0, 3.0, -0.3, 9.0, 4.6, 1.9)  # beside, same direction
    walker = Actor("ped", ActorKind.PEDESTRIAN, 0.0, 3.0, -np.pi / 2, 1.5, 0.5, 0.5)  # not a vehicle
    for actor in (ahead, cut_in, walker):
        assert _leader_ids(actor, clear=True) == [actor.id]


# ------------------------------------------------------- inflations capped at the ego's clearance

def test_clearances_to_boxes_and_boundary_segments() -> None:
    from argus_kernel.rerouting import clearances
    box = np.array([[10.0, 0.0, 0.0, 4.0, 2.0]])  # x in [8, 12], y in [-1, 1]
    bnd = [np.array([[-10.0, -3.0], [30.0, -3.0]])]
    assert clearances((5.0, 0.0), box, bnd) == pytest.approx((3.0, 3.0))
    assert clearances((14.0, 4.0), box, []) == (pytest.approx(np.hypot(2.0, 3.0)), np.inf)
    assert clearances((0.0, 0.0), np.zeros((0, 5)), []) == (np.inf, np.inf)


def test_reroute_clearance_cap_avoids_the_sideways_escape_of_an_ego_inside_the_inflation() -> None:
    """The ego drives 1.1 m from the road edge (its box 0.05 m from it) and the grid inflates the edge by
    1.2 m: its own cell is inside the inflation. Merging left (issue 6, `merge_lane_end`), A* leaves that
    cell with a sharp sideways step whose swinging corners meet the edge; straight on, the path is blocked
    at once and the ego stops in its lane. With the cap both follow the reference."""
    ego = EgoState(0.0, 1.1, 0.0, 9.0)
    edges = (np.array([[-50.0, 0.0], [90.0, 0.0]]), np.array([[-50.0, 7.0], [90.0, 7.0]]))
    scene = Scene((), (), edges, 10.0)
    cfg = KernelConfig.paper().replace(grid_cell=0.5)
    capped_cfg = cfg.replace(reroute_clearance_cap=True)
    head = lambda rr: rr.waypoints[rr.waypoints[:, 0] < 1.5]  # noqa: E731
    merge, straight = NavPoint(30.0, 5.25, 0.0), NavPoint(30.0, 1.1, 0.0)
    plain = reroute(ego, merge, scene, cfg, inflation=1.3, boundary_inflation=1.2)
    capped = reroute(ego, merge, scene, capped_cfg, inflation=1.3, boundary_inflation=1.2)
    assert plain.detours == 1 and float(np.ptp(head(plain)[:, 1])) > 0.5  # the escape step
    assert capped.detours == 0 and not capped.blocked and float(np.ptp(head(capped)[:, 1])) < 0.1
    assert reroute(ego, straight, scene, cfg, inflation=1.3, boundary_inflation=1.2).blocked
    assert not reroute(ego, straight, scene, capped_cfg, inflation=1.3, boundary_inflation=1.2).blocked


def test_reroute_without_search_is_the_reference_and_runs_no_astar() -> None:
    """The RQ4 ablation "w/o rerouting" (`mitigator_rerouting=False`) stops Algorithm 1 after the grid: the
    waypoints are the dense Bézier reference even through an obstacle, with no A* expansion."""
    ego = EgoState(0.0, 0.0, 0.0, 5.0)
    scene = Scene((Actor("box", ActorKind.STATIC, 15.0, 0.0, 0.0, 0.0, 2.0, 2.0),), (), (), 13.9)
    nav = NavPoint(35.0, 0.0, 0.0)
    full = reroute(ego, nav, scene, CFG, inflation=1.3)
    bare = reroute(ego, nav, scene, CFG, inflation=1.3, search=False)
    assert full.detours == 1 and full.expansions > 0
    assert bare.detours == 0 and bare.expansions == 0 and not bare.blocked
    np.testing.assert_array_equal(bare.waypoints, bare.reference)
    np.testing.assert_array_equal(bare.grid.blocked, full.grid.blocked)
