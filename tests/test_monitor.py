"""Hand-built scenes for each hazard rule of the monitor (SPEC §3), positive and negative cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from argus_kernel import (
    Actor,
    ActorKind,
    EgoState,
    Frame,
    KernelConfig,
    NavPoint,
    Scene,
    SignalKind,
    SignalState,
    StopSignal,
    Trajectory,
)
from argus_kernel.dynamics import MATH, kbm_step
from argus_kernel.monitor import HazardMonitor, stop_region


def straight(ego: EgoState, speed: float, n: int = 20, spacing: float = 2.0) -> Trajectory:
    c, s = math.cos(ego.heading), math.sin(ego.heading)
    pts = [(ego.x + (k + 1) * spacing * c, ego.y + (k + 1) * spacing * s) for k in range(n)]
    return Trajectory(pts, speed)


def frame(t: int, ego: EgoState, actors: tuple[Actor, ...] = (), signals: tuple[StopSignal, ...] = (),
          ads_speed: float | None = None) -> Frame:
    ads = straight(ego, ego.speed if ads_speed is None else ads_speed)
    return Frame(t, ego, ads, Scene(actors, signals), NavPoint(ego.x + 50.0, ego.y, ego.heading))


def vehicle(i: int, x: float, y: float, heading: float, speed: float) -> Actor:
    return Actor(i, ActorKind.VEHICLE, x, y, heading, speed, 4.9, 2.1)


EGO = EgoState(0.0, 0.0, 0.0, 10.0)


def test_collision_head_on() -> None:
    r = HazardMonitor().evaluate(frame(0, EGO, (vehicle(1, 40.0, 0.0, math.pi, 10.0),)))
    assert r.flags.collision and r.collision_frame is not None and 0 < r.collision_frame <= 60
    assert r.colliders == (1,) and r.collider_frames == (r.collision_frame,)


def test_no_collision_adjacent_lane() -> None:
    r = HazardMonitor().evaluate(frame(0, EGO, (vehicle(1, 20.0, 3.7, 0.0, 10.0),)))
    assert not r.flags.collision and r.collision_frame is None and r.colliders == ()


def test_no_collision_beyond_the_horizon() -> None:
    obstacle = Actor(7, ActorKind.STATIC, 100.0, 0.0, 0.0, 0.0, 2.0, 2.0)
    r = HazardMonitor().evaluate(frame(0, EGO, (obstacle,)))
    assert r.collision_frame is None and not r.flags.collision


def test_collision_rule_receding_vs_approaching() -> None:
    mon = HazardMonitor()
    lead = Actor(3, ActorKind.STATIC, 30.0, 0.0, 0.0, 0.0, 4.9, 2.1)
    r0 = mon.evaluate(frame(0, EGO, (lead,)))
    assert r0.flags.collision  # C^{t−1} is None: a predicted collision flags
    # the hazard recedes: the obstacle is now further away → C^t > C^{t−1} → no flag
    r1 = mon.evaluate(frame(1, EGO, (Actor(3, ActorKind.STATIC, 32.0, 0.0, 0.0, 0.0, 4.9, 2.1),)))
    assert r1.collision_frame is not None and r1.collision_frame > r0.collision_frame  # type: ignore[operator]
    assert not r1.flags.collision
    # the ego moves on towards it → C^t ≤ C^{t−1} → flag
    ego2 = EgoState(0.5, 0.0, 0.0, 10.0)
    r2 = mon.evaluate(frame(2, ego2, (Actor(3, ActorKind.STATIC, 32.0, 0.0, 0.0, 0.0, 4.9, 2.1),)))
    assert r2.collision_frame is not None and r2.collision_frame <= r1.collision_frame  # type: ignore[operator]
    assert r2.flags.collision


def test_crossing_pedestrian_is_a_collision_hazard() -> None:
    ped = Actor(9, ActorKind.PEDESTRIAN, 20.0, -5.0, math.pi / 2, 2.5, 0.6, 0.6)
    r = HazardMonitor().evaluate(frame(0, EGO, (ped,)))
    assert r.flags.collision and r.colliders == (9,)
    # the same pedestrian walking away is not
    away = Actor(9, ActorKind.PEDESTRIAN, 20.0, -5.0, -math.pi / 2, 2.5, 0.6, 0.6)
    assert not HazardMonitor().evaluate(frame(0, EGO, (away,))).flags.collision


def test_vehicle_controls_are_estimated_from_consecutive_frames() -> None:
    mon = HazardMonitor()
    x, y, th, v = 10.0, 4.0, 0.0, 8.0
    a_true, d_true = -1.5, 0.2
    mon.evaluate(frame(0, EgoState(-60.0, -40.0, 0.0, 0.0), (vehicle(5, x, y, th, v),)))
    x1, y1, th1, v1 = kbm_step(x, y, th, v, a_true, d_true, 4.9, 0.05, MATH)
    r = mon.evaluate(frame(1, EgoState(-60.0, -40.0, 0.0, 0.0), (vehicle(5, x1, y1, th1, v1),)))
    # the prediction from frame 1 equals the true motion under the held controls
    state = (x1, y1, th1, v1)
    for i in range(1, 61):
        state = kbm_step(*state, a_true, d_true, 4.9, 0.05, MATH)
        assert r.actors.x[0, i] == pytest.approx(state[0], abs=1e-9)
        assert r.actors.y[0, i] == pytest.approx(state[1], abs=1e-9)


def test_enlargement_schedule_is_linear() -> None:
    cfg = KernelConfig()
    r = HazardMonitor(cfg).evaluate(frame(0, EGO, (vehicle(1, 50.0, 30.0, 0.0, 0.0),)))
    assert r.ego.hl[0] == pytest.approx(4.9 / 2) and r.ego.hl[-1] == pytest.approx(1.3 * 4.9 / 2)
    assert r.actors.hw[0, 30] == pytest.approx(2.1 / 2 * 1.5)  # halfway to k = 2.0


def _sign(kind: SignalKind = SignalKind.STOP_SIGN, state: SignalState = SignalState.RED) -> StopSignal:
    return StopSignal(1, kind, 20.0, 0.0, 0.0, state)


def test_stop_sign_run_is_a_signal_hazard() -> None:
    r = HazardMonitor().evaluate(frame(0, EGO, signals=(_sign(),)))
    assert r.flags.signal and r.violated_signals == (1,)


def test_stop_sign_with_a_stopping_plan_is_not() -> None:
    ego = EgoState(10.0, 0.0, 0.0, 5.0)  # 7 m before the region; the plan brakes to 0 (a = −5 m/s²)
    r = HazardMonitor().evaluate(frame(0, ego, signals=(_sign(),), ads_speed=0.0))
    assert not r.flags.signal


def test_stop_sign_stopped_inside_then_deactivated() -> None:
    mon = HazardMonitor()
    rx, _, _, _, _ = stop_region(20.0, 0.0, 0.0, 3.0)
    stopped = EgoState(rx - 2.0, 0.0, 0.0, 0.0)
    r = mon.evaluate(frame(0, stopped, signals=(_sign(),), ads_speed=5.0))
    assert not r.flags.stall and r.in_region and r.active_signals == ()  # obeyed: deactivated now
    r = mon.evaluate(frame(1, EgoState(rx - 2.0, 0.0, 0.0, 3.0), signals=(_sign(),), ads_speed=8.0))
    assert not r.flags.signal and r.active_signals == ()


def test_red_light_vs_green_light() -> None:
    red = _sign(SignalKind.TRAFFIC_LIGHT, SignalState.RED)
    green = _sign(SignalKind.TRAFFIC_LIGHT, SignalState.GREEN)
    assert HazardMonitor().evaluate(frame(0, EGO, signals=(red,))).flags.signal
    assert not HazardMonitor().evaluate(frame(0, EGO, signals=(green,))).flags.signal


def test_stall_vs_valid_stop() -> None:
    still = EgoState(0.0, 0.0, 0.0, 0.0)
    assert HazardMonitor().evaluate(frame(0, still, ads_speed=0.0)).flags.stall
    at_light = EgoState(18.0, 0.0, 0.0, 0.0)
    red = _sign(SignalKind.TRAFFIC_LIGHT, SignalState.RED)
    r = HazardMonitor().evaluate(frame(0, at_light, signals=(red,), ads_speed=0.0))
    assert not r.flags.stall and r.in_region and not r.flags.signal


def test_release_preset_time_window_flags_imminent_receding_collisions() -> None:
    mon = HazardMonitor(KernelConfig.argus_release())
    near = Actor(3, ActorKind.STATIC, 10.0, 0.0, 0.0, 0.0, 4.9, 2.1)
    mon.evaluate(frame(0, EGO, (near,)))
    r = mon.evaluate(frame(1, EGO, (Actor(3, ActorKind.STATIC, 12.0, 0.0, 0.0, 0.0, 4.9, 2.1),)))
    assert r.collision_frame is not None and r.flags.collision  # receding but within 1.01 s


def test_tracking_mode_follows_a_curved_plan() -> None:
    cfg = KernelConfig().replace(ego_prediction="tracking")
    pts = [(10 * math.sin(k * 0.1), 10 - 10 * math.cos(k * 0.1)) for k in range(1, 30)]
    f = Frame(0, EGO, Trajectory(pts, 10.0), Scene(), NavPoint(0.0, 20.0, math.pi))
    r = HazardMonitor(cfg).evaluate(f)
    assert r.ego.y[-1] > 5.0 and np.all(np.isfinite(r.ego.x))


def test_yellow_light_is_active_only_with_yellow_stop_decel_and_while_the_ego_can_stop() -> None:
    """`KernelConfig.yellow_stop_decel` (SPEC §3 revision 2; on in the default, off in the paper preset): a
    YELLOW light's region is active while v² / 2b ≤ the distance from the ego's front to the line. The
    line is at x = 20. On the paper's region rule; the stop-line rule: test_stop_lines_*."""
    yellow = _sign(SignalKind.TRAFFIC_LIGHT, SignalState.YELLOW)
    assert KernelConfig().yellow_stop_decel == 4.0 and KernelConfig.paper().yellow_stop_decel is None
    opt = KernelConfig.paper().replace(yellow_stop_decel=4.0)
    far = EgoState(0.0, 0.0, 0.0, 10.0)  # front 17.55 m before the line, needs 12.5 m
    near = EgoState(8.0, 0.0, 0.0, 10.0)  # front 9.55 m before it: too late to stop, keep going
    assert not HazardMonitor(KernelConfig.paper()).evaluate(frame(0, far, signals=(yellow,))).flags.signal
    r = HazardMonitor(opt).evaluate(frame(0, far, signals=(yellow,)))
    assert r.flags.signal and r.active_signals == (1,)
    r = HazardMonitor(opt).evaluate(frame(0, near, signals=(yellow,)))
    assert not r.flags.signal and r.active_signals == ()
    green = _sign(SignalKind.TRAFFIC_LIGHT, SignalState.GREEN)
    assert not HazardMonitor(opt).evaluate(frame(0, far, signals=(green,))).flags.signal


