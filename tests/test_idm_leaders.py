"""IDM (paper Eq. IDM; SPEC §1 public function) and leading-actor augmentation (SPEC §4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from argus_kernel import Actor, ActorKind, EgoState, SignalKind, StopSignal
from argus_kernel.idm import idm_acceleration
from argus_kernel.leaders import PathFrame, find_leaders


def test_idm_golden_value_nuplan_devkit() -> None:
    # nuPlan devkit IDM test: v0=30, s0=2, T=1.5, a=0.73, b=1.67, ego 3 m/s, leader 2 m/s, net gap 5 m
    a = idm_acceleration(3.0, 5.0, 3.0 - 2.0, v0=30.0, s0=2.0, T=1.5, a=0.73, b=1.67, delta=4.0)
    assert a == pytest.approx(-1.073366, abs=1e-6)


def test_idm_free_road_and_standstill() -> None:
    kw = dict(v0=10.0, s0=4.0, T=0.25, a=11.0, b=20.0, delta=4.0)
    assert idm_acceleration(0.0, 1e9, 0.0, **kw) == pytest.approx(11.0)
    assert idm_acceleration(0.0, 4.0, 0.0, **kw) == pytest.approx(0.0)  # at s = s0 a stopped car stays
    assert idm_acceleration(0.0, 3.0, 0.0, **kw) < 0.0  # below s0 the IDM would reverse
    assert idm_acceleration(10.0, 1e9, 0.0, **kw) == pytest.approx(0.0, abs=1e-9)


def test_idm_demands_braking_beyond_physical_limits_with_paper_parameters() -> None:
    # docs/mitigator-verification.md §Background: about −37.5 m/s² at s = 4.06 m, v = 8, v_l ≈ 0.1 (v0 = 10)
    a = idm_acceleration(8.0, 4.06, 8.0 - 0.1, v0=10.0, s0=4.0, T=0.25, a=11.0, b=20.0, delta=4.0)
    assert a < -30.0


def test_idm_runs_on_numpy_arrays() -> None:
    v = np.array([0.0, 5.0, 10.0])
    a = idm_acceleration(v, np.array([10.0, 10.0, 10.0]), np.zeros(3), v0=10.0, s0=4.0, T=0.25, a=11.0,
                         b=20.0, delta=4.0, ops=__import__("argus_kernel.dynamics", fromlist=["NUMPY"]).NUMPY)
    assert a.shape == (3,) and a[0] > a[1] > a[2]


def test_path_frame_projection() -> None:
    pf = PathFrame(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]))
    s, lat, h = pf.project(np.array([5.0, 12.0, 10.0, -3.0]), np.array([1.0, 5.0, 20.0, 0.0]))
    assert s[0] == pytest.approx(5.0) and lat[0] == pytest.approx(1.0) and h[0] == pytest.approx(0.0)
    assert s[1] == pytest.approx(15.0) and lat[1] == pytest.approx(2.0) and h[1] == pytest.approx(math.pi / 2)
    assert s[2] == pytest.approx(30.0) and lat[2] == pytest.approx(0.0)  # beyond the end: extension
    assert s[3] == pytest.approx(-3.0)  # behind the ego


EGO = EgoState(0.0, 0.0, 0.0, 8.0)
PATH = np.array([[x, 0.0] for x in np.arange(0.0, 60.0, 1.0)])


def test_leaders_nearest_vehicle_in_corridor_static_and_colliders() -> None:
    actors = (
        Actor(1, ActorKind.VEHICLE, 30.0, 0.5, 0.0, 5.0, 4.9, 2.1),  # in corridor
        Actor(2, ActorKind.VEHICLE, 20.0, 0.0, 0.0, 6.0, 4.9, 2.1),  # nearer, in corridor → the leader
        Actor(3, ActorKind.VEHICLE, 15.0, 3.6, 0.0, 6.0, 4.9, 2.1),  # adjacent lane: not a leader
        Actor(4, ActorKind.STATIC, 40.0, 0.0, 0.0, 0.0, 2.0, 2.0),  # static in corridor
        Actor(5, ActorKind.PEDESTRIAN, 25.0, -4.0, math.pi / 2, 1.5, 0.6, 0.6),  # predicted collider
    )
    leaders = {lead.id: lead for lead in find_leaders(EGO, PATH, actors, (5,), (), (), None, stop_region_size=3.0)}
    assert set(leaders) == {2, 4, 5}
    assert leaders[2].gap == pytest.approx(20.0 - 2.45 - 2.45) and leaders[2].speed == pytest.approx(6.0)
    assert leaders[4].speed == 0.0 and leaders[5].reason == "collider"
    assert leaders[5].speed == pytest.approx(0.0, abs=1e-9)  # crossing: no speed along the path


def test_leaders_stop_line_and_blockage() -> None:
    sig = StopSignal(7, SignalKind.STOP_SIGN, 30.0, 0.0, 0.0)
    leaders = find_leaders(EGO, PATH, (), (), (sig,), (7,), (45.0, 0.0), stop_region_size=3.0)
    kinds = {lead.kind: lead for lead in leaders}
    assert kinds["stop_sign"].gap == pytest.approx(30.0 - 2.45)
    assert kinds["blockage"].gap == pytest.approx(45.0 - 2.45)
    # inactive signals are not leaders
    assert find_leaders(EGO, PATH, (), (), (sig,), (), None, stop_region_size=3.0) == []


def test_release_preset_uses_per_kind_standstill_gaps() -> None:
    from argus_kernel import KernelConfig
    from argus_kernel.leaders import Leader
    from argus_kernel.mitigator import HazardMitigator

    mit = HazardMitigator(KernelConfig.argus_release().replace(envelope_enabled=False))
    speeds = {kind: mit.speed(5.0, [Leader("x", kind, 7.0, 0.0, "corridor")], 13.9)[1]
              for kind in ("vehicle", "pedestrian", "red_light", "stop_sign")}
    # vehicles s0 = 4 m, T = 0.25 s; pedestrians 4 m, 0.1 s; red light 6 m; stop sign 2 m (SPEC §7)
    assert speeds["red_light"] < speeds["vehicle"] < speeds["pedestrian"] < speeds["stop_sign"]
    paper = HazardMitigator(KernelConfig().replace(envelope_enabled=False))
    p = {kind: paper.speed(5.0, [Leader("x", kind, 7.0, 0.0, "corridor")], 13.9)[1]
         for kind in ("vehicle", "pedestrian")}
    assert p["vehicle"] == p["pedestrian"]  # one (s0, T) for every kind in the paper preset


def _pruned_path(kind: int, n: int, rng: np.random.Generator) -> np.ndarray:
    if kind == 0:
        return np.column_stack([np.linspace(1.0, 900.0, n), 2.0 * np.sin(np.linspace(0.0, 30.0, n))])
    if kind == 1:
        return np.cumsum(rng.normal(0.0, 1.0, (n, 2)), axis=0)
    if kind == 2:  # integer lattice: equally near segments and repeated points
        return np.cumsum(rng.integers(-1, 2, (n, 2)), axis=0).astype(float)
    th = np.linspace(0.0, 12.0 * np.pi, n)  # a path that loops over itself
    return np.column_stack([20.0 * np.cos(th), 20.0 * np.sin(th)])


@pytest.mark.parametrize("kind", range(4))
def test_pruned_projection_is_bit_identical_to_the_full_search(kind: int) -> None:
    """Bounded work (issue 13): on long paths `PathFrame.project` prunes segment blocks; it must pick the
    same segment (the first of equally near ones) and give the same floats as the search over every
    segment, on straight, random-walk, lattice (ties) and self-overlapping paths."""
    rng = np.random.default_rng(kind)
    for _ in range(40):
        wps = _pruned_path(kind, int(rng.integers(70, 1001)), rng)
        frame = PathFrame(np.vstack([[0.0, 0.0], wps]))
        m = int(rng.integers(1, 257))
        lo, hi = wps.min(axis=0) - 50.0, wps.max(axis=0) + 50.0
        x, y = rng.uniform(lo[0], hi[0], m), rng.uniform(lo[1], hi[1], m)
        if kind == 2:
            x, y = np.round(x), np.round(y)
        full, pruned = frame._project_all(x, y), frame._project_pruned(x, y)
        for a, b in zip(full, pruned, strict=True):
            assert np.array_equal(a, b)


def test_pruned_projection_searches_the_end_blocks_always() -> None:
    """The pruning's one subtle step: the first and last segments extend to infinity, so their blocks'
    bounding boxes are no lower bound. A U-turn whose last segment points back at a far point: the point
    lies on that extension (lateral 0) though the last block's box is 250 m away and a vertex 100 m."""
    out = np.column_stack([np.linspace(1.0, 300.0, 300), np.zeros(300)])
    back = np.column_stack([np.linspace(300.0, 250.0, 60), np.full(60, 100.0)])
    frame = PathFrame(np.vstack([[0.0, 0.0], out, [[300.0, 50.0]], back]))
    s, lat, _ = frame._project_pruned(np.array([0.0]), np.array([100.0]))
    assert lat[0] == pytest.approx(0.0, abs=1e-9) and s[0] > frame.total
