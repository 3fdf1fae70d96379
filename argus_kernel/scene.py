"""Frame and scene value types: what the ADS and the BEV give the kernel each frame (SPEC §1, §6).

Every type is a frozen ``slots`` dataclass whose ``__post_init__`` hook coerces its inputs (numbers to
``float``, sequences to tuples, array-likes to read-only ``float64`` arrays, enum names to members).

Fail-safe construction (SPEC §6). A constructor never raises because a value is *wrong*: NaN, ±inf,
negative sizes, unknown enum values, duplicate ids and empty trajectories are all stored as given and
reported by ``problems(path)``, which returns one human-readable reason per defect, naming the field path
(``"frame.scene.actors[2].length: must be > 0, got -1.0"``) and recursing into children. A value that cannot
be coerced at all (a non-numeric coordinate, waypoints that are not an (K, 2) numeric array, an ``ego`` that
is not an ``EgoState``) is replaced by a placeholder (NaN, an empty (0, 2) array, a NaN-filled child) and the
reason is kept for ``problems()``, so that downstream code always sees the declared shapes and types — with
one deliberate exception: an unknown ``kind``/``state`` is kept as a ``str`` (the annotations say
``ActorKind | str`` etc.), so that code which dispatches on the kind must handle it.

Equality and hashing are structural over the stored values (arrays compared element-wise) and consistent:
NaN equals NaN and 0.0 equals −0.0, so a frame equals its JSON round trip. ``Decision`` holds a mutable
``record`` dict and is explicitly unhashable.

JSON (``to_json`` / ``from_json``): plain dicts in field order, floats as Python floats (``json.dumps``
round-trips them bit-exactly), non-finite floats as the strings ``"NaN"``, ``"Infinity"``, ``"-Infinity"``
so that the output is strict JSON (``allow_nan=False``); coercion reasons travel under ``"_coercion"``.
Standard library and numpy only.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import Field, dataclass, field, fields
from typing import Any, ClassVar, TypeVar, cast

import numpy as np
import numpy.typing as npt

from argus_kernel.control import Control, HazardFlags

__all__ = [
    "Actor",
    "ActorKind",
    "Decision",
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

FloatArray = npt.NDArray[np.float64]
Issues = tuple[tuple[str, str], ...]
"""Coercion reasons: (sub-path relative to the object, reason)."""

_E = TypeVar("_E", bound=enum.Enum)
_V = TypeVar("_V", bound="_Value")


class InputError(ValueError):
    """A frame violates SPEC §6: raised in strict mode (``ArgusKernel(strict=True)``) and by ``from_json``.

    ``problems`` holds every reason (the same strings ``problems()`` returns).
    """

    def __init__(self, problems: str | Iterable[str]) -> None:
        self.problems: tuple[str, ...] = (problems,) if isinstance(problems, str) else tuple(problems)
        super().__init__("; ".join(self.problems) if self.problems else "invalid input")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.problems,))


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


# --------------------------------------------------------------------------------------------------------
# Coercion helpers: each returns (stored value, reason or None) and never raises.


def _brief(value: object, limit: int = 60) -> str:
    """``repr(value)`` truncated to ``limit`` characters; never raises (huge ints, hostile ``__repr__``)."""
    try:
        text = repr(value)
    except Exception:  # fail-safe: e.g. int too large to print, or a raising __repr__
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _real(value: object) -> tuple[float, str | None]:
    if isinstance(value, bool | np.bool_):
        return math.nan, f"must be a real number, got bool {value!r}"
    if isinstance(value, int | float | np.integer | np.floating):
        try:
            return float(value), None
        except OverflowError:
            return math.nan, f"must be representable as a float, got {_brief(value)}"
        except Exception as err:  # fail-safe: a subclass whose __float__ raises
            return math.nan, f"must be a real number, its conversion raised {type(err).__name__}"
    return math.nan, f"must be a real number, got {type(value).__name__}"


_ID_MIN, _ID_MAX = -(2**63), 2**63 - 1


def _ident(value: object, placeholder: str) -> tuple[int | str, str | None]:
    if isinstance(value, bool | np.bool_):
        return placeholder, f"must be an int or str, got bool {value!r}"
    if isinstance(value, int | np.integer):
        if not _ID_MIN <= value <= _ID_MAX:
            return placeholder, "must fit in a signed 64-bit integer (JSON interchange)"
        return int(value), None
    if isinstance(value, str):
        return value, None
    return placeholder, f"must be an int or str, got {type(value).__name__}"


def _enum(value: object, cls: type[_E]) -> tuple[_E | str, str | None]:
    if isinstance(value, cls):
        return value, None
    if isinstance(value, str):
        member = cls.__members__.get(value.upper())
        return (member, None) if member is not None else (value, None)
    text = _brief(value)
    return text, f"must be {_an(cls.__name__)}, got {type(value).__name__} {text}"


def _an(noun: str) -> str:
    return f"an {noun}" if noun[0] in "AEIOU" else f"a {noun}"


def _empty_points() -> FloatArray:
    arr = np.zeros((0, 2), dtype=np.float64)
    arr.flags.writeable = False
    return arr


def _points(value: object) -> tuple[FloatArray, str | None]:
    """Coerce an array-like to a read-only float64 (K, 2) copy; (0, 2) plus a reason if impossible."""
    try:
        raw = np.asarray(value)
    except Exception as exc:  # fail-safe: numpy may raise anything on exotic inputs
        return _empty_points(), f"must be a numeric array of shape (K, 2), got {type(value).__name__} ({exc})"
    if raw.dtype.kind not in "iuf":
        return _empty_points(), f"must be a numeric array of shape (K, 2), got dtype {raw.dtype}"
    if raw.size == 0:
        return _empty_points(), None
    if raw.ndim != 2 or raw.shape[1] != 2:
        return _empty_points(), f"must have shape (K, 2), got shape {raw.shape}"
    arr = np.array(raw, dtype=np.float64)
    arr.flags.writeable = False
    return arr, None


def _speed(value: object) -> tuple[float | FloatArray, str | None]:
    if isinstance(value, bool | np.bool_ | int | float | np.integer | np.floating):
        return _real(value)
    try:
        raw = np.asarray(value)
    except Exception as exc:  # fail-safe
        return math.nan, f"must be a real number or a 1-D numeric array, got {type(value).__name__} ({exc})"
    if raw.dtype.kind not in "iuf":
        return math.nan, f"must be a real number or a 1-D numeric array, got dtype {raw.dtype}"
    if raw.ndim == 0:
        return float(raw), None
    if raw.ndim != 1:
        return math.nan, f"must be a real number or a 1-D numeric array, got shape {raw.shape}"
    arr = np.array(raw, dtype=np.float64)
    arr.flags.writeable = False
    return arr, None


def _items(value: object) -> tuple[tuple[object, ...], str | None]:
    if isinstance(value, str | bytes | Mapping):
        return (), f"must be a sequence, got {type(value).__name__}"
    try:
        return tuple(cast(Iterable[object], value)), None
    except Exception as exc:  # fail-safe: not iterable, or the iterator raised
        return (), f"must be a sequence, got {type(value).__name__} ({exc})"


# --------------------------------------------------------------------------------------------------------
# Checks used by problems()


def _check_real(out: list[str], where: str, value: float, rule: str = "") -> None:
    """Append a reason if ``value`` is not finite or violates ``rule`` ("" | ">0" | ">=0")."""
    if not math.isfinite(value):
        out.append(f"{where}: must be finite, got {value!r}")
    elif rule == ">0" and not value > 0:
        out.append(f"{where}: must be > 0, got {value!r}")
    elif rule == ">=0" and not value >= 0:
        out.append(f"{where}: must be ≥ 0, got {value!r}")


def _check_array(out: list[str], where: str, arr: FloatArray, *, nonneg: bool = False) -> None:
    """One reason for the non-finite rows/entries of ``arr`` (and one for the negative ones if ``nonneg``)."""
    if arr.size == 0:
        return
    rows = arr.reshape(arr.shape[0], -1)
    bad = np.flatnonzero(~np.isfinite(rows).all(axis=1))
    if bad.size:
        i = int(bad[0])
        more = f" ({bad.size - 1} more)" if bad.size > 1 else ""
        out.append(f"{where}[{i}]: must be finite, got {_show(arr[i])}{more}")
    if nonneg:
        neg = np.flatnonzero((rows < 0).any(axis=1))
        if neg.size:
            i = int(neg[0])
            more = f" ({neg.size - 1} more)" if neg.size > 1 else ""
            out.append(f"{where}[{i}]: must be ≥ 0, got {_show(arr[i])}{more}")


def _show(x: object) -> str:
    if isinstance(x, np.ndarray):
        return repr(tuple(float(v) for v in x.ravel())) if x.ndim else repr(float(x))
    return repr(float(x)) if isinstance(x, np.floating) else repr(x)


# --------------------------------------------------------------------------------------------------------
# JSON helpers

_NONFINITE = {"NaN": math.nan, "Infinity": math.inf, "-Infinity": -math.inf}


def _jf(x: float) -> float | str:
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Infinity" if x > 0 else "-Infinity"
    return x


def _pf(v: object, where: str) -> float:
    if isinstance(v, str) and v in _NONFINITE:
        return _NONFINITE[v]
    if isinstance(v, int | float) and not isinstance(v, bool):
        return float(v)
    raise InputError(f"{where}: expected a JSON number or one of {sorted(_NONFINITE)}, got {_brief(v)}")


def _jarr(arr: FloatArray) -> list[Any]:
    if arr.ndim in (1, 2) and bool(np.isfinite(arr).all()):  # the common case: plain floats, one C call
        out: list[Any] = np.asarray(arr, dtype=np.float64).tolist()
        return out
    return [[_jf(float(v)) for v in row] for row in arr] if arr.ndim == 2 else [_jf(float(v)) for v in arr]


def _parr(v: object, where: str, ndim: int) -> FloatArray:
    if not isinstance(v, list):
        raise InputError(f"{where}: expected a JSON array, got {type(v).__name__}")
    arr: FloatArray
    if ndim == 1:
        flat = [_pf(x, f"{where}[{i}]") for i, x in enumerate(v)]
        arr = np.array(flat, dtype=np.float64).reshape(len(flat))
    else:
        rows = []
        for i, row in enumerate(v):
            if not isinstance(row, list) or len(row) != 2:
                raise InputError(f"{where}[{i}]: expected a pair, got {_brief(row)}")
            rows.append([_pf(x, f"{where}[{i}]") for x in row])
        arr = np.array(rows, dtype=np.float64).reshape(len(rows), 2)
    arr.flags.writeable = False
    return arr


def _get(d: Mapping[str, Any], key: str, where: str) -> Any:
    if not isinstance(d, Mapping):
        raise InputError(f"{where}: expected a JSON object, got {type(d).__name__}")
    if key not in d:
        raise InputError(f"{where}.{key}: missing")
    return d[key]


def _canon(v: object) -> object:
    """A hashable key with NaN == NaN, used for structural equality (see module docstring)."""
    if isinstance(v, _Value):
        return v._key()
    if isinstance(v, float):
        return ("nan",) if math.isnan(v) else v
    if isinstance(v, np.ndarray):
        return ("ndarray", v.shape, tuple(_canon(float(x)) for x in v.ravel()))
    if isinstance(v, tuple):
        return tuple(_canon(x) for x in v)
    return v


# --------------------------------------------------------------------------------------------------------


class _Value:
    """Shared behaviour: structural eq/hash, coercion reasons, ``problems``/``require_valid``, JSON."""

    __slots__ = ()
    __dataclass_fields__: ClassVar[dict[str, Field[Any]]]
    _issues: Issues

    def _key(self) -> tuple[object, ...]:
        return (type(self).__name__, *(_canon(getattr(self, f.name)) for f in fields(self)))

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if type(other) is not type(self):
            return NotImplemented
        assert isinstance(other, _Value)
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def _coerce_floats(self, specs: tuple[tuple[str, str], ...], issues: list[tuple[str, str]]) -> None:
        """Coerce each named field to a float, keeping the reason when it could not be (SPEC §6)."""
        for name, _ in specs:
            v, why = _real(getattr(self, name))
            object.__setattr__(self, name, v)
            if why:
                issues.append((name, why))

    def _check_floats(self, specs: tuple[tuple[str, str], ...], out: list[str], path: str) -> None:
        """Append the coercion reason or the rule violation of each named float field to ``out``."""
        for name, rule in specs:
            if not self._reported(out, path, name):
                _check_real(out, f"{path}.{name}", getattr(self, name), rule)

    def _reported(self, out: list[str], path: str, sub: str) -> bool:
        """Append the coercion reason of ``sub`` (if any) to ``out``; True when one was appended, in which
        case the value checks of ``sub`` are skipped (its stored value is only a placeholder)."""
        found = [f"{path}.{sub}: {msg}" for s, msg in self._issues if s == sub]
        out.extend(found)
        return bool(found)

    def problems(self, path: str = "value") -> list[str]:
        """Every reason this value violates SPEC §1/§6, each naming its field path; [] when valid."""
        raise NotImplementedError

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict in field order (module docstring)."""
        raise NotImplementedError

    def require_valid(self, path: str | None = None) -> None:
        """Raise ``InputError`` carrying ``problems(path)`` if there is any (strict mode, SPEC §6)."""
        found = self.problems() if path is None else self.problems(path)
        if found:
            raise InputError(found)

    def _json_issues(self, d: dict[str, Any]) -> dict[str, Any]:
        if self._issues:
            d["_coercion"] = [[sub, msg] for sub, msg in self._issues]
        return d

    @classmethod
    def _with_issues(cls: type[_V], obj: _V, d: Mapping[str, Any], where: str) -> _V:
        raw = d.get("_coercion", [])
        if not isinstance(raw, list) or not all(
            isinstance(p, list) and len(p) == 2 and all(isinstance(s, str) for s in p) for p in raw
        ):
            raise InputError(f"{where}._coercion: expected a list of [path, reason] pairs")
        restored: Issues = tuple((str(s), str(m)) for s, m in raw)
        merged = tuple(dict.fromkeys((*restored, *obj._issues)))
        object.__setattr__(obj, "_issues", merged)
        return obj


