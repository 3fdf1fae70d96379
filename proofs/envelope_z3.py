"""The z3 side of F-c.envelope (and of G0, which reuses it): one proof context (`_Ctx`: symbolic
parameters, the translation of the sources by `proofs.translate`, fresh variables and their dimensions),
the envelope's call structure executed on z3 terms (`_compose`), the queries of F-c.envelope and
`prove_envelope`."""

from __future__ import annotations

import ast
import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import z3
from argus_kernel.proofs.claims import SmtQuery, smt2_of
from argus_kernel.proofs.fc_model import (
    _TIMEOUT_MS,
    Sources,
    shipped_sources,
)
from argus_kernel.proofs.translate import TranslationError, translate
from argus_kernel.proofs.units import ACC, LEN, TIME, VEL, Dim, dimension_check, numeral

from argus_kernel import envelope as envelope_module

__all__ = [
    "prove_envelope",
]


# ----------------------------------------------------------------------------------------------------------
# helpers: rationals, dimensions, one proof context
# ----------------------------------------------------------------------------------------------------------

def _q(x: float | int | str | Fraction) -> Any:
    """Exact z3 rational (a float is taken at its exact binary value)."""
    f = Fraction(x)
    return z3.RealVal(f"{f.numerator}/{f.denominator}")


_NUM_CONSTS: dict[str, Any] = {"_HALF": _q(envelope_module._HALF), "_ZERO": _q(envelope_module._ZERO),
                               "_SLACK": _q(envelope_module._SLACK)}

_EXACT = {"exact": lambda args, alive, ex: args[0]}
"""`envelope.exact` (a float's exact rational value) is the identity on the reals the proofs reason in."""


def _fn_params(source: str) -> tuple[list[str], list[str]]:
    fn = next(n for n in ast.parse(source).body if isinstance(n, ast.FunctionDef))
    return [a.arg for a in fn.args.args], [a.arg for a in fn.args.kwonlyargs]


class _Ctx:
    """Symbolic parameters, the translation of sources, fresh variables and their dimensions."""

    PARAMS: tuple[tuple[str, Dim], ...] = (("dt", TIME), ("b_ego", ACC), ("B_lead", ACC), ("b_phys", ACC),
                                           ("a_max", ACC), ("margin", LEN))

    def __init__(self, src: Sources, tag: str, *, normalized: bool) -> None:
        self.src = src
        self.tag = tag
        self.side: list[Any] = []
        self.obligations: list[Any] = []
        self.dims: dict[str, Dim] = {}
        self.roots: list[Any] = []
        self.p = {n: self.var(n, d) for n, d in self.PARAMS}
        self.normal = [self.p["dt"] == _q("1/20"), self.p["b_ego"] == 8] if normalized else []
        self.domain = self.fn(src.domain, {})

    def var(self, name: str, dim: Dim) -> Any:
        x = z3.Real(f"{self.tag}.{name}")
        self.dims[str(x)] = dim
        return x

    def fn(self, source: str, pos: dict[str, Any], kw: dict[str, Any] | None = None) -> Any:
        """The translated return value of the function in `source` (parameters by keyword from self.p)."""
        consts = {**_NUM_CONSTS, **(kw if kw is not None else self.p)}
        tr = translate(source, {}, pos, consts, must_return=True, calls=_EXACT)
        self.obligations += [o.formula for o in tr.obligations]
        return tr.returned

    # --- the kernel functions ---------------------------------------------------------------------------
    def J(self, v: Any, g: Any, vl: Any, u: Any) -> Any:
        return self.fn(self.src.committed, {"v": v, "gap": g, "v_lead": vl, "u": u})

    def phi(self, v: Any, g: Any, vl: Any) -> Any:
        return self.fn(self.src.phi, {"v": v, "gap": g, "v_lead": vl})

    def radicand(self, v: Any, g: Any, vl: Any) -> Any:
        return self.fn(self.src.radicand, {"v": v, "gap": g, "v_lead": vl})

    def envelope(self, v: Any, g: Any, vl: Any, *, root: str) -> Any:
        """`envelope_speed` composed from its source; root = "free" (any real) or "exact"."""
        return _compose(self, {"v": v, "gap": g, "v_lead": vl}, root)

    def admissible(self, e: Any, N: Any) -> Any:
        """The property of the envelope the invariance proof uses (proved of `envelope_speed`)."""
        p = self.p
        h = _NUM_CONSTS["_HALF"] * p["b_ego"] * p["dt"]
        return z3.Or(e == 0, z3.And(e > 0, p["B_lead"] * (e + h) * (e + h) <= N))

    # --- the model ----------------------------------------------------------------------------------------
    def step(self, v: Any, u: Any, tau: Any, name: str, *, who: str = "ego") -> tuple[Any, Any]:
        """(v′, d) of the exact update over tau; d a fresh variable constrained by the distance source."""
        sp, dist = ((self.src.ego_speed, self.src.ego_distance) if who == "ego"
                    else (self.src.leader_speed, self.src.leader_distance))
        d = self.var(f"d_{name}", LEN)
        self.side.append(self.fn(dist, {"v": v, "u": u, "tau": tau, "d": d}, {}))
        return self.fn(sp, {"v": v, "u": u, "tau": tau}, {}), d

    def actuator(self, c: Any, v: Any, name: str) -> Any:
        u = self.var(name, ACC)
        self.side.append(self.fn(self.src.actuator, {"c": c, "v": v, "u": u}))
        return u

    def leader(self, vl: Any, vl1: Any, dl: Any, dB: Any) -> Any:
        return self.fn(self.src.leader, {"v_lead": vl, "v_next": vl1, "d_lead": dl, "d_brake": dB})

    def base(self, g: Any, vl: Any) -> Any:
        """8·b·B × (the leader's stopping point − margin, relative to the ego): J's left-hand side."""
        p = self.p
        return 8 * p["b_ego"] * p["B_lead"] * (g - p["margin"]) + 4 * p["b_ego"] * vl * vl


