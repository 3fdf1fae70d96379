"""One closed-loop run: a scenario, an ADS stand-in, and either the bare ADS or the ADS behind the kernel
with a perception mode (issue 6; paper §RQ1–RQ5 setup).

Per frame t: the ADS plans from the world at t; with the kernel, the perception model turns the world into
the kernel's `Frame` and `ArgusKernel.step` decides what is dispatched; the world advances one frame with
that trajectory (the one vehicle controller, one frame of latency) and evaluates the ground truth.

Takeovers (ADS → mitigator transitions of the dispatched controller) are classified with the paper's
3-second rule (§RQ3, after ThirdEye): a takeover is *necessary* when the bare ADS, forked from the world at
the takeover frame and left in control, commits a violation within 3 s (the simulator is deterministic, so
this counterfactual is exact). At the takeover frame the ego state is checked against Φ_safe for every
leader the mitigator found (`argus_kernel.envelope.phi_safe`, SPEC §5 F-a/F-c), and, because that set
says nothing about crossing actors or road edges, the exact counterfactual "would full braking from here
avoid every contact?" is recorded too (`brake_avoidable` for 3 s, `stand_avoidable` for 10 s of braking and
standing still).

After the kernel's step the stand-in is told which controller was dispatched (``ads.observe("ADS" |
"MITIGATOR")``; bare runs: always "ADS"): the flawed planners ignore it, the adversarial ``surger`` uses it
to attack the moment control comes back (`argus_kernel.sim.adversarial`). The kernel's record may list the
assumptions its guarantees rest on that did not hold at a frame (``record["assumptions"]``: dicts with
``id`` and ``detail``; absent = none); ``assumption_violations`` counts, per id, the frames listing it.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from argus_kernel.config import KernelConfig
from argus_kernel.control import Control
from argus_kernel.envelope import phi_safe
from argus_kernel.kernel import ArgusKernel
from argus_kernel.prediction import wrap_angle
from argus_kernel.scene import EgoState, Frame, NavPoint, Trajectory
from argus_kernel.sim.ads import StandIn, make_ads
from argus_kernel.sim.perception import Perception
from argus_kernel.sim.scenario import Scenario
from argus_kernel.sim.world import World

__all__ = ["EVAL_CONFIG", "NAV_AHEAD", "RunSpec", "brake_avoidable", "drive_on_avoidable", "run",
           "stand_avoidable"]

#: The kernel configuration of the evaluation: the road-ready default, nothing added (docs/evaluation.md
#: "Configuration"; the options it once added are `KernelConfig()`'s since revision 2).
EVAL_CONFIG = KernelConfig()

NAV_AHEAD = 30.0  # m along the route: the next route target given to the ADS and the kernel
RULE_SECONDS = 3.0  # the paper's 3-second rule
STAND_SECONDS = 10.0  # the stand-still counterfactual's window (`stand_avoidable`)
TRACE_EVERY = 2  # frames between trace samples (10 Hz)


@dataclass(frozen=True)
class RunSpec:
    """What to run. ``perception`` None: the bare ADS. ``config``: the kernel's configuration."""

    scenario: Scenario
    ads: str
    perception: str | None
    variant: str = "full"
    config: KernelConfig | None = None
    seed: int = 0

    @property
    def label(self) -> str:
        """``scenario/ads/perception/variant``, the run's name (perception ``bare`` for the bare ADS)."""
        return f"{self.scenario.name}/{self.ads}/{self.perception or 'bare'}/{self.variant}"


def nav_point(world: World) -> NavPoint:
    """The frame's `NavPoint` (SPEC §1): the point of the route polyline `NAV_AHEAD` m beyond the ego's progress
    (clamped to the route's end), with the route's heading there."""
    s = min(world.progress + NAV_AHEAD, world.route.length)
    x, y, h = world.route.at(s)
    return NavPoint(float(x[0]), float(y[0]), float(h[0]))


def _seed(spec: RunSpec, salt: int) -> int:
    text = f"{spec.scenario.name}|{spec.ads}|{spec.perception}|{spec.seed}|{salt}"
    return int.from_bytes(text.encode(), "little") % (2 ** 63)


def _counterfactual(world: World, ads: StandIn) -> dict[str, Any] | None:
    """The first violation of the bare ADS within 3 s from this world state (a deep copy), or None."""
    w = copy.deepcopy(world)
    a = copy.deepcopy(ads)
    n0 = len(w.violations)
    end = w.frame + round(RULE_SECONDS / w.dt)
    while w.done is None and w.frame < end:
        traj = a.plan(w)
        a.observe(Control.ADS.name)  # left in control
        w.step(traj.waypoints, traj.speed)
    if len(w.violations) > n0:
        v = w.violations[n0]
        return {"kind": v.kind, "t": round(v.t, 4)}
    return None


