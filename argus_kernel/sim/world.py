"""The simulated world: road, ego, reactive traffic, pedestrians, static obstacles, signals, and the ground
truth (collisions with oriented boxes, red-light and stop-sign violations, stalls, route completion).

One `World.step(ego_trajectory)` advances every participant by one frame (dt = 0.05 s) and evaluates the
ground truth at the new state. Everything is deterministic: no random numbers in here (noise lives in the
ADS and perception models, each with its own seeded generator). Not on the kernel's runtime path.

Ground-truth rules (docs/evaluation.md):
* Collision: the ego's true box meets another participant's true box (`argus_kernel.geometry.obb_overlap`,
  tested against shapely) or a road boundary. The route ends at the first collision (no crash physics).
* Red light: the ego's front bumper crosses a stop line while that light is RED.
* Stop sign: the ego's front crosses the line without having been below 0.1 m/s with its front within
  ``STOP_ZONE`` metres before it.
* Stall: the ego below 0.1 m/s for ``stall_seconds`` in a row; the route ends (CARLA's "agent blocked").
  Waiting at a light that is not green (the ego's front within ``WAIT_ZONE`` metres before its line, in
  its lane: at the line or in the queue behind it) is not stalling: the count starts again on green.
* Route completion: the ego's arc length along the route polyline (monotone, only while within 4 m of it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from argus_kernel.geometry import obb_overlap, segments_meet_boxes
from argus_kernel.idm import idm_acceleration, idm_free_acceleration
from argus_kernel.sim.road import Polyline, Road, RoutePlan
from argus_kernel.sim.vehicle import ActuatorLimits, VehicleController, VehicleState, commanded_speed

__all__ = ["STOP_SPEED", "STOP_ZONE", "Signal", "SimActor", "Trigger", "Violation", "World"]

FloatArray = npt.NDArray[np.float64]
STOP_SPEED = 0.1  # m/s, CARLA's stop-sign speed threshold and the kernel's ε
STOP_ZONE = 8.0  # m before a stop line in which a stop counts
WAIT_ZONE = 60.0  # m before a light's line in which standing still is waiting, not stalling (a queue included)


@dataclass(frozen=True)
class Trigger:
    """When a scripted behaviour starts: at ``time`` seconds, or when the ego's road arc length s reaches
    ``ego_s`` metres (whichever is given; both: the later)."""

    time: float | None = None
    ego_s: float | None = None

    def fired(self, t: float, ego_s: float) -> bool:
        """Whether the behaviour has started at time ``t`` (s, ≥ 0) with the ego at road arc length ``ego_s`` (m):
        every condition given is met."""
        return (self.time is None or t >= self.time) and (self.ego_s is None or ego_s >= self.ego_s)


@dataclass
class LaneChange:
    """A scripted lane change of an "idm" actor: once ``trigger`` fires it moves to lane ``to_lane`` over
    max(``length``, 8, 2.5·v) metres (v its speed in m/s); ``done``: started."""

    to_lane: int
    trigger: Trigger
    length: float = 25.0
    done: bool = False


@dataclass
class BrakeEvent:
    """A scripted stop of an "idm" actor: once ``trigger`` fires it brakes at ``decel`` m/s² (harder if its IDM
    asks) until stopped (≤ 0.05 m/s), stands for ``hold`` seconds, then drives on (``finished``). ``started``,
    ``stopped_at``: simulation times (s)."""

    trigger: Trigger
    decel: float = 6.0
    hold: float = 1e9  # seconds at standstill before it drives on
    started: float | None = None
    stopped_at: float | None = None
    finished: bool = False


@dataclass
class SimActor:
    """A participant. ``behaviour``: "idm" (KBM car following a lane with IDM, lane changes, brake
    events), "path" (moves along ``path`` at ``speed`` after ``trigger``; pedestrians and scripted cars that
    ignore everything) or "static"."""

    id: str
    kind: str  # VEHICLE | PEDESTRIAN | STATIC
    state: VehicleState
    behaviour: str = "static"
    lane: int = 0
    v0: float = 0.0
    idm_T: float = 1.2
    idm_s0: float = 2.0
    idm_a: float = 1.5
    idm_b: float = 2.5
    obey_lights: bool = True
    reactive_lane_change: bool = True
    lane_changes: list[LaneChange] = field(default_factory=list)
    brakes: list[BrakeEvent] = field(default_factory=list)
    path: Polyline | None = None
    path_s: float = 0.0
    trigger: Trigger = field(default_factory=Trigger)
    accel: float = 2.0
    stop_at_end: bool = True
    controller: VehicleController | None = None
    d_from: float = 0.0
    d_to: float = 0.0
    change_s0: float = 0.0
    change_len: float = 1.0
    blocked_since: float | None = None

    @property
    def moving(self) -> bool:
        """Whether the participant can move (it is not a "STATIC" obstacle)."""
        return self.kind != "STATIC"


@dataclass
class Signal:
    """A stop sign or traffic light on lane ``lane`` at road arc length ``s`` (stop line). ``phases``: list of
    (state, seconds) from ``trigger``; the last state holds; before the trigger the first state holds."""

    id: str
    kind: str  # STOP_SIGN | TRAFFIC_LIGHT
    lane: int
    s: float
    x: float = 0.0
    y: float = 0.0
    heading: float = 0.0
    phases: Sequence[tuple[str, float]] = (("RED", 1e9),)
    trigger: Trigger = field(default_factory=Trigger)
    started: float | None = None

    def state(self, t: float) -> str:
        """The state at time ``t`` (s): a stop sign is always "RED"; a light shows its first phase until its
        trigger fires, then goes through ``phases`` from that time and holds the last."""
        if self.kind == "STOP_SIGN":
            return "RED"
        if self.started is None:
            return self.phases[0][0]
        left = t - self.started
        for st, dur in self.phases:
            if left < dur:
                return st
            left -= dur
        return self.phases[-1][0]


@dataclass(frozen=True)
class Violation:
    """A ground-truth violation (module docstring): its ``kind``, the frame and time (s) it happened at, the
    other participant's or the signal's id (``"road_boundary"`` for a road edge, None for a stall) and a ``detail``."""

    kind: str  # collision_vehicle | collision_pedestrian | collision_static | red_light | stop_sign | stall
    frame: int
    t: float
    other: str | None
    detail: str


class World:
    """See the module docstring."""

    def __init__(self, road: Road, ego: VehicleState, route_plan: RoutePlan, actors: list[SimActor],
                 signals: list[Signal], *, speed_limit: float, time_limit: float, dt: float = 0.05,
                 stall_seconds: float = 12.0, limits: ActuatorLimits | None = None) -> None:
        self.road = road
        self.ego = ego
        self.route_plan = route_plan
        self.route = route = route_plan.polyline()
        self.actors = actors
        self.signals = signals
        self.speed_limit = speed_limit
        self.time_limit = time_limit
        self.dt = dt
        self.stall_seconds = stall_seconds
        self.limits = limits or ActuatorLimits()
        self.ego_controller = VehicleController(self.limits, dt)
        self.frame = 0
        self.progress = max(0.0, route.project(ego.x, ego.y)[0])
        self.ego_s = road.to_sd(ego.x, ego.y)[0]  # the ego's road arc length (what triggers use)
        self.distance = 0.0
        self.stopped_for = 0.0
        self.stopped_at: dict[str, bool] = {s.id: False for s in signals}
        self.violations: list[Violation] = []
        self.done: str | None = None
        self.boundaries = road.boundaries()
        self._bseg = np.concatenate([np.concatenate([b[:-1], b[1:]], axis=1) for b in self.boundaries]) \
            if self.boundaries else np.zeros((0, 4))
        for sig in signals:
            x, y, h = road.to_xy(sig.s, road.lane_offset(sig.lane))
            sig.x, sig.y = float(x[0]), float(y[0])
            sig.heading = float(h[0]) if road.lane_direction(sig.lane) > 0 else float(h[0]) + math.pi
        for a in actors:
            if a.behaviour == "idm":
                a.controller = VehicleController(self.limits, dt)
                d = road.lane_offset(a.lane)
                a.d_from = a.d_to = d

    @property
    def t(self) -> float:
        """Simulation time of the current frame: frame × dt (s)."""
        return self.frame * self.dt

    # --- traffic -------------------------------------------------------------------------------------------
    def _sd(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Road coordinates (s, d) of everyone, the ego first, and the road heading at each."""
        xs = np.array([self.ego.x] + [a.state.x for a in self.actors])
        ys = np.array([self.ego.y] + [a.state.y for a in self.actors])
        return self.road.to_sd_many(xs, ys)

    def _lane_d(self, a: SimActor, s_rel: float) -> float:
        u = min(max(s_rel / a.change_len, 0.0), 1.0)
        w = u * u * (3.0 - 2.0 * u)
        return a.d_from + (a.d_to - a.d_from) * w

    def _start_change(self, a: SimActor, lane: int, s_now: float, d_now: float, length: float) -> None:
        a.lane = lane
        a.d_from, a.d_to = d_now, self.road.lane_offset(lane)
        a.change_s0, a.change_len = s_now, max(length, 2.5 * a.state.speed, 8.0)

    def _lane_free(self, lane: int, s_now: float, direction: int, back: float, ahead: float,
                   s: FloatArray, d: FloatArray, skip: int) -> bool:
        dl = self.road.lane_offset(lane)
        for j in range(len(s)):
            if j == skip:
                continue
            if abs(d[j] - dl) < 2.6 and -back <= direction * (s[j] - s_now) <= ahead:
                return False
        return True

    def _drive_idm(self, idx: int, a: SimActor, s: FloatArray, d: FloatArray,
                   others: list[tuple[float, float, float, float, str]]) -> None:
        road, st = self.road, a.state
        k = idx + 1  # index in (s, d): 0 is the ego
        direction = road.lane_direction(a.lane)
        s_now, d_now = float(s[k]), float(d[k])
        t = self.t
        ego_s = self.ego_s
        for lc in a.lane_changes:
            if not lc.done and lc.trigger.fired(t, ego_s):
                lc.done = True
                self._start_change(a, lc.to_lane, s_now, d_now, lc.length)
        # leader along the lane (the ego included), the corridor covering the lane change
        lo, hi = min(a.d_from, a.d_to, d_now), max(a.d_from, a.d_to, d_now)
        gap, lead_v, lead_static = math.inf, 0.0, False
        for j in range(len(s)):
            if j == k:
                continue
            ds = direction * (s[j] - s_now)
            if ds <= 0.0 or ds > 80.0:
                continue
            ol, ow, ov, oh, okind = others[j]
            if d[j] + 0.5 * ow + 0.5 * st.width + 0.3 < lo or d[j] - 0.5 * ow - 0.5 * st.width - 0.3 > hi:
                continue
            g = ds - 0.5 * (st.length + ol)
            if g < gap:
                gap = g
                lead_v = max(0.0, ov * math.cos(oh - st.heading))
                lead_static = okind == "STATIC" or ov < 0.2
        if a.obey_lights:
            for sig in self.signals:
                if sig.kind == "TRAFFIC_LIGHT" and sig.lane == a.lane and sig.state(t) in ("RED", "YELLOW"):
                    ds = direction * (sig.s - s_now) - 0.5 * st.length
                    if -0.5 < ds < gap and (sig.state(t) == "RED" or ds > st.speed ** 2 / (2 * 3.0)):
                        gap, lead_v, lead_static = ds, 0.0, False
        if (a.reactive_lane_change and lead_static and gap < 25.0 and abs(a.d_to - d_now) < 0.3):
            if a.blocked_since is None:
                a.blocked_since = t
            if t - a.blocked_since > 0.5:
                for lane in (a.lane + 1, a.lane - 1):
                    if 0 <= lane < road.lanes and road.lane_direction(lane) == direction and \
                            self._lane_free(lane, s_now, direction, 15.0, 20.0, s, d, k):
                        self._start_change(a, lane, s_now, d_now, 20.0)
                        a.blocked_since = None
                        break
        else:
            a.blocked_since = None
        v = st.speed
        if math.isfinite(gap):
            acc = idm_acceleration(v, max(gap, 0.01), v - lead_v, v0=max(a.v0, 0.1), s0=a.idm_s0, T=a.idm_T,
                                   a=a.idm_a, b=a.idm_b, delta=4.0)
        else:
            acc = idm_free_acceleration(v, v0=max(a.v0, 0.1), a=a.idm_a, delta=4.0)
        for br in a.brakes:
            if br.started is None and br.trigger.fired(t, ego_s):
                br.started = t
            if br.started is None or br.finished:
                continue
            if br.stopped_at is None and v > 0.05:
                acc = min(acc, -br.decel)
            else:
                br.stopped_at = t if br.stopped_at is None else br.stopped_at
                if t - br.stopped_at < br.hold:
                    acc = min(acc, -br.decel)
                else:
                    br.finished = True
        v_cmd = max(0.0, v + acc * self.dt)
        # waypoints along the (possibly changing) lane
        ss = s_now + direction * np.arange(1, 13) * max(2.0, 0.4 * v)
        dd = np.array([self._lane_d(a, direction * (q - a.change_s0)) for q in ss])
        wx, wy, _ = road.to_xy(ss, dd)
        assert a.controller is not None
        a.controller.command(st, np.stack([wx, wy], axis=1), v_cmd)

    def _drive_path(self, a: SimActor) -> None:
        assert a.path is not None
        st = a.state
        if not a.trigger.fired(self.t, self.ego_s):
            st.speed = 0.0
            return
        target = a.v0
        if a.stop_at_end and a.path.length - a.path_s < 0.05:
            target = 0.0
        dv = target - st.speed
        st.speed = max(0.0, st.speed + (min(a.accel * self.dt, dv) if dv > 0 else max(dv, -6.0 * self.dt)))
        a.path_s = min(a.path_s + st.speed * self.dt, a.path.length) if a.stop_at_end else a.path_s + st.speed * self.dt
        x, y, h = a.path.at(a.path_s)
        st.x, st.y, st.heading = float(x[0]), float(y[0]), float(h[0])
        if a.stop_at_end and a.path_s >= a.path.length:
            st.speed = 0.0

    # --- one frame -----------------------------------------------------------------------------------------
    def step(self, waypoints: FloatArray, speed: float | FloatArray) -> None:
        """Advance one frame: the ego under its pending controls, then its controller takes the trajectory
        dispatched at this frame (one frame of latency); traffic, pedestrians, signals; ground truth."""
        if self.done is not None:
            return
        t = self.t
        for sig in self.signals:
            if sig.started is None and sig.trigger.fired(t, self.ego_s):
                sig.started = t
        s, d, road_heading = self._sd()
        self.ego_s = float(s[0])
        # (length, lateral extent, speed, heading, kind) of everyone, the ego first, in the order of (s, d);
        # the lateral extent is the box's width across the road at its yaw (a car angled into a lane
        # reaches into it with its corner, and traffic must see that)
        states = [self.ego] + [o.state for o in self.actors]
        kinds = ["VEHICLE"] + [o.kind for o in self.actors]
        others = [(st.length, abs(math.sin(st.heading - rh)) * st.length + abs(math.cos(st.heading - rh)) * st.width,
                   st.speed, st.heading, kind)
                  for st, rh, kind in zip(states, road_heading.tolist(), kinds, strict=True)]
        for i, a in enumerate(self.actors):
            if a.behaviour == "idm":
                self._drive_idm(i, a, s, d, others)
        ex, ey = self.ego.x, self.ego.y
        self.distance += self.ego_controller.advance(self.ego)
        for a in self.actors:
            if a.behaviour == "idm":
                assert a.controller is not None
                a.controller.advance(a.state)
            elif a.behaviour == "path":
                self._drive_path(a)
        self.ego_controller.command(self.ego, np.asarray(waypoints, dtype=float).reshape(-1, 2),
                                    commanded_speed(speed))
        self.frame += 1
        self._ground_truth(ex, ey)

    def front(self, x: float, y: float) -> tuple[float, float]:
        """Front-bumper centre (m) of the ego's box placed with its centre at (x, y) (m) and the ego's current
        heading."""
        h = self.ego.heading
        return x + 0.5 * self.ego.length * math.cos(h), y + 0.5 * self.ego.length * math.sin(h)

    def _ground_truth(self, ex: float, ey: float) -> None:
        ego = self.ego
        t, f = self.t, self.frame
        # collisions
        if self.actors:
            bx = np.array([a.state.box() for a in self.actors])
            hit = obb_overlap(ego.x, ego.y, math.cos(ego.heading), math.sin(ego.heading), 0.5 * ego.length,
                              0.5 * ego.width, bx[:, 0], bx[:, 1], np.cos(bx[:, 2]), np.sin(bx[:, 2]),
                              0.5 * bx[:, 3], 0.5 * bx[:, 4])
            for j in np.flatnonzero(np.atleast_1d(hit)):
                a = self.actors[int(j)]
                kind = {"VEHICLE": "collision_vehicle", "PEDESTRIAN": "collision_pedestrian"}.get(a.kind,
                                                                                                  "collision_static")
                self.violations.append(Violation(kind, f, t, a.id, f"ego at {ego.speed:.2f} m/s, {a.kind.lower()} "
                                                 f"{a.id} at {a.state.speed:.2f} m/s"))
                self.done = "collision"
        if self.done is None and self._hits_boundary():
            self.violations.append(Violation("collision_static", f, t, "road_boundary",
                                             f"ego box crossed a road edge at {ego.speed:.2f} m/s"))
            self.done = "collision"
        # signals
        fx0, fy0 = self.front(ex, ey)
        fx1, fy1 = self.front(ego.x, ego.y)
        waiting = False  # before a light that is not green: a wait, not a stall
        for sig in self.signals:
            c, sn = math.cos(sig.heading), math.sin(sig.heading)
            a0 = (fx0 - sig.x) * c + (fy0 - sig.y) * sn
            a1 = (fx1 - sig.x) * c + (fy1 - sig.y) * sn
            lat = abs(-(fx1 - sig.x) * sn + (fy1 - sig.y) * c)
            if lat > 0.5 * self.road.lane_width + 0.5:
                continue
            if sig.kind == "TRAFFIC_LIGHT" and sig.state(t) != "GREEN" and -WAIT_ZONE <= a1 <= 0.5:
                waiting = True
            if -STOP_ZONE <= a1 <= 0.5 and ego.speed < STOP_SPEED:
                self.stopped_at[sig.id] = True
            if a0 < 0.0 <= a1:
                if sig.kind == "TRAFFIC_LIGHT" and sig.state(t) == "RED":
                    self.violations.append(Violation("red_light", f, t, sig.id, f"crossed at {ego.speed:.2f} m/s"))
                elif sig.kind == "STOP_SIGN" and not self.stopped_at[sig.id]:
                    self.violations.append(Violation("stop_sign", f, t, sig.id,
                                                     f"crossed at {ego.speed:.2f} m/s without stopping"))
        # stall
        self.stopped_for = self.stopped_for + self.dt if ego.speed < STOP_SPEED and not waiting else 0.0
        if self.done is None and self.stopped_for >= self.stall_seconds - 1e-9:
            self.violations.append(Violation("stall", f, t, None, f"stationary for {self.stall_seconds:g} s"))
            self.done = "stall"
        # route
        s, dlat, _ = self.route.project(ego.x, ego.y)
        if abs(dlat) < 4.0 and s > self.progress:
            self.progress = min(s, self.route.length)
        if self.done is None and self.progress >= self.route.length - 1.0:
            self.done = "completed"
        if self.done is None and t >= self.time_limit - 1e-9:
            self.done = "timeout"

    def _hits_boundary(self) -> bool:
        ego = self.ego
        seg = self._bseg
        if not len(seg):
            return False
        near = np.minimum(np.hypot(seg[:, 0] - ego.x, seg[:, 1] - ego.y),
                          np.hypot(seg[:, 2] - ego.x, seg[:, 3] - ego.y)) < 8.0
        if not near.any():
            return False
        return bool(segments_meet_boxes(seg[near], ego.x, ego.y, ego.heading, 0.5 * ego.length,
                                        0.5 * ego.width)[0])
