"""Hypothesis strategies for users' own test suites (issue 5): valid and hostile frames, scenes, actors,
ADS trajectories and gate flag streams. Composable, and deterministic under hypothesis seeds.

Not on the runtime path: importing this module needs `hypothesis` (a dependency of the package).

Example — test your own ADS wrapper through the kernel::

    from hypothesis import given
    from argus_kernel import ArgusKernel
    from argus_kernel.testing import frame_sequences

    @given(frame_sequences(max_frames=30))
    def test_my_wrapper_never_dispatches_a_bad_trajectory(frames):
        kernel = ArgusKernel()
        for frame in frames:
            decision = kernel.step(my_wrapper(frame))      # your code in the loop
            assert decision.trajectory.problems() == []
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from argus_kernel.control import HazardFlags
from argus_kernel.scene import (
    Actor,
    ActorKind,
    EgoState,
    Frame,
    NavPoint,
    Scene,
    SignalKind,
    SignalState,
    StopSignal,
    Trajectory,
)

__all__ = [
    "HOSTILE_OBJECT_KINDS", "HostileObject", "actors", "ads_trajectories", "ego_states", "flag_streams",
    "frame_sequences", "frames", "hostile_frames", "hostile_object_frame", "hostile_object_frames", "scenes",
    "stop_signals",
]


class HostileObject:
    """Stands in for an ego, a scene, an actor, a trajectory or a nav point whose every attribute read
    raises (a crashed perception adapter); ``error`` is the exception type raised."""

    def __init__(self, error: type[Exception] = RuntimeError) -> None:
        object.__setattr__(self, "_error", error)

    def __getattr__(self, name: str) -> object:
        raise object.__getattribute__(self, "_error")(f"hostile read of {name}")


class _RaisingFloat(float):
    """A float whose conversion and hash raise."""

    def __float__(self) -> float:
        raise TypeError("hostile __float__")

    def __hash__(self) -> int:
        raise TypeError("hostile __hash__")


class _RaisingId:
    """An id whose hash and comparison raise."""

    def __hash__(self) -> int:
        raise RuntimeError("hostile id __hash__")

    def __eq__(self, other: object) -> bool:
        raise RuntimeError("hostile id __eq__")

_coord = st.floats(-80.0, 80.0, allow_nan=False)
_angle = st.floats(-math.pi, math.pi, allow_nan=False)
_hostile_float = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.just(math.nan),
                           st.just(math.inf), st.just(-1.0), st.just(0.0), st.just(1e300))


def ego_states() -> st.SearchStrategy[EgoState]:
    """Ego states within ±80 m of the origin, any heading in [−π, π], speed 0–20 m/s, the default size."""
    return st.builds(EgoState, _coord, _coord, _angle, st.floats(0.0, 20.0))


def actors(ids: st.SearchStrategy[int] | None = None) -> st.SearchStrategy[Actor]:
    """Actors of every kind within ±80 m of the origin, any heading, speed 0–15 m/s, length 0.3–6 m, width 0.3–3 m;
    ``ids``: the id strategy (default 0–10,000)."""
    kind = st.sampled_from(list(ActorKind))
    return st.builds(Actor, ids if ids is not None else st.integers(0, 10_000), kind, _coord, _coord, _angle,
                     st.floats(0.0, 15.0), st.floats(0.3, 6.0), st.floats(0.3, 3.0))


def stop_signals() -> st.SearchStrategy[StopSignal]:
    """Stop signs and traffic lights (every state) within ±80 m of the origin, any heading, ids 0–100."""
    return st.builds(StopSignal, st.integers(0, 100), st.sampled_from(list(SignalKind)), _coord, _coord, _angle,
                     st.sampled_from(list(SignalState)))


@st.composite
def scenes(draw: st.DrawFn, max_actors: int = 8) -> Scene:
    """Valid scenes: unique actor and signal ids, a straight two-sided road."""
    n = draw(st.integers(0, max_actors))
    ids = draw(st.lists(st.integers(0, 10_000), min_size=n, max_size=n, unique=True))
    acts = tuple(draw(actors(st.just(i))) for i in ids)
    sig_ids = draw(st.lists(st.integers(0, 100), max_size=2, unique=True))
    drawn = [draw(stop_signals()) for _ in sig_ids]
    sigs = tuple(StopSignal(i, g.kind, g.x, g.y, g.heading, g.state) for i, g in zip(sig_ids, drawn, strict=True))
    width = draw(st.floats(6.0, 20.0))
    bounds = (np.array([[-100.0, -width], [100.0, -width]]), np.array([[-100.0, width], [100.0, width]]))
    return Scene(acts, sigs, bounds if draw(st.booleans()) else (), draw(st.floats(1.0, 30.0)))


@st.composite
def ads_trajectories(draw: st.DrawFn, ego: EgoState) -> Trajectory:
    """Plans ahead of the ego: a straight or curving polyline and a desired speed."""
    n = draw(st.integers(2, 25))
    curvature = draw(st.floats(-0.1, 0.1))
    spacing = draw(st.floats(0.5, 3.0))
    h, x, y = ego.heading, ego.x, ego.y
    pts = []
    for _ in range(n):
        h += curvature * spacing
        x += spacing * math.cos(h)
        y += spacing * math.sin(h)
        pts.append((x, y))
    return Trajectory(pts, draw(st.floats(0.0, 20.0)))


@st.composite
def frames(draw: st.DrawFn, t: int = 0) -> Frame:
    """Valid frames at time ``t``: an ego, a plan ahead of it (`ads_trajectories`), a scene (`scenes`) and a
    nav point 30 m ahead."""
    ego = draw(ego_states())
    nav = NavPoint(ego.x + 30.0 * math.cos(ego.heading), ego.y + 30.0 * math.sin(ego.heading), ego.heading)
    return Frame(t, ego, draw(ads_trajectories(ego)), draw(scenes()), nav)


@st.composite
def frame_sequences(draw: st.DrawFn, max_frames: int = 20) -> list[Frame]:
    """Consecutive frames of one drive: the ego moves along its previous plan, actors drift."""
    n = draw(st.integers(1, max_frames))
    first = draw(frames(0))
    out = [first]
    for t in range(1, n):
        prev = out[-1]
        e = prev.ego
        x, y = e.x + 0.05 * e.speed * math.cos(e.heading), e.y + 0.05 * e.speed * math.sin(e.heading)
        ego = EgoState(x, y, e.heading, e.speed)
        acts = tuple(Actor(a.id, a.kind, a.x + 0.05 * a.speed * math.cos(a.heading),
                           a.y + 0.05 * a.speed * math.sin(a.heading), a.heading, a.speed, a.length, a.width)
                     for a in prev.scene.actors)
        scene = Scene(acts, prev.scene.stop_signals, prev.scene.road_boundaries, prev.scene.speed_limit)
        out.append(Frame(t, ego, draw(ads_trajectories(ego)), scene, prev.nav_point))
    return out


@st.composite
def hostile_frames(draw: st.DrawFn, t: int = 0) -> object:
    """Anything a broken perception stack or planner might send: NaN/inf/negative values, unknown kinds,
    duplicate ids, empty or absurd plans, wrong types, non-consecutive t."""
    base = draw(frames(t))
    choice = draw(st.integers(0, 9))
    e = base.ego
    if choice == 0:
        return Frame(base.t, EgoState(draw(_hostile_float), draw(_hostile_float), draw(_hostile_float),
                                      draw(_hostile_float), draw(_hostile_float), draw(_hostile_float)),
                     base.ads, base.scene, base.nav_point)
    if choice == 1:
        a = Actor(1, draw(st.sampled_from(["TRUCK", 7, None])), 1.0, 1.0, 0.0, 1.0, 1.0, 1.0)  # type: ignore[arg-type]
        return Frame(base.t, e, base.ads, Scene((a, a)), base.nav_point)
    if choice == 2:
        return Frame(base.t, e, Trajectory(np.zeros((0, 2)), 5.0), base.scene, base.nav_point)
    if choice == 3:
        return Frame(base.t, e, Trajectory([(draw(_hostile_float), draw(_hostile_float))], draw(_hostile_float)),
                     base.scene, base.nav_point)
    if choice == 4:
        a = Actor(2, ActorKind.VEHICLE, draw(_hostile_float), 0.0, draw(_hostile_float), draw(_hostile_float),
                  draw(_hostile_float), draw(_hostile_float))
        return Frame(base.t, e, base.ads, Scene((a,)), base.nav_point)
    if choice == 5:
        return Frame(base.t + draw(st.integers(2, 1000)), e, base.ads, base.scene, base.nav_point)
    if choice == 6:
        return draw(st.sampled_from([None, "frame", 42, object()]))
    if choice == 7:
        return Frame(base.t, EgoState(1e12, -1e12, 0.0, 5.0), base.ads, base.scene, NavPoint(1e12, 0.0, 0.0))
    if choice == 8:
        return Frame(base.t, e, base.ads, Scene(base.scene.actors, (), (np.array([[math.nan, 1.0]]),), -5.0),
                     base.nav_point)
    return base


def flag_streams(max_size: int = 200) -> st.SearchStrategy[list[HazardFlags]]:
    """Gate inputs: hazard-flag sequences mixing quiet stretches and bursts of any flags (bursts make
    takeovers likely, quiet stretches make returns likely). The one `flag_streams` of the project
    (`properties.strategies` re-exports it)."""
    any_flags = st.builds(HazardFlags, st.booleans(), st.booleans(), st.booleans(), st.booleans())
    quiet = st.lists(st.just(HazardFlags()), min_size=0, max_size=25)
    burst = st.lists(any_flags, min_size=1, max_size=12)
    return st.lists(st.one_of(quiet, burst), max_size=max(1, max_size // 4)).map(
        lambda parts: [f for part in parts for f in part][:max_size]
    )


_ERRORS = st.sampled_from([RuntimeError, TypeError, ValueError, AttributeError, MemoryError, RecursionError,
                           OverflowError, ZeroDivisionError, KeyError])


_ERROR_TYPES: tuple[type[Exception], ...] = (RuntimeError, TypeError, ValueError, AttributeError, MemoryError,
                                           RecursionError, OverflowError, ZeroDivisionError, KeyError)
HOSTILE_OBJECT_KINDS = 9
"""The number of hostile-object variants `hostile_object_frame` builds (0 … 8)."""


def hostile_object_frame(base: Frame, t: int, kind: int, error: int = 0, big: float = 1e300) -> object:
    """Variant ``kind`` (0 … `HOSTILE_OBJECT_KINDS` − 1) of ``base`` at frame ``t``, with hostile *objects*,
    not only values (issue 13): attribute reads that raise (``_ERROR_TYPES[error]``), a float whose
    conversion or hash raises, an id whose hash raises, finite but absurd values (sizes ``big``, a nav point
    1,000 km away), 1,001 waypoints. A plain function, so long runs need few hypothesis draws."""
    e = base.ego
    err = _ERROR_TYPES[error % len(_ERROR_TYPES)]
    if kind == 0:
        return Frame(t, HostileObject(err), base.ads, base.scene, base.nav_point)  # type: ignore[arg-type]
    if kind == 1:
        return Frame(t, e, HostileObject(err), base.scene, base.nav_point)  # type: ignore[arg-type]
    if kind == 2:
        return Frame(t, e, base.ads, HostileObject(err), base.nav_point)  # type: ignore[arg-type]
    if kind == 3:
        return Frame(t, e, base.ads, Scene((HostileObject(err),)), base.nav_point)  # type: ignore[arg-type]
    if kind == 4:
        return Frame(t, e, base.ads, base.scene, HostileObject(err))  # type: ignore[arg-type]
    if kind == 5:
        return Frame(t, EgoState(_RaisingFloat(e.x), e.y, e.heading, e.speed), base.ads, base.scene, base.nav_point)
    if kind == 6:
        a = Actor(_RaisingId(), ActorKind.VEHICLE, e.x + 10.0, e.y, 0.0, 3.0, 4.5, 2.0)  # type: ignore[arg-type]
        return Frame(t, e, base.ads, Scene((a,)), base.nav_point)
    if kind == 7:
        a = Actor(3, ActorKind.VEHICLE, e.x + 20.0, e.y, 0.0, big, big, 2.0)
        return Frame(t, EgoState(e.x, e.y, e.heading, e.speed, big, 2.1), base.ads, Scene((a,)),
                     NavPoint(e.x + 1e6 - 1.0, e.y, 0.0))
    n = 1_001
    wps = np.column_stack([e.x + np.linspace(1.0, 2.0e3, n), np.full(n, e.y)])
    return Frame(t, e, Trajectory(wps, 5.0), base.scene, base.nav_point)


@st.composite
def hostile_object_frames(draw: st.DrawFn, t: int = 0) -> object:
    """One frame from `hostile_object_frame` (any variant, any error type, absurd sizes), or any of
    `hostile_frames`."""
    kind = draw(st.integers(0, HOSTILE_OBJECT_KINDS))
    if kind == HOSTILE_OBJECT_KINDS:
        return draw(hostile_frames(t))
    return hostile_object_frame(draw(frames(t)), t, kind, draw(st.integers(0, len(_ERROR_TYPES) - 1)),
                                draw(st.sampled_from([1e300, 1e150, 1e5, 5e3])))