def _compose(ctx: _Ctx, args: dict[str, Any], root: str) -> Any:
    """Execute the source of `envelope_speed`: only `x = f(...)` and `return f(...)` with f one of
    envelope_radicand, envelope_select (translated) and sqrt_ratio (modelled), arguments names or
    `exact(name)` (the identity on the reals)."""
    tree = ast.parse(ctx.src.speed)
    fn = next(n for n in tree.body if isinstance(n, ast.FunctionDef))
    env: dict[str, Any] = dict(args)
    known = {**ctx.p}
    helpers = {"envelope_radicand": ctx.src.radicand, "envelope_select": ctx.src.select}

    def value(node: ast.expr) -> Any:
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "exact" \
                and len(node.args) == 1 and not node.keywords:
            return value(node.args[0])  # the exact rational of a float: the identity on the reals
        if isinstance(node, ast.Name):
            if node.id in env:
                return env[node.id]
            if node.id in known:
                return known[node.id]
        raise TranslationError(f"line {node.lineno}: argument {ast.unparse(node)!r} not a known name")

    def call(node: ast.expr) -> Any:
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)):
            raise TranslationError(f"line {node.lineno}: only calls are composed, got {ast.unparse(node)!r}")
        name = node.func.id
        pos = [value(a) for a in node.args]
        kws = {k.arg: value(k.value) for k in node.keywords if k.arg is not None}
        if len(kws) != len(node.keywords):
            raise TranslationError(f"line {node.lineno}: **kwargs not supported")
        if name == "sqrt_ratio":
            if len(pos) != 2 or kws:
                raise TranslationError("sqrt_ratio(num, den) expected")
            num, den = pos
            r = ctx.var(f"root{len(ctx.roots)}", VEL)
            ctx.roots.append(r)
            if root == "exact":
                ctx.side.append(z3.If(num > 0, z3.And(r >= 0, r * r * den == num), r == 0))
            return r
        if name not in helpers:
            raise TranslationError(f"line {node.lineno}: call of {name!r} not supported")
        params, kwonly = _fn_params(helpers[name])
        if len(pos) != len(params) or set(kws) != set(kwonly):
            raise TranslationError(f"line {node.lineno}: {name} called with other arguments than it takes")
        return ctx.fn(helpers[name], dict(zip(params, pos, strict=True)), kws)

    for st in fn.body:
        if isinstance(st, ast.Expr) and isinstance(st.value, ast.Constant) and isinstance(st.value.value, str):
            continue
        if isinstance(st, ast.Assign) and len(st.targets) == 1 and isinstance(st.targets[0], ast.Name):
            env[st.targets[0].id] = call(st.value)
            continue
        if isinstance(st, ast.Return) and st.value is not None:
            return call(st.value)
        raise TranslationError(f"line {st.lineno}: statement not supported by the composition")
    raise TranslationError("envelope_speed does not return")