def _first_contact(world: World, horizon_s: float,
                   command: Callable[[World], tuple[np.ndarray, float]]) -> float | None:
    """Seconds until the first contact of the ego, commanded by ``command`` (waypoints, speed) every frame
    through the same controller (one frame of latency), within ``horizon_s`` on a copy of ``world``, or
    None. Everyone else behaves as they would."""
    w = copy.deepcopy(world)
    n0, t0 = len(w.violations), w.t
    end = w.frame + round(horizon_s / w.dt)
    while w.done is None and w.frame < end:
        w.step(*command(w))
    hits = [v for v in w.violations[n0:] if v.kind.startswith("collision")]
    return round(hits[0].t - t0, 6) if hits else None


def _avoids_contact(world: World, horizon_s: float,
                    command: Callable[[World], tuple[np.ndarray, float]]) -> bool:
    """Does the ego, commanded by ``command``, avoid every contact for ``horizon_s`` (`_first_contact`)?"""
    return _first_contact(world, horizon_s, command) is None


def _drive_on(w: World) -> tuple[np.ndarray, float]:
    x, y, _ = w.route.at(np.minimum(w.progress + np.array([2.0, 4.0, 6.0, 8.0, 10.0, 12.0]), w.route.length))
    return np.column_stack([x, y]), w.speed_limit


def _brake_straight(world: World) -> Callable[[World], tuple[np.ndarray, float]]:
    c, s = math.cos(world.ego.heading), math.sin(world.ego.heading)

    def brake_straight(w: World) -> tuple[np.ndarray, float]:
        return np.array([[w.ego.x + c * k, w.ego.y + s * k] for k in (2.0, 4.0, 6.0, 8.0)]), 0.0
    return brake_straight


def brake_avoidable(world: World, horizon_s: float = RULE_SECONDS) -> bool:
    """Could full braking from this world state avoid every contact for ``horizon_s``? The exact
    counterfactual: the ego is commanded to stop straight ahead. False: a braking controller cannot keep
    this state safe (a crossing car that hits a stopped ego, a road edge too close). "Straight" is the
    heading at the start, held while the ego stops."""
    return _avoids_contact(world, horizon_s, _brake_straight(world))


def stand_avoidable(world: World, horizon_s: float = STAND_SECONDS) -> bool:
    """Could full braking and then standing still avoid every contact for ``horizon_s`` (10 s)? The
    `brake_avoidable` counterfactual run longer: a 3-s window says "braking avoids contact" of an ego that
    stops and is then hit where it stands, by a car that drifts into its lane or a crossing car. A
    braking controller cannot avoid that contact."""
    return brake_avoidable(world, horizon_s)


def drive_on_avoidable(world: World, horizon_s: float = RULE_SECONDS) -> bool:
    """Could driving on avoid every contact for ``horizon_s``? The other extreme of `brake_avoidable`: the
    ego follows its route at full acceleration up to the speed limit. A state from which neither braking
    nor driving on avoids a contact is treated as lost at the takeover (an inevitable-collision state as
    far as these two manoeuvres tell; steering escapes are not searched)."""
    return _avoids_contact(world, horizon_s, _drive_on)


def _triggers(gate: dict[str, Any], errors: list[str], flags: dict[str, Any] | None = None) -> list[str]:
    out = []
    if flags is not None and flags.get("imminent"):
        out.append("imminent")
    if gate["count_c"] >= gate["l"]:
        out.append("collision")
    if gate["count_s"] >= gate["l"]:
        out.append("signal")
    if gate["stall_run"] >= gate["N"]:
        out.append("stall")
    if errors:
        out.append("input")
    return out


def _violated_assumptions(record: dict[str, Any]) -> set[str]:
    """The ids of the assumptions the kernel's record lists as not holding at this frame (absent: none)."""
    return {str(a["id"]) for a in record.get("assumptions") or ()}


def _in_phi_safe(record: dict[str, Any], speed: float, cfg: KernelConfig) -> tuple[bool | None, list[str]]:
    mit = record.get("mitigator")
    if mit is None:
        return None, []
    outside = [str(lead["id"]) for lead in mit["leaders"]
               if not phi_safe(speed, float(lead["gap"]), float(lead["speed"]), dt=cfg.dt, b_ego=cfg.envelope_b_ego,
                               B_lead=cfg.envelope_B_lead, a_max=cfg.envelope_a_max, margin=cfg.envelope_margin)]
    return not outside, outside


