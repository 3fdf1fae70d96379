"""Physical dimensions of the F-c and G0 proof terms (issue 19, 4: out of `fc_proofs`): every z3 variable carries
(length, time) exponents, and `dimension_check` rejects a formula that adds or compares unlike dimensions. A
dimensionally consistent formula keeps its truth value under any change of the units of length and time, so
a proof about it does not depend on the units the configuration states its constants in."""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import z3
from argus_kernel.proofs.translate import TranslationError

__all__ = ["ACC", "LEN", "TIME", "VEL", "Dim", "dimension_check", "numeral"]

#: (length, time) exponents: m, s, m/s, m/s²
LEN, TIME, VEL, ACC = (1, 0), (0, 1), (1, -1), (1, -2)
Dim = tuple[int, int]




def numeral(v: Any) -> float:
    """The value of a z3 numeral (rational, algebraic, integer or Boolean) as a float."""
    if z3.is_rational_value(v):
        return float(Fraction(v.numerator_as_long(), v.denominator_as_long()))
    if z3.is_algebraic_value(v):
        return float(Fraction(v.approx(20).as_fraction()))
    if z3.is_int_value(v):
        return float(v.as_long())
    if z3.is_true(v) or z3.is_false(v):
        return float(z3.is_true(v))
    raise TypeError(f"not a numeral: {v}")


_BOOL = "bool"


def dimension_check(formulas: list[Any], dims: dict[str, Dim]) -> str | None:
    """None if every formula is dimensionally consistent, else the first offending subterm.

    Variables carry (length, time) exponents; non-zero numerals are dimensionless, 0 takes any dimension;
    +, −, comparisons and if-then-else need like dimensions, * adds them, / subtracts them. A consistent
    formula keeps its truth value under x → λ^l σ^t x for all λ, σ > 0 (each atom is multiplied by one positive factor).
    """
    memo: dict[int, Any] = {}

    def unify(a: Any, b: Any, e: Any) -> Any:
        if a is None:
            return b
        if b is None or a == b:
            return a
        raise TranslationError(f"dimensions {a} and {b} in {str(e)[:200]}")

    def go(e: Any) -> Any:
        key = e.get_id()
        if key in memo:
            return memo[key]
        res: Any
        if z3.is_rational_value(e) or z3.is_int_value(e) or z3.is_algebraic_value(e):
            res = None if (not z3.is_algebraic_value(e) and numeral(e) == 0.0) else (0, 0)
        elif z3.is_true(e) or z3.is_false(e):
            res = _BOOL
        elif z3.is_const(e) and e.decl().kind() == z3.Z3_OP_UNINTERPRETED:
            if z3.is_bool(e):
                res = _BOOL
            elif str(e) in dims:
                res = dims[str(e)]
            else:
                raise TranslationError(f"no dimension for {e}")
        else:
            k = e.decl().kind()
            ch = [go(c) for c in e.children()]
            if k in (z3.Z3_OP_AND, z3.Z3_OP_OR, z3.Z3_OP_NOT, z3.Z3_OP_IMPLIES, z3.Z3_OP_XOR):
                res = _BOOL
            elif k in (z3.Z3_OP_LE, z3.Z3_OP_LT, z3.Z3_OP_GE, z3.Z3_OP_GT, z3.Z3_OP_EQ, z3.Z3_OP_DISTINCT):
                d: Any = None
                for c in ch:
                    if c != _BOOL:
                        d = unify(d, c, e)
                res = _BOOL
            elif k in (z3.Z3_OP_ADD, z3.Z3_OP_SUB):
                d = None
                for c in ch:
                    d = unify(d, c, e)
                res = d
            elif k in (z3.Z3_OP_UMINUS, z3.Z3_OP_TO_REAL):
                res = ch[0]
            elif k == z3.Z3_OP_MUL:
                res = None if any(c is None for c in ch) else (sum(c[0] for c in ch), sum(c[1] for c in ch))
            elif k == z3.Z3_OP_DIV:  # a / b: exponents subtract (b scales by a positive factor too)
                if ch[1] is None:
                    raise TranslationError(f"division by 0 in {str(e)[:200]}")
                res = None if ch[0] is None else (ch[0][0] - ch[1][0], ch[0][1] - ch[1][1])
            elif k == z3.Z3_OP_ITE:
                res = unify(ch[1], ch[2], e)
            else:
                raise TranslationError(f"operator {e.decl()} not covered by the dimension check")
        memo[key] = res
        return res

    try:
        for f in formulas:
            go(f)
    except TranslationError as exc:
        return str(exc)
    return None
