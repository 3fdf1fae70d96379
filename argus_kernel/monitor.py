"""The hazard monitor (paper §Hazard Monitor "Hazard Evaluation", Eqs. tcoll, signal, stall, buffer; SPEC §3).

`HazardMonitor.evaluate(frame)` predicts the ego along the ADS trajectory and the traffic over frames
t … t+H (`argus_kernel.prediction`), then evaluates:

* C^t = the least absolute frame i ∈ [t, t+H] at which the (enlarged) ego box meets a vehicle, pedestrian
  or static box (paper Eq. tcoll); collision flag = C^t is not None and (C^{t−1} is None or C^t ≤ C^{t−1})
  (paper Eq. buffer). With `collision_time_window` set (release preset, SPEC §7) a collision predicted
  within that time of frame t also sets the flag.
* Stop-signal regions: a `stop_region_size` square lying before the stop line, on the signal's direction
  of travel. A stop sign's region is active until the ego's box at frame t meets it with speed < ε (then
  it is deactivated for the rest of this monitor's run); a traffic light's region is active while RED.
  Signal flag = some active region is met by the predicted ego boxes and the predicted ego speed is > ε at
  every frame where it is met (paper Eq. signal; `KernelConfig.paper()`). With `KernelConfig.stop_lines`
  (the default, SPEC §3 revision 2) a light binds while RED, and while YELLOW as long as the ego can still
  stop before its line (`yellow_stop_decel`); a stop sign binds until the ego has stopped in its region;
  signal flag = the predicted ego front crosses a binding line within the horizon (`crosses_stop_line`),
  whatever the ego's speed now: a stopped ego whose plan goes on is flagged, so it never gets control back.
* Stall flag = ego speed at t < ε and the ego box at t meets no stop-signal region, active or not (paper
  Eq. stall, ValidStop).

Runtime imports: standard library and numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from argus_kernel.columns import PREDICTION_COLUMNS
from argus_kernel.columns import ActorColumn as Col
from argus_kernel.config import KernelConfig
from argus_kernel.control import HazardFlags
from argus_kernel.dynamics import reference_controls
from argus_kernel.geometry import obb_overlap
from argus_kernel.prediction import (
    KIND_CODES,
    Boxes,
    enlargement,
    estimate_vehicle_controls,
    predict_constant,
    predict_ego_tracking,
)
from argus_kernel.scene import ActorKind, Frame, SignalKind, SignalState

__all__ = ["HazardMonitor", "MonitorResult", "collision_rule", "crosses_stop_line", "recovery_flags", "stop_region"]

_OBEYED_MAX = 1024
"""Stop signs remembered as obeyed (SPEC §3: deactivated for the run); beyond this many the oldest is
forgotten and binds again if it is seen again (conservative), so memory stays bounded (SPEC §6)."""

_VEHICLE, _PEDESTRIAN, _STATIC = KIND_CODES["vehicle"], KIND_CODES["pedestrian"], KIND_CODES["static"]


def _kind_code(kind: object) -> int:
    """The `KIND_CODES` code of an actor kind by identity (an enum's ``__hash__`` runs in Python); an
    unknown kind counts as a vehicle (the kernel never lets one through its input check)."""
    if kind is ActorKind.VEHICLE:
        return _VEHICLE
    if kind is ActorKind.STATIC:
        return _STATIC
    if kind is ActorKind.PEDESTRIAN:
        return _PEDESTRIAN
    return _VEHICLE


def collision_rule(has_c: bool, c: int, has_prev: bool, prev: int, t: int, window: int) -> bool:
    """The collision flag of paper Eq. buffer, I(C^t ≤ C^{t−1}), with C^t = c if has_c else None and
    C^{t−1} = prev if has_prev else None; a window ≥ 0 (release preset, SPEC §7) also flags a collision
    predicted within `window` frames of t. Kept in the z3 translator's subset: `proofs/monitor_claims.py`
    proves the F-b lemma about this very function."""
    if not has_c:
        return False
    if not has_prev:
        return True
    if c <= prev:
        return True
    return window >= 0 and c - t <= window


def stop_region(x: float, y: float, heading: float, size: float) -> tuple[float, float, float, float, float]:
    """The influence region of a stop signal (SPEC §3): the size × size square that ends at the stop line
    (centre (x, y)) and lies behind it against the direction of travel `heading`; as (x, y, θ, L, W)."""
    return (x - 0.5 * size * math.cos(heading), y - 0.5 * size * math.sin(heading), heading, size, size)


@dataclass(frozen=True)
class MonitorResult:
    """One frame's hazard evaluation of the ADS trajectory.

    `overlap[j, i]` is True when the ego box meets actor j's box at frame t + i. `colliders` lists the ids
    of every actor predicted to meet the ego within the horizon, ordered by first frame
    (`collider_frames`, absolute), which the mitigator adds as leaders (SPEC §4).
    """

    t: int
    flags: HazardFlags
    collision_frame: int | None
    previous_collision_frame: int | None
    colliders: tuple[int | str, ...]
    collider_frames: tuple[int, ...]
    ego: Boxes
    actors: Boxes
    actor_ids: tuple[int | str, ...]
    actor_kinds: np.ndarray
    overlap: np.ndarray
    ego_controls: tuple[float, float]
    active_signals: tuple[int | str, ...]
    violated_signals: tuple[int | str, ...]
    in_region: bool
    notes: tuple[str, ...] = field(default=())

    def to_json(self) -> dict[str, Any]:
        """The audit-relevant part (SPEC §1 Decision.record)."""
        return {
            "t": self.t,
            "flags": {"collision": self.flags.collision, "signal": self.flags.signal, "stall": self.flags.stall},
            "collision_frame": self.collision_frame,
            "previous_collision_frame": self.previous_collision_frame,
            "colliders": list(self.colliders),
            "collider_frames": list(self.collider_frames),
            "ego_controls": list(self.ego_controls),
            "active_signals": list(self.active_signals),
            "violated_signals": list(self.violated_signals),
            "in_region": self.in_region,
            "notes": list(self.notes),
        }


class HazardMonitor:
    """Stateful across frames: the previous frame's actor states (for (a, δ)), C^{t−1}, and the stop signs
    already obeyed. `reset()` forgets all three."""

    def __init__(self, config: KernelConfig | None = None) -> None:
        self.config = config or KernelConfig()
        cfg = self.config
        H = cfg.horizon
        self._grow = enlargement(np.array([cfg.enlarge_vehicle, cfg.enlarge_pedestrian, cfg.enlarge_static]), H)
        self._grow_ego = enlargement(cfg.enlarge_ego, H)
        self._window_frames = (-1 if cfg.collision_time_window is None
                               else math.floor(cfg.collision_time_window / cfg.dt + 1e-9))
        self.reset()

    def reset(self) -> None:
        """Forget everything from earlier frames: previous actor states, C^{t−1} and the stop signs obeyed."""
        self._prev: dict[int | str, tuple[int, float, float]] = {}
        self._prev_c: int | None = None
        self._obeyed: dict[int | str, None] = {}  # insertion-ordered: the oldest is forgotten first

    def forget_history(self) -> None:
        """After a gap in the frames (SPEC §6 sequencing): forget what needs consecutive frames (the actors'
        previous states, C^{t−1}); the stop signs already obeyed stay obeyed."""
        self._prev = {}
        self._prev_c = None

    # -- the state the gate's caller may audit ------------------------------------------------------------
    def state_json(self) -> dict[str, Any]:
        """The monitor's memory of earlier frames, as the audit record shows it (C^{t−1}, obeyed stop signs,
        each actor's previous frame, speed and heading)."""
        return {
            "previous_collision_frame": self._prev_c,
            "obeyed_stop_signs": sorted(self._obeyed, key=repr),  # the ids, sorted
            "previous_actors": [[k, *v] for k, v in sorted(self._prev.items(), key=lambda kv: repr(kv[0]))],
        }

    # -- evaluation -----------------------------------------------------------------------------------------
    def _ego_controls(self, frame: Frame) -> tuple[tuple[float, float], np.ndarray, np.ndarray, bool]:
        """(a, δ) the reference controller parses from the ADS trajectory at frame t (mode "paper")."""
        cfg, ego, ads = self.config, frame.ego, frame.ads
        wps = ads.waypoints
        speeds = ads.speeds()
        ok = wps.shape[0] > 0 and bool(np.isfinite(wps).all()) and bool(np.isfinite(speeds).all())
        if not ok:
            return (0.0, 0.0), wps, speeds, False
        controls = reference_controls(ego.x, ego.y, ego.heading, ego.speed, wps, speeds, ego.length,
                                      cfg.pp_lookahead, cfg.speed_kp, cfg.max_steer, -cfg.ref_max_brake,
                                      cfg.ref_max_accel)
        return controls, wps, speeds, True

    def _predict(self, frame: Frame) -> tuple[Boxes, Boxes, tuple[float, float], tuple[int | str, ...],
                                               np.ndarray, list[str]]:
        """Ego (row 0) and actors (rows 1…) in one vectorised constant-control rollout (SPEC §3)."""
        cfg = self.config
        ego = frame.ego
        actors = frame.scene.actors
        t, dt, H = frame.t, cfg.dt, cfg.horizon
        notes: list[str] = []
        controls, wps, speeds, ok = self._ego_controls(frame)
        if not ok:
            notes.append("ADS trajectory unusable: ego predicted with a = δ = 0")
        n = len(actors)
        ids = tuple(a.id for a in actors)
        codes = [_kind_code(a.kind) for a in actors]
        kinds = np.array(codes, dtype=np.int64)
        table = [(ego.x, ego.y, ego.heading, ego.speed, ego.length, ego.width, controls[0], controls[1])]
        prev = self._prev
        steer_max = cfg.actor_max_steer
        before = t - 1
        for a, k in zip(actors, codes, strict=True):
            if k == _VEHICLE:
                p = prev.get(a.id)
                if p is not None and p[0] == before:
                    acc, steer = estimate_vehicle_controls(a.speed, p[1], a.heading, p[2], a.length, dt, steer_max)
                    table.append((a.x, a.y, a.heading, a.speed, a.length, a.width, acc, steer))
                    continue
            table.append((a.x, a.y, a.heading, 0.0 if k == _STATIC else a.speed, a.length, a.width, 0.0, 0.0))
        rows = np.array(table, dtype=np.float64).reshape(n + 1, PREDICTION_COLUMNS)
        self._next_prev = {a.id: (t, a.speed, a.heading) for a in actors}
        x, y, th, v = predict_constant(rows[:, Col.X], rows[:, Col.Y], rows[:, Col.HEADING], rows[:, Col.SPEED],
                                       rows[:, Col.ACCEL], rows[:, Col.STEER], rows[:, Col.LENGTH], dt, H)
        if cfg.ego_prediction == "tracking" and ok:
            ex, ey, eth, ev = predict_ego_tracking(ego.x, ego.y, ego.heading, ego.speed, wps, speeds, ego.length,
                                                   dt, H, cfg.pp_lookahead, cfg.speed_kp, cfg.max_steer,
                                                   -cfg.ref_max_brake, cfg.ref_max_accel)
        else:
            ex, ey, eth, ev = x[0], y[0], th[0], v[0]
        g = self._grow_ego
        ego_boxes = Boxes.build(ex, ey, eth, ego.length * g, ego.width * g, ev)
        grow = self._grow[kinds]
        # δ = 0: the rollout keeps the heading θ + 2·(±0) = θ at every frame (`kbm_step`), bit for bit
        actor_boxes = Boxes.build(x[1:], y[1:], th[1:], rows[1:, Col.LENGTH, None] * grow,
                                  rows[1:, Col.WIDTH, None] * grow, v[1:], steady=rows[1:, Col.STEER] == 0.0)
        return ego_boxes, actor_boxes, controls, ids, kinds, notes

    def evaluate(self, frame: Frame) -> MonitorResult:
        """The flags, C^t, predicted boxes and predicted colliders of this frame's ADS trajectory."""
        cfg = self.config
        t, eps = frame.t, cfg.epsilon
        ego, actors, controls, ids, kinds, notes = self._predict(frame)

        # collision hazard (paper Eq. tcoll and Eq. buffer)
        overlap = obb_overlap(ego.x, ego.y, ego.c, ego.s, ego.hl, ego.hw,
                                   actors.x, actors.y, actors.c, actors.s, actors.hl, actors.hw)
        any_frame = overlap.any(axis=0) if len(ids) else np.zeros(cfg.horizon + 1, dtype=bool)
        c_t: int | None = None
        colliders: tuple[int | str, ...] = ()
        collider_frames: tuple[int, ...] = ()
        if any_frame.any():
            c_t = t + int(np.argmax(any_frame))
            hit = overlap.any(axis=1)
            first = np.argmax(overlap, axis=1)
            order = sorted((int(first[j]), j) for j in np.flatnonzero(hit))
            colliders = tuple(ids[j] for _, j in order)
            collider_frames = tuple(t + f for f, _ in order)
        prev_c = self._prev_c
        collision = collision_rule(c_t is not None, c_t or 0, prev_c is not None, prev_c or 0, t,
                                   self._window_frames)

        # stop-signal hazard (paper Eq. signal) and stall hazard (paper Eq. stall)
        ego_now = (frame.ego.x, frame.ego.y, frame.ego.heading, frame.ego.length, frame.ego.width)
        in_region = False
        active: list[int | str] = []
        violated: list[int | str] = []
        for sig in frame.scene.stop_signals:
            rx, ry, rh, rl, rw = stop_region(sig.x, sig.y, sig.heading, cfg.stop_region_size)
            cr, sr = math.cos(rh), math.sin(rh)
            now = bool(obb_overlap(ego_now[0], ego_now[1], math.cos(ego_now[2]), math.sin(ego_now[2]),
                                   0.5 * ego_now[3], 0.5 * ego_now[4], rx, ry, cr, sr, 0.5 * rl, 0.5 * rw))
            in_region = in_region or now
            if sig.kind == SignalKind.STOP_SIGN:
                if now and frame.ego.speed < eps:
                    self._obeyed.pop(sig.id, None)
                    self._obeyed[sig.id] = None
                    if len(self._obeyed) > _OBEYED_MAX:  # bounded memory (SPEC §6): forget the oldest;
                        del self._obeyed[next(iter(self._obeyed))]  # it binds again if seen again
                is_active = sig.id not in self._obeyed
            else:
                is_active = sig.state == SignalState.RED or (
                    sig.state == SignalState.YELLOW and _can_stop_before(frame, sig.x, sig.y, sig.heading,
                                                                         cfg.yellow_stop_decel))
            if not is_active:
                continue
            active.append(sig.id)
            if cfg.stop_lines:  # SPEC §3 revision 2: the plan crosses a binding line, whatever the speed now
                if crosses_stop_line(ego.x, ego.y, ego.c, ego.s, 0.5 * frame.ego.length, 0.5 * frame.ego.width,
                                     sig.x, sig.y, sig.heading, cfg.stop_region_size):
                    violated.append(sig.id)
                continue
            met = obb_overlap(ego.x, ego.y, ego.c, ego.s, ego.hl, ego.hw, rx, ry, cr, sr, 0.5 * rl, 0.5 * rw)
            if met.any() and bool(np.all(ego.v[met] > eps)):
                violated.append(sig.id)
        stall = frame.ego.speed < eps and not in_region

        self._prev = self._next_prev
        self._prev_c = c_t
        flags = HazardFlags(collision=bool(collision), signal=bool(violated), stall=bool(stall))
        return MonitorResult(t, flags, c_t, prev_c, colliders, collider_frames, ego, actors, ids, kinds,
                             overlap, controls, tuple(active), tuple(violated), in_region, tuple(notes))


def crosses_stop_line(x: np.ndarray, y: np.ndarray, c: np.ndarray, s: np.ndarray, half_length: float,
                      half_width: float, line_x: float, line_y: float, heading: float, size: float) -> bool:
    """SPEC §3 revision 2: does the predicted ego front cross the stop line at (line_x, line_y) (travel
    direction ``heading``, the line ``size`` wide across it) within the horizon? The ego's centres
    (x, y) and heading cosines/sines (c, s) over frames t … t+H; its front centre is ``half_length``
    ahead (the ego's own half length, not the enlarged box: the line is a rule, not an uncertain actor).
    It crosses when the front is not past the line at frame t and is past it at a later frame, with the
    front edge (± ``half_width``) reaching the line's span (± size/2) at the first such frame. A front
    already past the line at t does not cross it (an ego that entered on a yellow it could not stop for
    clears the junction)."""
    cu, su = math.cos(heading), math.sin(heading)
    fx = np.asarray(x) + half_length * np.asarray(c) - line_x
    fy = np.asarray(y) + half_length * np.asarray(s) - line_y
    along = fx * cu + fy * su
    if not along.shape[0] or not along[0] <= 0.0:
        return False
    past = np.flatnonzero(along > 0.0)
    if not past.shape[0]:
        return False
    i = int(past[0])
    lateral = float(-fx[i] * su + fy[i] * cu)
    return abs(lateral) <= 0.5 * size + half_width


def _can_stop_before(frame: Frame, x: float, y: float, heading: float, decel: float | None) -> bool:
    """`KernelConfig.yellow_stop_decel`: can the ego still stop before the stop line at (x, y) (travel
    direction ``heading``) braking at ``decel``? False when the option is off (None)."""
    if decel is None:
        return False
    ego = frame.ego
    ahead = (x - ego.x) * math.cos(heading) + (y - ego.y) * math.sin(heading) - 0.5 * ego.length
    return ahead >= 0.0 and ego.speed * ego.speed <= 2.0 * decel * ahead


def recovery_flags(frame: Frame, result: MonitorResult, config: KernelConfig) -> HazardFlags:
    """The flags the gate gets during a takeover with `KernelConfig.recovery_strict` (paper Eq. recovery,
    strengthened; see that field): collision when any collision of the ADS trajectory is predicted
    (C^t exists); stall also when the ADS trajectory comes to rest (predicted speed < ε) with a static
    obstacle within ``config.stall_lookahead`` m ahead of the ego's predicted box there, or when the ego's
    box placed along the ADS waypoints — continued straight to the distance the horizon covers at the speed
    limit — meets a static obstacle (the ADS would stop behind it or hit it)."""
    f = result.flags
    boxes = None if f.stall else _static_boxes(result)  # the static obstacles at frame t, for both checks
    stall = f.stall or (boxes is not None and (_rests_behind_static(result, config, boxes)
                                               or _path_blocked(frame, config, boxes)))
    return HazardFlags(collision=f.collision or result.collision_frame is not None, signal=f.signal,
                       stall=stall)


def _static_boxes(result: MonitorResult) -> tuple[np.ndarray, ...] | None:
    """The static obstacles' boxes at frame t as `obb_overlap` arguments, or None without one."""
    act = result.actors
    k = np.flatnonzero(result.actor_kinds == _STATIC)
    if not k.size:
        return None
    return (act.x[k, :1], act.y[k, :1], act.c[k, :1], act.s[k, :1],
            np.broadcast_to(act.hl, act.x.shape)[k, :1], np.broadcast_to(act.hw, act.x.shape)[k, :1])


def _rests_behind_static(result: MonitorResult, config: KernelConfig, boxes: tuple[np.ndarray, ...]) -> bool:
    """Whether the ADS's predicted ego comes to rest (speed < ε) with a static obstacle (``boxes``:
    `_static_boxes`) within ``config.stall_lookahead`` m ahead of its box there (`recovery_flags`)."""
    ego = result.ego
    rest = np.flatnonzero(np.asarray(ego.v) < config.epsilon)
    if not rest.size:
        return False
    i = int(rest[0])
    d = config.stall_lookahead
    hl = float(np.broadcast_to(ego.hl, ego.x.shape)[i])
    hw = float(np.broadcast_to(ego.hw, ego.x.shape)[i])
    c, s = float(ego.c[i]), float(ego.s[i])
    x, y = float(ego.x[i]) + 0.5 * d * c, float(ego.y[i]) + 0.5 * d * s
    return bool(np.any(obb_overlap(x, y, c, s, hl + 0.5 * d, hw, *boxes)))


def _path_blocked(frame: Frame, config: KernelConfig, boxes: tuple[np.ndarray, ...]) -> bool:
    """Whether the ego's box placed along the ADS waypoints, continued straight on to what the horizon covers
    at the speed limit, meets a static obstacle (``boxes``: `_static_boxes`) (`recovery_flags`)."""
    ego = frame.ego
    wps = np.asarray(frame.ads.waypoints, dtype=float).reshape(-1, 2)
    pts = np.vstack([[ego.x, ego.y], wps])
    d = np.diff(pts, axis=0)
    keep = np.hypot(d[:, 0], d[:, 1]) > 1e-6
    if not keep.any():
        return False
    h = np.arctan2(d[keep, 1], d[keep, 0])
    p = pts[1:][keep]
    length = float(np.hypot(d[keep, 0], d[keep, 1]).sum())
    reach = config.horizon * config.dt * max(float(frame.scene.speed_limit), 0.0)
    if math.isfinite(reach) and reach > length:  # straight on to what the horizon covers at the limit
        extra = np.arange(1, math.ceil((reach - length) / ego.length) + 1) * ego.length
        hc, hs = math.cos(float(h[-1])), math.sin(float(h[-1]))
        p = np.vstack([p, p[-1] + np.outer(np.minimum(extra, reach - length), [hc, hs])])
        h = np.concatenate([h, np.full(extra.shape, h[-1])])
    met = obb_overlap(p[:, 0], p[:, 1], np.cos(h), np.sin(h), 0.5 * ego.length, 0.5 * ego.width, *boxes)
    return bool(np.any(met))
