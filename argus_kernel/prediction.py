"""Motion prediction of the hazard monitor (paper §Hazard Monitor "Motion Prediction"; SPEC §3).

Everything is vectorised over (actors × frames i = t … t+H) with `argus_kernel.dynamics.kbm_rollout`
(the exact constant-control KBM solution), no Python loop over frames.

* Ego: the kinematic bicycle model from the ego state; mode "paper" holds the (a, δ) that the reference
  controller parses from the ADS trajectory at frame t; mode "tracking" re-applies the controller at every
  predicted step (a loop over frames, by nature).
* Vehicles: (a, δ) estimated per actor id from the previous frame: a = (v_t − v_{t−1})/dt and δ from the
  yaw rate, δ = atan(L · Δθ / ds) with Δθ = wrap(θ_t − θ_{t−1}) and ds = (v_{t−1} + v_t)·dt/2 the distance
  the exact KBM step covers; an actor first seen (or not seen at t−1) gets a = δ = 0.
* Pedestrians: constant speed along the heading. Static obstacles: fixed.
* Enlargement: length and width × (1 + (k − 1)(i − t)/H), k per kind (SPEC §3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from argus_kernel.dynamics import (
    MATH,
    Ops,
    kbm_rollout,
    kbm_step,
    pursuit_controls,
    pursuit_target,
    sinc,
    speed_control,
    step_distance,
)
from argus_kernel.floatpath import float_compiled

__all__ = [
    "KIND_CODES",
    "PREDICT_EGO_TRACKING",
    "Boxes",
    "enlargement",
    "estimate_vehicle_controls",
    "predict_ego_tracking",
    "predict_ego_tracking_source",
    "wrap_angle",
]

#: Integer codes of actor kinds inside the monitor's arrays.
KIND_CODES = {"vehicle": 0, "pedestrian": 1, "static": 2}


def wrap_angle(a: float) -> float:
    """a wrapped into [−π, π)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Boxes:
    """Oriented boxes as broadcastable arrays: centre, cos/sin of heading, half length / width, speed."""

    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    c: np.ndarray
    s: np.ndarray
    hl: np.ndarray
    hw: np.ndarray
    v: np.ndarray

    @classmethod
    def build(cls, x: np.ndarray, y: np.ndarray, heading: np.ndarray, length: np.ndarray,
              width: np.ndarray, v: np.ndarray, steady: np.ndarray | None = None) -> Boxes:
        """Boxes with centres (x, y), heading (rad), full length and width (m) and speed (m/s); all broadcast.
        ``steady``: per row of a 2-d ``heading`` (rows × frames), True where that row holds one value (an
        actor predicted with δ = 0 keeps its heading bit for bit); the cosine and sine of such a row are
        computed once and repeated (the same floats, a fraction of the work for static and straight-driving
        actors)."""
        if steady is None or heading.ndim != 2 or not steady.any():
            return cls(x, y, heading, np.cos(heading), np.sin(heading), 0.5 * length, 0.5 * width, v)
        frames = heading.shape[1]
        first = heading[:, :1]
        c = np.repeat(np.cos(first), frames, axis=1)
        s = np.repeat(np.sin(first), frames, axis=1)
        if not steady.all():
            turning = np.flatnonzero(~steady)
            c[turning] = np.cos(heading[turning])
            s[turning] = np.sin(heading[turning])
        return cls(x, y, heading, c, s, 0.5 * length, 0.5 * width, v)

    def frame(self, i: int) -> tuple[float, float, float, float, float]:
        """(x, y, heading, length, width) of a single-series box at horizon index i."""
        return (float(self.x[..., i]), float(self.y[..., i]), float(self.heading[..., i]),
                float(2.0 * np.broadcast_to(self.hl, self.x.shape)[..., i]),
                float(2.0 * np.broadcast_to(self.hw, self.x.shape)[..., i]))


