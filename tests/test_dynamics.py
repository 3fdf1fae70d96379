"""Dynamics written once (issue 3 item 2): the KBM and the reference controller on floats, numpy and casadi."""

from __future__ import annotations

import itertools
import math

import casadi as ca
import numpy as np
import pytest
from argus_kernel.proofs.casadi_ops import CASADI, kbm_step_function, pure_pursuit_function
from argus_kernel.properties.profiles import load_profile
from hypothesis import given
from hypothesis import strategies as st

from argus_kernel.dynamics import MATH, NUMPY, kbm_rollout, kbm_step, pure_pursuit, step_distance

load_profile()


def _random_states(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([
        rng.uniform(-80, 80, n), rng.uniform(-80, 80, n), rng.uniform(-math.pi, math.pi, n),
        rng.uniform(0, 25, n), rng.uniform(-10, 5, n), rng.uniform(-0.6, 0.6, n),
        rng.uniform(0.5, 6.0, n), rng.choice([0.05, 0.5, 3.0], n),
    ])


def test_kbm_numpy_math_and_casadi_agree_to_1e_12() -> None:
    f = kbm_step_function()
    rows = _random_states(3000, 1)
    vec = np.array(kbm_step(*rows.T, NUMPY))
    for k, row in enumerate(rows):
        cas = np.array([float(o) for o in f(*row)])
        scal = np.array(kbm_step(*row, MATH), dtype=float)
        assert np.max(np.abs(cas - vec[:, k])) <= 1e-12
        assert np.max(np.abs(scal - vec[:, k])) <= 1e-12


def test_kbm_casadi_jacobian_matches_finite_differences() -> None:
    sym = [ca.SX.sym(n) for n in ("x", "y", "theta", "v", "a", "delta")]
    L, dt = 4.9, 0.05
    out = ca.vertcat(*kbm_step(*sym, L, dt, CASADI))
    jac = ca.Function("J", sym, [ca.jacobian(out, ca.vertcat(*sym))])
    rng = np.random.default_rng(2)
    for _ in range(200):
        p = np.array([rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-3, 3), rng.uniform(1, 20),
                      rng.uniform(-5, 4), rng.uniform(-0.5, 0.5)])
        J = np.array(jac(*p))
        h = 1e-6
        fd = np.zeros((4, 6))
        for j in range(6):
            e = np.zeros(6)
            e[j] = h
            fd[:, j] = (np.array(kbm_step(*(p + e), L, dt, MATH)) - np.array(kbm_step(*(p - e), L, dt, MATH))) / (2 * h)
        assert np.allclose(J, fd, rtol=1e-6, atol=1e-7)


def test_kbm_rollout_equals_iterated_step() -> None:
    rows = _random_states(50, 3)
    for x, y, th, v, a, d, L, _ in rows:
        xs, ys, ths, vs = kbm_rollout(x, y, th, v, a, d, L, 0.05, 60)
        state = (x, y, th, v)
        for k in range(1, 61):
            state = kbm_step(*state, a, d, L, 0.05, MATH)
            assert abs(xs[k] - state[0]) < 1e-9 and abs(ys[k] - state[1]) < 1e-9
            assert abs(ths[k] - state[2]) < 1e-12 and abs(vs[k] - state[3]) < 1e-12


@given(v=st.floats(0, 40), a=st.floats(-50, 20), dt=st.floats(1e-4, 5))
def test_speed_never_below_zero_and_distance_never_negative(v: float, a: float, dt: float) -> None:
    v1, ds = step_distance(v, a, dt, MATH)
    assert v1 >= 0.0 and ds >= 0.0
    if v + a * dt < 0:
        assert v1 == 0.0 and ds == pytest.approx(v * v / (-2 * a))


def test_straight_line_and_circle_are_exact() -> None:
    x, y, th, v = kbm_step(0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 4.0, 1.0, MATH)
    assert (x, y, th, v) == (10.0, 0.0, 0.0, 10.0)
    # a quarter circle of radius R = L / tan δ
    L, delta = 4.0, 0.3
    R = L / math.tan(delta)
    t = (math.pi / 2) * R / 10.0
    x, y, th, _ = kbm_step(0.0, 0.0, 0.0, 10.0, 0.0, delta, L, t, MATH)
    assert x == pytest.approx(R, abs=1e-9) and y == pytest.approx(R, abs=1e-9) and th == pytest.approx(math.pi / 2)


def test_pure_pursuit_numpy_and_casadi_agree() -> None:
    wx, wy, wv = [2.0, 5.0, 9.0, 14.0], [0.5, 1.5, 3.0, 5.0], [5.0, 6.0, 7.0, 8.0]
    kw = dict(lookahead=4.0, kp=1.0, max_steer=0.6, a_min=-8.0, a_max=4.0)
    f = pure_pursuit_function(wx, wy, wv, **kw)
    rng = np.random.default_rng(4)
    for _ in range(500):
        s = [rng.uniform(-5, 10), rng.uniform(-5, 5), rng.uniform(-1, 1), rng.uniform(0, 15), 4.9]
        a_c, d_c = (float(o) for o in f(*s))
        a_m, d_m = pure_pursuit(*s[:4], wx, wy, wv, s[4], kw["lookahead"], kw["kp"], kw["max_steer"],
                                kw["a_min"], kw["a_max"], MATH)
        assert abs(a_c - a_m) <= 1e-12 and abs(d_c - d_m) <= 1e-12
        assert -0.6 <= d_m <= 0.6 and -8.0 <= a_m <= 4.0


