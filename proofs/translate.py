"""Mechanical translation of the shipped gate code into z3 terms (issue 2, "about the shipped transition").

`translate(source, state, args, consts)` symbolically executes the *source text* of a Python method on z3
terms. It is not a model of the gate: it understands a small, explicit subset of Python and refuses
everything else (`TranslationError`), so the proofs are about the code that runs, or about nothing.

Subset: `name = e`, `self.attr = e`, `xs[i] = e`, `x += e`, `if/elif/else`, `return e`, `pass`, docstrings;
expressions: int/bool constants, names, `self.attr`, `arg.attr`, `xs[i]`, `+ - *` (and `[c] * n` with a
concrete n), unary `-`/`not`, `and`/`or`, single comparisons (`is`/`is not` between booleans and enum
constants, which the proofs encode as booleans), `a if c else b`. Calls (as expressions or statements) and
attribute reads that are not state are accepted only when the caller names them in `calls`: the callee is
then executed by the caller's own callback (e.g. `self.gate.step(flags)` by the gate's translation), with
the path condition, so a composed proof is built from translations of every piece and nothing else.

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
from typing import Any

import z3

__all__ = ["Call", "Obligation", "Translation", "TranslationError", "merge_state", "method_source", "translate"]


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


@dataclass
class _Ref:
    """A local alias of a list held in `self` (e.g. `bc = self._bc`)."""

    attr: str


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
    if isinstance(v, bool):
        return z3.IntVal(int(v))
    if isinstance(v, int):
        return z3.IntVal(v)
    if z3.is_bool(v):
        return z3.If(v, z3.IntVal(1), z3.IntVal(0))
    if z3.is_arith(v):
        return v
    raise TranslationError(f"not a number: {v!r}")


def _as_bool(v: Any) -> Any:
    if isinstance(v, bool):
        return z3.BoolVal(v)
    if isinstance(v, int):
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
    return v


def _merge(guard: Any, new: Any, old: Any) -> Any:
    new, old = _lift(new), _lift(old)
    if z3.is_bool(new) != z3.is_bool(old):
        new, old = _as_int(new), _as_int(old)
    return z3.If(guard, new, old)


class _Executor:
    def __init__(self, state: dict[str, Any], args: dict[str, Any], consts: dict[str, Any],
                 calls: dict[str, Call] | None = None) -> None:
        self.calls = dict(calls or {})
        self.state = {k: (list(v) if isinstance(v, list) else v) for k, v in state.items()}
        self.env: dict[str, Any] = dict(args)
        self.consts = consts
        self.returns: list[tuple[Any, Any]] = []
        self.obligations: list[Obligation] = []
        self.reads: set[str] = set()
        self.writes: set[str] = set()
        self.defined: dict[str, Any] = {name: z3.BoolVal(True) for name in args}

    # -- expressions -------------------------------------------------------------------------------------
    def expr(self, node: ast.expr, alive: Any) -> Any:
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool | int) and not isinstance(node.value, float):
                return node.value
            raise TranslationError(f"line {node.lineno}: constant {node.value!r} not supported")
        if isinstance(node, ast.Name):
            if node.id in self.env:
                self.obligations.append(Obligation(
                    f"local {node.id!r} is bound", node.lineno, z3.Implies(alive, self.defined[node.id])
                ))
                return self.env[node.id]
            if node.id in self.consts:
                return self.consts[node.id]
            raise TranslationError(f"line {node.lineno}: unknown name {node.id!r}")
        if isinstance(node, ast.Attribute):
            base = node.value
            if isinstance(base, ast.Name) and base.id == "self":
                if node.attr not in self.state:
                    raise TranslationError(f"line {node.lineno}: self.{node.attr} is not part of the state")
                self.reads.add(node.attr)
                v = self.state[node.attr]
                return _Ref(node.attr) if isinstance(v, list) else v
            key = ast.unparse(node)
            if key in self.calls:  # a property the caller executes (e.g. self.gate.control)
                return self.calls[key]([], alive, self)
            obj = self.expr(base, alive)
            if isinstance(obj, dict) and node.attr in obj:
                return obj[node.attr]
            raise TranslationError(f"line {node.lineno}: attribute {ast.unparse(node)!r} not supported")
        if isinstance(node, ast.Subscript):
            seq = self._list(self.expr(node.value, alive), node)
            idx = _as_int(self.expr(node.slice, alive))
            self._bounds(seq, idx, alive, node)
            result: Any = _lift(seq[-1])
            for j in range(len(seq) - 2, -1, -1):
                result = _merge(idx == j, seq[j], result)
            return z3.simplify(result) if len(seq) == 1 else result
        if isinstance(node, ast.BinOp):
            left, right = self.expr(node.left, alive), self.expr(node.right, alive)
            if isinstance(node.op, ast.Mult) and isinstance(left, list):
                if not isinstance(right, int):
                    raise TranslationError(f"line {node.lineno}: list repetition needs a concrete length")
                return left * right
            a, b = _as_int(left), _as_int(right)
            if isinstance(node.op, ast.Add):
                return a + b
            if isinstance(node.op, ast.Sub):
                return a - b
            if isinstance(node.op, ast.Mult):
                return a * b
            raise TranslationError(f"line {node.lineno}: operator {type(node.op).__name__} not supported")
        if isinstance(node, ast.UnaryOp):
            v = self.expr(node.operand, alive)
            if isinstance(node.op, ast.Not):
                return z3.Not(_as_bool(v))
            if isinstance(node.op, ast.USub):
                return -_as_int(v)
            raise TranslationError(f"line {node.lineno}: unary {type(node.op).__name__} not supported")
        if isinstance(node, ast.BoolOp):
            parts = [_as_bool(self.expr(v, alive)) for v in node.values]
            return z3.And(*parts) if isinstance(node.op, ast.And) else z3.Or(*parts)
        if isinstance(node, ast.Compare):
            if len(node.ops) != 1:
                raise TranslationError(f"line {node.lineno}: chained comparison not supported")
            a = self.expr(node.left, alive)
            b = self.expr(node.comparators[0], alive)
            op = node.ops[0]
            if isinstance(op, ast.Is | ast.IsNot):
                if not (z3.is_bool(_lift(a)) and z3.is_bool(_lift(b))):
                    raise TranslationError(f"line {node.lineno}: `is` only between booleans / enum constants")
                eq = _lift(a) == _lift(b)
                return eq if isinstance(op, ast.Is) else z3.Not(eq)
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
                raise TranslationError(f"line {node.lineno}: comparison {type(op).__name__} not supported")
            return fn(x, y)
        if isinstance(node, ast.IfExp):
            cond = _as_bool(self.expr(node.test, alive))
            return _merge(cond, self.expr(node.body, alive), self.expr(node.orelse, alive))
        if isinstance(node, ast.List):
            return [self.expr(e, alive) for e in node.elts]
        if isinstance(node, ast.Call):
            key = ast.unparse(node.func)
            if key not in self.calls or node.keywords:
                raise TranslationError(f"line {node.lineno}: call of {key!r} not supported")
            return self.calls[key]([self.expr(a, alive) for a in node.args], alive, self)
        raise TranslationError(f"line {node.lineno}: expression {type(node).__name__} not supported")

    def _list(self, v: Any, node: ast.AST) -> list[Any]:
        if isinstance(v, _Ref):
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

    def _assign(self, target: ast.expr, value: Any, alive: Any) -> None:
        if isinstance(target, ast.Name):
            old = self.env.get(target.id)
            self.defined[target.id] = z3.Or(self.defined.get(target.id, z3.BoolVal(False)), alive)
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
            if isinstance(value, list):
                if not isinstance(old, list) or len(old) != len(value):
                    raise TranslationError(f"line {target.lineno}: list shape of self.{target.attr} changes")
                self.state[target.attr] = [_merge(alive, n, o) for n, o in zip(value, old, strict=True)]
            else:
                self.state[target.attr] = _merge(alive, value, old)
            return
        if isinstance(target, ast.Subscript):
            ref = self.expr(target.value, alive)
            if not isinstance(ref, _Ref):
                raise TranslationError(f"line {target.lineno}: item assignment only into lists of self")
            seq = self.state[ref.attr]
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
            self._assign(st.targets[0], self.expr(st.value, alive), alive)
            return alive
        if isinstance(st, ast.AugAssign):
            binop = ast.BinOp(left=_load(st.target), op=st.op, right=st.value)
            ast.copy_location(binop, st)
            self._assign(st.target, self.expr(binop, alive), alive)
            return alive
        if isinstance(st, ast.If):
            cond = _as_bool(self.expr(st.test, alive))
            a1 = self.block(st.body, z3.And(alive, cond))
            a2 = self.block(st.orelse, z3.And(alive, z3.Not(cond)))
            return z3.Or(a1, a2)
        if isinstance(st, ast.Return):
            value = None if st.value is None else self.expr(st.value, alive)
            self.returns.append((alive, value))
            return z3.BoolVal(False)
        raise TranslationError(f"line {st.lineno}: statement {type(st).__name__} not supported")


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
    return Translation(ex.state, returned, obligations, ex.reads, ex.writes)
