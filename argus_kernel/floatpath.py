"""The float fast path of the dynamics (docs/architecture.md "The float fast path"): a scalar loop written
once on the `dynamics.Ops` backends, compiled at import for Python floats from its own source.

The kernel's scalar loops — the ego's tracking prediction (`prediction.predict_ego_tracking`) and its
longitudinal part (`dynamics.speed_profile`) — call the generic functions of `argus_kernel.dynamics`
(`kbm_step`, `pursuit_controls`, `step_distance`, `sinc`, `speed_control`) with the float backend `MATH`
60 times a prediction. On floats, most of their time is the calls themselves: the functions, and the
backend's operations (``ops.where`` is a Python function on floats). `float_compiled` removes the calls, not
the arithmetic: it parses the loop's source (`ast`), inlines every call of a listed generic function that
passes the float backend (recursively, renaming the callee's locals), writes the backend's operations as
what they are on floats (``ops.where(c, a, b)`` → ``a if c else b``, ``ops.fmin`` → ``min``, ``ops.sin`` →
``math.sin``, a method such as ``ops.clip`` inlined from its source), and compiles the result. Every
arithmetic expression is the source's own, in the source's order, so the compiled loop returns the same
floats bit for bit (tests/test_floatpath.py checks it against the source function on random and edge-case
inputs); only a branch of ``where`` that is not selected is no longer evaluated (on floats it cannot change
the value selected).

Only straight-line callees are inlined (assignments and one final ``return``); anything else stays a
call. If compiling fails (no source available, e.g. a frozen install), the source function itself is used:
slower, never different. The generated source of each compiled loop is `FloatCompiled.source`.

Runtime imports: standard library only.
"""

from __future__ import annotations

import ast
import copy
import inspect
import itertools
import textwrap
from collections.abc import Callable, Iterable
from typing import Any, Generic, TypeVar

__all__ = ["FloatCompiled", "float_compiled"]

F = TypeVar("F", bound=Callable[..., Any])

_MAX_DEPTH = 4  # nested inlining (kbm_step inlines step_distance and sinc: depth 2)


class FloatCompiled(Generic[F]):
    """The compiled loop (`call`, the same signature as ``source_fn``), its generated source, and why it
    fell back to the source function (None: compiled)."""

    def __init__(self, source_fn: F, call: F, source: str, fallback: str | None) -> None:
        self.source_fn = source_fn
        self.call = call
        self.source = source
        self.fallback = fallback


class _RefusedError(Exception):
    """A construct the compiler does not inline (the call stays as it is)."""


def _body(fn: ast.FunctionDef) -> list[ast.stmt]:
    """``fn``'s statements without its docstring."""
    return [s for s in fn.body if not (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant))]


def _straight_line(fn: ast.FunctionDef) -> bool:
    body = _body(fn)
    return bool(body) and isinstance(body[-1], ast.Return) and all(
        isinstance(s, (ast.Assign, ast.AnnAssign)) for s in body[:-1])


