"""Mechanical translation of the shipped gate code into z3 terms (issue 2, "about the shipped transition").

`translate(source, state, args, consts)` symbolically executes the *source text* of a Python method on z3
terms. It is not a model of the gate: it understands a small, explicit subset of Python and refuses
everything else (`TranslationError`), so the proofs are about the code that runs, or about nothing.

Subset: `name = e`, `a, b = e1, e2`, `self.attr = e`, `xs[i] = e`, `x += e`, `if/elif/else`, `for x in
<a list or tuple of known length>` (unrolled; no `break`, `continue` or `else`), `return e`, `raise`
(kills the path: nothing is caught), `assert` (an obligation), `pass`, docstrings; expressions: int, bool,
float (its exact rational value), str and None constants, f-strings and tuples (values the proofs carry
but never compute with), names, `self.attr`, `arg.attr`, `xs[i]`, `+ - *` (and `[c] * n` with a concrete
n), unary `-`/`not`, `and`/`or` (short-circuit, as CPython), comparisons (chained ones too; `is` / `is
not` between booleans and enum constants, which the proofs encode as booleans, or with None), `a if c
else b`, the builtins `min` and `max` of two arguments (CPython's choice of the first of equals). Calls
(as expressions or statements, keyword arguments included) and attribute reads that are not state are
accepted only when the caller names them in `calls`: the callee is then executed by the caller's own
callback (e.g. `self.gate.step(flags)` by the gate's translation), with the path condition, so a composed
proof is built from translations of every piece and nothing else.

Refused because the translation could differ from CPython (proof trust issue, item 2): a local alias of a
list of `self` used after that attribute was rebound (CPython's alias still sees the old list); a list
stored into `self` from a name or from another attribute (two names would share one list); `and`/`or`
whose value (not only its truth) is used on non-booleans (CPython returns an operand); arithmetic on
None, strings, f-strings or tuples; a list whose length depends on the path.

Semantics: every assignment is guarded by the path condition `alive`, so both branches of an `if` run in
sequence and each sees the other's writes only under a false guard; a `return` records (guard, value)
and kills its path. Python's bool/int coercions are made explicit (`If(b, 1, 0)`, `x != 0`). Every list
access adds a proof obligation `alive ⇒ 0 ≤ i < len` (Python's negative indices count as violations);
falling off the end of a method that must return is an obligation too. The translation also records the
attributes of `self` that the code reads and writes (used by the determinism claim G8).
"""

from __future__ import annotations

import ast
import inspect
import textwrap
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import z3

__all__ = ["NONE", "Call", "Obligation", "Opaque", "Opt", "PyType", "Translation", "TranslationError", "merge_state",
           "method_source", "translate"]


class TranslationError(Exception):
    """The source uses a construct outside the translator's subset."""


@dataclass(frozen=True)
class Obligation:
    """A condition the code needs to be total (index in bounds, method returns)."""

    what: str
    line: int
    formula: Any  # z3.BoolRef


@dataclass
class Translation:
    """Result of translating one method call."""

    state: dict[str, Any]
    returned: Any  # z3 term, or None for a method without a return value
    obligations: list[Obligation] = field(default_factory=list)
    reads: set[str] = field(default_factory=set)
    writes: set[str] = field(default_factory=set)
    completes: Any = None  # z3 Bool: the call returns (it does not reach a `raise`)


@dataclass(frozen=True)
class _Ref:
    """A local alias of a list held in `self` (e.g. `bc = self._bc`), valid while `self.attr` is not rebound
    (`generation` counts the rebinds)."""

    attr: str
    generation: int = 0


class _NoneType:
    """Python's None as a translated value."""

    def __repr__(self) -> str:
        return "None"


NONE = _NoneType()


@dataclass(frozen=True)
class Opaque:
    """A value the proofs carry but never compute with (a str, an f-string, a merge of different ones)."""

    what: str


