"""Rigorous interval arithmetic for F-c's replay (issue 19, 4: out of `fc_proofs`): closed intervals of
rationals whose every operation is rounded outward to 2⁻¹²⁰, and an `Ops` backend (`INTERVAL_OPS`) so that the
shipped `idm_acceleration` and `step_distance` run on them unchanged (`fc_proofs.replay_intervals`). A result
interval contains the exact real result of the same expression on any reals in the operands' intervals."""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

from argus_kernel.dynamics import Ops

__all__ = ["INTERVAL_OPS", "Interval", "Tri", "interval", "interval_max", "interval_min"]

_GRID = 1 << 120


def _down(x: Fraction) -> Fraction:
    return Fraction(math.floor(x * _GRID), _GRID)


def _up(x: Fraction) -> Fraction:
    return Fraction(math.ceil(x * _GRID), _GRID)


class Tri:
    """A comparison of intervals: True, False or undecided."""

    def __init__(self, value: bool | None) -> None:
        self.value = value


def interval(x: Any) -> Interval:
    """``x`` itself if it is an `Interval`, else the point interval [x, x] (x a number or a Fraction)."""
    return x if isinstance(x, Interval) else Interval(Fraction(x), Fraction(x))


class Interval:
    """A closed interval [lo, hi] of rationals, every operation rounded outward to 2^-120."""

    __slots__ = ("hi", "lo")

    def __init__(self, lo: Fraction, hi: Fraction, *, exact: bool = False) -> None:
        self.lo, self.hi = (lo, hi) if exact else (_down(lo), _up(hi))

    def __add__(self, o: Any) -> Interval:
        o = interval(o)
        return Interval(self.lo + o.lo, self.hi + o.hi)

    __radd__ = __add__

    def __neg__(self) -> Interval:
        return Interval(-self.hi, -self.lo, exact=True)

    def __sub__(self, o: Any) -> Interval:
        return self + (-interval(o))

    def __rsub__(self, o: Any) -> Interval:
        return interval(o) + (-self)

    def __mul__(self, o: Any) -> Interval:
        o = interval(o)
        ps = [self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi]
        return Interval(min(ps), max(ps))

    __rmul__ = __mul__

    def __truediv__(self, o: Any) -> Interval:
        o = interval(o)
        if o.lo <= 0 <= o.hi:
            raise ZeroDivisionError("interval divisor contains 0")
        return self * Interval(1 / o.hi, 1 / o.lo)

    def __rtruediv__(self, o: Any) -> Interval:
        return interval(o) / self

    def __pow__(self, k: Any) -> Interval:
        n = int(k)
        if n != k or n < 0:
            raise ValueError("integer powers only")
        if n % 2 == 1 or self.lo >= 0:  # monotone
            return Interval(self.lo ** n, self.hi ** n)
        if self.hi <= 0:
            return Interval(self.hi ** n, self.lo ** n)
        return Interval(Fraction(0), max(self.lo ** n, self.hi ** n))

    def __lt__(self, o: Any) -> Tri:
        o = interval(o)
        return Tri(True if self.hi < o.lo else (False if self.lo >= o.hi else None))

    def mid(self) -> float:
        """The midpoint, as a float."""
        return float((self.lo + self.hi) / 2)


def interval_sqrt(x: Any) -> Interval:
    """√x, rounded outward (x ≥ 0)."""
    x = interval(x)
    lo = Fraction(math.isqrt(math.floor(x.lo * _GRID * _GRID)), _GRID)
    hi = Fraction(math.isqrt(math.ceil(x.hi * _GRID * _GRID)) + 1, _GRID)
    return Interval(lo, hi, exact=True)


def interval_min(a: Any, b: Any) -> Interval:
    """min(a, b) over the intervals (exact)."""
    a, b = interval(a), interval(b)
    return Interval(min(a.lo, b.lo), min(a.hi, b.hi), exact=True)


def interval_max(a: Any, b: Any) -> Interval:
    """max(a, b) over the intervals (exact)."""
    a, b = interval(a), interval(b)
    return Interval(max(a.lo, b.lo), max(a.hi, b.hi), exact=True)


def interval_where(c: Any, a: Any, b: Any) -> Interval:
    """``a`` or ``b`` by a decided comparison ``c`` (a `Tri` or a bool); both's hull when undecided."""
    if isinstance(c, Tri) and c.value is not None:
        return interval(a) if c.value else interval(b)
    if isinstance(c, bool):
        return interval(a) if c else interval(b)
    a, b = interval(a), interval(b)
    return Interval(min(a.lo, b.lo), max(a.hi, b.hi), exact=True)


def _unsupported(*_a: Any) -> Any:
    raise TypeError("not needed by idm_acceleration / step_distance")


INTERVAL_OPS = Ops("interval", _unsupported, _unsupported, _unsupported, _unsupported, interval_sqrt,
              _unsupported, interval_min, interval_max, interval_where)