class _Compiler:
    """Inlines calls of ``callees`` (name → (FunctionDef, its module globals, the function)) that pass the
    backend ``ops``, named ``ops_name`` in the compiled code (every inlined callee's backend parameter is
    renamed to it)."""

    def __init__(self, callees: dict[str, tuple[ast.FunctionDef, dict[str, Any], Callable[..., Any]]], ops: Any,
                 ops_name: str, methods: dict[str, tuple[ast.FunctionDef, dict[str, Any]]]) -> None:
        self.callees = callees
        self.ops = ops
        self.ops_name = ops_name
        self.methods = methods
        self.counter = itertools.count()
        self.closure: dict[str, Any] = {}  # closure variable → value bound at compile time

    # -- expressions ---------------------------------------------------------------------------------------
    def _is_ops(self, node: ast.expr) -> bool:
        return isinstance(node, ast.Name) and node.id == self.ops_name

    def expr(self, node: ast.expr, pre: list[ast.stmt], depth: int) -> ast.expr:
        """``node`` with the backend's operations written for floats and the listed calls inlined; the
        statements of inlined bodies are appended to ``pre`` (they run before the expression)."""
        if isinstance(node, ast.Call):
            func = node.func
            if isinstance(func, ast.Attribute) and self._is_ops(func.value):
                args = [self.expr(a, pre, depth) for a in node.args]
                if node.keywords:
                    raise _RefusedError("keyword arguments to a backend operation")
                if func.attr == "where":
                    if len(args) != 3:
                        raise _RefusedError("where takes three arguments")
                    return ast.IfExp(test=args[0], body=args[1], orelse=args[2])
                if func.attr in self.methods:
                    mdef, mglob = self.methods[func.attr]
                    return self.inline(mdef, mglob, args, {}, pre, depth, self_name=True)
                value = getattr(self.ops, func.attr)
                name = f"_op_{func.attr}"
                self.closure[name] = value
                return ast.Call(func=ast.Name(id=name, ctx=ast.Load()), args=args, keywords=[])
            if isinstance(func, ast.Name) and func.id in self.callees:
                fdef, glob, fobj = self.callees[func.id]
                params = [a.arg for a in fdef.args.args]
                if params and params[-1] == "ops" and not any(isinstance(a, ast.Starred) for a in node.args):
                    passed = node.args[-1] if len(node.args) == len(params) else next(
                        (k.value for k in node.keywords if k.arg == "ops"), None)
                    if (passed is not None and self._is_ops(passed) and _straight_line(fdef)
                            and depth < _MAX_DEPTH):
                        args = [self.expr(a, pre, depth) for a in node.args[:len(params) - 1]]
                        kw = {k.arg: self.expr(k.value, pre, depth) for k in node.keywords
                              if k.arg is not None and k.arg != "ops"}
                        return self.inline(fdef, glob, args, kw, pre, depth)
                name = f"_g_{func.id}"  # not inlined: called, bound to the function itself
                self.closure[name] = fobj
                node.func = ast.Name(id=name, ctx=ast.Load())
        for field, value in ast.iter_fields(node):
            if isinstance(value, ast.expr):
                setattr(node, field, self.expr(value, pre, depth))
            elif isinstance(value, list):
                setattr(node, field, [self.expr(v, pre, depth) if isinstance(v, ast.expr) else v
                                      for v in value])
        return node

    # -- inlining ------------------------------------------------------------------------------------------
    def inline(self, fdef: ast.FunctionDef, glob: dict[str, Any], args: list[ast.expr],
               kw: dict[str, ast.expr], pre: list[ast.stmt], depth: int,
               self_name: bool = False) -> ast.expr:
        """Append ``fdef``'s body to ``pre`` with its locals renamed and its parameters bound to ``args``;
        returns the expression of its result. ``self_name``: a method of the backend (its first parameter
        is the backend itself)."""
        params = [a.arg for a in fdef.args.args]
        prefix = f"_{fdef.name}{next(self.counter)}_"
        backend = {params[0]} if self_name else {params[-1]}
        value_params = params[1:] if self_name else params[:-1]
        if len(args) > len(value_params):
            raise _RefusedError(f"too many arguments to {fdef.name}")
        bound = dict(zip(value_params, args, strict=False)) | kw
        if set(bound) != set(value_params):
            raise _RefusedError(f"{fdef.name}: every parameter must be passed")
        body = _body(fdef)
        stored = {t.id for s in body for t in ast.walk(s) if isinstance(t, ast.Name) and isinstance(t.ctx, ast.Store)}
        local = stored | set(value_params)
        rename: dict[str, ast.expr] = {}
        for p in value_params:
            arg = bound[p]
            if p not in stored and isinstance(arg, (ast.Name, ast.Constant)):
                rename[p] = arg  # a name or a constant is substituted (the body cannot rebind it)
            else:
                pre.append(ast.Assign(targets=[ast.Name(id=prefix + p, ctx=ast.Store())], value=arg))
        for s in body:
            for n in ast.walk(s):
                if (isinstance(n, ast.Name) and n.id not in local and n.id not in backend and n.id in glob
                        and n.id not in self.callees):
                    name = f"_g_{n.id}"
                    if name in self.closure and self.closure[name] is not glob[n.id]:
                        raise _RefusedError(f"two globals named {n.id}")
                    self.closure[name] = glob[n.id]

        callees = self.callees
        target_ops = self.ops_name

        def renamed(tree: ast.AST) -> ast.AST:
            class R(ast.NodeTransformer):
                def visit_Name(self, n: ast.Name) -> ast.AST:
                    if n.id in rename and isinstance(n.ctx, ast.Load):
                        sub: ast.expr = _copy(rename[n.id])
                        return ast.copy_location(sub, n)
                    if n.id in local:
                        return ast.copy_location(ast.Name(id=prefix + n.id, ctx=n.ctx), n)
                    if n.id in backend:
                        return ast.copy_location(ast.Name(id=target_ops, ctx=n.ctx), n)
                    if n.id in glob and n.id not in callees:
                        return ast.copy_location(ast.Name(id=f"_g_{n.id}", ctx=n.ctx), n)
                    return n
            out: ast.AST = R().visit(tree)
            return out

        result: ast.expr | None = None
        for s in body:
            s = renamed(_copy(s))  # type: ignore[assignment]
            if isinstance(s, ast.Return):
                if s.value is None:
                    raise _RefusedError(f"{fdef.name} returns nothing")
                result = self.expr(s.value, pre, depth + 1)
            elif isinstance(s, ast.Assign):
                s.value = self.expr(s.value, pre, depth + 1)
                pre.append(s)
            elif isinstance(s, ast.AnnAssign) and s.value is not None:
                pre.append(ast.Assign(targets=[s.target], value=self.expr(s.value, pre, depth + 1)))
            else:
                raise _RefusedError(f"{fdef.name}: not a straight-line body")
        if result is None:
            raise _RefusedError(f"{fdef.name} has no return")
        return result

    # -- statements ----------------------------------------------------------------------------------------
    def block(self, stmts: list[ast.stmt]) -> list[ast.stmt]:
        """The statements of the loop's own body, each preceded by what its expressions inlined."""
        out: list[ast.stmt] = []
        for s in stmts:
            for field, value in ast.iter_fields(s):
                if isinstance(value, list) and value and all(isinstance(v, ast.stmt) for v in value):
                    setattr(s, field, self.block(value))
            pre: list[ast.stmt] = []
            for field, value in ast.iter_fields(s):
                if isinstance(value, ast.expr):
                    setattr(s, field, self.expr(value, pre, 0))
            if isinstance(s, (ast.For, ast.While, ast.If)) and pre:
                raise _RefusedError("a call inlined into a loop or branch condition")
            out += pre
            out.append(s)
        return out