@dataclass(frozen=True)
class Opt:
    """A value that is None where `none` holds and `some` elsewhere (e.g. ``env = None`` then ``env = e`` on
    some paths). Using `some` records the obligation that the path excludes None (CPython would raise)."""

    none: Any  # z3 Bool
    some: Any


@dataclass(frozen=True)
class PyType:
    """A builtin type named in the source (`int`, `bool`, `float`), for `isinstance` callbacks."""

    name: str


Call = Callable[[list[Any], Any, "_Executor"], Any]
"""A callee's executor: (evaluated arguments, path condition, the calling executor) → returned term."""


def merge_state(guard: Any, new: dict[str, Any], old: dict[str, Any]) -> dict[str, Any]:
    """``new`` where ``guard`` holds, else ``old``, slot by slot (lists element-wise): the state after a
    call that happens only on some paths."""
    out: dict[str, Any] = {}
    for k, o in old.items():
        n = new[k]
        if isinstance(o, list):
            out[k] = [_merge(guard, a, b) for a, b in zip(n, o, strict=True)]
        elif isinstance(o, int) and not isinstance(o, bool) and n is o:
            out[k] = o
        else:
            out[k] = _merge(guard, n, o)
    return out


def method_source(func: Callable[..., Any]) -> str:
    """The dedented source of a function or method."""
    return textwrap.dedent(inspect.getsource(func))


def _as_int(v: Any) -> Any:
    if _special(v):
        raise TranslationError(f"arithmetic on {v!r} is not supported")
    if isinstance(v, bool):
        return z3.IntVal(int(v))
    if isinstance(v, int):
        return z3.IntVal(v)
    if isinstance(v, Fraction):
        return z3.RealVal(v)
    if z3.is_bool(v):
        return z3.If(v, z3.IntVal(1), z3.IntVal(0))
    if z3.is_arith(v):
        return v
    raise TranslationError(f"not a number: {v!r}")


def _as_bool(v: Any) -> Any:
    if isinstance(v, _NoneType):
        return z3.BoolVal(False)
    if isinstance(v, str | tuple):
        return z3.BoolVal(len(v) != 0)
    if _special(v):
        raise TranslationError(f"truth value of {v!r} is not supported")
    if isinstance(v, bool):
        return z3.BoolVal(v)
    if isinstance(v, int):
        return z3.BoolVal(v != 0)
    if isinstance(v, Fraction):
        return z3.BoolVal(v != 0)
    if z3.is_bool(v):
        return v
    if z3.is_arith(v):
        return v != 0
    raise TranslationError(f"not a truth value: {v!r}")


def _lift(v: Any) -> Any:
    if isinstance(v, bool):
        return z3.BoolVal(v)
    if isinstance(v, int):
        return z3.IntVal(v)
    if isinstance(v, Fraction):
        return z3.RealVal(v)
    return v


def _special(v: Any) -> bool:
    return isinstance(v, _NoneType | Opaque | Opt | str | tuple | PyType)


def _merge(guard: Any, new: Any, old: Any) -> Any:
    if new is old:
        return new
    if _special(new) or _special(old):
        return _merge_special(guard, new, old)
    new, old = _lift(new), _lift(old)
    if z3.is_bool(new) != z3.is_bool(old):
        new, old = _as_int(new), _as_int(old)
    return z3.If(guard, new, old)