def test_pure_pursuit_goes_straight_on_a_straight_path() -> None:
    a, d = pure_pursuit(0.0, 0.0, 0.0, 5.0, [2.0, 6.0, 10.0], [0.0, 0.0, 0.0], [5.0, 5.0, 5.0], 4.9,
                        4.0, 1.0, 0.6, -8.0, 4.0, MATH)
    assert a == 0.0 and d == 0.0


# --------------------------------------------------------------------------- the tracking prediction


def _bend(n: int = 16, straight: float = 10.0, radius: float = 20.0, spacing: float = 2.5) -> np.ndarray:
    """Waypoints from 2.5 m ahead: ``straight`` m along +x, then a left arc of ``radius``."""
    pts = []
    for q in np.arange(1, n + 1) * spacing:
        u = max(q - straight, 0.0) / radius
        pts.append((min(q, straight) + radius * math.sin(u), radius * (1.0 - math.cos(u))))
    return np.array(pts)


def _tracking_loop(state: tuple[float, float, float, float], wps: np.ndarray, speed: float,
                   horizon: int = 60) -> np.ndarray:
    """The oracle: the controller re-applied at every step, every step computed (no early exit), the
    target searched from the last step's target on."""
    from argus_kernel.dynamics import pursuit_controls, pursuit_target

    wx, wy = wps[:, 0].tolist(), wps[:, 1].tolist()
    states, target = [state], 0
    for _ in range(horizon):
        target = pursuit_target(state[0], state[1], wx, wy, 4.0, target)
        a, d = pursuit_controls(*state, wx[target], wy[target], speed, 4.9, 1.0, 0.6, -6.0, 3.0, MATH)
        state = kbm_step(*state, a, d, 4.9, 0.05, MATH)
        states.append(state)
    return np.array(states).T


@pytest.mark.parametrize("v0", [0.0, 2.0, 8.0])
@pytest.mark.parametrize("speed", [0.0, 3.0, 8.0, 14.0])
def test_tracking_prediction_equals_the_step_by_step_loop(v0: float, speed: float) -> None:
    """`predict_ego_tracking` stops computing once the predicted ego stands still for good (a fixed point
    of the step): its states must still be those of every step computed, bit for bit."""
    from argus_kernel.prediction import predict_ego_tracking

    wps = _bend()
    got = np.array(predict_ego_tracking(0.0, 0.0, 0.0, v0, wps, np.full(wps.shape[0], speed), 4.9, 0.05, 60,
                                        4.0, 1.0, 0.6, -6.0, 3.0))
    want = _tracking_loop((0.0, 0.0, 0.0, v0), wps, speed)
    assert got.shape == want.shape == (4, 61)
    assert np.array_equal(got, want) and np.array_equal(np.signbit(got), np.signbit(want))


def test_tracking_prediction_follows_the_bend_after_the_first_waypoints() -> None:
    """The controller's progress along the path is kept: once the ego is the look-ahead past the first
    waypoint, that waypoint must not become the target again (the prediction would run straight on
    through the bend: 4 m off the path after 3 s on this one)."""
    from argus_kernel.prediction import predict_ego_tracking

    wps = _bend()
    x, y, _, _ = predict_ego_tracking(0.0, 0.0, 0.0, 8.0, wps, np.full(wps.shape[0], 8.0), 4.9, 0.05, 60,
                                      4.0, 1.0, 0.6, -6.0, 3.0)
    line = np.vstack([[0.0, 0.0], wps])
    dense = np.vstack([np.linspace(p, q, 26)[:-1] for p, q in itertools.pairwise(line)])
    off = [float(np.min(np.hypot(dense[:, 0] - px, dense[:, 1] - py))) for px, py in zip(x, y, strict=True)]
    assert max(off) < 0.5  # within 0.5 m of the path at every frame (the old search: 4 m off at 3 s)
    assert y[-1] > 4.0  # it turned with the bend


@pytest.mark.parametrize("v0", [0.0, 2.0, 8.0])
@pytest.mark.parametrize("speed", [0.0, 2.0, 3.0, 8.0, 14.0])
def test_speed_profile_is_the_tracking_predictions_speed_bit_for_bit(v0: float, speed: float) -> None:
    """`speed_profile` is the longitudinal part of the tracking prediction (the same `speed_control` and
    `step_distance`); its fixed-point shortcut (speed reached exactly, or standing) changes nothing."""
    from argus_kernel.dynamics import speed_profile
    from argus_kernel.prediction import predict_ego_tracking

    wps = _bend()
    _, _, _, v = predict_ego_tracking(0.0, 0.0, 0.0, v0, wps, np.full(wps.shape[0], speed), 4.9, 0.05, 60,
                                      4.0, 1.0, 0.6, -6.0, 3.0)
    speeds, dist = speed_profile(v0, speed, 1.0, -6.0, 3.0, 0.05, 60)
    assert np.array_equal(np.array(speeds), v)
    assert len(dist) == 61 and dist[0] == 0.0 and all(b >= a for a, b in itertools.pairwise(dist))
    want = [0.0]
    for k in range(60):  # the distances of the step-by-step update, summed in the same order
        want.append(want[-1] + step_distance(v[k], min(max(1.0 * (speed - v[k]), -6.0), 3.0), 0.05, MATH)[1])
    assert dist == want
