"""Frame and scene value types: what the ADS and the BEV give the kernel each frame (SPEC §1, §6).

Every type is a frozen ``slots`` dataclass whose ``__post_init__`` hook coerces its inputs (numbers to
``float``, sequences to tuples, array-likes to read-only ``float64`` arrays, enum names to members). A
constructor never raises because a value is wrong; ``problems(path)`` names every defect (SPEC §6). How
coercion, equality and the strict-JSON codec work is the value machinery's, `argus_kernel.values`. One
deliberate exception to "the declared types": an unknown ``kind``/``state`` is kept as a ``str`` (the
annotations say ``ActorKind | str`` etc.), so that code which dispatches on the kind must handle it. The
kernel's output, `Decision`, is in `argus_kernel.decision`. Standard library and numpy only.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from argus_kernel.values import (
    _ID_MAX,
    _ID_MIN,
    FloatArray,
    InputError,
    Issues,
    _an,
    _brief,
    _check_array,
    _check_real,
    _empty_points,
    _enum,
    _get,
    _ident,
    _items,
    _jarr,
    _jf,
    _kind_problem,
    _parr,
    _pf,
    _points,
    _real,
    _speed,
    _Value,
)

__all__ = [
    "POSE_FLOATS",
    "SPEED_LIMIT_RULE",
    "Actor",
    "ActorKind",
    "EgoState",
    "Frame",
    "InputError",
    "NavPoint",
    "Scene",
    "SignalKind",
    "SignalState",
    "StopSignal",
    "Trajectory",
]


class ActorKind(enum.Enum):
    """Kind of a BEV traffic participant (SPEC §1; paper §Hazard Monitor "Motion Prediction")."""

    VEHICLE = "VEHICLE"
    PEDESTRIAN = "PEDESTRIAN"
    STATIC = "STATIC"


class SignalKind(enum.Enum):
    """Kind of stop signal (SPEC §1, §3; paper §Hazard Monitor, "influence regions of stop signals")."""

    STOP_SIGN = "STOP_SIGN"
    TRAFFIC_LIGHT = "TRAFFIC_LIGHT"


class SignalState(enum.Enum):
    """Traffic-light state; a stop sign is always ``RED`` (SPEC §1, §3)."""

    RED = "RED"
    YELLOW = "YELLOW"
    GREEN = "GREEN"


@dataclass(frozen=True, slots=True, eq=False)
class EgoState(_Value):
    """The ego vehicle at frame t (SPEC §1): position (m), heading (rad, CCW from +x), speed ≥ 0 (m/s),
    box length/width (m). Paper §Hazard Monitor "Motion Prediction": p, θ, v from onboard sensors, L, W
    from the vehicle specification."""

    x: float
    y: float
    heading: float
    speed: float
    length: float = 4.9
    width: float = 2.1
    _issues: Issues = field(default=(), init=False, repr=False, compare=False)

    _FLOATS: ClassVar[tuple[tuple[str, str], ...]] = (
        ("x", ""), ("y", ""), ("heading", ""), ("speed", ">=0"), ("length", ">0"), ("width", ">0"),
    )

    def __post_init__(self) -> None:
        issues: list[tuple[str, str]] = []
        self._coerce_floats(self._FLOATS, issues)
        object.__setattr__(self, "_issues", tuple(issues))

    def problems(self, path: str = "ego") -> list[str]:
        """Non-finite values, negative speed, non-positive length/width (SPEC §6)."""
        p = path
        out: list[str] = []
        self._check_floats(self._FLOATS, out, p)
        return out

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict, field order (module docstring)."""
        return self._json_issues({name: _jf(getattr(self, name)) for name, _ in self._FLOATS})

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "ego") -> EgoState:
        """Inverse of ``to_json``; raises ``InputError`` only if ``d`` is structurally malformed."""
        vals = [_pf(_get(d, n, where), f"{where}.{n}") for n, _ in cls._FLOATS]
        return cls._with_issues(cls(*vals), d, where)


