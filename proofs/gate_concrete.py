"""Translation validation of the gate proofs, and a concrete search for code the translator refuses
(docs/proofs.md "translation validation"; the proof-trust issue, item 2).

The gate claims are proved about z3 terms that `proofs.translate` builds from the source of the gate. Two
checks here make that translation itself evidence rather than trust:

* ``differential``: the compiled `step` (CPython running the very source that was translated) and the
  z3 term of its translation are executed on the same concrete pre-states and flags, and every slot of the
  post-state and the returned controller must agree. Every state and input of the stated bound is run: all
  window sizes M ≤ `EXHAUSTIVE_M` exhaustively (every Bc, Bs, ring index, stall run and recovery run, both
  controllers, all 16 flag combinations) over a parameter grid that puts N, R and l on both sides of every
  comparison the step makes, and for M = `EXHAUSTIVE_M` + 1 … `MAX_M` a fixed-seed sample of `SAMPLE` cases
  per size. The z3 terms are evaluated by a small vectorised interpreter of z3's integer and boolean
  operators (numpy, all cases at once); that interpreter is itself checked against z3's own evaluation
  (``substitute`` + ``simplify``) on a sample of cases. The constructor's domain (the translated
  `TakeoverGate.__init__` / `gate_domain_violation`) is compared with CPython on every int M ≤ `MAX_M` and
  N, R, l in −1 … 8.
* ``concrete_counterexample``: for code the translator refuses (it raises `TranslationError` where it
  cannot follow CPython, e.g. an alias of a list used after the list was rebound), nothing can be proved,
  and `verify` reports the claims UNKNOWN; this search runs the compiled code from the initial state on
  every flag sequence (breadth first, states merged) and judges the runs with the independent reference
  `proofs.gate_reference`, so that a wrong gate still gets a concrete counterexample (REFUTED).
"""

from __future__ import annotations

import ast
import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np
import z3
from argus_kernel.proofs import gate_model as gm
from argus_kernel.proofs.gate_reference import ReferenceGate, trace_violations
from argus_kernel.proofs.translate import TranslationError

from argus_kernel import gate as gate_module
from argus_kernel import gate_domain as domain_module
from argus_kernel.control import Control, HazardFlags
from argus_kernel.gate import TakeoverGate

__all__ = ["EXHAUSTIVE_M", "MAX_M", "SAMPLE", "compiled_gate", "concrete_counterexample", "differential",
           "z3_eval"]

EXHAUSTIVE_M = 3
"""Every state and input is run for window sizes M ≤ this."""
MAX_M = 5
"""Window sizes EXHAUSTIVE_M + 1 … MAX_M are run on a fixed-seed sample."""
SAMPLE = 40_000
"""Cases per sampled window size."""
Z3_SAMPLE = 40
"""Cases per window size on which the vectorised evaluator is checked against z3's own evaluation."""
_SEED = 20261218
_FLAGS = [HazardFlags(*bits) for bits in itertools.product((False, True), repeat=4)]


# ----------------------------------------------------------------------------------------------------------
# the compiled code
# ----------------------------------------------------------------------------------------------------------

def compiled_gate(code: gm.GateCode) -> type[TakeoverGate]:
    """`TakeoverGate` with `step` and `_reset` compiled from `code`'s sources (the shipped module's globals)."""
    namespace: dict[str, Any] = dict(vars(gate_module))
    exec(compile(ast.parse(code.step_src), f"<gate {code.name} step>", "exec"), namespace)
    step_fn = namespace["step"]
    exec(compile(ast.parse(code.reset_src), f"<gate {code.name} reset>", "exec"), namespace)
    reset_fn = namespace["_reset"]
    return type(f"Gate_{code.name}", (TakeoverGate,), {"step": step_fn, "_reset": reset_fn, "__slots__": ()})


def _compiled_domain(code: gm.GateCode) -> Any:
    namespace: dict[str, Any] = dict(vars(domain_module))
    exec(compile(ast.parse(code.domain()), f"<gate {code.name} domain>", "exec"), namespace)
    return namespace["gate_domain_violation"]


def _new(cls: type[TakeoverGate], M: int, N: int, R: int, l: int) -> TakeoverGate:
    gate = cls.__new__(cls)
    gate._M, gate._N, gate._R, gate._l = M, N, R, l
    gate._reset()
    return gate


# ----------------------------------------------------------------------------------------------------------
# a vectorised evaluator of z3 terms
# ----------------------------------------------------------------------------------------------------------