def _merge_special(guard: Any, new: Any, old: Any) -> Any:
    """Merges that involve None, tuples or opaque values (the `_merge` of values the code only carries)."""
    if isinstance(new, _NoneType | Opt) or isinstance(old, _NoneType | Opt):
        def split(v: Any) -> tuple[Any, Any]:
            if isinstance(v, _NoneType):
                return z3.BoolVal(True), None
            if isinstance(v, Opt):
                return v.none, v.some
            return z3.BoolVal(False), v
        n_none, n_some = split(new)
        o_none, o_some = split(old)
        if n_some is None and o_some is None:
            return NONE
        some = o_some if n_some is None else n_some if o_some is None else _merge(guard, n_some, o_some)
        return Opt(z3.If(guard, n_none, o_none), some)
    if isinstance(new, tuple) and isinstance(old, tuple) and len(new) == len(old):
        return tuple(_merge(guard, a, b) for a, b in zip(new, old, strict=True))
    if isinstance(new, str) and isinstance(old, str) and new == old:
        return new
    if isinstance(new, str | Opaque) and isinstance(old, str | Opaque):
        return Opaque("text")
    raise TranslationError(f"cannot merge {new!r} with {old!r} (values of different kinds on two paths)")


class _Executor:
    def __init__(self, state: dict[str, Any], args: dict[str, Any], consts: dict[str, Any],
                 calls: dict[str, Call] | None = None) -> None:
        self.calls = dict(calls or {})
        self.state = {k: (list(v) if isinstance(v, list) else v) for k, v in state.items()}
        self.env: dict[str, Any] = dict(args)
        self.consts = consts
        self.returns: list[tuple[Any, Any]] = []
        self.raises: list[Any] = []
        self.obligations: list[Obligation] = []
        self.reads: set[str] = set()
        self.writes: set[str] = set()
        self.generation: dict[str, int] = {}
        self.defined: dict[str, Any] = {name: z3.BoolVal(True) for name in args}

    # -- expressions -------------------------------------------------------------------------------------
    def expr(self, node: ast.expr, alive: Any) -> Any:
        if isinstance(node, ast.Constant):
            v = node.value
            if v is None:
                return NONE
            if isinstance(v, bool | int | str):
                return v
            if isinstance(v, float) and v == v and v not in (float("inf"), float("-inf")):
                return Fraction(v)  # the float's exact value
            raise TranslationError(f"line {node.lineno}: constant {v!r} not supported")
        if isinstance(node, ast.Name):
            if node.id in self.env:
                self.obligations.append(Obligation(
                    f"local {node.id!r} is bound", node.lineno, z3.Implies(alive, self.defined[node.id])
                ))
                return self.env[node.id]
            if node.id in self.consts:
                return self.consts[node.id]
            if node.id in _BUILTIN_TYPES:
                return PyType(node.id)
            raise TranslationError(f"line {node.lineno}: unknown name {node.id!r}")
        if isinstance(node, ast.Attribute):
            base = node.value
            if isinstance(base, ast.Name) and base.id == "self":
                if node.attr not in self.state:
                    raise TranslationError(f"line {node.lineno}: self.{node.attr} is not part of the state")
                self.reads.add(node.attr)
                v = self.state[node.attr]
                return _Ref(node.attr, self.generation.get(node.attr, 0)) if isinstance(v, list) else v
            key = ast.unparse(node)
            if key in self.calls:  # a property the caller executes (e.g. self.gate.control)
                return self.calls[key]([], alive, self)
            obj = self.expr(base, alive)
            if isinstance(obj, dict) and node.attr in obj:
                return obj[node.attr]
            raise TranslationError(f"line {node.lineno}: attribute {ast.unparse(node)!r} not supported")
        if isinstance(node, ast.Subscript):
            container = self._unwrap(self.expr(node.value, alive), alive, node)
            if isinstance(container, tuple):
                idx = self.expr(node.slice, alive)
                if isinstance(idx, bool) or not isinstance(idx, int) or not -len(container) <= idx < len(container):
                    raise TranslationError(f"line {node.lineno}: a tuple is indexed by a known int only")
                return container[idx]
            seq = self._list(container, node)
            idx = _as_int(self.expr(node.slice, alive))
            self._bounds(seq, idx, alive, node)
            result: Any = _lift(seq[-1])
            for j in range(len(seq) - 2, -1, -1):
                result = _merge(idx == j, seq[j], result)
            return z3.simplify(result) if len(seq) == 1 else result
        if isinstance(node, ast.BinOp):
            left, right = self.expr(node.left, alive), self.expr(node.right, alive)
            if isinstance(node.op, ast.Mult) and isinstance(left, list):
                if isinstance(right, bool) or not isinstance(right, int):
                    raise TranslationError(f"line {node.lineno}: list repetition needs a concrete length")
                return left * right
            a = _as_int(self._unwrap(left, alive, node))
            b = _as_int(self._unwrap(right, alive, node))
            if isinstance(node.op, ast.Add):
                return a + b
            if isinstance(node.op, ast.Sub):
                return a - b
            if isinstance(node.op, ast.Mult):
                return a * b
            if isinstance(node.op, ast.Div):  # true division: reals (z3's Int / Int would floor)
                x, y = (z3.RealVal(t.as_long()) if z3.is_int_value(t) else z3.ToReal(t) if z3.is_int(t) else t
                        for t in (a, b))
                self.obligations.append(Obligation(f"no division by zero: {ast.unparse(node)}", node.lineno,
                                                   z3.Implies(alive, y != 0)))
                return x / y
            raise TranslationError(f"line {node.lineno}: operator {type(node.op).__name__} not supported")
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.Not):
                return z3.Not(self.cond(node.operand, alive))
            v = self._unwrap(self.expr(node.operand, alive), alive, node)
            if isinstance(node.op, ast.USub):
                if isinstance(v, int | Fraction) and not isinstance(v, bool):
                    return -v
                return -_as_int(v)
            raise TranslationError(f"line {node.lineno}: unary {type(node.op).__name__} not supported")
        if isinstance(node, ast.BoolOp):
            parts = self._short_circuit(node, alive, value=True)
            return z3.And(*parts) if isinstance(node.op, ast.And) else z3.Or(*parts)
        if isinstance(node, ast.Compare):
            # a < b < c is (a < b) and (b < c), b evaluated once, c only when a < b holds (CPython)
            left = self.expr(node.left, alive)
            results: list[Any] = []
            guard = alive
            for op, comp in zip(node.ops, node.comparators, strict=True):
                right = self.expr(comp, guard)
                r = self._compare(left, op, right, guard, node)
                results.append(r)
                guard = z3.And(guard, r)
                left = right
            return results[0] if len(results) == 1 else z3.And(*results)
        if isinstance(node, ast.IfExp):
            cond = self.cond(node.test, alive)
            return _merge(cond, self.expr(node.body, z3.And(alive, cond)),
                          self.expr(node.orelse, z3.And(alive, z3.Not(cond))))
        if isinstance(node, ast.List):
            return [self.expr(e, alive) for e in node.elts]
        if isinstance(node, ast.Tuple):
            return tuple(self.expr(e, alive) for e in node.elts)
        if isinstance(node, ast.JoinedStr):
            # the text is never computed with; its expressions are evaluated (they could raise) unless the
            # path is dead
            if not z3.is_false(z3.simplify(alive)):
                for part in node.values:
                    if isinstance(part, ast.FormattedValue):
                        self.expr(part.value, alive)
            return Opaque("f-string")
        if isinstance(node, ast.Call):
            key = ast.unparse(node.func)
            args = [self.expr(a, alive) for a in node.args]
            kwargs = {k.arg: self.expr(k.value, alive) for k in node.keywords if k.arg is not None}
            if len(kwargs) != len(node.keywords):
                raise TranslationError(f"line {node.lineno}: ** arguments not supported")
            if key in self.calls:
                if kwargs:
                    return self.calls[key](args, alive, self, kwargs)  # type: ignore[call-arg]
                return self.calls[key](args, alive, self)
            if key in ("min", "max") and len(args) == 2 and not kwargs:
                a = self._unwrap(args[0], alive, node)
                b = self._unwrap(args[1], alive, node)
                x, y = _as_int(a), _as_int(b)
                # CPython keeps the first argument unless the second is strictly better
                return z3.If(y > x, y, x) if key == "max" else z3.If(y < x, y, x)
            if key == "isinstance" and len(args) == 2 and not kwargs:
                return _isinstance(args[0], args[1], node)
            raise TranslationError(f"line {node.lineno}: call of {key!r} not supported")
        raise TranslationError(f"line {node.lineno}: expression {type(node).__name__} not supported")

    def cond(self, node: ast.expr, alive: Any) -> Any:
        """The truth value of `node` (an `if`, `assert`, `not` or `a if c else b` test): here `and`/`or` may
        have operands of any kind, since only the truth of the operand CPython returns matters."""
        if isinstance(node, ast.BoolOp):
            parts = self._short_circuit(node, alive, value=False)
            return z3.And(*parts) if isinstance(node.op, ast.And) else z3.Or(*parts)
        return _as_bool(self.expr(node, alive))

    def _short_circuit(self, node: ast.BoolOp, alive: Any, *, value: bool) -> list[Any]:
        """The operands' truth values, each evaluated only where CPython evaluates it (after the earlier
        ones were true for `and`, false for `or`); with `value`, every operand must be a boolean (CPython's
        `and`/`or` return an operand, which is the same as the truth value only for booleans)."""
        is_and = isinstance(node.op, ast.And)
        parts: list[Any] = []
        guard = alive
        for operand in node.values:
            if value:
                v = self.expr(operand, guard)
                if not (isinstance(v, bool) or (z3.is_expr(v) and z3.is_bool(v))):
                    raise TranslationError(f"line {node.lineno}: the value of `and`/`or` on a non-boolean "
                                           "is one of its operands in CPython; use it only as a condition")
                t = _as_bool(v)
            else:
                t = self.cond(operand, guard)
            parts.append(t)
            decided = z3.simplify(t if not is_and else z3.Not(t))
            if z3.is_true(decided):  # CPython stops here: the remaining operands are never evaluated
                break
            guard = z3.And(guard, t if is_and else z3.Not(t))
        return parts

    def _compare(self, a: Any, op: ast.cmpop, b: Any, alive: Any, node: ast.AST) -> Any:
        line = getattr(node, "lineno", "?")
        if isinstance(op, ast.Is | ast.IsNot):
            if isinstance(a, _NoneType | Opt) or isinstance(b, _NoneType | Opt):
                if not (isinstance(a, _NoneType) or isinstance(b, _NoneType)):
                    raise TranslationError(f"line {line}: `is` with None on one side only")
                other = b if isinstance(a, _NoneType) else a
                eq = (z3.BoolVal(True) if isinstance(other, _NoneType) else
                      other.none if isinstance(other, Opt) else z3.BoolVal(False))
                return eq if isinstance(op, ast.Is) else z3.Not(eq)
            if not (z3.is_bool(_lift(a)) and z3.is_bool(_lift(b))):
                raise TranslationError(f"line {line}: `is` only between booleans / enum constants")
            eq = _lift(a) == _lift(b)
            return eq if isinstance(op, ast.Is) else z3.Not(eq)
        a, b = self._unwrap(a, alive, node), self._unwrap(b, alive, node)
        if isinstance(op, ast.Eq | ast.NotEq) and isinstance(a, str) and isinstance(b, str):
            return z3.BoolVal((a == b) == isinstance(op, ast.Eq))
        if isinstance(op, ast.Eq | ast.NotEq) and (z3.is_bool(_lift(a)) and z3.is_bool(_lift(b))):
            eq = _lift(a) == _lift(b)
            return eq if isinstance(op, ast.Eq) else z3.Not(eq)
        x, y = _as_int(a), _as_int(b)
        table: dict[type, Callable[[Any, Any], Any]] = {
            ast.Eq: lambda p, q: p == q, ast.NotEq: lambda p, q: p != q,
            ast.Lt: lambda p, q: p < q, ast.LtE: lambda p, q: p <= q,
            ast.Gt: lambda p, q: p > q, ast.GtE: lambda p, q: p >= q,
        }
        fn = table.get(type(op))
        if fn is None:
            raise TranslationError(f"line {line}: comparison {type(op).__name__} not supported")
        return fn(x, y)

    def _unwrap(self, v: Any, alive: Any, node: ast.AST) -> Any:
        """An `Opt` used as a value: CPython needs it to be not None here (an obligation), then it is `some`."""
        if isinstance(v, Opt):
            self.obligations.append(Obligation(f"not None: {ast.unparse(node)}", getattr(node, "lineno", 0),
                                               z3.Implies(alive, z3.Not(v.none))))
            return v.some
        if isinstance(v, _NoneType):
            self.obligations.append(Obligation(f"not None: {ast.unparse(node)}", getattr(node, "lineno", 0),
                                               z3.Not(alive)))
            return z3.IntVal(0)  # never used on a live path
        return v

    def _list(self, v: Any, node: ast.AST) -> list[Any]:
        if isinstance(v, _Ref):
            if v.generation != self.generation.get(v.attr, 0):
                raise TranslationError(f"line {getattr(node, 'lineno', '?')}: an alias of self.{v.attr} is used "
                                       f"after self.{v.attr} was rebound (CPython's alias still holds the old list)")
            lst = self.state[v.attr]
            assert isinstance(lst, list)
            return lst
        if isinstance(v, list):
            return v
        raise TranslationError(f"line {getattr(node, 'lineno', '?')}: subscript of a non-list")

    def _bounds(self, seq: list[Any], idx: Any, alive: Any, node: ast.AST) -> None:
        self.obligations.append(Obligation(
            f"index in bounds: {ast.unparse(node)}", getattr(node, "lineno", 0),
            z3.Implies(alive, z3.And(idx >= 0, idx < len(seq))),
        ))

    # -- statements --------------------------------------------------------------------------------------
    def block(self, stmts: list[ast.stmt], alive: Any) -> Any:
        for st in stmts:
            alive = self.stmt(st, alive)
        return alive

    def _assign(self, target: ast.expr, value: Any, alive: Any, value_node: ast.expr | None = None,
                *, every_path: bool = False) -> None:
        """Assign under the path condition `alive`; `every_path`: the assignment happens on every path still
        alive (a `for` target), so the old value is only kept on dead paths, where nothing observes it."""
        if isinstance(target, ast.Tuple):
            if not isinstance(value, tuple) or len(value) != len(target.elts):
                raise TranslationError(f"line {target.lineno}: unpacking needs a tuple of {len(target.elts)}")
            for t, v in zip(target.elts, value, strict=True):
                self._assign(t, v, alive, every_path=every_path)
            return
        if isinstance(target, ast.Name):
            old = self.env.get(target.id)
            self.defined[target.id] = z3.Or(self.defined.get(target.id, z3.BoolVal(False)), alive)
            if every_path:
                self.env[target.id] = value
                return
            if isinstance(value, dict) or isinstance(old, dict):
                if old is not None and old is not value:
                    raise TranslationError(f"line {target.lineno}: {target.id!r} would hold one of two objects")
                self.env[target.id] = value
                return
            if isinstance(value, _Ref | list) or isinstance(old, _Ref | list):
                if old is not None and not (isinstance(old, _Ref) and isinstance(value, _Ref) and old == value):
                    raise TranslationError(f"line {target.lineno}: list alias {target.id!r} is rebound")
                self.env[target.id] = value
            elif old is None:
                self.env[target.id] = value
            else:
                self.env[target.id] = _merge(alive, value, old)
            return
        if isinstance(target, ast.Attribute) and isinstance(target.value, ast.Name) and target.value.id == "self":
            if target.attr not in self.state:
                raise TranslationError(f"line {target.lineno}: self.{target.attr} is not part of the state")
            self.writes.add(target.attr)
            old = self.state[target.attr]
            if isinstance(value, _Ref):
                raise TranslationError(f"line {target.lineno}: self.{target.attr} would share the list of "
                                       f"self.{value.attr} (an alias the translation cannot follow)")
            if isinstance(value, list):
                fresh = isinstance(value_node, ast.List) or (
                    isinstance(value_node, ast.BinOp) and isinstance(value_node.op, ast.Mult)
                    and isinstance(value_node.left, ast.List))
                if not fresh:
                    raise TranslationError(f"line {target.lineno}: a list is stored into self.{target.attr} "
                                           "from a name (two names would share it): store a new list display")
                if not isinstance(old, list) or len(old) != len(value):
                    raise TranslationError(f"line {target.lineno}: list shape of self.{target.attr} changes")
                self.state[target.attr] = [_merge(alive, n, o) for n, o in zip(value, old, strict=True)]
                self.generation[target.attr] = self.generation.get(target.attr, 0) + 1  # old aliases go stale
            else:
                if isinstance(old, list):
                    raise TranslationError(f"line {target.lineno}: self.{target.attr} changes from a list")
                self.state[target.attr] = _merge(alive, value, old)
            return
        if isinstance(target, ast.Subscript):
            ref = self.expr(target.value, alive)
            if not isinstance(ref, _Ref):
                raise TranslationError(f"line {target.lineno}: item assignment only into lists of self")
            seq = self._list(ref, target)
            idx = _as_int(self.expr(target.slice, alive))
            self._bounds(seq, idx, alive, target)
            self.writes.add(ref.attr)
            self.state[ref.attr] = [_merge(z3.And(alive, idx == j), value, old) for j, old in enumerate(seq)]
            return
        raise TranslationError(f"line {target.lineno}: assignment target {ast.unparse(target)!r} not supported")

    def stmt(self, st: ast.stmt, alive: Any) -> Any:
        if isinstance(st, ast.Expr) and isinstance(st.value, ast.Constant) and isinstance(st.value.value, str):
            return alive  # docstring
        if isinstance(st, ast.Pass):
            return alive
        if isinstance(st, ast.Expr) and isinstance(st.value, ast.Call):
            self.expr(st.value, alive)  # a call for its effect (the callee's callback applies it)
            return alive
        if isinstance(st, ast.Assign):
            if len(st.targets) != 1:
                raise TranslationError(f"line {st.lineno}: multiple assignment targets not supported")
            self._assign(st.targets[0], self.expr(st.value, alive), alive, st.value)
            return alive
        if isinstance(st, ast.AnnAssign) and st.value is not None and st.simple:
            self._assign(st.target, self.expr(st.value, alive), alive, st.value)
            return alive
        if isinstance(st, ast.AugAssign):
            binop = ast.BinOp(left=_load(st.target), op=st.op, right=st.value)
            ast.copy_location(binop, st)
            self._assign(st.target, self.expr(binop, alive), alive)
            return alive
        if isinstance(st, ast.If):
            cond = self.cond(st.test, alive)
            a1 = self.block(st.body, z3.And(alive, cond))
            a2 = self.block(st.orelse, z3.And(alive, z3.Not(cond)))
            return z3.Or(a1, a2)
        if isinstance(st, ast.For):
            if st.orelse or any(isinstance(n, ast.Break | ast.Continue) for n in ast.walk(st)):
                raise TranslationError(f"line {st.lineno}: `for` with break, continue or else not supported")
            items = self.expr(st.iter, alive)
            if not isinstance(items, list | tuple):
                raise TranslationError(f"line {st.lineno}: `for` over a value of unknown length")
            for item in items:
                self._assign(st.target, item, alive, every_path=True)
                alive = self.block(st.body, alive)
            return alive
        if isinstance(st, ast.Return):
            value = None if st.value is None else self.expr(st.value, alive)
            self.returns.append((alive, value))
            return z3.BoolVal(False)
        if isinstance(st, ast.Raise):
            self.raises.append(alive)  # nothing is caught: the path ends (its message is never evaluated)
            return z3.BoolVal(False)
        if isinstance(st, ast.Assert):
            self.obligations.append(Obligation(f"assert {ast.unparse(st.test)}", st.lineno,
                                               z3.Implies(alive, self.cond(st.test, alive))))
            return alive
        raise TranslationError(f"line {st.lineno}: statement {type(st).__name__} not supported")