@dataclass(frozen=True, slots=True, eq=False)
class Actor(_Value):
    """A BEV traffic participant (SPEC §1; paper §Hazard Monitor "Motion Prediction": p, v, θ, L, W).

    ``id`` (a str, or an int that fits in 64 bits) must be unique within a scene and stable across
    frames (the monitor differences speed and heading against the previous frame, SPEC §3). A ``kind``
    that is not an ``ActorKind`` is kept as a str and reported by ``problems()``.
    """

    id: int | str
    kind: ActorKind | str
    x: float
    y: float
    heading: float
    speed: float
    length: float
    width: float
    _issues: Issues = field(default=(), init=False, repr=False, compare=False)

    _FLOATS: ClassVar[tuple[tuple[str, str], ...]] = EgoState._FLOATS

    def __post_init__(self) -> None:
        issues: list[tuple[str, str]] = []
        ident, why = _ident(self.id, f"<invalid id {_brief(self.id)}>")
        object.__setattr__(self, "id", ident)
        if why:
            issues.append(("id", why))
        kind, why = _enum(self.kind, ActorKind)
        object.__setattr__(self, "kind", kind)
        if why:
            issues.append(("kind", why))
        self._coerce_floats(self._FLOATS, issues)
        object.__setattr__(self, "_issues", tuple(issues))

    def problems(self, path: str = "actor") -> list[str]:
        """Bad id type, unknown kind, non-finite values, negative speed, non-positive size (SPEC §6)."""
        p = path
        out: list[str] = []
        self._reported(out, p, "id")
        if not self._reported(out, p, "kind"):
            _kind_problem(out, f"{p}.kind", self.kind, ActorKind)
        self._check_floats(self._FLOATS, out, p)
        return out

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict, field order (module docstring)."""
        kind = self.kind.value if isinstance(self.kind, ActorKind) else self.kind
        d: dict[str, Any] = {"id": self.id, "kind": kind}
        d.update({name: _jf(getattr(self, name)) for name, _ in self._FLOATS})
        return self._json_issues(d)

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "actor") -> Actor:
        """Inverse of ``to_json``; raises ``InputError`` only if ``d`` is structurally malformed."""
        vals = [_pf(_get(d, n, where), f"{where}.{n}") for n, _ in cls._FLOATS]
        return cls._with_issues(cls(_get(d, "id", where), _get(d, "kind", where), *vals), d, where)


#: The float fields of a stop signal and of the nav point, and their rules (finite).
POSE_FLOATS: tuple[tuple[str, str], ...] = (("x", ""), ("y", ""), ("heading", ""))
#: The rule of `Scene.speed_limit` (SPEC §6).
SPEED_LIMIT_RULE = ">0"


@dataclass(frozen=True, slots=True, eq=False)
class StopSignal(_Value):
    """A stop sign or traffic light (SPEC §1, §3): (x, y) is the centre of the stop line and ``heading`` the
    direction of travel it governs; the 3 × 3 m influence region lies just before the line (paper §Hazard
    Monitor). ``state`` matters only for traffic lights (a region is active while RED)."""

    id: int | str
    kind: SignalKind | str
    x: float
    y: float
    heading: float
    state: SignalState | str = SignalState.RED
    _issues: Issues = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        issues: list[tuple[str, str]] = []
        ident, why = _ident(self.id, f"<invalid id {_brief(self.id)}>")
        object.__setattr__(self, "id", ident)
        if why:
            issues.append(("id", why))
        kind, why = _enum(self.kind, SignalKind)
        object.__setattr__(self, "kind", kind)
        if why:
            issues.append(("kind", why))
        for name, _ in POSE_FLOATS:
            v, why = _real(getattr(self, name))
            object.__setattr__(self, name, v)
            if why:
                issues.append((name, why))
        state, why = _enum(self.state, SignalState)
        object.__setattr__(self, "state", state)
        if why:
            issues.append(("state", why))
        object.__setattr__(self, "_issues", tuple(issues))

    def problems(self, path: str = "signal") -> list[str]:
        """Bad id type, unknown kind/state, non-finite position/heading (SPEC §6)."""
        p = path
        out: list[str] = []
        self._reported(out, p, "id")
        if not self._reported(out, p, "kind"):
            _kind_problem(out, f"{p}.kind", self.kind, SignalKind)
        for name, _ in POSE_FLOATS:
            if not self._reported(out, p, name):
                _check_real(out, f"{p}.{name}", getattr(self, name))
        if not self._reported(out, p, "state"):
            _kind_problem(out, f"{p}.state", self.state, SignalState)
        return out

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict, field order (module docstring)."""
        kind = self.kind.value if isinstance(self.kind, SignalKind) else self.kind
        state = self.state.value if isinstance(self.state, SignalState) else self.state
        d: dict[str, Any] = {"id": self.id, "kind": kind}
        d.update({name: _jf(getattr(self, name)) for name, _ in POSE_FLOATS})
        d["state"] = state
        return self._json_issues(d)

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "signal") -> StopSignal:
        """Inverse of ``to_json``; raises ``InputError`` only if ``d`` is structurally malformed."""
        x, y, h = (_pf(_get(d, n, where), f"{where}.{n}") for n, _ in POSE_FLOATS)
        obj = cls(_get(d, "id", where), _get(d, "kind", where), x, y, h, _get(d, "state", where))
        return cls._with_issues(obj, d, where)