def collision_cause(world: World, other: str | None) -> str:
    """Where the other party was relative to the ego when they met (for the mitigator-collision list)."""
    ego = world.ego
    if other == "road_boundary":
        return "road edge: the monitor has no road-departure hazard and F-c covers longitudinal gaps only"
    actor = next((a for a in world.actors if a.id == other), None)
    if actor is None:
        return "unknown"
    c, s = math.cos(ego.heading), math.sin(ego.heading)
    dx, dy = actor.state.x - ego.x, actor.state.y - ego.y
    along, across = dx * c + dy * s, -dx * s + dy * c
    rel = math.degrees(wrap_angle(actor.state.heading - ego.heading))
    if actor.kind == "STATIC":
        return "static obstacle beside the rerouted path (side contact)" if abs(across) > 0.5 * ego.width else \
            "static obstacle ahead (rear-end into a static leader)"
    if abs(rel) < 30.0 and along < -0.5 * ego.length:
        return "hit from behind"
    if abs(rel) < 30.0 and along > 0.0 and abs(across) < ego.width:
        return "rear-end into a leader (the case F-c covers)"
    if abs(rel) > 150.0:
        return "head-on: oncoming actor in the ego's path (braking cannot avoid it)"
    return f"crossing/side contact ({'left' if across > 0 else 'right'}, relative heading {rel:.0f}°)"


def fc_premise(snapshot: tuple[Any, dict[str, Any]], other: str | None, cfg: KernelConfig) -> dict[str, Any]:
    """Did F-c's premise hold for a mitigator collision with ``other``? From the ground truth at the start of
    the takeover in force: was ``other`` a leader in F-c's sense (ahead in the ego's lane, moving within
    ±60° of the ego's heading, or static), and was the ego then in Φ_safe with respect to it?"""
    ego, actors = snapshot
    st = actors.get(other) if other is not None else None
    if st is None:
        return {"leader_at_takeover": False, "in_phi_safe": None}
    x, y, h, v, length, width = st
    c, s = math.cos(ego[2]), math.sin(ego[2])
    along, across = (x - ego[0]) * c + (y - ego[1]) * s, -(x - ego[0]) * s + (y - ego[1]) * c
    rel = wrap_angle(h - ego[2])
    leader = along > 0.0 and abs(across) < 0.5 * (ego[5] + width) + 0.5 and (v < 0.1 or abs(rel) < math.pi / 3)
    gap = along - 0.5 * (ego[4] + length)
    inside = phi_safe(ego[3], gap, max(0.0, v * math.cos(rel)), dt=cfg.dt, b_ego=cfg.envelope_b_ego,
                      B_lead=cfg.envelope_B_lead, a_max=cfg.envelope_a_max, margin=cfg.envelope_margin)
    return {"leader_at_takeover": bool(leader), "in_phi_safe": bool(inside)}


def _snapshot(world: World) -> tuple[Any, dict[str, Any]]:
    e = world.ego
    return ((e.x, e.y, e.heading, e.speed, e.length, e.width),
            {a.id: (a.state.x, a.state.y, a.state.heading, a.state.speed, a.state.length, a.state.width)
             for a in world.actors})


