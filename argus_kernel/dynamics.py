"""Vehicle dynamics written once: the kinematic bicycle model and the reference controller.

Paper Eq. KBM: ẋ = v cos θ, ẏ = v sin θ, θ̇ = v tan δ / L, v̇ = a (L = the vehicle's length, paper
§Hazard Monitor). The functions here take an `ops` backend and run unchanged on Python floats (`MATH`),
on numpy arrays (`NUMPY`) and on casadi symbols (`proofs.casadi_ops.CASADI`, verification only), so the
runtime and the casadi verification evaluate the same code (issue 3, "dynamics written once").

The one discrete-time integrator, `kbm_step`, is the *exact* solution of Eq. KBM over a step of length dt
with the controls (a, δ) held (zero-order hold), with the speed stopping at 0 instead of reversing:

* if v + a·dt ≥ 0: v′ = v + a·dt and the distance travelled is ds = v·dt + a·dt²/2;
* else: v′ = 0 and ds = v² / (−2a) (the car stops inside the step and stays);
* the path is an arc of constant curvature κ = tan δ / L: θ′ = θ + κ·ds and the position moves along the
  chord, ds · sinc(κ·ds/2) in direction θ + κ·ds/2.

Because the update is exact, a constant-control rollout over k frames is `kbm_step` with dt = k·frame:
`kbm_rollout` evaluates that for every k at once, vectorised over (actors × frames), with no Python loop
and no accumulated integration error. Every branch is computed in a form that is finite on both sides
(the backends evaluate both sides of `where`), so no division by zero or NaN can arise.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from argus_kernel.floatpath import float_compiled

__all__ = [
    "MATH",
    "NUMPY",
    "SPEED_PROFILE",
    "Ops",
    "kbm_rollout",
    "kbm_step",
    "pure_pursuit",
    "pursuit_controls",
    "pursuit_target",
    "reference_controls",
    "sinc",
    "speed_control",
    "speed_profile",
    "speed_profile_source",
    "step_distance",
]

_SMALL = 1e-9


@dataclass(frozen=True)
class Ops:
    """The operations the dynamics need, for one backend (floats, numpy arrays or casadi symbols)."""

    name: str
    sin: Any
    cos: Any
    tan: Any
    atan2: Any
    sqrt: Any
    fabs: Any
    fmin: Any
    fmax: Any
    where: Any  # where(cond, if_true, if_false); both sides are evaluated

    def clip(self, x: Any, lo: Any, hi: Any) -> Any:
        """min(max(x, lo), hi) with this backend's fmin and fmax (lo ≤ hi)."""
        return self.fmin(self.fmax(x, lo), hi)


def _py_where(cond: Any, a: Any, b: Any) -> Any:
    return a if cond else b


MATH = Ops("math", math.sin, math.cos, math.tan, math.atan2, math.sqrt, abs, min, max, _py_where)
NUMPY = Ops("numpy", np.sin, np.cos, np.tan, np.arctan2, np.sqrt, np.abs, np.minimum, np.maximum, np.where)


def sinc(u: Any, ops: Ops) -> Any:
    """sin(u)/u with sinc(0) = 1 (Taylor branch for |u| < 1e-4, error < 1e-17)."""
    small = ops.fabs(u) < 1e-4
    safe = ops.where(small, 1.0, u)
    return ops.where(small, 1.0 - u * u / 6.0, ops.sin(safe) / safe)


def step_distance(v: Any, a: Any, dt: Any, ops: Ops) -> tuple[Any, Any]:
    """(v′, ds) of the exact constant-acceleration update with a stop at v = 0 (v ≥ 0 assumed)."""
    v_lin = v + a * dt
    stops = v_lin < 0.0
    v_next = ops.where(stops, 0.0, v_lin)
    ds = ops.where(stops, v * v / (2.0 * ops.fmax(-a, _SMALL)), v * dt + 0.5 * a * dt * dt)
    return v_next, ds


def kbm_step(x: Any, y: Any, theta: Any, v: Any, a: Any, delta: Any, L: Any, dt: Any,
             ops: Ops) -> tuple[Any, Any, Any, Any]:
    """One exact zero-order-hold step of paper Eq. KBM (see module docstring); returns (x′, y′, θ′, v′)."""
    kappa = ops.tan(delta) / L
    v_next, ds = step_distance(v, a, dt, ops)
    half = 0.5 * kappa * ds
    chord = ds * sinc(half, ops)
    heading = theta + half
    return x + chord * ops.cos(heading), y + chord * ops.sin(heading), theta + 2.0 * half, v_next