# --- stop lines (SPEC §3 revision 2, `KernelConfig.stop_lines`, the default) -------------------------------

PAPER = KernelConfig.paper()


def test_stop_lines_flag_a_stopped_ego_whose_plan_crosses_a_red_line() -> None:
    """The creeping bug of the paper's rule: an ego stopped 0.55 m before a red line, its ADS planning to
    drive on. The region rule sees a stopped ego in the region (speed ≤ ε there): no flag, so control goes
    back to the ADS. The stop-line rule flags the plan, whatever the speed now."""
    red = _sign(SignalKind.TRAFFIC_LIGHT, SignalState.RED)  # line at x = 20
    ego = EgoState(20.0 - 0.55 - 2.45, 0.0, 0.0, 0.0)
    go = frame(0, ego, signals=(red,), ads_speed=8.0)
    assert HazardMonitor().evaluate(go).flags.signal
    assert not HazardMonitor(PAPER).evaluate(go).flags.signal  # the paper's rule: the creeping bug
    wait = frame(0, ego, signals=(red,), ads_speed=0.0)
    assert not HazardMonitor().evaluate(wait).flags.signal  # a plan that stays is not flagged
    green = frame(0, ego, signals=(_sign(SignalKind.TRAFFIC_LIGHT, SignalState.GREEN),), ads_speed=8.0)
    assert not HazardMonitor().evaluate(green).flags.signal