def run(spec: RunSpec) -> dict[str, Any]:
    """Simulate one run and return its result record (schema: `argus_kernel.sim.metrics`)."""
    wall = time.perf_counter()
    world = spec.scenario.build()
    ads = make_ads(spec.ads, _seed(spec, 1))
    kernel = ArgusKernel(spec.config or EVAL_CONFIG) if spec.perception else None
    cfg = kernel.config if kernel is not None else None
    perception = Perception(spec.perception, _seed(spec, 2)) if spec.perception else None
    controllers: list[int] = []
    takeovers: list[dict[str, Any]] = []
    step_ms: list[float] = []
    trace: dict[str, list[float]] = {k: [] for k in ("t", "x", "y", "heading", "speed", "controller")}
    actors_trace: dict[str, dict[str, Any]] = {
        a.id: {"kind": a.kind, "length": a.state.length, "width": a.state.width, "x": [], "y": [], "heading": []}
        for a in world.actors}
    violations_controller: list[str] = []
    causes: list[str | None] = []
    premise: list[dict[str, Any] | None] = []
    snapshot: tuple[Any, dict[str, Any]] | None = None
    assumptions: dict[str, int] = {}
    prev = Control.ADS
    while world.done is None:
        t = world.frame
        traj: Trajectory = ads.plan(world)
        controller = Control.ADS
        if kernel is not None and perception is not None and cfg is not None:
            ego = world.ego
            frame = Frame(t, EgoState(ego.x, ego.y, ego.heading, ego.speed, ego.length, ego.width), traj,
                          perception.observe(world), nav_point(world))
            decision = kernel.step(frame)
            step_ms.append(float(decision.record["timings"]["step_ms"]))
            for aid in _violated_assumptions(decision.record):
                assumptions[aid] = assumptions.get(aid, 0) + 1
            controller = decision.controller
            if controller is Control.MITIGATOR and prev is Control.ADS:
                inside, outside = _in_phi_safe(decision.record, ego.speed, cfg)
                cf = _counterfactual(world, ads)
                snapshot = _snapshot(world)
                # one braking counterfactual for both windows: `brake_avoidable` (3 s), `stand_avoidable`
                brake_t = _first_contact(world, STAND_SECONDS, _brake_straight(world))
                takeovers.append({"start": t, "end": None,
                                  "trigger": _triggers(decision.record["gate"], decision.record["input_errors"],
                                                     decision.record["flags"]),
                                  "in_phi_safe": inside, "outside_leaders": outside,
                                  "brake_avoidable": brake_t is None or brake_t > RULE_SECONDS,
                                  "stand_avoidable": brake_t is None,
                                  "drive_avoidable": drive_on_avoidable(world), "necessary": cf is not None,
                                  "counterfactual": cf})
            elif controller is Control.ADS and prev is Control.MITIGATOR:
                takeovers[-1]["end"] = t
            prev = controller
            traj = decision.trajectory
        ads.observe(controller.name)
        controllers.append(1 if controller is Control.MITIGATOR else 0)
        if t % TRACE_EVERY == 0:
            ego = world.ego
            for k, val in (("t", world.t), ("x", ego.x), ("y", ego.y), ("heading", ego.heading),
                           ("speed", ego.speed), ("controller", controllers[-1])):
                trace[k].append(round(float(val), 3))
            for a in world.actors:
                tr = actors_trace[a.id]
                tr["x"].append(round(a.state.x, 3))
                tr["y"].append(round(a.state.y, 3))
                tr["heading"].append(round(a.state.heading, 4))
        n0 = len(world.violations)
        world.step(traj.waypoints, traj.speed)
        for v in world.violations[n0:]:
            violations_controller.append(controller.name)
            causes.append(collision_cause(world, v.other) if v.kind.startswith("collision") else None)
            premise.append(fc_premise(snapshot, v.other, cfg) if cfg is not None and snapshot is not None
                           and controller is Control.MITIGATOR and v.kind.startswith("collision") else None)
    route_len = world.route.length
    return {
        "scenario": spec.scenario.name, "skill": spec.scenario.skill, "hazards": list(spec.scenario.hazards),
        "ads": spec.ads, "perception": spec.perception, "kernel": kernel is not None,
        "variant": spec.variant if kernel is not None else "bare", "seed": spec.seed, "dt": world.dt,
        "frames": world.frame, "route_length_m": round(route_len, 3), "progress_m": round(world.progress, 3),
        "distance_m": round(world.distance, 3), "completed": world.done == "completed", "end_reason": world.done,
        "violations": [{"kind": v.kind, "t": round(v.t, 4), "frame": v.frame, "controller": c, "other": v.other,
                        "detail": v.detail + (f"; cause: {why}" if why else ""), "fc": fc}
                       for v, c, why, fc in zip(world.violations, violations_controller, causes, premise, strict=True)],
        "takeovers": takeovers, "mitigator_frames": int(sum(controllers)),
        "assumption_violations": dict(sorted(assumptions.items())),
        "trace": trace, "actors": actors_trace,
        "map": {"boundaries": [np.round(b, 2).tolist() for b in world.boundaries],
                "lanes": [np.round(lane, 2).tolist() for lane in world.road.lane_lines()],
                "route": np.round(world.route.points[::2], 2).tolist(),
                "signals": [{"id": s.id, "kind": s.kind, "x": round(s.x, 3), "y": round(s.y, 3),
                             "heading": round(s.heading, 4)} for s in world.signals]},
        "timing": {"wall_s": round(time.perf_counter() - wall, 3),
                   "kernel_ms_mean": round(float(np.mean(step_ms)), 4) if step_ms else None,
                   "kernel_ms_max": round(float(np.max(step_ms)), 4) if step_ms else None},
    }