# ----------------------------------------------------------------------------------------------------------
# the F-c.envelope queries
# ----------------------------------------------------------------------------------------------------------

@dataclass
class _Query:
    name: str
    normalized: bool
    premise: list[Any]
    goal: Any  # proved when premise ∧ ¬goal is unsat
    dims: dict[str, Dim]
    show: dict[str, Any]  # variables to report in a counterexample
    normal: list[Any]  # dt = 1/20, b_ego = 8 when normalised (exempt from the dimension check)


def _state(ctx: _Ctx, u_name: str = "u0") -> tuple[Any, Any, Any, Any, list[Any]]:
    p = ctx.p
    v, g, vl, u0 = ctx.var("v", VEL), ctx.var("gap", LEN), ctx.var("v_lead", VEL), ctx.var(u_name, ACC)
    return v, g, vl, u0, [v >= 0, vl >= 0, u0 >= -p["b_phys"], u0 <= p["a_max"]]


def _envelope_queries(src: Sources) -> list[_Query]:
    """The lemmas whose conjunction is F-c.envelope (docs/mitigator-verification.md, "the proof")."""
    out: list[_Query] = []

    def done(name: str, ctx: _Ctx, premise: list[Any], goal: Any, show: dict[str, Any]) -> None:
        out.append(_Query(name, bool(ctx.normal), [ctx.domain, *premise, *ctx.side], goal,
                          ctx.dims, {**ctx.p, **show}, ctx.normal))

    # E1: what envelope_speed returns is 0 or passes the exact test, whatever the square root returns
    c = _Ctx(src, "E1", normalized=False)
    v, g, vl, _u, rng = _state(c)
    e = c.envelope(v, g, vl, root="free")
    done("E1 envelope_speed is admissible for any square root", c, rng,
         c.admissible(e, c.radicand(v, g, vl)), {"v": v, "gap": g, "v_lead": vl, "envelope": e})

    # E2: with the exact root, envelope_speed = max(0, sqrt(N/B) − b·dt/2)
    c = _Ctx(src, "E2", normalized=False)
    v, g, vl, _u, rng = _state(c)
    e = c.envelope(v, g, vl, root="exact")
    r = c.roots[-1]
    h = _NUM_CONSTS["_HALF"] * c.p["b_ego"] * c.p["dt"]
    done("E2 exact root: envelope = max(0, root − b·dt/2)", c, rng, e == z3.If(r - h > 0, r - h, 0),
         {"v": v, "gap": g, "v_lead": vl, "envelope": e})

    # E3: the leader abstraction moves J's left-hand side by at most the ego's displacement
    c = _Ctx(src, "E3", normalized=False)
    vl, vl1, dl, d1, g = (c.var("v_lead", VEL), c.var("v_lead1", VEL), c.var("d_lead", LEN),
                          c.var("d_ego", LEN), c.var("gap", LEN))
    _vB, dB = c.step(vl, -c.p["B_lead"], c.p["dt"], "brake", who="leader")
    g1 = g + dl - d1
    done("E3 leader: stopping point never decreases", c, [vl >= 0, c.leader(vl, vl1, dl, dB)],
         z3.And(c.base(g1, vl1) >= c.base(g, vl) - 8 * c.p["b_ego"] * c.p["B_lead"] * d1, g1 >= g + dB - d1),
         {"v_lead": vl, "v_lead1": vl1, "d_lead": dl})

    # E4: gap ≥ margin at the end of the frame (leader at maximum braking is the worst case, E3)
    c = _Ctx(src, "E4", normalized=True)
    v, g, vl, u0, rng = _state(c)
    _v1, d1 = c.step(v, u0, c.p["dt"], "ego")
    _vB, dB = c.step(vl, -c.p["B_lead"], c.p["dt"], "brake", who="leader")
    done("E4 gap ≥ margin at the end of the frame", c, [*rng, c.J(v, g, vl, u0)],
         g + dB - d1 >= c.p["margin"], {"v": v, "gap": g, "v_lead": vl, "u0": u0})

    # E5: the inductive step for every command in [0, envelope]
    c = _Ctx(src, "E5", normalized=True)
    v, g, vl, u0, rng = _state(c)
    env_v = c.var("envelope", VEL)
    cmd = c.var("command", VEL)
    v1, d1 = c.step(v, u0, c.p["dt"], "ego")
    u1 = c.actuator(cmd, v1, "u1")
    g1, vl1 = c.var("gap1", LEN), c.var("v_lead1", VEL)
    done("E5 step: J(s, u) ∧ 0 ≤ command ≤ envelope ⇒ J(s′, u′)", c,
         [*rng, c.J(v, g, vl, u0), c.admissible(env_v, c.radicand(v, g, vl)), cmd >= 0, cmd <= env_v,
          vl1 >= 0, g1 >= c.p["margin"],
          c.base(g1, vl1) >= c.base(g, vl) - 8 * c.p["b_ego"] * c.p["B_lead"] * d1],
         c.J(v1, g1, vl1, u1),
         {"v": v, "gap": g, "v_lead": vl, "u0": u0, "envelope": env_v, "command": cmd, "gap1": g1,
          "v_lead1": vl1, "u1": u1})

    # E6, E7: no collision inside the frame
    c = _Ctx(src, "E6", normalized=True)
    v, g, vl, u0, rng = _state(c)
    tau = c.var("tau", TIME)
    ve, de = c.step(v, u0, tau, "ego")
    vB, dB = c.step(vl, -c.p["B_lead"], tau, "brake", who="leader")
    done("E6 inside the frame: 2B(gap(τ) − margin) ≥ v_e(τ)² − v_l(τ)²", c,
         [*rng, c.J(v, g, vl, u0), tau > 0, tau <= c.p["dt"]],
         2 * c.p["B_lead"] * (g + dB - de - c.p["margin"]) >= ve * ve - vB * vB,
         {"v": v, "gap": g, "v_lead": vl, "u0": u0, "tau": tau})
    c = _Ctx(src, "E7", normalized=True)
    v, g, vl, u0, rng = _state(c)
    tau = c.var("tau", TIME)
    ve, de = c.step(v, u0, tau, "ego")
    vB, dB = c.step(vl, -c.p["B_lead"], tau, "brake", who="leader")
    done("E7 inside the frame: a faster leader has travelled farther", c, [*rng, tau > 0, ve < vB],
         dB >= de, {"v": v, "v_lead": vl, "u0": u0, "tau": tau})

    # E8: Φ_safe ⇒ J for every pending acceleration
    c = _Ctx(src, "E8", normalized=True)
    v, g, vl, u0, rng = _state(c)
    done("E8 entry: Φ_safe ⇒ J(s, u) for every pending u", c, [*rng, c.phi(v, g, vl)], c.J(v, g, vl, u0),
         {"v": v, "gap": g, "v_lead": vl, "u0": u0})
    return out


