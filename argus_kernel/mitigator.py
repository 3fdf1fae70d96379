"""The hazard mitigator (paper §Hazard Mitigator: Algorithm 1 "Waypoint Rerouting" and "Leading Actor
Augmentation"; SPEC §4), with the verified braking envelope of SPEC §5 F-c.

Every mitigator frame (rerouting is redone at every frame; the public release's "once per route" is a bug):

1. `argus_kernel.rerouting.reroute`: Bézier reference path to the nav point, occupancy grid, A* detours,
   smoothing re-checked against the grid; with no path the waypoints stop at the blockage.
2. `argus_kernel.leaders.find_leaders`: corridor leader, the monitor's predicted colliders, static obstacles,
   active stop-signal regions (virtual leader at the stop line), the blockage.
3. Speed: per leader v_i = max(0, v + dt · a_IDM(v, s_i, Δv_i)) with the leader kind's (s0, T); free road
   v_free = max(0, v + dt · a(1 − (v/v0)^δ)); the IDM speed is the minimum. The dispatched speed is
   min(IDM speed, envelope) where the envelope (`argus_kernel.envelope.envelope_speed`, proved in
   `proofs/fc_proofs.py`) is the minimum over leaders of the largest command that keeps Φ_safe invariant.
   The raw IDM alone is not safe (F-c.raw-idm, REFUTED); with `envelope_enabled=False` it is used alone.

Ablation switches (paper RQ4, `KernelConfig`): ``mitigator_rerouting=False`` follows the Bézier reference
(no A*, no blockage leader); ``mitigator_augmentation=False`` keeps only the nearest non-static actor in the
corridor as leader; both False is the paper's "IDM-only approach".
``mitigator_path_colliders=True`` (beyond the paper, off in the paper preset) also treats the actors
predicted to meet the ego along the mitigator's own path as leaders (`HazardMitigator.path_colliders`).

Runtime imports: standard library and numpy.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from argus_kernel.config import KernelConfig
from argus_kernel.dynamics import speed_profile
from argus_kernel.envelope import envelope_speed, phi_safe
from argus_kernel.geometry import circumradius, may_meet, obb_overlap
from argus_kernel.idm import idm_acceleration, idm_free_acceleration
from argus_kernel.leaders import Leader, find_leaders
from argus_kernel.monitor import MonitorResult
from argus_kernel.prediction import KIND_CODES, Boxes, enlargement, predict_ego_tracking
from argus_kernel.rerouting import Reroute, reroute
from argus_kernel.scene import EgoState, Frame, Trajectory

__all__ = ["HazardMitigator", "MitigatorPlan"]

_PATH_CHECK_SPEED = 3.0  # m/s: the least speed the path check assumes the ego will drive at
_PATH_CHECK_POINTS = 16  # waypoints kept for the path check's tracking prediction
_SWEPT_MARGIN = 0.15  # m around the ego's own box in the swept check against static obstacles
_SWITCH_FRAMES = 3  # frames of later first contact it takes the collider response to leave a committed candidate
_GAP_KIND = {"vehicle": "vehicle", "pedestrian": "pedestrian", "static": "static", "blockage": "static",
             "stop_sign": "stop_sign", "red_light": "red_light"}


@dataclass
class _Predictions:
    """The ego predictions of one plan along its path (the same ego state and waypoints): the tracking
    predictions by desired speed, the distance-indexed poses of each for `_retimed` (by its speed), and
    the `_retimed` predictions by desired speed (`_predicted`; the path check and the collider response
    often ask for the same speed)."""

    tracks: dict[float, tuple[np.ndarray, ...]] = field(default_factory=dict)
    along: dict[float, tuple[np.ndarray, ...]] = field(default_factory=dict)
    retimed: dict[float, tuple[np.ndarray, ...]] = field(default_factory=dict)
    points: np.ndarray | None = None  # `_check_points` of the plan's waypoints
    followers: np.ndarray | None = None  # `_followers` of the plan's frame


@dataclass(frozen=True)
class MitigatorPlan:
    """The mitigator's trajectory for one frame and why (for the audit record)."""

    trajectory: Trajectory
    speed: float
    idm_speed: float
    envelope_speed: float | None
    binding: str  # what limits the speed: "free", "idm:<leader id>", "envelope:<leader id>"
    leaders: tuple[Leader, ...]
    reroute: Reroute

    def to_json(self) -> dict[str, object]:
        """The plan as it goes into the audit record: speeds, what bound the speed, leaders and the reroute."""
        return {
            "speed": self.speed, "idm_speed": self.idm_speed, "envelope_speed": self.envelope_speed,
            "binding": self.binding, "blocked": self.reroute.blocked,
            "blockage": list(self.reroute.blockage) if self.reroute.blockage else None,
            "leaders": [{"id": lead.id, "kind": lead.kind, "gap": lead.gap, "speed": lead.speed,
                         "reason": lead.reason} for lead in self.leaders],
        }


