"""The closed loop in floats, intervals and casadi (F-c.raw-idm's counterexample, F-c.envelope-idm's
evidence): the SPEC §4 IDM speed with the envelope clamp, one frame of latency and the actuator; the
casadi/IPOPT worst-case leader search, its replay through the shipped functions in floats and in
outward-rounded interval arithmetic, and the plant cross-check."""

from __future__ import annotations

import ast
import random
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import z3
from argus_kernel.proofs.claims import SmtQuery
from argus_kernel.proofs.envelope_z3 import (
    _q,
)
from argus_kernel.proofs.fc_model import (
    ACTUATOR,
    ENVELOPE,
    HORIZON,
    PLANT_DISTANCE,
    PLANT_SPEED,
)
from argus_kernel.proofs.idm_z3 import (
    _solve,
    paper_idm,
)
from argus_kernel.proofs.intervals import INTERVAL_OPS, Interval, interval, interval_max, interval_min

from argus_kernel import envelope as envelope_module
from argus_kernel.dynamics import MATH, step_distance
from argus_kernel.envelope import EnvelopeParams, actuator_acceleration

__all__ = [
    "idm_speed",
    "phi_gap",
    "plant_cross_check",
    "replay_floats",
    "replay_intervals",
    "worst_case_search",
]


# ----------------------------------------------------------------------------------------------------------
# the closed loop (floats, intervals, casadi): SPEC §4 IDM speed, envelope clamp, latency, actuator
# ----------------------------------------------------------------------------------------------------------

def phi_gap(v: float, v_lead: float, prm: EnvelopeParams = ENVELOPE) -> float:
    """The smallest gap with Φ_safe(v, gap, v_lead) (the bound of `phi_safe` solved for the gap)."""
    dt, b, B, A, m = prm.dt, prm.b_ego, prm.B_lead, prm.a_max, prm.margin
    w = v + A * dt
    return m + max(0.0, v * dt + 0.5 * A * dt * dt + w * w / (2 * b) + b * dt * dt / 8 - v_lead * v_lead / (2 * B))


def idm_speed(v: float, gap: float, v_lead: float, v0: float, dt: float = ENVELOPE.dt) -> float:
    """SPEC §4 per-leader speed max(0, v + dt·a_IDM(v, s, v − v_l)), paper parameters."""
    return max(0.0, v + dt * float(paper_idm(v, gap, v - v_lead, v0)))


def replay_floats(v: float, gap: float, v_lead: float, u0: float, leader_acc: list[float], *, v0: float,
                  with_envelope: bool, prm: EnvelopeParams = ENVELOPE) -> dict[str, list[float]]:
    """The closed loop in floats through the shipped functions: per frame the command (IDM, then the
    envelope if asked) is decided from the measured state and acts one frame later via the actuator."""
    gaps, speeds, leads, cmds = [gap], [v], [v_lead], []
    u = u0
    for al in leader_acc:
        c = idm_speed(v, gap, v_lead, v0, prm.dt)
        if with_envelope:
            c = min(c, prm.envelope(v, gap, v_lead))
        v1, d = step_distance(v, u, prm.dt, MATH)
        vl1, dl = step_distance(v_lead, al, prm.dt, MATH)
        gap, v, v_lead = gap + dl - d, v1, vl1
        u = actuator_acceleration(v, c, dt=prm.dt, b_phys=prm.b_phys, a_max=prm.a_max)
        gaps.append(gap)
        speeds.append(v)
        leads.append(v_lead)
        cmds.append(c)
    return {"gap": gaps, "v": speeds, "v_lead": leads, "command": cmds}