def _tightness_query(src: Sources) -> _Query:
    """E9: any command above the envelope (within the reachable band) loses J when the pending
    acceleration is a_max and the leader brakes at exactly B_lead: the envelope is the largest."""
    c = _Ctx(src, "E9", normalized=True)
    p = c.p
    v, g, vl, _u, rng = _state(c)
    u0 = p["a_max"]
    N = c.radicand(v, g, vl)
    r = c.var("root", VEL)
    h = _NUM_CONSTS["_HALF"] * p["b_ego"] * p["dt"]
    e = z3.If(r - h > 0, r - h, 0)  # = envelope_speed with the exact root (E2)
    cmd = c.var("command", VEL)
    v1, d1 = c.step(v, u0, p["dt"], "ego")
    vB, dB = c.step(vl, -p["B_lead"], p["dt"], "brake", who="leader")
    u1 = c.actuator(cmd, v1, "u1")
    prem = [*rng, g >= p["margin"], z3.If(N > 0, z3.And(r >= 0, r * r * p["B_lead"] == N), r == 0),
            cmd > e, cmd >= v1 - p["b_phys"] * p["dt"], cmd <= v1 + p["a_max"] * p["dt"]]
    return _Query("E9 tight: every larger command can lose J", True,
                  [c.domain, *prem, *c.side], z3.Not(c.J(v1, g + dB - d1, vB, u1)), c.dims,
                  {**p, "v": v, "gap": g, "v_lead": vl, "envelope": e, "command": cmd}, c.normal)