def _check_members(
    out: list[str], owner: _Value, p: str, attr: str, label: str, seq: Sequence[Actor | StopSignal]
) -> None:
    """Each member's problems, and one reason per duplicate id (naming the first occurrence)."""
    owner._reported(out, p, attr)
    first: dict[int | str, int] = {}
    for i, item in enumerate(seq):
        sub = f"{attr}[{i}]"
        if owner._reported(out, p, sub):
            continue
        out.extend(item.problems(f"{p}.{sub}"))
        if any(s == "id" for s, _ in item._issues):
            continue
        if item.id in first:
            where = f"{attr}[{first[item.id]}]"
            out.append(f"{p}.{sub}.id: duplicate {label} id {_brief(item.id)} (first at {where})")
        else:
            first[item.id] = i


def _placeholder_actor(i: int) -> Actor:
    nan = math.nan
    return Actor(f"<invalid actors[{i}]>", "<invalid>", nan, nan, nan, nan, nan, nan)


def _placeholder_signal(i: int) -> StopSignal:
    nan = math.nan
    return StopSignal(f"<invalid stop_signals[{i}]>", "<invalid>", nan, nan, nan, "<invalid>")


def _typed_members(value: object, name: str, cls: type, noun: str, placeholder: Any,
                   issues: list[tuple[str, str]]) -> tuple[Any, ...]:
    """The elements of `value` that are `cls` instances; any other element is replaced by its placeholder at
    the same index and reported (SPEC §6: nothing is silently dropped)."""
    items, why = _items(value)
    if why:
        issues.append((name, why))
    out: list[Any] = []
    for i, item in enumerate(items):
        if isinstance(item, cls):
            out.append(item)
        else:
            out.append(placeholder(i))
            issues.append((f"{name}[{i}]", f"must be {noun}, got {type(item).__name__}"))
    return tuple(out)


