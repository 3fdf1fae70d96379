"""The value machinery of the input types (`argus_kernel.scene`; SPEC §1, §6): coercion that never raises,
the checks behind ``problems()``, the strict-JSON codec, and `_Value`, the shared behaviour of every
input type. Internal to the package: its users import the types from `argus_kernel` or `argus_kernel.scene`.

Fail-safe construction (SPEC §6). A constructor never raises because a value is *wrong*: NaN, ±inf,
negative sizes, unknown enum values, duplicate ids and empty trajectories are all stored as given and
reported by ``problems(path)``, which returns one human-readable reason per defect, naming the field path
(``"frame.scene.actors[2].length: must be > 0, got -1.0"``) and recursing into children. A value that cannot
be coerced at all (a non-numeric coordinate, waypoints that are not an (K, 2) numeric array, an ``ego`` that
is not an ``EgoState``) is replaced by a placeholder (NaN, an empty (0, 2) array, a NaN-filled child) and the
reason is kept for ``problems()``.

Equality and hashing are structural over the stored values (arrays compared element-wise) and consistent:
NaN equals NaN and 0.0 equals −0.0, so a frame equals its JSON round trip.

JSON (``to_json`` / ``from_json``): plain dicts in field order, floats as Python floats (``json.dumps``
round-trips them bit-exactly), non-finite floats as the strings ``"NaN"``, ``"Infinity"``, ``"-Infinity"``
so that the output is strict JSON (``allow_nan=False``); coercion reasons travel under ``"_coercion"``.
Standard library and numpy only.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable, Mapping
from dataclasses import Field, fields
from typing import Any, ClassVar, TypeVar, cast

import numpy as np
import numpy.typing as npt

__all__ = ["FloatArray", "InputError", "Issues", "satisfies"]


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


def satisfies(value: float, rule: str) -> bool:
    """Whether ``value`` keeps ``rule`` (SPEC §6: "" finite, ">0" finite and positive, ">=0" finite and not
    negative): the test `_check_real` reports on, and the one the kernel's fast input screen applies
    (argus_kernel/kernel.py), written once."""
    if not math.isfinite(value):
        return False
    return not ((rule == ">0" and not value > 0) or (rule == ">=0" and not value >= 0))


def _check_real(out: list[str], where: str, value: float, rule: str = "") -> None:
    """Append a reason if ``value`` is not finite or violates ``rule`` ("" | ">0" | ">=0")."""
    if satisfies(value, rule):
        return
    if not math.isfinite(value):
        out.append(f"{where}: must be finite, got {value!r}")
    elif rule == ">0":
        out.append(f"{where}: must be > 0, got {value!r}")
    else:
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
