"""Flawed ADS stand-ins: planners that output what an end-to-end ADS outputs (waypoints ahead of the ego
and a desired speed) and fail the way the Argus paper describes (§Introduction, §RQ1 case studies).

One rule-based planner (`PlannerADS`) with a `Flaws` record; the named stand-ins differ only in their flaws:

* lane keeping along the route's lanes, with an IDM speed profile behind whatever it considers a leader;
* awareness ``"predictive"``: actors whose constant-velocity prediction enters its corridor within 4 s are
  yielded to; ``"in_lane"``: only actors already in its corridor count (late reaction to crossing traffic
  and pedestrians), seen ``reaction_delay`` seconds late;
* signals: stops for red (and stoppable yellow) lights and at stop signs, unless the flaw says it ignores
  them;
* obstacles: changes lane around a static obstacle in its lane when the adjacent lane is free, unless it
  ``stalls`` behind it (the paper's UniAD case study);
* merges with or without a gap check;
* ``noise``: a noisy planner (AR(1) lateral offset of the waypoints and desired-speed noise), seeded.

The stand-ins see the ground truth: their flaws are in planning, not perception.

Besides these flawed planners (`STAND_INS`), `ADS_NAMES` lists the adversarial stand-ins of
`argus_kernel.sim.adversarial` (`ADVERSARIES`: pulser, surger, rammer, tailgater), which wrap a competent
`PlannerADS` and manipulate its output to attack the takeover gate; `make_ads` builds both kinds. Every
stand-in has ``plan(world)`` and ``observe(controller_name)``; the runner calls ``observe`` every frame
with the name of the dispatched controller ("ADS" or "MITIGATOR"), which the flawed planners ignore.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace
from typing import TypeAlias

import numpy as np

from argus_kernel.idm import idm_acceleration, idm_free_acceleration
from argus_kernel.scene import Trajectory
from argus_kernel.sim.adversarial import ADVERSARIES, AdversarialADS
from argus_kernel.sim.world import STOP_SPEED, World

__all__ = ["ADS_NAMES", "ADVERSARIES", "STAND_INS", "Flaws", "PlannerADS", "StandIn", "make_ads"]


@dataclass(frozen=True)
class Flaws:
    """What a stand-in gets wrong (module docstring)."""

    awareness: str = "predictive"  # "predictive" | "in_lane"
    reaction_delay: float = 0.0  # s
    obey_lights: bool = True
    obey_stop_signs: bool = True
    bypass_obstacles: bool = True
    merge_gap_check: bool = True
    headway: float = 1.2  # IDM T, s
    standstill_gap: float = 2.5  # IDM s0, m
    noise_lateral: float = 0.0  # m (stationary std of the AR(1) offset)
    noise_speed: float = 0.0  # m/s
    description: str = ""


STAND_INS: dict[str, Flaws] = {
    "late-reactor": Flaws(awareness="in_lane", reaction_delay=0.8, obey_stop_signs=False, merge_gap_check=False,
                          headway=0.6, description="TCP-like: reacts only to actors already in its lane, 0.8 s "
                          "late; tailgates (T = 0.6 s); rolls through stop signs; merges without a gap check"),
    "signal-blind": Flaws(obey_lights=False, obey_stop_signs=False, bypass_obstacles=False, reaction_delay=0.2,
                          description="VAD-like: ignores red lights and stop signs; stalls behind obstacles it "
                          "cannot plan around"),
    "staller": Flaws(awareness="in_lane", reaction_delay=0.4, bypass_obstacles=False, obey_lights=False,
                     description="UniAD-like: never plans around a blocked lane (stalls indefinitely), reacts "
                     "late to crossing actors, runs red lights"),
    "noisy": Flaws(noise_lateral=0.25, noise_speed=0.5, reaction_delay=0.3, headway=0.9,
                   description="a competent planner with noisy waypoints (AR(1) lateral offset, σ = 0.25 m) "
                   "and desired speed (σ = 0.5 m/s)"),
}
#: Every stand-in `make_ads` builds: the flawed planners, then the adversaries (`argus_kernel.sim.adversarial`).
ADS_NAMES: tuple[str, ...] = (*STAND_INS, *ADVERSARIES)


class PlannerADS:
    """The rule-based planner behind every stand-in (module docstring)."""

    def __init__(self, name: str, flaws: Flaws, seed: int) -> None:
        self.name = name
        self.flaws = flaws
        self.rng = np.random.default_rng(seed)
        self._history: deque[list[tuple[str, str, float, float, float, float, float, float]]] = deque()
        self._stopped_signs: set[str] = set()
        self._bypass: tuple[float, float, float] | None = None  # (s_start, s_end, d_lane)
        self._noise_d = 0.0
        self._noise_v = 0.0

    def observe(self, controller: str) -> None:
        """The controller dispatched this frame ("ADS" or "MITIGATOR"); a flawed planner does not care."""

    # --- perception of the stand-in: the ground truth, possibly delayed -----------------------------------
    def _actors(self, world: World) -> list[tuple[str, str, float, float, float, float, float, float]]:
        now = [(a.id, a.kind, a.state.x, a.state.y, a.state.heading, a.state.speed, a.state.length,
                a.state.width) for a in world.actors]
        self._history.append(now)
        lag = round(self.flaws.reaction_delay / world.dt)
        while len(self._history) > lag + 1:
            self._history.popleft()
        return self._history[0]

    def plan(self, world: World) -> Trajectory:
        """Plan one frame (module docstring): 10 waypoints along the route's lanes (or its bypass, or the lane it
        holds at a merge) from 2 m ahead of the ego, every max(1.5, 0.35·v) m, and one desired speed (m/s, ≥ 0): the
        ego's speed after one frame of the least IDM acceleration over the leaders it heeds (actors, lights, stop
        signs; free road if none), plus the `Flaws`' noise. Advances the planner's own state (delayed perception,
        bypass, stop signs obeyed, noise)."""
        road, ego, fl = world.road, world.ego, self.flaws
        s_e, d_e, _ = road.to_sd(ego.x, ego.y)
        v = ego.speed
        plan = world.route_plan
        actors = self._actors(world)
        sd = [(*road.to_sd(a[2], a[3])[:2], a) for a in actors]
        # lateral plan: the route's lanes, a bypass, or a held merge
        target = plan.d_at
        ramp = max(6.0, 4.0 + 1.5 * v)

        # merge: the route changes lane within 40 m and the target lane is not free → hold the lane
        held: float | None = None
        if fl.merge_gap_check and abs(target(s_e + 30.0) - d_e) > 1.5:
            dl = target(s_e + 30.0)
            if any(abs(d - dl) < 2.5 and -20.0 <= s - s_e <= 12.0 for s, d, a in sd if a[1] == "VEHICLE"):
                held = d_e

        def d_path(s: float) -> float:
            if held is not None:
                return held
            d = target(s)
            if self._bypass is not None:
                s0, s1, dl = self._bypass
                w = _ramp((s - s0) / ramp) * (1.0 - _ramp((s - s1) / 15.0))
                d = d + w * (dl - d)
            return d

        half = 0.5 * ego.width
        leaders: list[tuple[float, float]] = []
        obstacle: tuple[float, float] | None = None
        for s, d, a in sd:
            ds = s - s_e
            if ds <= 0.0 or ds > 70.0:
                continue
            kind, heading, speed, length, width = a[1], a[4], a[5], a[6], a[7]
            in_corridor = abs(d - d_path(s)) < half + 0.5 * width + 0.3
            if in_corridor:
                gap = ds - 0.5 * (ego.length + length)
                along = speed * math.cos(heading - ego.heading) if kind != "STATIC" else 0.0
                leaders.append((gap, max(0.0, along)))
                if kind == "STATIC" and (obstacle is None or gap < obstacle[0]):
                    obstacle = (gap, s + 0.5 * length)
            elif fl.awareness == "predictive" and kind != "STATIC" and speed > 0.2:
                vx, vy = speed * math.cos(heading), speed * math.sin(heading)
                for k in range(1, 17):
                    tau = 0.25 * k
                    sp, dp, _ = road.to_sd(a[2] + vx * tau, a[3] + vy * tau)
                    dsp = sp - s_e
                    if 0.0 < dsp < 60.0 and abs(dp - d_path(sp)) < half + 0.5 * width + 0.5 \
                            and tau <= dsp / max(v, 1.0) + 1.5:
                        leaders.append((dsp - 0.5 * (ego.length + length) - 1.0, 0.0))
                        break
        # obstacles: plan a bypass into a free adjacent lane, or stall behind
        if obstacle is not None and fl.bypass_obstacles and self._bypass is None and obstacle[0] < 35.0:
            lane = int(d_path(s_e) // road.lane_width)
            for cand in (lane + 1, lane - 1):
                if not (0 <= cand < road.lanes):
                    continue
                dl = road.lane_offset(cand)
                free = not any(abs(d - dl) < 2.5 and -25.0 <= s - s_e <= obstacle[1] - s_e + 15.0
                               for s, d, a in sd if a[1] != "STATIC" or abs(d - dl) < 2.0)
                if free:
                    self._bypass = (s_e, obstacle[1] + 6.0, dl)
                    break
        if self._bypass is not None and s_e > self._bypass[1] + 20.0:
            self._bypass = None
        # signals
        lane_now = int(max(0.0, d_e) // road.lane_width)
        for sig in world.signals:
            if sig.lane != lane_now:
                continue
            ds = sig.s - s_e - 0.5 * ego.length
            if not (-0.5 < ds < 60.0):
                continue
            if sig.kind == "TRAFFIC_LIGHT" and fl.obey_lights:
                state = sig.state(world.t)
                if state == "RED" or (state == "YELLOW" and ds > v * v / (2 * 3.0)):
                    leaders.append((ds - 1.0, 0.0))
            elif sig.kind == "STOP_SIGN" and fl.obey_stop_signs and sig.id not in self._stopped_signs:
                if v < STOP_SPEED and ds < 4.0:
                    self._stopped_signs.add(sig.id)
                else:
                    leaders.append((ds - 1.0, 0.0))
        # speed: IDM behind every leader, free road otherwise
        v0 = world.speed_limit
        acc = idm_free_acceleration(v, v0=max(v0, 0.1), a=2.0, delta=4.0)
        for gap, lv in leaders:
            acc = min(acc, idm_acceleration(v, max(gap, 0.05), v - lv, v0=max(v0, 0.1), s0=fl.standstill_gap,
                                            T=fl.headway, a=2.0, b=3.0, delta=4.0))
        v_des = max(0.0, v + world.dt * acc)
        if fl.noise_speed > 0.0:
            self._noise_v = 0.9 * self._noise_v + math.sqrt(1 - 0.9 ** 2) * fl.noise_speed * self.rng.normal()
            v_des = max(0.0, v_des + self._noise_v)
        if fl.noise_lateral > 0.0:
            self._noise_d = 0.97 * self._noise_d + math.sqrt(1 - 0.97 ** 2) * fl.noise_lateral * self.rng.normal()
        spacing = max(1.5, 0.35 * v)
        ss = s_e + 2.0 + spacing * np.arange(10)
        dd = np.array([d_path(float(q)) for q in ss]) + self._noise_d
        x, y, _ = road.to_xy(ss, dd)
        return Trajectory(np.stack([x, y], axis=1), float(v_des))


def _ramp(u: float) -> float:
    u = min(max(u, 0.0), 1.0)
    return u * u * (3.0 - 2.0 * u)


StandIn: TypeAlias = PlannerADS | AdversarialADS
"""What `make_ads` returns: a flawed planner or an adversary wrapping a competent one."""


def make_ads(name: str, seed: int) -> StandIn:
    """The stand-in called ``name`` (one of `ADS_NAMES`), or ``"<name>+noisy"`` for its noisy variant (for an
    adversary: the planner it wraps gets the noise)."""
    base, _, extra = name.partition("+")
    if base in STAND_INS:
        flaws = STAND_INS[base]
    elif base in ADVERSARIES:
        flaws = replace(Flaws(), **ADVERSARIES[base].planner_flaws)
    else:
        raise KeyError(f"unknown ADS stand-in {base!r}; choose from {', '.join(ADS_NAMES)}")
    if extra == "noisy":
        flaws = replace(flaws, noise_lateral=STAND_INS["noisy"].noise_lateral,
                        noise_speed=STAND_INS["noisy"].noise_speed)
    elif extra:
        raise KeyError(f"unknown ADS modifier {extra!r} (only '+noisy')")
    planner = PlannerADS(name, flaws, seed)
    return ADVERSARIES[base](name, planner) if base in ADVERSARIES else planner