@dataclass(frozen=True, slots=True, eq=False, init=False)
class Scene(_Value):
    """The BEV scene at frame t (SPEC §1): actors, stop signals, road boundaries, speed limit (m/s).

    A road boundary is a polyline of K ≥ 2 points, stored as a read-only float64 (K, 2) array. Actor ids
    and signal ids must each be unique. An element that is not an ``Actor``/``StopSignal`` or a boundary
    that is not numeric (K, 2) is replaced by a NaN placeholder (empty array) at the same index and
    reported (nothing is silently dropped, SPEC §6). The explicit ``__init__`` accepts any iterables and
    array-likes and then runs the ``__post_init__`` hook.
    """

    actors: tuple[Actor, ...]
    stop_signals: tuple[StopSignal, ...]
    road_boundaries: tuple[FloatArray, ...]
    speed_limit: float
    _issues: Issues


    def __init__(
        self,
        actors: Iterable[Actor] = (),
        stop_signals: Iterable[StopSignal] = (),
        road_boundaries: Iterable[npt.ArrayLike] = (),
        speed_limit: float = 8.33,
    ) -> None:
        object.__setattr__(self, "actors", actors)
        object.__setattr__(self, "stop_signals", stop_signals)
        object.__setattr__(self, "road_boundaries", road_boundaries)
        object.__setattr__(self, "speed_limit", speed_limit)
        object.__setattr__(self, "_issues", ())
        self.__post_init__()

    def __post_init__(self) -> None:
        issues: list[tuple[str, str]] = []
        object.__setattr__(self, "actors", _typed_members(self.actors, "actors", Actor, "an Actor",
                                                          _placeholder_actor, issues))
        object.__setattr__(self, "stop_signals", _typed_members(self.stop_signals, "stop_signals", StopSignal,
                                                                "a StopSignal", _placeholder_signal, issues))

        items, why = _items(self.road_boundaries)
        if why:
            issues.append(("road_boundaries", why))
        bounds = []
        for i, b in enumerate(items):
            arr, why = _points(b)
            bounds.append(arr)
            if why:
                issues.append((f"road_boundaries[{i}]", why))
        object.__setattr__(self, "road_boundaries", tuple(bounds))

        v, why = _real(self.speed_limit)
        object.__setattr__(self, "speed_limit", v)
        if why:
            issues.append(("speed_limit", why))
        object.__setattr__(self, "_issues", tuple(issues))

    def problems(self, path: str = "scene") -> list[str]:
        """Children's problems, duplicate actor/signal ids, boundaries with < 2 points or non-finite
        points, non-positive speed limit (the IDM's v0 = 0.72 · limit must be > 0, SPEC §4)."""
        p = path
        out: list[str] = []
        _check_members(out, self, p, "actors", "actor", self.actors)
        _check_members(out, self, p, "stop_signals", "signal", self.stop_signals)
        self._reported(out, p, "road_boundaries")
        for i, b in enumerate(self.road_boundaries):
            sub = f"road_boundaries[{i}]"
            if self._reported(out, p, sub):
                continue
            if b.shape[0] < 2:
                out.append(f"{p}.{sub}: a polyline needs at least 2 points, got {b.shape[0]}")
            else:
                _check_array(out, f"{p}.{sub}", b)
        if not self._reported(out, p, "speed_limit"):
            _check_real(out, f"{p}.speed_limit", self.speed_limit, SPEED_LIMIT_RULE)
        return out

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict, field order (module docstring)."""
        return self._json_issues(
            {
                "actors": [a.to_json() for a in self.actors],
                "stop_signals": [s.to_json() for s in self.stop_signals],
                "road_boundaries": [_jarr(b) for b in self.road_boundaries],
                "speed_limit": _jf(self.speed_limit),
            }
        )

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "scene") -> Scene:
        """Inverse of ``to_json``; raises ``InputError`` only if ``d`` is structurally malformed."""
        lists = {}
        for key in ("actors", "stop_signals", "road_boundaries"):
            v = _get(d, key, where)
            if not isinstance(v, list):
                raise InputError(f"{where}.{key}: expected a JSON array, got {type(v).__name__}")
            lists[key] = v
        actors = [Actor.from_json(a, f"{where}.actors[{i}]") for i, a in enumerate(lists["actors"])]
        signals = [
            StopSignal.from_json(s, f"{where}.stop_signals[{i}]") for i, s in enumerate(lists["stop_signals"])
        ]
        bounds = [
            _parr(b, f"{where}.road_boundaries[{i}]", 2) for i, b in enumerate(lists["road_boundaries"])
        ]
        obj = cls(actors, signals, bounds, _pf(_get(d, "speed_limit", where), f"{where}.speed_limit"))
        return cls._with_issues(obj, d, where)


@dataclass(frozen=True, slots=True, eq=False, init=False)
class Trajectory(_Value):
    """A planned trajectory (SPEC §1): K waypoints (world frame, ordered ahead of the ego) as a read-only
    float64 (K, 2) array, and the desired speed ≥ 0 (m/s) — one float, or a read-only float64 (K,) array
    with one value per waypoint. Paper §Approach Overview: "the desired waypoints and speed".

    The explicit ``__init__`` accepts array-likes (SPEC §1) and then runs the ``__post_init__`` hook.
    """

    waypoints: FloatArray
    speed: float | FloatArray
    _issues: Issues


    def __init__(self, waypoints: npt.ArrayLike, speed: float | npt.ArrayLike) -> None:
        object.__setattr__(self, "waypoints", waypoints)
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "_issues", ())
        self.__post_init__()

    def __post_init__(self) -> None:
        issues: list[tuple[str, str]] = []
        wp, why = _points(self.waypoints)
        object.__setattr__(self, "waypoints", wp)
        if why:
            issues.append(("waypoints", why))
        sp, why = _speed(self.speed)
        object.__setattr__(self, "speed", sp)
        if why:
            issues.append(("speed", why))
        object.__setattr__(self, "_issues", tuple(issues))

    def speeds(self) -> FloatArray:
        """The speed at each waypoint, shape (K,): a scalar speed broadcast; NaNs if the lengths differ."""
        k = self.waypoints.shape[0]
        if isinstance(self.speed, np.ndarray):
            out = self.speed if self.speed.shape == (k,) else np.full(k, math.nan)
        else:
            out = np.full(k, self.speed, dtype=np.float64)
        if out.flags.writeable:
            out.flags.writeable = False
        return out

    def problems(self, path: str = "trajectory") -> list[str]:
        """Empty trajectory, non-finite waypoints, non-finite or negative speed, speed/waypoint count
        mismatch, uncoercible shapes (SPEC §6)."""
        p = path
        out: list[str] = []
        k = self.waypoints.shape[0]
        if not self._reported(out, p, "waypoints"):
            if k == 0:
                out.append(f"{p}.waypoints: must contain at least one waypoint, got 0")
            else:
                _check_array(out, f"{p}.waypoints", self.waypoints)
        if not self._reported(out, p, "speed"):
            if isinstance(self.speed, np.ndarray):
                if self.speed.shape[0] != k:
                    n = self.speed.shape[0]
                    out.append(f"{p}.speed: must have one value per waypoint ({k}), got {n}")
                _check_array(out, f"{p}.speed", self.speed, nonneg=True)
            else:
                _check_real(out, f"{p}.speed", self.speed, ">=0")
        return out

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict, field order (module docstring)."""
        speed = _jarr(self.speed) if isinstance(self.speed, np.ndarray) else _jf(self.speed)
        return self._json_issues({"waypoints": _jarr(self.waypoints), "speed": speed})

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "trajectory") -> Trajectory:
        """Inverse of ``to_json``; raises ``InputError`` only if ``d`` is structurally malformed."""
        wp = _parr(_get(d, "waypoints", where), f"{where}.waypoints", 2)
        raw = _get(d, "speed", where)
        speed = _parr(raw, f"{where}.speed", 1) if isinstance(raw, list) else _pf(raw, f"{where}.speed")
        return cls._with_issues(cls(wp, speed), d, where)