def _kind_problem(out: list[str], where: str, value: object, cls: type[enum.Enum]) -> None:
    if not isinstance(value, cls):
        names = ", ".join(cls.__members__)
        out.append(f"{where}: unknown {cls.__name__} {_brief(value)} (expected one of {names})")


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


_SIGNAL_FLOATS: tuple[tuple[str, str], ...] = (("x", ""), ("y", ""), ("heading", ""))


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
        for name, _ in _SIGNAL_FLOATS:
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
        for name, _ in _SIGNAL_FLOATS:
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
        d.update({name: _jf(getattr(self, name)) for name, _ in _SIGNAL_FLOATS})
        d["state"] = state
        return self._json_issues(d)

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "signal") -> StopSignal:
        """Inverse of ``to_json``; raises ``InputError`` only if ``d`` is structurally malformed."""
        x, y, h = (_pf(_get(d, n, where), f"{where}.{n}") for n, _ in _SIGNAL_FLOATS)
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
            _check_real(out, f"{p}.speed_limit", self.speed_limit, ">0")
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
        for name, _ in _SIGNAL_FLOATS:
            v, why = _real(getattr(self, name))
            object.__setattr__(self, name, v)
            if why:
                issues.append((name, why))
        object.__setattr__(self, "_issues", tuple(issues))

    def problems(self, path: str = "nav_point") -> list[str]:
        """Non-finite position or heading (SPEC §6)."""
        p = path
        out: list[str] = []
        for name, _ in _SIGNAL_FLOATS:
            if not self._reported(out, p, name):
                _check_real(out, f"{p}.{name}", getattr(self, name))
        return out

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict, field order (module docstring)."""
        return self._json_issues({name: _jf(getattr(self, name)) for name, _ in _SIGNAL_FLOATS})

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "nav_point") -> NavPoint:
        """Inverse of ``to_json``; raises ``InputError`` only if ``d`` is structurally malformed."""
        x, y, h = (_pf(_get(d, n, where), f"{where}.{n}") for n, _ in _SIGNAL_FLOATS)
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


@dataclass(frozen=True, slots=True)
class Decision:
    """The kernel's output for one frame (SPEC §1): the controller whose trajectory is dispatched, that
    trajectory, the hazard flags of the ADS trajectory, C^t (SPEC §3; None if no predicted collision) and
    the JSON-serialisable audit ``record`` (SPEC §6: ``record["input_errors"]``).

    Equality compares fields (``record`` by dict equality). ``record`` is a mutable dict, so a Decision is
    explicitly unhashable.
    """

    controller: Control
    trajectory: Trajectory
    flags: HazardFlags
    collision_frame: int | None
    record: dict[str, Any]

    __hash__ = None  # type: ignore[assignment]  # explicitly unhashable: ``record`` is a mutable dict

    def problems(self, path: str = "decision") -> list[str]:
        """Type errors of the fields and the trajectory's problems (a kernel self-check)."""
        out: list[str] = []
        if not isinstance(self.controller, Control):
            out.append(f"{path}.controller: must be a Control, got {_brief(self.controller)}")
        if isinstance(self.trajectory, Trajectory):
            out.extend(self.trajectory.problems(f"{path}.trajectory"))
        else:
            out.append(f"{path}.trajectory: must be a Trajectory, got {type(self.trajectory).__name__}")
        if not isinstance(self.flags, HazardFlags):
            out.append(f"{path}.flags: must be a HazardFlags, got {type(self.flags).__name__}")
        cf = self.collision_frame
        if cf is not None and (isinstance(cf, bool) or not isinstance(cf, int)):
            out.append(f"{path}.collision_frame: must be an int or None, got {_brief(cf)}")
        if not isinstance(self.record, dict):
            out.append(f"{path}.record: must be a dict, got {type(self.record).__name__}")
        return out

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict, field order."""
        f = self.flags
        return {
            "controller": self.controller.value,
            "trajectory": self.trajectory.to_json(),
            "flags": {"collision": f.collision, "signal": f.signal, "stall": f.stall},
            "collision_frame": self.collision_frame,
            "record": self.record,
        }

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "decision") -> Decision:
        """Inverse of ``to_json``; raises ``InputError`` if ``d`` is malformed."""
        fl = _get(d, "flags", where)
        bits = [_get(fl, k, f"{where}.flags") for k in ("collision", "signal", "stall")]
        try:
            controller = Control(_get(d, "controller", where))
            flags = HazardFlags(*bits)
        except (ValueError, TypeError) as exc:
            raise InputError(f"{where}: {exc}") from exc
        record = _get(d, "record", where)
        if not isinstance(record, dict):
            raise InputError(f"{where}.record: expected a JSON object, got {type(record).__name__}")
        cf = _get(d, "collision_frame", where)
        if cf is not None and (isinstance(cf, bool) or not isinstance(cf, int)):
            raise InputError(f"{where}.collision_frame: expected an integer or null, got {_brief(cf)}")
        traj = Trajectory.from_json(_get(d, "trajectory", where), f"{where}.trajectory")
        return cls(controller, traj, flags, cf, dict(record))
