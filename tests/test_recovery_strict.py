"""`KernelConfig.recovery_strict` (issue 6; off in the paper preset): what the gate is fed while the
mitigator drives (`argus_kernel.monitor.recovery_flags`), and that it keeps the takeover going while the ADS
trajectory is not safe to return to. The gate itself is unchanged: its proofs (G1–G8) are about any flag
sequence."""

from __future__ import annotations

from argus_kernel import Actor, ActorKind, Control, EgoState, Frame, KernelConfig, NavPoint, Scene, Trajectory
from argus_kernel.kernel import ArgusKernel
from argus_kernel.monitor import HazardMonitor, recovery_flags

STRICT = KernelConfig.paper().replace(recovery_strict=True)


def _frame(t: int, *, v: float = 2.0, ads_speed: float = 0.0, obstacle_x: float = 20.0, obstacle_y: float = 0.0,
           wps_to: float = 30.0, limit: float = 10.0) -> Frame:
    ego = EgoState(0.0, 0.0, 0.0, v)
    n = 15
    ads = Trajectory([(2.0 + (wps_to - 2.0) * k / (n - 1), 0.0) for k in range(n)], ads_speed)
    box = Actor("box", ActorKind.STATIC, obstacle_x, obstacle_y, 0.0, 0.0, 4.0, 2.0)
    return Frame(t, ego, ads, Scene((box,), (), (), limit), NavPoint(35.0, 0.0, 0.0))


def test_a_predicted_collision_that_keeps_its_distance_flags_only_in_recovery() -> None:
    """C^t > C^{t−1} (the obstacle keeps ahead of the ego, as when the mitigator, not the ADS, drives): the
    paper's C^t ≤ C^{t−1} does not flag it; in recovery any predicted collision does."""
    mon = HazardMonitor(STRICT)
    first = mon.evaluate(_frame(0, v=8.0, ads_speed=8.0, obstacle_x=20.0))
    second = mon.evaluate(_frame(1, v=8.0, ads_speed=8.0, obstacle_x=20.0 + 8.0 * STRICT.dt))
    assert first.collision_frame is not None and second.collision_frame is not None
    assert second.collision_frame > first.collision_frame and not second.flags.collision
    assert recovery_flags(_frame(1, v=8.0, ads_speed=8.0), second, STRICT).collision


def test_an_ads_path_through_a_static_obstacle_is_a_stall_in_recovery() -> None:
    """The ADS plans to stop (no collision predicted, the ego still moves, so no paper flag) on a path
    that runs into a parked box: handing back would stall behind it. A box beside the path does not count."""
    for y, blocked in ((0.0, True), (4.0, False)):
        f = _frame(5, obstacle_y=y)
        res = HazardMonitor(STRICT).evaluate(f)
        assert res.collision_frame is None and res.flags == res.flags.__class__(False, False, False)
        assert recovery_flags(f, res, STRICT).stall is blocked


def test_the_path_is_continued_to_what_the_horizon_covers_at_the_speed_limit() -> None:
    """Waypoints ending 10 m before the box: continued straight to H·dt·limit = 30 m they reach it; with a
    speed limit of 2 m/s (6 m) they do not."""
    far = _frame(5, wps_to=8.0, obstacle_x=20.0)
    assert recovery_flags(far, HazardMonitor(STRICT).evaluate(far), STRICT).stall
    slow = _frame(5, wps_to=8.0, obstacle_x=20.0, limit=2.0)
    assert not recovery_flags(slow, HazardMonitor(STRICT).evaluate(slow), STRICT).stall


def test_coming_to_rest_right_behind_a_static_obstacle_is_a_stall_in_recovery() -> None:
    """Waypoints that end before the box (no path block, no extension at a speed limit of 0.5 m/s) but a
    predicted standstill within `stall_lookahead` of it."""
    near = _frame(5, v=2.0, ads_speed=0.0, wps_to=3.0, obstacle_x=8.0, limit=0.5)
    res = HazardMonitor(STRICT).evaluate(near)
    assert res.collision_frame is None
    assert recovery_flags(near, res, STRICT).stall
    assert not recovery_flags(near, res, STRICT.replace(stall_lookahead=0.0)).stall


def _hold(cfg: KernelConfig) -> list[Control]:
    """Three bad frames force a takeover (SPEC §6 fail-safe flags), then good frames whose ADS trajectory
    plans to stop on a path blocked by a box 20 m ahead."""
    k = ArgusKernel(cfg)
    out = []
    for t in range(60):
        f = _frame(t)
        if t < cfg.l:
            f = Frame(t, EgoState(float("nan"), 0.0, 0.0, 2.0), f.ads, f.scene, f.nav_point)
        out.append(k.step(f).controller)
    return out


def test_recovery_strict_holds_the_takeover_while_the_ads_path_is_blocked_and_the_paper_returns() -> None:
    paper, strict = _hold(KernelConfig.paper()), _hold(STRICT)
    r, l = KernelConfig.paper().R, KernelConfig.paper().l
    assert paper[l - 1] is Control.MITIGATOR and strict[l - 1] is Control.MITIGATOR
    assert paper.index(Control.ADS, l) == l + r - 1  # R hazard-free frames after the takeover step (G3)
    assert all(c is Control.MITIGATOR for c in strict[l - 1:])