_BUILTIN_TYPES = ("int", "bool", "float", "str")


def _isinstance(v: Any, t: Any, node: ast.AST) -> Any:
    """`isinstance(v, t)` by the kind of the translated value: a z3 Int (or a Python int) is an int and not a
    bool, a z3 Bool a bool (and so an int), a z3 Real or a float constant a float, a str a str. That the
    caller's Int-sorted arguments are Python ints is its stated assumption."""
    types = t if isinstance(t, tuple) else (t,)
    if not all(isinstance(x, PyType) for x in types):
        raise TranslationError(f"line {getattr(node, 'lineno', '?')}: isinstance with an unknown type")
    if isinstance(v, bool) or (z3.is_expr(v) and z3.is_bool(v)):
        kinds = {"bool", "int"}
    elif isinstance(v, int) or (z3.is_expr(v) and z3.is_int(v)):
        kinds = {"int"}
    elif isinstance(v, Fraction) or (z3.is_expr(v) and z3.is_real(v)):
        kinds = {"float"}
    elif isinstance(v, str):
        kinds = {"str"}
    else:
        raise TranslationError(f"line {getattr(node, 'lineno', '?')}: isinstance of {v!r}")
    return z3.BoolVal(any(x.name in kinds for x in types))


def _load(target: ast.expr) -> ast.expr:
    node = ast.parse(ast.unparse(target), mode="eval").body
    return ast.copy_location(node, target)


