"""Scenes with exact prediction for F-b (docs/specification.md §5): every participant moves exactly as the
monitor's own model predicts, and `run_exact_scene` compares the monitor's flags with the simulated truth.
The scene model and its hypothesis strategy live here, below the property suite
`argus_kernel.properties.monitor_props` and the claim module `argus_kernel.proofs.monitor_claims`, which both
use them (a checker must not import a test suite). The scene construction and the checked properties are
described in `argus_kernel.properties.monitor_props`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from hypothesis import strategies as st

from argus_kernel.config import KernelConfig
from argus_kernel.dynamics import MATH, kbm_step
from argus_kernel.geometry import obb_overlap
from argus_kernel.monitor import HazardMonitor
from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory

__all__ = ["T_OBSERVED", "ExactActor", "ExactOutcome", "ExactScene", "exact_scenes", "run_exact_scene"]


T_OBSERVED = 20  # frames the monitor sees after frame 0


@dataclass(frozen=True)
class ExactActor:
    """One participant of an exact scene at frame 0: centre (x, y) in m, heading in rad, speed in m/s, the
    constant controls of its KBM motion (`accel` in m/s², `steer` in rad) and its size (`length`, `width`) in m."""

    kind: ActorKind
    x: float
    y: float
    heading: float
    speed: float
    accel: float
    steer: float
    length: float
    width: float


@dataclass(frozen=True)
class ExactScene:
    """The ego at the origin, straight at constant `ego_speed` (m/s, ≥ 0) along `ego_heading` (rad), the
    `actors`, and `frames` the monitor sees after frame 0."""

    ego_speed: float
    ego_heading: float
    actors: tuple[ExactActor, ...]
    frames: int = T_OBSERVED


@dataclass
class ExactOutcome:
    """What the run showed; `*_failures` are (actor index, true frame j, frame t) triples."""

    true_intersections: list[tuple[int, int]] = field(default_factory=list)
    prediction_failures: list[tuple[int, int, int]] = field(default_factory=list)
    eventual_failures: list[tuple[int, int]] = field(default_factory=list)
    first_frame_failures: list[tuple[int, int, int]] = field(default_factory=list)
    collision_frames: list[int | None] = field(default_factory=list)
    flags: list[bool] = field(default_factory=list)


@st.composite
def exact_actor(draw: st.DrawFn, ego_speed: float, ego_heading: float, steps: int) -> ExactActor:
    """One `ExactActor`: a vehicle (half the draws), pedestrian or static obstacle 0–70 m ahead along
    `ego_heading` (rad) and up to 8 m to either side, any heading; a vehicle's acceleration is raised so that it
    still moves (≥ 0.3 m/s) after `steps` frames (≥ 1). `ego_speed` is not used."""
    kind = draw(st.sampled_from([ActorKind.VEHICLE, ActorKind.VEHICLE, ActorKind.PEDESTRIAN, ActorKind.STATIC]))
    along = draw(st.floats(0.0, 70.0))
    lateral = draw(st.floats(-8.0, 8.0))
    c, s = math.cos(ego_heading), math.sin(ego_heading)
    x, y = along * c - lateral * s, along * s + lateral * c
    heading = draw(st.floats(-math.pi, math.pi))
    if kind is ActorKind.VEHICLE:
        speed = draw(st.floats(0.5, 15.0))
        accel = draw(st.floats(-3.0, 2.0))
        accel = max(accel, (0.3 - speed) / (steps * 0.05))  # keeps moving: the (a, δ) estimate stays exact
        steer = draw(st.floats(-0.5, 0.5))
        length, width = draw(st.floats(3.5, 5.5)), draw(st.floats(1.6, 2.3))
    elif kind is ActorKind.PEDESTRIAN:
        speed, accel, steer = draw(st.floats(0.0, 3.0)), 0.0, 0.0
        length = width = draw(st.floats(0.4, 0.9))
    else:
        speed, accel, steer = 0.0, 0.0, 0.0
        length, width = draw(st.floats(0.5, 4.0)), draw(st.floats(0.5, 4.0))
    return ExactActor(kind, x, y, heading, speed, accel, steer, length, width)


@st.composite
def exact_scenes(draw: st.DrawFn, horizon: int = 60) -> ExactScene:
    """Scenes whose participants move exactly as the monitor predicts (see module docstring)."""
    ego_speed = draw(st.floats(0.0, 15.0))
    ego_heading = draw(st.floats(-math.pi, math.pi))
    steps = T_OBSERVED + horizon + 1
    actors = tuple(draw(st.lists(exact_actor(ego_speed, ego_heading, steps), min_size=1, max_size=4)))
    return ExactScene(ego_speed, ego_heading, actors)


def _truth(scene: ExactScene, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """True states (x, y, θ, v) of the ego (steps,4) and actors (A, steps, 4) by iterating `kbm_step`."""
    ego = np.empty((steps, 4))
    state = (0.0, 0.0, scene.ego_heading, scene.ego_speed)
    for k in range(steps):
        ego[k] = state
        state = kbm_step(*state, 0.0, 0.0, 4.9, 0.05, MATH)
    acts = np.empty((len(scene.actors), steps, 4))
    for j, a in enumerate(scene.actors):
        st_ = (a.x, a.y, a.heading, a.speed)
        for k in range(steps):
            acts[j, k] = st_
            st_ = kbm_step(*st_, a.accel, a.steer, a.length, 0.05, MATH)
    return ego, acts


def run_exact_scene(scene: ExactScene, config: KernelConfig | None = None) -> ExactOutcome:
    """Run the monitor over frames 0 … T of an exact scene and judge F-b (module docstring)."""
    cfg = config or KernelConfig()
    H = cfg.horizon
    steps = scene.frames + H + 1
    ego_t, act_t = _truth(scene, steps)
    sizes = np.array([(a.length, a.width) for a in scene.actors])
    ov = obb_overlap(ego_t[:, 0], ego_t[:, 1], np.cos(ego_t[:, 2]), np.sin(ego_t[:, 2]), 4.9 / 2, 2.1 / 2,
                     act_t[:, :, 0], act_t[:, :, 1], np.cos(act_t[:, :, 2]), np.sin(act_t[:, :, 2]),
                     sizes[:, 0:1] / 2, sizes[:, 1:2] / 2)
    mon = HazardMonitor(cfg)
    out = ExactOutcome()
    c, s = math.cos(scene.ego_heading), math.sin(scene.ego_heading)
    for t in range(scene.frames + 1):
        ex, ey, eh, ev = ego_t[t]
        ego = EgoState(ex, ey, eh, ev)
        plan = Trajectory([(ex + 2.0 * (k + 1) * c, ey + 2.0 * (k + 1) * s) for k in range(30)], scene.ego_speed)
        actors = tuple(Actor(j, a.kind, float(act_t[j, t, 0]), float(act_t[j, t, 1]), float(act_t[j, t, 2]),
                             float(act_t[j, t, 3]), a.length, a.width) for j, a in enumerate(scene.actors))
        r = mon.evaluate(Frame(t, ego, plan, Scene(actors), NavPoint(ex + 60 * c, ey + 60 * s, eh)))
        out.collision_frames.append(r.collision_frame)
        out.flags.append(r.flags.collision)
    T = scene.frames
    for j_actor, j in zip(*np.nonzero(ov), strict=True):
        j = int(j)
        tp = max(1, j - H)
        if tp > T:
            continue
        out.true_intersections.append((int(j_actor), j))
        for t in range(tp, min(j, T) + 1):
            ct = out.collision_frames[t]
            if ct is None or ct > j:
                out.prediction_failures.append((int(j_actor), j, t))
        onset = j == 0 or not ov[j_actor, j - 1]  # the first frame of a contact with this actor
        if not onset:
            continue
        if tp >= 2 and not out.flags[tp]:  # C^{tp−1} comes from an exact frame only from frame 1 on
            out.first_frame_failures.append((int(j_actor), j, tp))
        if j <= T and not any(out.flags[tp: j + 1]):
            in_contact = all(out.collision_frames[t] == t for t in range(tp - 1, j + 1))
            if not in_contact:
                out.eventual_failures.append((int(j_actor), j))
    return out