def enlargement(k: float | np.ndarray, horizon: int) -> np.ndarray:
    """Size factor 1 + (k − 1) · i / H for i = 0 … H (SPEC §3); k may be an array (per actor)."""
    ramp = np.arange(horizon + 1, dtype=float) / float(horizon)
    return 1.0 + (np.asarray(k, dtype=float)[..., None] - 1.0) * ramp


def estimate_vehicle_controls(v: float, v_prev: float, heading: float, heading_prev: float, length: float,
                              dt: float, max_steer: float) -> tuple[float, float]:
    """(a, δ) of a vehicle from two consecutive frames (SPEC §3; exact for the KBM step, see module doc)."""
    a = (v - v_prev) / dt
    ds = 0.5 * (v + v_prev) * dt
    if ds <= 1e-9:
        return a, 0.0
    delta = math.atan(length * wrap_angle(heading - heading_prev) / ds)
    return a, max(-max_steer, min(max_steer, delta))


def predict_ego_tracking_source(x: float, y: float, theta: float, v: float, waypoints: np.ndarray,
                                speeds: np.ndarray, L: float, dt: float, horizon: int, lookahead: float, kp: float,
                                max_steer: float, a_min: float, a_max: float) -> tuple[np.ndarray, ...]:
    """Mode "tracking": the reference controller re-applied at every predicted step (SPEC §3;
    docs/specification.md §3).

    The controller's progress along the path is kept: each step's target search starts at the waypoint
    the step before steered to (`pursuit_target`), so waypoints already passed are not steered to again.
    (Searching from the first waypoint at every step, the first waypoint would become the target again
    once the ego is the look-ahead past it, and the prediction would run straight on through the path's
    bends.) The first step is `reference_controls`, the controller on the whole path.

    This is the definition; the runtime calls `predict_ego_tracking`, this loop compiled for floats
    (`argus_kernel.floatpath`: the same floats, without the calls)."""
    wx, wy, wv = waypoints[:, 0].tolist(), waypoints[:, 1].tolist(), speeds.tolist()
    px, py, ph, pv = float(x), float(y), float(theta), float(v)
    states = [(px, py, ph, pv)]
    target = 0
    for k in range(horizon):
        target = pursuit_target(px, py, wx, wy, lookahead, target)
        a, d = pursuit_controls(px, py, ph, pv, wx[target], wy[target], wv[target], L, kp, max_steer, a_min, a_max,
                                MATH)
        after = kbm_step(px, py, ph, pv, a, d, L, dt, MATH)
        if after[3] == 0.0 and _same(after, (px, py, ph, pv)):
            # a fixed point of the step (stopped, and the controller does not start it again): the step
            # is a function of the state and the target alone, and the target of an unchanged state is
            # unchanged, so every later state is this one, bit for bit
            states.extend([(px, py, ph, pv)] * (horizon - k))
            break
        px, py, ph, pv = after
        states.append(after)
    out = np.array(states, dtype=np.float64).T  # (4, horizon + 1), filled in one call
    return out[0], out[1], out[2], out[3]


def _same(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    """Whether two states are the same floats bit for bit (== alone equates 0.0 and −0.0)."""
    return all(p == q and math.copysign(1.0, p) == math.copysign(1.0, q) for p, q in zip(a, b, strict=True))


#: `predict_ego_tracking_source` compiled for floats (`argus_kernel.floatpath`), and the function the
#: runtime calls.
PREDICT_EGO_TRACKING = float_compiled(predict_ego_tracking_source, MATH, "MATH", methods=Ops,
                                      inline=(pursuit_controls, kbm_step, speed_control, step_distance, sinc),
                                      name="predict_ego_tracking")
predict_ego_tracking = PREDICT_EGO_TRACKING.call


def predict_constant(x: np.ndarray, y: np.ndarray, heading: np.ndarray, v: np.ndarray, a: np.ndarray,
                     delta: np.ndarray, L: np.ndarray, dt: float,
                     horizon: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Constant-control KBM predictions (actors × frames) via the exact closed form."""
    return kbm_rollout(x, y, heading, v, a, delta, L, dt, horizon)