_NARY = {z3.Z3_OP_AND: np.logical_and.reduce, z3.Z3_OP_OR: np.logical_or.reduce}


def z3_eval(term: Any, env: dict[str, np.ndarray], memo: dict[int, Any] | None = None) -> Any:
    """The value of the z3 integer/boolean term `term` on every case at once: `env` maps the name of each
    free constant to its values (numpy arrays of equal length). Raises ValueError on an operator it does
    not know (so an unexpected translation cannot pass unnoticed)."""
    memo = {} if memo is None else memo
    key = term.get_id()
    if key in memo:
        return memo[key]
    if z3.is_true(term):
        out: Any = np.bool_(True)
    elif z3.is_false(term):
        out = np.bool_(False)
    elif z3.is_int_value(term):
        out = np.int64(term.as_long())
    elif z3.is_const(term) and term.decl().kind() == z3.Z3_OP_UNINTERPRETED:
        out = env[str(term)]
    else:
        kind = term.decl().kind()
        args = [z3_eval(a, env, memo) for a in term.children()]
        if kind in _NARY:
            out = _NARY[kind]([np.broadcast_to(a, _shape(args)) for a in args]) if len(args) > 1 else args[0]
        elif kind == z3.Z3_OP_NOT:
            out = np.logical_not(args[0])
        elif kind == z3.Z3_OP_ITE:
            out = np.where(args[0], args[1], args[2])
        elif kind == z3.Z3_OP_EQ:
            out = np.equal(args[0], args[1])
        elif kind == z3.Z3_OP_DISTINCT and len(args) == 2:
            out = np.not_equal(args[0], args[1])
        elif kind == z3.Z3_OP_IMPLIES:
            out = np.logical_or(np.logical_not(args[0]), args[1])
        elif kind in (z3.Z3_OP_LE, z3.Z3_OP_LT, z3.Z3_OP_GE, z3.Z3_OP_GT):
            fn = {z3.Z3_OP_LE: np.less_equal, z3.Z3_OP_LT: np.less, z3.Z3_OP_GE: np.greater_equal,
                  z3.Z3_OP_GT: np.greater}[kind]
            out = fn(args[0], args[1])
        elif kind == z3.Z3_OP_ADD:
            out = sum(args[1:], args[0])
        elif kind == z3.Z3_OP_SUB:
            out = args[0]
            for a in args[1:]:
                out = out - a
        elif kind == z3.Z3_OP_MUL:
            out = args[0]
            for a in args[1:]:
                out = out * a
        elif kind == z3.Z3_OP_UMINUS:
            out = -args[0]
        else:
            raise ValueError(f"z3_eval: operator {term.decl()} not supported")
    memo[key] = out
    return out


def _shape(args: Sequence[Any]) -> tuple[int, ...]:
    return np.broadcast_shapes(*(np.shape(a) for a in args))


# ----------------------------------------------------------------------------------------------------------
# differential execution: compiled step vs translated step
# ----------------------------------------------------------------------------------------------------------