class HazardMitigator:
    """Stateless per frame (SPEC §4): `plan(frame, monitor_result)` → `MitigatorPlan`."""

    def __init__(self, config: KernelConfig | None = None) -> None:
        self.config = config or KernelConfig()

    def speed(self, v: float, leaders: tuple[Leader, ...] | list[Leader], speed_limit: float,
              observed: tuple[float, float] | None = None) -> tuple[float, float, float | None, str]:
        """(dispatched speed, IDM speed, envelope speed or None, binding constraint) for ego speed v.
        ``observed``: (leader braking, ego acceleration) observed beyond the envelope's bounds this frame
        (the assumption monitors); the envelope then uses the larger of each, which only lowers it."""
        cfg = self.config
        B_lead, a_max = cfg.envelope_B_lead, cfg.envelope_a_max
        if observed is not None:
            B_lead, a_max = max(B_lead, observed[0]), max(a_max, observed[1])
        dt = cfg.dt
        v0 = max(cfg.idm_v0_factor * speed_limit, 0.1)  # a speed limit of 0 would divide by zero
        best = max(0.0, v + dt * idm_free_acceleration(v, v0=v0, a=cfg.idm_a, delta=cfg.idm_delta))
        binding = "free"
        for lead in leaders:
            s0, T = cfg.idm_gap_for(_GAP_KIND.get(lead.kind, "static"))
            a = idm_acceleration(v, lead.gap, v - lead.speed, v0=v0, s0=s0, T=T, a=cfg.idm_a, b=cfg.idm_b,
                                 delta=cfg.idm_delta)
            vi = max(0.0, v + dt * a)
            if vi < best:
                best, binding = vi, f"idm:{lead.id}"
        idm_speed = best
        env: float | None = None
        if cfg.envelope_enabled:
            for lead in leaders:
                e = envelope_speed(v, lead.gap, lead.speed, dt=dt, b_ego=cfg.envelope_b_ego,
                                   B_lead=B_lead, a_max=a_max, margin=cfg.envelope_margin)
                if env is None or e < env:
                    env = e
                if e < best:
                    best, binding = e, f"envelope:{lead.id}"
        if best > cfg.max_speed:
            best, binding = cfg.max_speed, "max_speed"
        return best, idm_speed, env, binding

    def _can_stop(self, v: float) -> Callable[[float], bool]:
        """Net gap → whether the ego at speed v can still stop before a standing obstacle there: the
        envelope's own Φ_safe (`envelope.phi_safe`, leader speed 0) with the configured bounds."""
        cfg = self.config

        def can_stop(gap: float) -> bool:
            return phi_safe(v, gap, 0.0, dt=cfg.dt, b_ego=cfg.envelope_b_ego, B_lead=cfg.envelope_B_lead,
                            a_max=cfg.envelope_a_max, margin=cfg.envelope_margin)
        return can_stop

    def _leaders(self, frame: Frame, rr: Reroute, monitor: MonitorResult,
                 colliders: tuple[int | str, ...], cache: dict[str, Any] | None = None,
                 v: float = 0.0) -> tuple[Leader, ...]:
        cfg = self.config
        # collider_response: a crossing car whose band the ego can no longer stop before is answered by
        # `collider_response` (plan, stop or hold, by predicted contact), not braked for as a leader
        can_stop = self._can_stop(v) if cfg.collider_response else None
        leaders = tuple(find_leaders(frame.ego, rr.waypoints, frame.scene.actors, colliders,
                                     frame.scene.stop_signals, monitor.active_signals,
                                     rr.blockage if rr.blocked else None, stop_region_size=cfg.stop_region_size,
                                     clear_side_colliders=cfg.mitigator_clear_side_colliders, cache=cache,
                                     can_stop=can_stop))
        if not cfg.mitigator_augmentation:  # RQ4 ablation: plain IDM behind the nearest actor in the corridor
            leaders = tuple(lead for lead in leaders if lead.reason == "corridor" and lead.kind != "static")
        return leaders

    @staticmethod
    def _check_points(waypoints: np.ndarray) -> np.ndarray:
        """The mitigator's path without its first point (the ego), at most `_PATH_CHECK_POINTS` of it: the
        waypoints the tracking predictions of `path_colliders` and `collider_response` follow."""
        wps = waypoints[1:] if waypoints.shape[0] > 1 else waypoints
        if wps.shape[0] > _PATH_CHECK_POINTS:
            # more than _PATH_CHECK_POINTS waypoints: the rounded, evenly spaced indices are > 1 apart, so
            # they are distinct and increasing already (no np.unique needed)
            wps = wps[np.linspace(0, wps.shape[0] - 1, _PATH_CHECK_POINTS).round().astype(np.intp)]
        return wps

    def _track(self, ego: EgoState, wps: np.ndarray, speed: float,
               memo: _Predictions | None = None) -> tuple[np.ndarray, ...]:
        """The ego predicted driving ``wps`` at desired ``speed`` (mode "tracking", SPEC §3). ``memo``: the
        predictions already made in this plan for the same ego and ``wps``, by speed (the path check and
        the collider response's candidates often ask for the same speed; the arrays are not modified)."""
        if memo is not None and float(speed) in memo.tracks:
            return memo.tracks[float(speed)]
        cfg = self.config
        track = predict_ego_tracking(ego.x, ego.y, ego.heading, ego.speed, wps, np.full(wps.shape[0], speed),
                                     ego.length, cfg.dt, cfg.horizon, cfg.pp_lookahead, cfg.speed_kp,
                                     cfg.max_steer, -cfg.ref_max_brake, cfg.ref_max_accel)
        if memo is not None:
            memo.tracks[float(speed)] = track
        return track

    @staticmethod
    def _own(ego: EgoState, track: tuple[np.ndarray, ...]) -> Boxes:
        """The ego's own box (not enlarged, plus ``_SWEPT_MARGIN`` around it) along a `_track` prediction:
        the collider response compares candidates by it (enlarged boxes of a crossing car and of the ego meet
        for every candidate alike)."""
        ex, ey, eth, ev = track
        length, width = HazardMitigator._own_size(ego)
        return Boxes.build(ex, ey, eth, np.full_like(ex, length), np.full_like(ex, width), ev)

    @staticmethod
    def _own_size(ego: EgoState) -> tuple[float, float]:
        """Length and width of the ego's own box plus ``_SWEPT_MARGIN`` all round (`_own`, `_series`)."""
        return ego.length + 2 * _SWEPT_MARGIN, ego.width + 2 * _SWEPT_MARGIN

    def _enlarged(self, ego: EgoState, track: tuple[np.ndarray, ...]) -> Boxes:
        """The ego's enlarged boxes (paper's enlargement schedule) along a `_track` prediction."""
        g = enlargement(self.config.enlarge_ego, self.config.horizon)
        ex, ey, eth, ev = track
        return Boxes.build(ex, ey, eth, ego.length * g, ego.width * g, ev)

    def path_colliders(self, frame: Frame, waypoints: np.ndarray, monitor: MonitorResult,
                       v_intent: float, memo: _Predictions | None = None,
                       reference: float | None = None) -> tuple[tuple[int | str, ...], tuple[Leader, ...]]:
        """The ego predicted driving the rerouted ``waypoints`` at ``v_intent`` (mode "tracking"). Returns
        (1) the moving actors whose predicted boxes (the monitor's, enlarged) meet the enlarged ego boxes,
        except actors right behind the ego in its own lane (a follower must not hold the ego still), and
        (2) a "swept" leader per static obstacle that the ego's own box
        (not enlarged, plus ``_SWEPT_MARGIN``) would touch along the path, with the gap the distance driven
        before the touching pose (0 when the margin touches already): the grid's inflation does not bound
        the corners of a turning box, this does. Skipped only when the ego's box itself already overlaps
        (stopping cannot help then). ``reference``: a desired speed ≥ ``v_intent`` whose tracking prediction
        the one at ``v_intent`` is `_retimed` from (`_predicted`; None: its own tracking prediction)."""
        ego = frame.ego
        memo = memo if memo is not None else _Predictions()
        track = self._predicted(ego, self._points(waypoints, memo), v_intent, reference, memo)
        ex, ey = track[0], track[1]
        eb = self._enlarged(ego, track)
        ab = monitor.actors
        static = monitor.actor_kinds == KIND_CODES["static"]
        hit = obb_overlap(eb.x, eb.y, eb.c, eb.s, eb.hl, eb.hw, ab.x, ab.y, ab.c, ab.s, ab.hl, ab.hw).any(axis=1)
        out = [monitor.actor_ids[int(j)] for j in np.flatnonzero(hit & ~static & ~self._behind(ego, monitor, memo))]
        swept: list[Leader] = []
        own = self._own(ego, track)
        travelled = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(ex), np.diff(ey)))])

        if static.any():
            k = np.flatnonzero(static)
            touch = obb_overlap(own.x, own.y, own.c, own.s, own.hl, own.hw, ab.x[k, :1], ab.y[k, :1], ab.c[k, :1],
                                ab.s[k, :1], ab.hl[k, :1], ab.hw[k, :1]).reshape(k.shape[0], -1)
            now = np.atleast_1d(obb_overlap(ego.x, ego.y, math.cos(ego.heading), math.sin(ego.heading),
                                            0.5 * ego.length, 0.5 * ego.width, ab.x[k, 0], ab.y[k, 0], ab.c[k, 0],
                                            ab.s[k, 0], ab.hl[k, 0], ab.hw[k, 0]))
            # per obstacle, the first pose whose box (with margin) touches; none if it never touches, or if
            # the ego's own box already overlaps at the current pose (stopping cannot help then; moving on may)
            first = np.argmax(touch, axis=1)
            hits = touch.any(axis=1) & ~((first == 0) & now)
            for row in np.flatnonzero(hits).tolist():
                at = int(first[row])
                swept.append(Leader(monitor.actor_ids[int(k[row])], "static", float(travelled[max(at - 1, 0)]),
                                    0.0, "swept"))
        return tuple(out), tuple(swept)

    def plan(self, frame: Frame, monitor: MonitorResult,
             observed: tuple[float, float] | None = None, held: tuple[int | str, ...] = (),
             committed: str | None = None) -> MitigatorPlan:
        """Reroute, augment the leaders, and compute the speed for this frame (SPEC §4); ``observed``: see
        `speed`; ``held``: colliders of the last frames the monitor does not predict this frame
        (`KernelConfig.collider_hold`, kept by the kernel), answered as if predicted (a flickering prediction
        must not release the brake); ``committed``: the candidate the collider response dispatched within
        the last collider_hold − 1 frames ("stop", "hold", "proceed"; kept by the kernel): it is kept
        unless another is predicted clearly better (`collider_response`), and a stop is kept on a frame on
        which no answered collider is left to evaluate (perception dropped it) (docs/mitigator.md,
        F-c.R3)."""
        cfg = self.config
        ego = frame.ego
        rr = reroute(ego, frame.nav_point, frame.scene, cfg, inflation=cfg.obstacle_inflation,
                     boundary_inflation=cfg.road_boundary_inflation,
                     search=cfg.mitigator_rerouting)  # False: RQ4 ablation, the Bézier reference, no A*
        speed_limit = frame.scene.speed_limit if math.isfinite(frame.scene.speed_limit) else 0.0
        v = ego.speed if math.isfinite(ego.speed) and ego.speed >= 0.0 else 0.0
        present = set(monitor.actor_ids)
        colliders = monitor.colliders + tuple(i for i in held if i not in monitor.colliders and i in present)
        cache: dict[str, Any] = {}  # one path frame and projection for both leader searches of this plan
        v_up: float | None = None  # the speed of the plan's one tracking prediction (`_predicted`)
        memo = _Predictions()  # the ego predictions along rr.waypoints
        leaders = self._leaders(frame, rr, monitor, colliders, cache, v)
        speed, idm_speed, env, binding = self.speed(v, leaders, speed_limit, observed)
        if cfg.mitigator_path_colliders and monitor.actor_ids:
            v_intent = max(speed, min(cfg.idm_v0_factor * speed_limit, _PATH_CHECK_SPEED))
            if cfg.collider_response:  # one tracking prediction per plan, at least as fast as any asked for
                v_up = max(v_intent, min(max(v, speed_limit), cfg.max_speed))
            moving, swept = self.path_colliders(frame, rr.waypoints, monitor, v_intent, memo, v_up)
            extra = tuple(i for i in moving if i not in colliders)
            if extra or swept:
                colliders = colliders + extra
                leaders = self._leaders(frame, rr, monitor, colliders, cache, v) + swept
                speed, idm_speed, env, binding = self.speed(v, leaders, speed_limit, observed)
        if cfg.collider_response:
            answered = self._answered(monitor, leaders, colliders)
            if answered:
                cap = min(cfg.max_speed, env if env is not None else math.inf)
                answer = self.collider_response(frame, rr.waypoints, monitor, leaders, answered, speed,
                                                min(v, cap), min(max(v, speed_limit), cap), committed, memo,
                                                v_up)
                if answer is not None:
                    speed, binding = answer
            elif committed == "stop" and speed > 0.0:
                speed, binding = 0.0, "response:stop-held"
        waypoints = rr.waypoints[1:] if rr.waypoints.shape[0] > 1 else rr.waypoints
        return MitigatorPlan(Trajectory(waypoints, speed), speed, idm_speed, env, binding, leaders, rr)

    def collider_response(self, frame: Frame, waypoints: np.ndarray, monitor: MonitorResult,
                          leaders: tuple[Leader, ...], colliders: tuple[int | str, ...], speed: float,
                          hold: float, proceed: float, committed: str | None = None,
                          memo: _Predictions | None = None,
                          reference: float | None = None) -> tuple[float, str] | None:
        """docs/mitigator.md "Collider response" (issue 15; `KernelConfig.collider_response`): the answer to
        ``colliders``, the predicted colliders the IDM does not brake for (`_answered` selects them, and
        `plan` passes what it selected): an oncoming one (`Leader.oncoming`), one that is
        not a longitudinal leader (`Leader.along` False: a crossing car or pedestrian not yet in the
        corridor), and a moving collider `find_leaders` dropped (a crossing car at the ego's side or whose
        band the ego can no longer stop before, `leaders._at_side`; a follower cut off by the ADS's lane
        change). Static colliders beside the reroute stay unanswered (the rerouting avoids them).

        Up to four candidates, each inside the braking envelope of every leader of the path (so G0 holds
        for them): the plan (``speed``), braking to a stop (0), holding the current speed (``hold``) and
        proceeding at the speed limit (``proceed``); hold and proceed are capped by ``max_speed`` and the
        least envelope, taken only when they exceed the plan, and only when no answered collider is
        oncoming. Each is predicted along the mitigator's path with the ego tracking prediction
        (`predict_ego_tracking`, as in `path_colliders`) against the monitor's predicted boxes of these
        colliders, twice: with the ego's enlarged boxes (`_enlarged`, as the monitor) and with its own box
        plus a margin (`_own`: enlarged boxes of a crossing car and the ego meet for every candidate alike);
        hold and proceed also against every other moving actor except a follower in the ego's lane (they
        do not slow for them). The candidate with the latest first contact of the enlarged boxes, then of
        the own box (none counts as after the horizon), then the fewest own-box contact frames, is
        dispatched; ties keep the plan, then the stop, the hold, the proceed, except that when the stop
        scores worse than the plan (the escape is forward) a tie goes to the fastest, and with an oncoming
        collider to the stop (creeping towards it gains nothing). A ``committed`` candidate (the one
        dispatched on a recent frame) is kept unless the best one's first contact, of the enlarged or of the
        own boxes, comes at least `_SWITCH_FRAMES` later than its own: alternating between a stop and a
        proceed executes neither. Returns (speed, "response:<candidate>:<ids>"), or None to keep the
        plan."""
        cfg = self.config
        by_id = {lead.id: lead for lead in leaders}
        index = {a: j for j, a in enumerate(monitor.actor_ids)}
        ids = colliders
        if not ids:
            return None
        rows = np.array([index[c] for c in ids], dtype=np.intp)
        ego = frame.ego
        known = memo if memo is not None else _Predictions()
        wps = self._points(waypoints, known)
        ab = monitor.actors
        hl, hw = np.broadcast_to(ab.hl, ab.x.shape), np.broadcast_to(ab.hw, ab.x.shape)
        # hold and proceed only away from oncoming colliders: driving on towards a car that comes head-on
        # is no escape the constant-control prediction can vouch for
        forward = not any(by_id[c].oncoming for c in ids if c in by_id)
        candidates = [(speed, "plan"), (0.0, "stop")]
        if forward:
            candidates += [(c, label) for c, label in ((hold, "hold"), (proceed, "proceed")) if c > speed]
        never = cfg.horizon + 1
        # the rows each candidate is tested against: the answered colliders; for hold and proceed also
        # every other moving actor except a follower in the ego's lane (they do not slow for them)
        g = enlargement(cfg.enlarge_ego, cfg.horizon)
        others = self._others(monitor, rows, self._behind(ego, monitor, known))
        scored: list[tuple[tuple[int, int, int], float, str]] = []
        # the fastest candidate by the tracking prediction; the others along its path at their own speeds
        # (`_retimed`), unless this plan has predicted their speed already
        top_speed = max(max(cmd for cmd, _ in candidates), reference if reference is not None else -math.inf)
        tracks = [self._predicted(ego, wps, cmd, top_speed, known) for cmd, _ in candidates]
        # every candidate's enlarged (series 0) and own (series 1) boxes
        eb = self._series(ego, tracks, g)
        # the rows tested: the answered colliders, then the others that may meet the hold's or the
        # proceed's boxes somewhere (`geometry.may_meet`, by the ego's larger circumradius per frame plus
        # each other actor's; the SAT of an other row is used for those two only)
        reach = circumradius(hl[others], hw[others]) + circumradius(eb.hl, eb.hw).max(axis=0)
        near = np.zeros(others.shape[0], dtype=bool)
        for tr in (tr for tr, (_, label) in zip(tracks, candidates, strict=True) if label in ("hold", "proceed")):
            near |= may_meet(tr[0], tr[1], ab.x[others], ab.y[others], reach).any(axis=1)
        test = np.concatenate([rows, others[near]])
        # against every tested actor in one SAT call: (actors, candidates, 2, frames)
        met = obb_overlap(eb.x, eb.y, eb.c, eb.s, eb.hl, eb.hw, ab.x[test, None, None], ab.y[test, None, None],
                          ab.c[test, None, None], ab.s[test, None, None], hl[test, None, None], hw[test, None, None])
        # per candidate and series, the frames with a contact: against the answered colliders only, and for
        # hold and proceed against every tested row; (candidates, 2, frames)
        fast = np.array([label in ("hold", "proceed") for _, label in candidates])
        hit: np.ndarray = np.asarray(met[:rows.shape[0]].any(axis=0))
        if fast.any():
            hit[fast] |= np.asarray(met[rows.shape[0]:, fast].any(axis=0))
        first = np.where(hit.any(axis=2), np.argmax(hit, axis=2), never).tolist()
        count = hit[:, 1].sum(axis=1).tolist()
        for j, (cmd, label) in enumerate(candidates):
            scored.append(((first[j][0], first[j][1], -count[j]), cmd, label))
        top = max(score for score, _, _ in scored)
        tied = [entry for entry in scored if entry[0] == top]
        # stopping predicted worse than the plan: the escape is forward, so a tie goes to the faster
        # candidate; with an oncoming collider a tie goes to the stop (creeping towards it gains nothing)
        ahead = forward and scored[1][0] < scored[0][0]
        if ahead:
            best = max(tied, key=lambda entry: entry[1])
        elif not forward:
            best = min(tied, key=lambda entry: entry[1])
        else:
            best = tied[0]
        kept = next((entry for entry in scored if entry[2] == committed), None)
        if kept is not None and not (best[0][0] >= kept[0][0] + _SWITCH_FRAMES
                                     or best[0][1] >= kept[0][1] + _SWITCH_FRAMES):
            best = kept
        if best[2] == "plan":
            return None
        return best[1], f"response:{best[2]}:" + ",".join(str(i) for i in ids)

    @staticmethod
    def _answered(monitor: MonitorResult, leaders: tuple[Leader, ...],
                  colliders: tuple[int | str, ...]) -> tuple[int | str, ...]:
        """The colliders `collider_response` answers (see there), among those present in this frame."""
        by_id = {lead.id: lead for lead in leaders}
        index = {a: j for j, a in enumerate(monitor.actor_ids)}
        static = KIND_CODES["static"]
        return tuple(c for c in colliders if c in index and (
            (c in by_id and by_id[c].reason == "collider" and (by_id[c].oncoming or not by_id[c].along))
            or (c not in by_id and int(monitor.actor_kinds[index[c]]) != static)))

    @staticmethod
    def _followers(ego: EgoState, monitor: MonitorResult) -> np.ndarray:
        """Per actor row, whether it is a follower in the ego's lane (behind the ego, within its half width
        plus the actor's): the path check and the collider response's hold and proceed ignore them (a
        follower must not hold the ego still)."""
        ab = monitor.actors
        hw = np.broadcast_to(ab.hw, ab.x.shape)
        c, s = math.cos(ego.heading), math.sin(ego.heading)
        ax, ay = ab.x[:, 0] - ego.x, ab.y[:, 0] - ego.y
        return np.asarray((ax * c + ay * s < 0.0) & (np.abs(-ax * s + ay * c) < hw[:, 0] + 0.5 * ego.width))

    def _points(self, waypoints: np.ndarray, memo: _Predictions) -> np.ndarray:
        """`_check_points` of the plan's ``waypoints``, made once per plan (kept in ``memo``)."""
        if memo.points is None:
            memo.points = self._check_points(waypoints)
        return memo.points

    def _behind(self, ego: EgoState, monitor: MonitorResult, memo: _Predictions) -> np.ndarray:
        """`_followers` of the plan's frame, found once per plan (kept in ``memo``)."""
        if memo.followers is None:
            memo.followers = self._followers(ego, monitor)
        return memo.followers

    def _predicted(self, ego: EgoState, wps: np.ndarray, speed: float, reference: float | None,
                   memo: _Predictions) -> tuple[np.ndarray, ...]:
        """The ego driving ``wps`` at desired ``speed``: its tracking prediction (`_track`) if this plan has
        made it already (``memo``) or ``reference`` is None or not faster, else `_retimed` from the
        tracking prediction at ``reference`` (made once per plan and kept in ``memo``, with the distances
        it drives; the retimed prediction is kept there as well)."""
        if reference is None or reference <= speed or float(speed) in memo.tracks:
            return self._track(ego, wps, speed, memo)
        done = memo.retimed.get(float(speed))
        if done is not None:
            return done
        table = memo.along.get(float(reference))
        if table is None:
            table = memo.along[float(reference)] = self._along(self._track(ego, wps, reference, memo),
                                                               np.array(self._profile(ego, reference)[1]))
        out = memo.retimed[float(speed)] = self._retimed(table, speed, ego)
        return out

    def _profile(self, ego: EgoState, speed: float) -> tuple[list[float], list[float]]:
        """Speeds and distances of the ego holding the desired ``speed`` (`speed_profile`, as in `_track`)."""
        cfg = self.config
        return speed_profile(ego.speed, speed, cfg.speed_kp, -cfg.ref_max_brake, cfg.ref_max_accel, cfg.dt,
                             cfg.horizon)

    @staticmethod
    def _along(reference: tuple[np.ndarray, ...], along: np.ndarray) -> tuple[np.ndarray, ...]:
        """The poses of the tracking prediction ``reference`` by the distance driven (``along``: at each
        frame), for `_retimed`: (distances, x, y, heading), without the repeated poses of a standstill
        (it adds no distance) and continued straight on along the last heading 10 km beyond the last pose."""
        rx, ry, rth, _ = reference
        keep = np.concatenate([[True], np.diff(along) > 0.0])
        far = 1e4  # m: beyond the reference's last pose, straight on along its heading
        end = float(rth[-1])
        return (np.append(along[keep], along[-1] + far), np.append(rx[keep], rx[-1] + far * math.cos(end)),
                np.append(ry[keep], ry[-1] + far * math.sin(end)), np.append(rth[keep], end))

    def _retimed(self, table: tuple[np.ndarray, ...], speed: float, ego: EgoState) -> tuple[np.ndarray, ...]:
        """The ego driving the path of a tracking prediction (made from the same state along the same
        waypoints at a desired speed ≥ ``speed``; ``table``: its poses by distance driven, `_along`) at
        desired ``speed``: its speeds and distances are the controller's own (`_profile`: the longitudinal
        part of a tracking prediction, bit for bit), its poses those of the reference at the same distance
        driven (linear between the predicted poses, straight on beyond the last). The controller's path
        hardly depends on the speed (pure pursuit steers by the pose alone), and this costs a fraction of a
        tracking prediction (F-d)."""
        speeds, dist = self._profile(ego, speed)
        s, x, y, th = table
        return np.interp(dist, s, x), np.interp(dist, s, y), np.interp(dist, s, th), np.array(speeds)

    @staticmethod
    def _others(monitor: MonitorResult, answered: np.ndarray, followers: np.ndarray) -> np.ndarray:
        """The rows of the moving actors not in ``answered``, other than a follower in the ego's lane
        (``followers``: `_followers`)."""
        keep = ~followers & (monitor.actor_kinds != KIND_CODES["static"])
        keep[answered] = False
        return np.flatnonzero(keep)

    def _series(self, ego: EgoState, tracks: list[tuple[np.ndarray, ...]], g: np.ndarray) -> Boxes:
        """`_enlarged` (series 0; ``g`` its enlargement schedule) and `_own` (series 1) along each of the
        ``tracks`` (`_track` predictions), as boxes of shape (tracks, 2, frames) (centres and headings
        (tracks, 1, frames), sizes (2, frames)): the collider response tests all of them in one SAT call."""
        ex, ey, eth, ev = (np.array([tr[k] for tr in tracks])[:, None] for k in range(4))
        own_length, own_width = self._own_size(ego)
        lengths = np.stack([ego.length * g, np.full_like(g, own_length)])
        widths = np.stack([ego.width * g, np.full_like(g, own_width)])
        return Boxes.build(ex, ey, eth, lengths, widths, ev)
