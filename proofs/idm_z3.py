"""The z3 side of the IDM claims (F-c.no-stall, F-c.static-leader-stall, the raw-IDM facts): the shipped
`idm_acceleration` executed on z3 terms (`_idm_z3`) and `prove_no_stall`."""

from __future__ import annotations

import time
from typing import Any

import z3
from argus_kernel.proofs.claims import SmtQuery, smt2_of
from argus_kernel.proofs.envelope_z3 import (
    _Ctx,
    _q,
)
from argus_kernel.proofs.fc_model import (
    _TIMEOUT_MS,
    ENVELOPE,
    EPS,
    IDM_PAPER,
    S_GO,
    V0_MIN,
    V_LEAD_MAX,
    shipped_sources,
)
from argus_kernel.proofs.translate import TranslationError
from argus_kernel.proofs.units import LEN, VEL, numeral

from argus_kernel.dynamics import MATH, Ops
from argus_kernel.envelope import EnvelopeParams
from argus_kernel.idm import idm_acceleration, idm_free_acceleration

__all__ = [
    "paper_idm",
    "prove_no_stall",
]


# ----------------------------------------------------------------------------------------------------------
# z3 backend for the IDM (F-c.no-stall, F-c.static-leader-stall, raw-IDM facts)
# ----------------------------------------------------------------------------------------------------------

def paper_idm(v: Any, s: Any, dv: Any, v0: Any, ops: Ops = MATH) -> Any:
    """`idm_acceleration` with the paper's parameters (SPEC §4) on any backend."""
    p = IDM_PAPER
    return idm_acceleration(v, s, dv, v0=v0, s0=p["s0"], T=p["T"], a=p["a"], b=p["b"], delta=p["delta"], ops=ops)


def _z3_ops(side: list[Any]) -> Ops:
    """`dynamics.Ops` on z3 terms: sqrt(x) is a fresh r with r ≥ 0, r² = x (sound for x ≥ 0)."""
    def sqrt(x: Any) -> Any:
        r = z3.FreshReal("sqrt")
        side.extend([r >= 0, r * r == x])
        return r

    def unsupported(*_a: Any) -> Any:
        raise TranslationError("operation not available on z3 terms")

    return Ops("z3", unsupported, unsupported, unsupported, unsupported, sqrt, unsupported,
               lambda a, b: z3.If(a <= b, a, b), lambda a, b: z3.If(a >= b, a, b), z3.If)


def _idm_z3(v: Any, s: Any, dv: Any, v0: Any, side: list[Any], idm: dict[str, float] | None = None) -> Any:
    p = {k: (_q(val) if k != "delta" else int(val)) for k, val in (idm or IDM_PAPER).items()}
    return idm_acceleration(v, s, dv, v0=v0, s0=p["s0"], T=p["T"], a=p["a"], b=p["b"], delta=p["delta"],
                            ops=_z3_ops(side))


def _solve(name: str, formulas: list[Any], queries: list[SmtQuery], keep_smt2: bool,
           show: dict[str, Any] | None = None, timeout_ms: int = _TIMEOUT_MS) -> tuple[str, dict[str, float] | None]:
    s = z3.Solver()
    s.set("timeout", timeout_ms)
    s.add(*formulas)
    t0 = time.perf_counter()
    res = s.check()
    queries.append(SmtQuery(name, str(res), time.perf_counter() - t0, smt2_of(s) if keep_smt2 else ""))
    if res == z3.sat and show:
        m = s.model()
        return "sat", {k: numeral(m.eval(x, model_completion=True)) for k, x in show.items()}
    return str(res), None