def _witness_query(src: Sources) -> _Query:
    """Non-vacuity: the premise of E5 holds with a moving ego, a moving leader and command = envelope > 0."""
    c = _Ctx(src, "W", normalized=True)
    p = c.p
    v, g, vl, u0, rng = _state(c)
    env_v = c.envelope(v, g, vl, root="exact")
    cmd = c.var("command", VEL)
    v1, _d1 = c.step(v, u0, p["dt"], "ego")
    c.actuator(cmd, v1, "u1")
    prem = [*rng, v == 10, g == 20, vl == 8, u0 == 0, p["B_lead"] == 8, p["b_phys"] == 8, p["a_max"] == 4,
            p["margin"] == _q("1/2"), c.J(v, g, vl, u0), c.admissible(env_v, c.radicand(v, g, vl)),
            env_v > 0, cmd == env_v]
    return _Query("W premise of E5 satisfiable (v = 10, gap = 20, v_lead = 8)", False,
                  [c.domain, *prem, *c.side], z3.BoolVal(False), c.dims,
                  {**p, "v": v, "gap": g, "v_lead": vl, "envelope": env_v}, c.normal)


def _run(q: _Query, queries: list[SmtQuery], keep_smt2: bool, *, timeout_ms: int = _TIMEOUT_MS,
         prefix: str = "F-c.envelope") -> tuple[str, dict[str, float] | None]:
    """Decide premise ∧ ¬goal; returns ("unsat" | "sat" | "unknown" | "dimension: …", model)."""
    formulas = [*q.premise, z3.Not(q.goal)]
    if q.normalized:
        # the query without the normalising equalities must be scale-invariant (module docstring)
        bad = dimension_check(formulas, q.dims)
        if bad is not None:
            queries.append(SmtQuery(f"{prefix} {q.name}", f"dimension: {bad}", 0.0))
            return f"dimension: {bad}", None
    s = z3.Solver()
    s.set("timeout", timeout_ms)
    s.add(*formulas, *q.normal)
    t0 = time.perf_counter()
    res = s.check()
    dt = time.perf_counter() - t0
    queries.append(SmtQuery(f"{prefix} {q.name}", str(res), dt, smt2_of(s) if keep_smt2 else ""))
    if res == z3.sat:
        m = s.model()
        model: dict[str, float] = {}
        for k, x in q.show.items():
            try:
                model[k] = numeral(m.eval(x, model_completion=True))
            except TypeError:
                model[k] = float("nan")
        return "sat", model
    return str(res), None


def _obligations_query(src: Sources) -> _Query:
    ctx = _Ctx(src, "OB", normalized=False)
    # every translated source once, to collect the translator's obligations
    v, g, vl, u0, _rng = _state(ctx)
    ctx.J(v, g, vl, u0)
    ctx.phi(v, g, vl)
    ctx.envelope(v, g, vl, root="free")
    ctx.step(v, u0, ctx.p["dt"], "ego")
    ctx.actuator(v, v, "u1")
    ctx.leader(vl, vl, g, g)
    return _Query("E0 translation obligations (names bound, every path returns)", False, [],
                  z3.And(*ctx.obligations) if ctx.obligations else z3.BoolVal(True), ctx.dims, {}, [])


def prove_envelope(src: Sources | None = None, *, keep_smt2: bool = False, queries: list[SmtQuery] | None = None,
                   stop_at_first_failure: bool = False, tightness: bool = True,
                   timeout_ms: int = _TIMEOUT_MS, prefix: str = "F-c.envelope") -> dict[str, Any]:
    """Run the F-c.envelope lemmas on `src` (default: shipped). Returns {"proved", "results", "failure"}."""
    src = src or shipped_sources()
    queries = queries if queries is not None else []
    qs = [_obligations_query(src), *_envelope_queries(src)]
    if tightness:
        qs.append(_tightness_query(src))
    results: dict[str, str] = {}
    failure: dict[str, Any] | None = None
    for q in qs:
        res, model = _run(q, queries, keep_smt2, timeout_ms=timeout_ms, prefix=prefix)
        results[q.name] = res
        if res != "unsat":
            if failure is None:
                failure = {"lemma": q.name, "answer": res, "model": model}
            if stop_at_first_failure:
                break
    return {"proved": failure is None, "results": results, "failure": failure}