def _copy(node: Any) -> Any:
    return copy.deepcopy(node)


def _parse(fn: Callable[..., Any]) -> ast.FunctionDef:
    tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
    fdef = tree.body[0]
    if not isinstance(fdef, ast.FunctionDef):
        raise _RefusedError(f"{fn.__name__} is not a plain function")
    fdef.decorator_list = []
    return fdef


def float_compiled(fn: F, ops: Any, ops_name: str, inline: Iterable[Callable[..., Any]],
                   methods: type | None = None, name: str | None = None) -> FloatCompiled[F]:
    """``fn`` compiled for floats (module docstring): every call of a function in ``inline`` that passes
    the backend ``ops`` — named ``ops_name`` in ``fn``'s module, ``ops`` inside the callees — inlined, and
    the backend's operations (and the methods of the class ``methods``, e.g. `dynamics.Ops`) written for
    floats; ``name``: the compiled function's ``__name__`` (default ``fn``'s). Falls back to ``fn`` itself,
    with the reason, if anything cannot be compiled."""
    try:
        callees = {f.__name__: (_parse(f), f.__globals__, f) for f in inline}
        meths: dict[str, tuple[ast.FunctionDef, dict[str, Any]]] = {}
        if methods is not None:
            for attr, member in vars(methods).items():
                if inspect.isfunction(member) and not attr.startswith("__"):  # not dataclass-generated ones
                    meths[attr] = (_parse(member), member.__globals__)
        comp = _Compiler(callees, ops, ops_name, meths)
        fdef = _parse(fn)
        fdef.body = comp.block(fdef.body)
        closure = sorted(comp.closure)
        module = ast.parse(f"def _make({', '.join(closure)}):\n    return {fdef.name}\n")
        maker = module.body[0]
        assert isinstance(maker, ast.FunctionDef)
        maker.body.insert(0, fdef)
        module = ast.fix_missing_locations(module)
        source = ast.unparse(module)
        namespace = fn.__globals__  # the loop's own module: its other names stay live
        code = compile(module, filename=f"<float path of {fn.__module__}.{fn.__qualname__}>", mode="exec")
        local: dict[str, Any] = {}
        exec(code, namespace, local)  # the module's own source, transformed (module docstring)
        compiled = local["_make"](*(comp.closure[c] for c in closure))
        compiled.__doc__ = fn.__doc__
        compiled.__name__ = compiled.__qualname__ = name or fn.__name__
        compiled.__wrapped__ = fn
        return FloatCompiled(fn, compiled, source, None)
    except Exception as err:  # fail-safe: the source function is the same computation
        return FloatCompiled(fn, fn, "", f"{type(err).__name__}: {err}")