def test_stop_lines_an_approaching_plan_that_stops_before_the_line_is_not_flagged() -> None:
    red = _sign(SignalKind.TRAFFIC_LIGHT, SignalState.RED)
    runs = frame(0, EgoState(0.0, 0.0, 0.0, 10.0), signals=(red,))  # 17.55 m to the line, 30 m in 3 s
    assert HazardMonitor().evaluate(runs).flags.signal
    stops = frame(0, EgoState(10.0, 0.0, 0.0, 5.0), signals=(red,), ads_speed=0.0)  # brakes to 0 in ~2.5 m
    assert not HazardMonitor().evaluate(stops).flags.signal


def test_stop_lines_a_front_already_past_the_line_does_not_cross_it() -> None:
    """An ego that entered on a yellow it could not stop for clears the junction: the light turning red
    with its front past the line does not flag (else it would stop in the junction)."""
    red = _sign(SignalKind.TRAFFIC_LIGHT, SignalState.RED)
    inside = EgoState(20.0 - 2.45 + 0.3, 0.0, 0.0, 8.0)  # front 0.3 m past the line
    assert not HazardMonitor().evaluate(frame(0, inside, signals=(red,))).flags.signal


def test_stop_lines_only_the_lanes_line_binds() -> None:
    """The line spans `stop_region_size` across its lane: an ego in the next lane (3.5 m over) crossing
    the same x is not flagged; one offset by 1 m in its own lane is."""
    red = _sign(SignalKind.TRAFFIC_LIGHT, SignalState.RED)
    assert not HazardMonitor().evaluate(frame(0, EgoState(0.0, 3.5, 0.0, 10.0), signals=(red,))).flags.signal
    assert HazardMonitor().evaluate(frame(0, EgoState(0.0, 1.0, 0.0, 10.0), signals=(red,))).flags.signal