def prove_no_stall(s_go: float = S_GO, *, keep_smt2: bool = False, queries: list[SmtQuery] | None = None,
                   v_lead_max: float | None = V_LEAD_MAX, prefix: str = "F-c.no-stall",
                   idm: dict[str, float] | None = None, prm: EnvelopeParams | None = None,
                   pin_margin: bool = False) -> dict[str, Any]:
    """z3: ego speed ≤ ε, every leader at net gap ≥ s_go with speed in [0, v_lead_max] (or a free road) ⇒
    the mitigator's command (IDM per SPEC §4, then the envelope with ENVELOPE's bounds, any margin ≤ 2 m)
    exceeds ε, and two frames later (latency, actuator) the speed exceeds ε."""
    queries = queries if queries is not None else []
    idm = idm or IDM_PAPER
    prm = prm or ENVELOPE
    eps, dt = _q(EPS), _q(prm.dt)
    results: dict[str, str] = {}
    failure: dict[str, Any] | None = None

    def record(name: str, res: str, model: dict[str, float] | None) -> None:
        nonlocal failure
        results[name] = res
        if res != "unsat" and failure is None:
            failure = {"lemma": name, "answer": res, "model": model}

    # N1: IDM behind a leader
    side: list[Any] = []
    v, s, vl, v0 = z3.Reals("v gap v_lead v0")
    acc = _idm_z3(v, s, v - vl, v0, side, idm)
    prem = [v >= 0, v <= eps, vl >= 0, s >= _q(s_go), v0 >= _q(V0_MIN)]
    if v_lead_max is not None:
        prem.append(vl <= _q(v_lead_max))
    name = f"{prefix} N1 IDM command v + dt·a_IDM > ε behind a leader at gap ≥ {s_go} m"
    record(name, *_solve(name, [*side, *prem, z3.Not(v + dt * acc > eps)], queries, keep_smt2,
                         {"v": v, "gap": s, "v_lead": vl, "v0": v0, "a_idm": acc}))
    # N2: free road
    v, v0 = z3.Reals("v v0")
    free = idm_free_acceleration(v, v0=v0, a=_q(idm["a"]), delta=int(idm["delta"]))
    name = f"{prefix} N2 free road: v + dt·a_free > ε"
    record(name, *_solve(name, [v >= 0, v <= eps, v0 >= _q(V0_MIN), z3.Not(v + dt * free > eps)], queries,
                         keep_smt2, {"v": v, "v0": v0}))
    # N3: the envelope does not hold the ego back there (exact root, E2); margin symbolic in [0, 2]
    ctx = _Ctx(shipped_sources(), "N3", normalized=False)
    p = ctx.p
    v, g, vl = ctx.var("v", VEL), ctx.var("gap", LEN), ctx.var("v_lead", VEL)
    e = ctx.envelope(v, g, vl, root="exact")
    fixed = [p["dt"] == dt, p["b_ego"] == _q(prm.b_ego), p["B_lead"] == _q(prm.B_lead),
             p["b_phys"] == _q(prm.b_phys), p["a_max"] == _q(prm.a_max),
             *([p["margin"] == _q(prm.margin)] if pin_margin else [p["margin"] >= 0, p["margin"] <= 2])]
    name = f"{prefix} N3 envelope > ε at gap ≥ {s_go} m " + (f"(margin {prm.margin:g} m)" if pin_margin
                                                              else "(margin ≤ 2 m)")
    record(name, *_solve(name, [*fixed, *ctx.side, v >= 0, v <= eps, vl >= 0, g >= _q(s_go),
                                z3.Not(e > eps)], queries, keep_smt2, {"v": v, "gap": g, "margin": p["margin"]}))
    # N4: a command > ε gives a speed > ε one frame after it takes effect (a_max·dt > ε)
    ctx = _Ctx(shipped_sources(), "N4", normalized=False)
    p = ctx.p
    v1, cmd = ctx.var("v1", VEL), ctx.var("command", VEL)
    u1 = ctx.actuator(cmd, v1, "u1")
    v2, _d2 = ctx.step(v1, u1, p["dt"], "ego")
    name = f"{prefix} N4 speed > ε two frames after a command > ε"
    record(name, *_solve(name, [ctx.domain, *ctx.side, p["a_max"] * p["dt"] > eps, v1 >= 0, cmd > eps,
                                z3.Not(v2 > eps)], queries, keep_smt2, {"v1": v1, "command": cmd}))
    # non-vacuity: the premise of N1 is satisfiable
    side = []
    v, s, vl, v0 = z3.Reals("v gap v_lead v0")
    acc = _idm_z3(v, s, v - vl, v0, side, idm)
    name = f"{prefix} W premise satisfiable"
    res, _m = _solve(name, [*side, v == 0, s == _q(s_go + 1.0), vl == 0, v0 == 6, v + dt * acc > eps], queries,
                     keep_smt2)
    results[name] = res
    if res != "sat" and failure is None:
        failure = {"lemma": name, "answer": res}
    return {"proved": failure is None, "results": results, "failure": failure}