def _casadi_search(v0: float, with_envelope: bool, prm: EnvelopeParams, horizon: int, beta: float) -> Any:
    import casadi as ca
    from argus_kernel.proofs.casadi_ops import CASADI

    al = ca.SX.sym("a_lead", horizon)
    st = ca.SX.sym("s0", 4)
    v, g, vl, u = st[0], st[1], st[2], st[3]
    gaps = []
    for k in range(horizon):
        c = ca.fmax(0, v + prm.dt * paper_idm(v, g, v - vl, v0, CASADI))
        if with_envelope:
            radicand: Any = envelope_module.envelope_radicand  # runs unchanged on casadi symbols
            N = radicand(v, g, vl, dt=prm.dt, b_ego=prm.b_ego, B_lead=prm.B_lead,
                                                  a_max=prm.a_max, margin=prm.margin)
            c = ca.fmin(c, ca.fmax(0, ca.sqrt(ca.fmax(N, 1e-12) / prm.B_lead) - 0.5 * prm.b_ego * prm.dt))
        v1, d = step_distance(v, u, prm.dt, CASADI)
        vl1, dl = step_distance(vl, al[k], prm.dt, CASADI)
        g, v, vl = g + dl - d, v1, vl1
        u = ca.fmin(ca.fmax((c - v) / prm.dt, -prm.b_phys), prm.a_max)
        gaps.append(g)
    G = ca.vertcat(*gaps)
    lo = ca.mmin(G)
    soft = lo - ca.log(ca.sum1(ca.exp(-beta * (G - lo)))) / beta  # soft-min (−logsumexp(−βg)/β)
    return ca.nlpsol("worst", "ipopt", {"x": al, "p": st, "f": soft},
                     {"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes", "ipopt.max_iter": 200})


def worst_case_search(v0: float, *, with_envelope: bool, prm: EnvelopeParams = ENVELOPE,
                      horizon: int = HORIZON, speeds: tuple[float, ...] = (1.0, 0.75, 0.5),
                      lead_ratios: tuple[float, ...] = (1.0, 0.5, 0.0), inside: float = 0.1,
                      u0: float = 0.0, seed: int = 4, beta: float = 20.0) -> dict[str, Any]:
    """casadi/IPOPT multistart: the leader's per-frame acceleration in [−B_lead, a_max] minimising the
    soft-min of the gap, from initial states `inside` metres inside Φ_safe; every result replayed in floats.
    Returns the worst start (smallest float gap) and the number of starts."""
    solver = _casadi_search(v0, with_envelope, prm, horizon, beta)
    rnd = random.Random(seed)
    best: dict[str, Any] | None = None
    starts = 0
    for fv in speeds:
        v = fv * v0
        for fl in lead_ratios:
            vl = fl * v
            gap = phi_gap(v, vl, prm) + inside
            guesses = [[-prm.B_lead] * horizon, [0.0] * 10 + [-prm.B_lead] * (horizon - 10),
                       [rnd.uniform(-prm.B_lead, prm.a_max) for _ in range(horizon)]]
            for x0 in guesses:
                starts += 1
                sol = solver(x0=x0, p=[v, gap, vl, u0], lbx=-prm.B_lead, ubx=prm.a_max)
                acc = [float(x) for x in sol["x"].full().ravel()]
                acc = [-prm.B_lead if abs(x + prm.B_lead) < 1e-6 else (prm.a_max if abs(x - prm.a_max) < 1e-6
                                                                       else x) for x in acc]
                run = replay_floats(v, gap, vl, u0, acc, v0=v0, with_envelope=with_envelope, prm=prm)
                mg = min(run["gap"])
                if best is None or mg < best["min_gap"]:
                    best = {"v": v, "gap": gap, "v_lead": vl, "u0": u0, "leader_acc": acc, "min_gap": mg,
                            "min_gap_after_start": min(run["gap"][1:]),
                            "gaps": run["gap"], "speeds": run["v"], "lead_speeds": run["v_lead"],
                            "phi_safe_initially": prm.safe(v, gap, vl)}
    assert best is not None
    best["starts"] = starts
    return best


def _residual_fn(source: str) -> Callable[..., float]:
    """The relation in `source` as a Python function returning lhs − rhs of each `==` (floats)."""
    class _EqToSub(ast.NodeTransformer):
        def visit_Compare(self, node: ast.Compare) -> ast.AST:
            if len(node.ops) == 1 and isinstance(node.ops[0], ast.Eq):
                return ast.copy_location(ast.BinOp(self.visit(node.left), ast.Sub(),
                                                   self.visit(node.comparators[0])), node)
            return self.generic_visit(node)

    tree = ast.fix_missing_locations(_EqToSub().visit(ast.parse(source)))
    ns: dict[str, Any] = {}
    exec(compile(tree, "<relation>", "exec"), ns)  # the module's own constant source strings
    fn = next(v for k, v in ns.items() if k != "__builtins__" and callable(v))
    return fn  # type: ignore[no-any-return]