def test_stop_lines_a_stop_sign_binds_until_the_ego_has_stopped_in_its_region() -> None:
    sign = _sign()
    mon = HazardMonitor()
    at_line = EgoState(20.0 - 0.55 - 2.45, 0.0, 0.0, 0.0)  # stopped in the region
    rolling = EgoState(20.0 - 0.55 - 2.45, 0.0, 0.0, 3.0)
    assert mon.evaluate(frame(0, rolling, signals=(sign,))).flags.signal  # rolling through: flagged
    assert not mon.evaluate(frame(1, at_line, signals=(sign,), ads_speed=5.0)).flags.signal  # stopped: obeyed
    assert not mon.evaluate(frame(2, at_line, signals=(sign,), ads_speed=5.0)).flags.signal  # then it may go


def test_crosses_stop_line_geometry() -> None:
    """`crosses_stop_line` on hand-made predictions: a front moving over the line crosses it; one that
    stays before it, or passes 3.5 m to the side of the line's span, does not."""
    import numpy as np

    from argus_kernel.monitor import crosses_stop_line

    x = np.linspace(17.0, 21.0, 61)  # the front goes from 0.55 m before the line to 3.45 m past it
    zeros, ones = np.zeros(61), np.ones(61)
    assert crosses_stop_line(x, zeros, ones, zeros, 2.45, 1.05, 20.0, 0.0, 0.0, 3.0)
    assert not crosses_stop_line(x[:5], zeros[:5], ones[:5], zeros[:5], 2.45, 1.05, 20.0, 0.0, 0.0, 3.0)
    assert not crosses_stop_line(x, zeros + 3.5, ones, zeros, 2.45, 1.05, 20.0, 0.0, 0.0, 3.0)


def test_steady_rows_of_the_rollout_give_the_boxes_trig_bit_for_bit() -> None:
    """The monitor passes ``steady`` (δ = 0) to `Boxes.build`, which then computes one cosine and sine per
    row: a KBM rollout with δ = ±0 must keep each row's heading bit for bit, and the boxes must equal those
    built with the trig of every frame (mixed, all-steady and no-steady rows; signed zeros)."""
    from argus_kernel.prediction import Boxes, predict_constant

    rng = np.random.default_rng(3)
    n = 40
    heading = rng.uniform(-math.pi, math.pi, n)
    heading[:3] = (0.0, -0.0, math.pi)
    delta = np.where(rng.random(n) < 0.5, 0.0, rng.normal(0.0, 0.3, n))
    delta[3:5] = (-0.0, 0.0)
    v, a = rng.uniform(0.0, 20.0, n), rng.normal(0.0, 3.0, n)
    x, y, th, sp = predict_constant(rng.normal(size=n), rng.normal(size=n), heading, v, a, delta,
                                    rng.uniform(2.0, 6.0, n), 0.05, 60)
    steady = delta == 0.0
    assert all(np.array_equal(th[j], np.full(th.shape[1], th[j, 0])) for j in np.flatnonzero(steady))
    for rows in (np.arange(n), np.flatnonzero(steady), np.flatnonzero(~steady)):  # mixed, all, none steady
        got = Boxes.build(x[rows], y[rows], th[rows], 4.5, 2.0, sp[rows], steady=steady[rows])
        want = Boxes.build(x[rows], y[rows], th[rows], 4.5, 2.0, sp[rows])
        assert got.c.tobytes() == want.c.tobytes() and got.s.tobytes() == want.s.tobytes()