def kbm_rollout(x: Any, y: Any, theta: Any, v: Any, a: Any, delta: Any, L: Any, dt: float,
                horizon: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """States at frames 0 … horizon under constant (a, δ): arrays of shape (*batch, horizon + 1).

    `kbm_step` over the duration k·dt for every k at once (exact for constant controls).
    """
    k = np.arange(horizon + 1, dtype=float) * dt
    col = [np.asarray(q, dtype=float)[..., None] for q in (x, y, theta, v, a, delta, L)]
    xs, ys, ths, vs = kbm_step(col[0], col[1], col[2], col[3], col[4], col[5], col[6], k, NUMPY)
    shape = np.broadcast_shapes(xs.shape, ys.shape, ths.shape, vs.shape)
    if any(q.shape != shape for q in (xs, ys, ths, vs)):
        xs, ys, ths, vs = (np.broadcast_to(q, shape) for q in (xs, ys, ths, vs))
    return xs, ys, ths, vs


def pursuit_target(x: float, y: float, wx: Sequence[float], wy: Sequence[float], lookahead: float,
                   start: int = 0) -> int:
    """The index of the waypoint `pure_pursuit` steers to, on floats: the first one from index ``start``
    on that is at least ``lookahead`` away from (x, y), else the last one."""
    reach = lookahead * lookahead
    last = len(wx) - 1
    for j in range(min(max(start, 0), last), last):
        dxj, dyj = wx[j] - x, wy[j] - y
        if dxj * dxj + dyj * dyj >= reach:
            return j
    return last


def pure_pursuit(x: Any, y: Any, theta: Any, v: Any, wx: Sequence[float], wy: Sequence[float],
                 wv: Sequence[float], L: Any, lookahead: float, kp: float, max_steer: float,
                 a_min: float, a_max: float, ops: Ops) -> tuple[Any, Any]:
    """The reference controller (SPEC §3): pure pursuit on the waypoints + a speed P-controller.

    Target: the first waypoint at least `lookahead` away from (x, y), else the last one (`pursuit_target`
    on floats); the controls towards it are `pursuit_controls`. The target is chosen with a chain of
    `where`s from the last waypoint back to the first, so the same code runs on casadi symbols. (A
    prediction that re-applies the controller keeps its progress along the path instead:
    `prediction.predict_ego_tracking`.)
    """
    n = len(wx)
    if n == 0 or len(wy) != n or len(wv) != n:
        raise ValueError("pure_pursuit needs at least one waypoint and one speed per waypoint")
    tx, ty, tv = wx[n - 1], wy[n - 1], wv[n - 1]
    if ops is MATH:  # floats: the chain below selects the first far waypoint, so stop at it
        j = pursuit_target(x, y, wx, wy, lookahead)
        tx, ty, tv = wx[j], wy[j], wv[j]
    else:
        for j in range(n - 2, -1, -1):
            dxj, dyj = wx[j] - x, wy[j] - y
            far = dxj * dxj + dyj * dyj >= lookahead * lookahead
            tx, ty, tv = ops.where(far, wx[j], tx), ops.where(far, wy[j], ty), ops.where(far, wv[j], tv)
    return pursuit_controls(x, y, theta, v, tx, ty, tv, L, kp, max_steer, a_min, a_max, ops)


def pursuit_controls(x: Any, y: Any, theta: Any, v: Any, tx: Any, ty: Any, tv: Any, L: Any, kp: float,
                     max_steer: float, a_min: float, a_max: float, ops: Ops) -> tuple[Any, Any]:
    """(a, δ) of the reference controller towards the target waypoint (tx, ty) with desired speed tv
    (SPEC §3). Steering δ = atan2(2 L sin α, d) with α the bearing of the target relative to θ and d its
    distance, clipped to ±max_steer. Acceleration a = kp · (tv − v), clipped to [a_min, a_max]."""
    dx, dy = tx - x, ty - y
    dist = ops.sqrt(dx * dx + dy * dy + _SMALL * _SMALL)
    alpha = ops.atan2(dy, dx) - theta
    delta = ops.clip(ops.atan2(2.0 * L * ops.sin(alpha), dist), -max_steer, max_steer)
    return speed_control(v, tv, kp, a_min, a_max, ops), delta


def speed_control(v: Any, tv: Any, kp: float, a_min: float, a_max: float, ops: Ops) -> Any:
    """The reference controller's speed P-controller (SPEC §3): a = kp · (tv − v), clipped to [a_min, a_max]."""
    return ops.clip(kp * (tv - v), a_min, a_max)


def speed_profile_source(v: float, tv: float, kp: float, a_min: float, a_max: float, dt: float,
                         steps: int) -> tuple[list[float], list[float]]:
    """Speeds and distances driven, at frames 0 … steps, of the reference controller holding the desired
    speed ``tv`` (floats): `speed_control` and the exact update `step_distance` at every step, i.e. the
    longitudinal part of a tracking prediction whose waypoints all ask for ``tv`` (the steering does not
    change the speed). Once the speed is a fixed point of the step (it has reached ``tv`` exactly, or 0 with
    no acceleration) the rest is that speed, without computing it.

    This is the definition; the runtime calls `speed_profile`, this loop compiled for floats
    (`argus_kernel.floatpath`: the same floats, without the calls)."""
    speeds, dist = [v], [0.0]
    driven = 0.0
    for k in range(steps):
        a = speed_control(v, tv, kp, a_min, a_max, MATH)
        if a == 0.0 and v >= 0.0:  # a fixed point: v′ = v, and every later step drives v·dt
            ds = v * dt
            for _ in range(steps - k):
                driven += ds
                speeds.append(v)
                dist.append(driven)
            break
        v, ds = step_distance(v, a, dt, MATH)
        driven += ds
        speeds.append(v)
        dist.append(driven)
    return speeds, dist


#: `speed_profile_source` compiled for floats (`argus_kernel.floatpath`), and the function the runtime calls.
SPEED_PROFILE = float_compiled(speed_profile_source, MATH, "MATH", inline=(speed_control, step_distance), methods=Ops,
                               name="speed_profile")
speed_profile = SPEED_PROFILE.call


def reference_controls(x: float, y: float, theta: float, v: float, waypoints: np.ndarray,
                       speeds: np.ndarray, L: float, lookahead: float, kp: float, max_steer: float,
                       a_min: float, a_max: float) -> tuple[float, float]:
    """`pure_pursuit` on floats for one ego state (the runtime's fast path; same function, MATH backend)."""
    wx = waypoints[:, 0].tolist()
    wy = waypoints[:, 1].tolist()
    wv = speeds.tolist()
    a, d = pure_pursuit(x, y, theta, v, wx, wy, wv, L, lookahead, kp, max_steer, a_min, a_max, MATH)
    return float(a), float(d)