def _grid(M: int) -> list[tuple[int, int, int]]:
    """(N, R, l): l at both ends and in between, R at the smallest accepted value and one more, N at 1 and
    2 (every comparison of the step, with both outcomes)."""
    out = []
    for l in sorted({1, (M + 1) // 2, M}):
        for R in (M - l + 1, M - l + 2):
            for N in (1, 2):
                out.append((N, R, l))
    return out


def _cases(M: int, rng: np.random.Generator | None, sample: int) -> dict[str, np.ndarray]:
    """Every (parameters, state, flags) of the bound for window size M, or `sample` of them drawn with
    `rng` (each component uniformly from its range)."""
    grid = _grid(M)
    if rng is None:
        rows = [(N, R, l, mit, bcw, bsw, i, run, clean, fl) for N, R, l in grid
                for mit, bcw, bsw, i, run, clean, fl in itertools.product(
                    (0, 1), range(1 << M), range(1 << M), range(M), range(N + 1), range(R), range(16))]
        arr = np.array(rows, dtype=np.int64)
    else:
        g = np.array(grid, dtype=np.int64)[rng.integers(0, len(grid), sample)]
        N, R = g[:, 0], g[:, 1]
        arr = np.column_stack([g, rng.integers(0, 2, sample), rng.integers(0, 1 << M, sample),
                               rng.integers(0, 1 << M, sample), rng.integers(0, M, sample),
                               (rng.random(sample) * (N + 1)).astype(np.int64),
                               (rng.random(sample) * R).astype(np.int64), rng.integers(0, 16, sample)])
    N, R, l, mit, bcw, bsw, i, run, clean, fl = arr.T
    cases = {"N": N, "R": R, "l": l, "mit": mit.astype(bool), "bcw": bcw, "bsw": bsw, "i": i, "run": run,
             "clean": clean, "fl": fl}
    popcount = np.array([bin(w).count("1") for w in range(1 << M)], dtype=np.int64)
    cases["nc"], cases["ns"] = popcount[bcw], popcount[bsw]
    return cases


def _python_run(cls: type[TakeoverGate], M: int, cases: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """CPython: the compiled step on every case; the post-state slot by slot and the output."""
    n = len(cases["N"])
    post = {k: np.zeros(n, dtype=np.int64) for k in ("_mit", "_i", "_nc", "_ns", "_run", "_clean", "out",
                                                      "bcw", "bsw", "error")}
    gate = cls.__new__(cls)
    gate._M = M
    cols = [cases[k].tolist() for k in ("N", "R", "l", "mit", "bcw", "bsw", "i", "nc", "ns", "run", "clean",
                                         "fl")]
    bits = [[bool((w >> j) & 1) for j in range(M)] for w in range(1 << M)]
    for k, (N, R, l, mit, bcw, bsw, i, nc, ns, run, clean, fl) in enumerate(zip(*cols, strict=True)):
        gate._N, gate._R, gate._l, gate._mit = N, R, l, bool(mit)
        gate._bc, gate._bs = list(bits[bcw]), list(bits[bsw])
        gate._i, gate._nc, gate._ns, gate._run, gate._clean = i, nc, ns, run, clean
        try:
            out = gate.step(_FLAGS[fl])
        except Exception:
            post["error"][k] = 1
            continue
        post["out"][k] = out is Control.MITIGATOR
        post["_mit"][k], post["_i"][k], post["_nc"][k] = gate._mit, gate._i, gate._nc
        post["_ns"][k], post["_run"][k], post["_clean"][k] = gate._ns, gate._run, gate._clean
        post["bcw"][k] = sum(1 << j for j, b in enumerate(gate._bc) if b) if len(gate._bc) == M else -1
        post["bsw"][k] = sum(1 << j for j, b in enumerate(gate._bs) if b) if len(gate._bs) == M else -1
    return post


def _env(M: int, pre: dict[str, Any], flags: tuple[Any, ...], params: tuple[Any, ...],
         cases: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    env: dict[str, np.ndarray] = {}
    for sym, key in zip(params, ("N", "R", "l"), strict=True):
        env[str(sym)] = cases[key]
    for slot, key in (("_mit", "mit"), ("_i", "i"), ("_nc", "nc"), ("_ns", "ns"), ("_run", "run"),
                      ("_clean", "clean")):
        env[str(pre[slot])] = cases[key]
    for j in range(M):
        env[str(pre["_bc"][j])] = ((cases["bcw"] >> j) & 1).astype(bool)
        env[str(pre["_bs"][j])] = ((cases["bsw"] >> j) & 1).astype(bool)
    for j, sym in enumerate(flags):  # HazardFlags field order: collision, signal, stall, imminent
        env[str(sym)] = ((cases["fl"] >> (3 - j)) & 1).astype(bool)
    return env


def _z3_run(step: Any, M: int, env: dict[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    memo: dict[int, Any] = {}

    def ev(t: Any) -> np.ndarray:
        t = t if z3.is_expr(t) else (z3.BoolVal(t) if isinstance(t, bool) else z3.IntVal(t))
        return np.broadcast_to(np.asarray(z3_eval(t, env, memo)), (n,)).astype(np.int64)

    post = {k: ev(step.post[k]) for k in ("_mit", "_i", "_nc", "_ns", "_run", "_clean")}
    post["out"] = ev(step.out)
    post["bcw"] = sum((ev(step.post["_bc"][j]) << j for j in range(M)), np.zeros(n, dtype=np.int64))
    post["bsw"] = sum((ev(step.post["_bs"][j]) << j for j in range(M)), np.zeros(n, dtype=np.int64))
    obligations = np.ones(n, dtype=bool)
    for o in step.obligations:
        obligations &= ev(o).astype(bool)
    post["error"] = (~obligations).astype(np.int64)
    return post


def _z3_own(step: Any, M: int, env: dict[str, np.ndarray], rows: Sequence[int]) -> int:
    """Disagreements between `z3_eval` and z3's own substitute + simplify on `rows` (slots, output)."""
    terms = [step.post[k] for k in ("_mit", "_i", "_nc", "_ns", "_run", "_clean")] + [step.out]
    terms += list(step.post["_bc"]) + list(step.post["_bs"])
    terms = [t if z3.is_expr(t) else (z3.BoolVal(t) if isinstance(t, bool) else z3.IntVal(t)) for t in terms]
    consts = {str(c): c for t in terms for c in _consts(t)}
    bad = 0
    memo: dict[int, Any] = {}
    values = [np.broadcast_to(np.asarray(z3_eval(t, env, memo)), (len(env[next(iter(env))]),)) for t in terms]
    for r in rows:
        subst = []
        for name, c in consts.items():
            v = env[name][r]
            subst.append((c, z3.BoolVal(bool(v)) if z3.is_bool(c) else z3.IntVal(int(v))))
        for t, vals in zip(terms, values, strict=True):
            s = z3.simplify(z3.substitute(t, *subst))
            mine = int(vals[r])
            theirs = int(z3.is_true(s)) if z3.is_bool(s) else s.as_long()
            bad += mine != theirs
    return bad


def _consts(t: Any) -> list[Any]:
    out, seen, todo = [], set(), [t]
    while todo:
        e = todo.pop()
        if e.get_id() in seen:
            continue
        seen.add(e.get_id())
        if z3.is_const(e) and e.decl().kind() == z3.Z3_OP_UNINTERPRETED:
            out.append(e)
        todo.extend(e.children())
    return out


def differential(code: gm.GateCode | None = None, *, max_m: int = MAX_M, exhaustive_m: int = EXHAUSTIVE_M,
                 sample: int = SAMPLE) -> dict[str, Any]:
    """Run the compiled and the translated step of `code` (default: the shipped gate) on every case of the
    bound; returns the counts per window size, the disagreements (at most 5 shown) and ``ok``."""
    code = code or gm.shipped_code()
    cls = compiled_gate(code)
    rng = np.random.default_rng(_SEED)
    per_m: list[dict[str, Any]] = []
    mismatches: list[dict[str, Any]] = []
    evaluator_bad = 0
    for M in range(1, max_m + 1):
        cases = _cases(M, None if M <= exhaustive_m else rng, sample)
        n = len(cases["N"])
        params = gm._params("_diff")
        pre = gm._sym_state(M, *params, "diff")
        flags = z3.Bools("dc ds dst dim")
        step = gm._transition(code, pre, *flags)
        env = _env(M, pre, tuple(flags), params, cases)
        mine = _z3_run(step, M, env, n)
        cpy = _python_run(cls, M, cases)
        bad = np.zeros(n, dtype=bool)
        for k in cpy:
            if k == "error":
                bad |= cpy[k] != mine[k]
            else:
                bad |= (cpy[k] != mine[k]) & (cpy["error"] == 0) & (mine["error"] == 0)
        rows = [int(r) for r in np.linspace(0, n - 1, min(Z3_SAMPLE, n)).astype(int)]
        evaluator_bad += _z3_own(step, M, env, rows)
        per_m.append({"M": M, "cases": n, "exhaustive": M <= exhaustive_m, "disagreements": int(bad.sum())})
        for r in np.flatnonzero(bad)[:5]:
            if len(mismatches) < 5:
                mismatches.append({"M": M, **{k: int(v[r]) for k, v in cases.items()},
                                   "cpython": {k: int(v[r]) for k, v in cpy.items()},
                                   "translation": {k: int(v[r]) for k, v in mine.items()}})
    dom = _domain_differential(code, max_m)
    total = sum(p["cases"] for p in per_m)
    ok = all(p["disagreements"] == 0 for p in per_m) and evaluator_bad == 0 and dom["disagreements"] == 0
    return {"ok": ok, "cases": total, "per_m": per_m, "mismatches": mismatches,
            "evaluator_checked": len(per_m) * Z3_SAMPLE, "evaluator_disagreements": evaluator_bad,
            "domain": dom}


def _domain_differential(code: gm.GateCode, max_m: int) -> dict[str, Any]:
    """The translated constructor's domain against CPython's gate_domain_violation on a box of ints."""
    fn = _compiled_domain(code)
    N, R, l = z3.Ints("dN dR dl")
    box = range(-1, 9)
    cases = disagreements = 0
    shown: list[dict[str, int]] = []
    for M in range(1, max_m + 1):
        try:
            term = gm.constructed(code, M, N, R, l)
        except TranslationError as exc:
            return {"cases": 0, "disagreements": 1, "refused": str(exc), "shown": []}
        rows = np.array(list(itertools.product(box, box, box)), dtype=np.int64)
        env = {"dN": rows[:, 0], "dR": rows[:, 1], "dl": rows[:, 2]}
        mine = np.broadcast_to(np.asarray(z3_eval(term, env)), (len(rows),))
        for (n_, r_, l_), m in zip(rows.tolist(), mine.tolist(), strict=True):
            cases += 1
            accepted = fn(M, n_, r_, l_) is None
            if accepted != bool(m):
                disagreements += 1
                if len(shown) < 5:
                    shown.append({"M": M, "N": n_, "R": r_, "l": l_, "cpython_accepts": int(accepted)})
    return {"cases": cases, "disagreements": disagreements, "shown": shown}


# ----------------------------------------------------------------------------------------------------------
# concrete search on code the translator refuses
# ----------------------------------------------------------------------------------------------------------

def _judge(cls_gate: TakeoverGate, M: int, N: int, R: int, l: int, flags: list[HazardFlags],
           outs: list[Control], ref: ReferenceGate) -> set[str]:
    found = {v.claim for v in trace_violations(M, N, R, l, flags, outs)}
    if cls_gate.windows() != ref.windows() or cls_gate._nc != sum(ref.bc) or cls_gate._ns != sum(ref.bs):
        found.add("G7")
    return found


def concrete_counterexample(code: gm.GateCode, *, max_m: int = 3, depth: int = 10) -> dict[str, Any] | None:
    """The shortest flag sequence (breadth first, M ≤ max_m, a small parameter grid) on which the compiled
    `code` violates a gate claim, judged by `proofs.gate_reference` (G1–G7, G9; G8 for an exception), or
    None. States reached twice are explored once, so this is a search, not a proof of absence."""
    cls = compiled_gate(code)
    for M in range(1, max_m + 1):
        for N, R, l in _grid(M):
            gate = _new(cls, M, N, R, l)
            frontier: list[tuple[list[Any], list[HazardFlags], list[Control]]] = [(_slots(gate), [], [])]
            seen = {(tuple(map(_freeze, frontier[0][0])), ())}
            for _ in range(depth):
                nxt = []
                for slots, flags, outs in frontier:
                    for f in _FLAGS:
                        g = cls.__new__(cls)
                        _load(g, slots)
                        ref = ReferenceGate(M, N, R, l)
                        for f0 in flags:
                            ref.step(f0)
                        ref.step(f)
                        try:
                            out = g.step(f)
                        except Exception as exc:
                            return _cex(code, M, N, R, l, [*flags, f], outs, ["G8"], repr(exc))
                        trace_f, trace_o = [*flags, f], [*outs, out]
                        found = _judge(g, M, N, R, l, trace_f, trace_o, ref)
                        if found:
                            return _cex(code, M, N, R, l, trace_f, trace_o, sorted(found), "")
                        key = (tuple(map(_freeze, _slots(g))), _ref_key(ref))
                        if key not in seen:
                            seen.add(key)
                            nxt.append((_slots(g), trace_f, trace_o))
                frontier = nxt
                if not frontier:
                    break
    return None


def _slots(g: TakeoverGate) -> list[Any]:
    return [list(v) if isinstance(v, list) else v for v in (getattr(g, s) for s in gate_module.STATE_SLOTS)]


def _load(g: TakeoverGate, slots: list[Any]) -> None:
    for s, v in zip(gate_module.STATE_SLOTS, slots, strict=True):
        setattr(g, s, list(v) if isinstance(v, list) else v)


def _freeze(v: Any) -> Any:
    return tuple(v) if isinstance(v, list) else v


def _ref_key(ref: ReferenceGate) -> tuple[Any, ...]:
    return (ref.control, tuple(ref.bc), tuple(ref.bs), tuple(ref.bst), tuple(ref.br))


def _cex(code: gm.GateCode, M: int, N: int, R: int, l: int, flags: list[HazardFlags], outs: list[Control],
         claims: list[str], error: str) -> dict[str, Any]:
    return {"variant": code.name, "params": {"M": M, "N": N, "R": R, "l": l},
            "flags": [[int(f.collision), int(f.signal), int(f.stall), int(f.imminent)] for f in flags],
            "outputs": [o.name for o in outs], "violates": claims, "error": error,
            "method": "concrete search on the compiled code (the translator refuses it), judged by "
                      "proofs.gate_reference"}