def plant_cross_check(samples: int = 2000, seed: int = 7) -> dict[str, Any]:
    """The division-free plant/actuator sources the proofs translate agree with the runtime's
    `dynamics.step_distance` and `envelope.actuator_acceleration` (max residual over random floats)."""
    rnd = random.Random(seed)
    ns: dict[str, Any] = {}
    exec(PLANT_SPEED, ns)  # the module's own constant source strings
    speed_fn = ns["speed"]
    dist = _residual_fn(PLANT_DISTANCE)
    act = _residual_fn(ACTUATOR)
    worst_p = worst_a = 0.0
    for _ in range(samples):
        v, u, tau = rnd.uniform(0, 40), rnd.uniform(-12, 6), rnd.choice([0.05, rnd.uniform(1e-3, 0.2)])
        v1, d = step_distance(v, u, tau, MATH)
        worst_p = max(worst_p, abs(speed_fn(v, u, tau) - v1), abs(dist(v, u, tau, d)) / (1.0 + v * v))
        c = rnd.uniform(0, 40)
        a = actuator_acceleration(v, c, dt=0.05, b_phys=8.0, a_max=4.0)
        worst_a = max(worst_a, abs(act(c, v, a, dt=0.05, b_phys=8.0, a_max=4.0)))
    return {"samples": samples, "plant": worst_p, "actuator": worst_a,
            "ok": worst_p < 1e-9 and worst_a < 1e-9}


def replay_intervals(v: float, gap: float, v_lead: float, u0: float, leader_acc: list[float], *, v0: float,
                     prm: EnvelopeParams = ENVELOPE) -> list[tuple[Interval, Interval, Interval]]:
    """The raw-IDM closed loop of `replay_floats` in exact interval arithmetic through the shipped
    `idm_acceleration` and `step_distance` (floats read as their exact rationals): (v, gap, v_lead) per frame."""
    V, G, L, U = interval(v), interval(gap), interval(v_lead), interval(u0)
    out = [(V, G, L)]
    dt = Fraction(prm.dt)
    for al in leader_acc:
        a = paper_idm(V, G, V - L, v0, INTERVAL_OPS)
        c = interval_max(interval(0), V + dt * a)
        V1, D = step_distance(V, U, dt, INTERVAL_OPS)
        L1, DL = step_distance(L, Fraction(al), dt, INTERVAL_OPS)
        G, V, L = G + DL - D, interval(V1), interval(L1)
        U = interval_min(interval_max((c - V) / dt, -Fraction(prm.b_phys)), Fraction(prm.a_max))
        out.append((V, G, L))
    return out


def _unavoidable(states: list[tuple[Interval, Interval, Interval]], leader_acc: list[float], prm: EnvelopeParams,
                 queries: list[SmtQuery], keep_smt2: bool) -> dict[str, Any] | None:
    """z3: the first frame j at which the leader stands (and stays: no positive acceleration later) and
    every state in the interval box has gap < v²/(2·b_phys): no ego braking ≤ b_phys avoids the collision."""
    for j, (V, G, L) in enumerate(states):
        if not (L.lo == 0 and L.hi == 0) or any(a > 0 for a in leader_acc[j:]):
            continue
        v, g = z3.Reals("v gap")
        bp = _q(prm.b_phys)
        name = f"F-c.raw-idm unavoidable collision from frame {j}"
        res, _m = _solve(name, [v >= _q(V.lo), v <= _q(V.hi), g >= _q(G.lo), g <= _q(G.hi),
                                2 * bp * g >= v * v], queries, keep_smt2)
        if res == "unsat":
            return {"frame": j, "v": [float(V.lo), float(V.hi)], "gap": [float(G.lo), float(G.hi)],
                    "z3": "unsat: gap ≥ v²/(2·b_phys) impossible in the box"}
    return None