@dataclass(frozen=True, slots=True, eq=False)
class NavPoint(_Value):
    """The next route target given to the ADS (SPEC §1): position (m), heading (rad). It is P3 of the
    mitigator's Bézier reference path (paper §Hazard Mitigator "Dense Waypoint Generation", SPEC §4)."""

    x: float
    y: float
    heading: float
    _issues: Issues = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        issues: list[tuple[str, str]] = []
        for name, _ in POSE_FLOATS:
            v, why = _real(getattr(self, name))
            object.__setattr__(self, name, v)
            if why:
                issues.append((name, why))
        object.__setattr__(self, "_issues", tuple(issues))

    def problems(self, path: str = "nav_point") -> list[str]:
        """Non-finite position or heading (SPEC §6)."""
        p = path
        out: list[str] = []
        for name, _ in POSE_FLOATS:
            if not self._reported(out, p, name):
                _check_real(out, f"{p}.{name}", getattr(self, name))
        return out

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict, field order (module docstring)."""
        return self._json_issues({name: _jf(getattr(self, name)) for name, _ in POSE_FLOATS})

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "nav_point") -> NavPoint:
        """Inverse of ``to_json``; raises ``InputError`` only if ``d`` is structurally malformed."""
        x, y, h = (_pf(_get(d, n, where), f"{where}.{n}") for n, _ in POSE_FLOATS)
        return cls._with_issues(cls(x, y, h), d, where)


def _placeholder_child(name: str) -> _Value:
    nan = math.nan
    if name == "ego":
        return EgoState(nan, nan, nan, nan, nan, nan)
    if name == "ads":
        return Trajectory(_empty_points(), nan)
    if name == "scene":
        return Scene()
    return NavPoint(nan, nan, nan)


_CHILDREN: tuple[tuple[str, type[_Value]], ...] = (
    ("ego", EgoState),
    ("ads", Trajectory),
    ("scene", Scene),
    ("nav_point", NavPoint),
)


@dataclass(frozen=True, slots=True, eq=False)
class Frame(_Value):
    """One kernel input (SPEC §1): frame index ``t`` (int ≥ 0, +1 per step; consecutiveness is checked by
    the kernel, SPEC §6), the ego state, the ADS trajectory, the BEV scene and the nav point.

    A child of the wrong type is replaced by a NaN/empty placeholder of the right type and reported.
    """

    t: int
    ego: EgoState
    ads: Trajectory
    scene: Scene
    nav_point: NavPoint
    _issues: Issues = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        issues: list[tuple[str, str]] = []
        t = self.t
        if isinstance(t, int | np.integer) and not isinstance(t, bool | np.bool_) and _ID_MIN <= t <= _ID_MAX:
            object.__setattr__(self, "t", int(t))
        elif isinstance(t, int | np.integer) and not isinstance(t, bool | np.bool_):
            object.__setattr__(self, "t", -1)
            issues.append(("t", "must fit in a signed 64-bit integer"))
        else:
            object.__setattr__(self, "t", -1)
            issues.append(("t", f"must be an int, got {type(t).__name__} {_brief(t)}"))
        for name, cls in _CHILDREN:
            value = getattr(self, name)
            if not isinstance(value, cls):
                object.__setattr__(self, name, _placeholder_child(name))
                issues.append((name, f"must be {_an(cls.__name__)}, got {type(value).__name__}"))
        object.__setattr__(self, "_issues", tuple(issues))

    def problems(self, path: str = "frame") -> list[str]:
        """Every reason the frame violates SPEC §6 (t < 0 or not an int, and each child's problems)."""
        p = path
        out: list[str] = []
        if not self._reported(out, p, "t") and self.t < 0:
            out.append(f"{p}.t: must be ≥ 0, got {self.t}")
        for name, _ in _CHILDREN:
            if not self._reported(out, p, name):
                out.extend(getattr(self, name).problems(f"{p}.{name}"))
        return out

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict, field order (module docstring); ``Frame.from_json`` inverts it exactly."""
        return self._json_issues(
            {
                "t": self.t,
                "ego": self.ego.to_json(),
                "ads": self.ads.to_json(),
                "scene": self.scene.to_json(),
                "nav_point": self.nav_point.to_json(),
            }
        )

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "frame") -> Frame:
        """Inverse of ``to_json`` (bit-identical floats, equal frame); raises ``InputError`` only if ``d`` is
        structurally malformed (missing keys, wrong JSON types)."""
        t = _get(d, "t", where)
        if isinstance(t, bool) or not isinstance(t, int):
            raise InputError(f"{where}.t: expected a JSON integer, got {_brief(t)}")
        obj = cls(
            t,
            EgoState.from_json(_get(d, "ego", where), f"{where}.ego"),
            Trajectory.from_json(_get(d, "ads", where), f"{where}.ads"),
            Scene.from_json(_get(d, "scene", where), f"{where}.scene"),
            NavPoint.from_json(_get(d, "nav_point", where), f"{where}.nav_point"),
        )
        return cls._with_issues(obj, d, where)