def translate(
    source: str,
    state: dict[str, Any],
    args: dict[str, Any],
    consts: dict[str, Any],
    *,
    must_return: bool,
    calls: dict[str, Call] | None = None,
) -> Translation:
    """Symbolically execute the method or function in `source` (first `def`) on `state` and `args`.

    `state` maps attribute names of `self` to z3 terms, Python ints (concrete parameters) or lists of terms;
    `args` maps the parameters after `self` to terms or to dicts of attribute terms; `consts` maps global
    names (e.g. `_ADS`) to terms (or to dicts, for `Enum.MEMBER`); `calls` maps the source text of a callee
    (`"self.gate.step"`, `"plan"`) or of a computed attribute to a callback `(args, alive, executor)` that
    executes it (module docstring).
    """
    tree = ast.parse(source)
    fn = next((n for n in tree.body if isinstance(n, ast.FunctionDef)), None)
    if fn is None:
        raise TranslationError("no function definition in source")
    names = [a.arg for a in fn.args.args]
    params = names[1:] if names and names[0] == "self" else names
    if set(params) != set(args):
        raise TranslationError(f"arguments {names} do not match {sorted(args)} (plus an optional self)")
    ex = _Executor(state, args, consts, calls)
    alive_end = ex.block(fn.body, z3.BoolVal(True))
    obligations = list(ex.obligations)
    if must_return:
        obligations.append(Obligation("method returns a value", fn.lineno, z3.Not(alive_end)))
    returned: Any = None
    values = [(g, v) for g, v in ex.returns if v is not None]
    if values:
        returned = _lift(values[-1][1])
        for g, v in reversed(values[:-1]):
            returned = _merge(g, v, returned)
    completes = z3.Or(alive_end, *[g for g, _ in ex.returns])  # not simplified: z3 orders by context ids
    return Translation(ex.state, returned, obligations, ex.reads, ex.writes, completes)
