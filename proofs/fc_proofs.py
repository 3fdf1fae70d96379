"""F-c, mitigator forward invariance (SPEC §4, §5; docs/mitigator-verification.md#background): the claims.

* ``F-c.envelope`` (PROVED, z3): every speed command in [0, `envelope_speed`] keeps the invariant J of
  `argus_kernel.envelope` for every leader braking at most B_lead, under one frame of latency and the exact
  zero-order-hold update with a stop (`dynamics.step_distance`); Φ_safe implies J for any pending
  acceleration; no collision (gap ≥ margin) at any instant of a frame; the envelope is the largest such
  command. Every formula about the kernel is `proofs.translate` applied to the *source text* of
  `committed_safe`, `phi_safe`, `envelope_radicand`, `envelope_select`, and the call structure of
  `envelope_speed` is executed by `_compose` (calls of those functions and of `sqrt_ratio`, nothing else).
* ``F-c.raw-idm`` (REFUTED): the paper's raw IDM (no envelope) under an 8 m/s² braking limit: casadi/IPOPT
  multistart worst-case leader braking over 3 s finds a rear-end collision from inside Φ_safe; replayed
  in floats through the shipped `idm_acceleration` / `step_distance`, then in outward-rounded rational
  interval arithmetic through the same functions, and the collision is shown unavoidable in z3.
* ``F-c.envelope-idm`` (PROVED): min(IDM, envelope) is a command in [0, envelope], so F-c.envelope
  applies; the same NLP search is the (consistent) numerical evidence.
* ``F-c.no-stall`` (PROVED, z3 over `idm_acceleration` executed on z3 terms): from a speed ≤ ε with every
  leader at a net gap ≥ `S_GO` (derived: s0/√(1 − ε/(a·dt)), rounded up) or a free road, the command
  exceeds ε at once and the speed exceeds ε two frames later.
* ``F-c.static-leader-stall`` (REFUTED): behind a static leader the IDM stops at ≈ 3.24 m < s0 and stays
  (z3: standstill with a gap ≤ s0 is absorbing): a stall by the paper's definition, left to rerouting.

Normalisation (F-c.envelope): every formula of the nonlinear queries passes a dimensional-analysis check
(`dimension_check`: sums and comparisons only of like dimensions, numerals dimensionless, 0 polymorphic),
so each query is invariant under the scalings x → λ^l σ^s x (length λ, time σ) and it suffices to decide
it at dt = 1/20 s and b_ego = 8 m/s²: that covers every dt > 0 and b_ego > 0. B_lead ≥ b_phys ≥ b_ego,
a_max ≥ 0 and margin ≥ 0 stay symbolic.
"""

from __future__ import annotations

import ast
import math
import random
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Any

import z3
from argus_kernel.proofs.claims import ClaimResult, SmtQuery, Status, smt2_of
from argus_kernel.proofs.intervals import INTERVAL_OPS, Interval, interval, interval_max, interval_min
from argus_kernel.proofs.translate import TranslationError, method_source, translate
from argus_kernel.proofs.units import ACC, LEN, TIME, VEL, Dim, dimension_check, numeral

from argus_kernel import envelope as envelope_module
from argus_kernel.config import IDM_GAP_KINDS, KernelConfig
from argus_kernel.dynamics import MATH, Ops, step_distance
from argus_kernel.envelope import EnvelopeParams, actuator_acceleration, restart_gap
from argus_kernel.idm import idm_acceleration, idm_free_acceleration

__all__ = [
    "ENVELOPE",
    "EPS",
    "HORIZON",
    "IDM_PAPER",
    "S_GO",
    "V0_CEX",
    "VARIANTS",
    "Sources",
    "Variant",
    "dimension_check",
    "idm_speed",
    "paper_idm",
    "phi_gap",
    "plant_cross_check",
    "prove_envelope",
    "prove_no_stall",
    "replay_floats",
    "replay_intervals",
    "run_fc_claims",
    "shipped_sources",
    "worst_case_search",
]

Progress = Callable[[str], None] | None

_PAPER_CFG = KernelConfig.paper()
_SHIPPED_CFG = KernelConfig()


def idm_params(cfg: KernelConfig, kind: str = "vehicle") -> dict[str, float]:
    """The IDM parameters the mitigator uses behind a leader of ``kind`` under ``cfg`` (SPEC §4, §7:
    `KernelConfig.idm_gap_for`), as the proofs take them: read from the configuration, never restated."""
    s0, T = cfg.idm_gap_for(kind)
    return {"s0": s0, "T": T, "a": cfg.idm_a, "b": cfg.idm_b, "delta": float(cfg.idm_delta)}


def envelope_params(cfg: KernelConfig) -> EnvelopeParams:
    """The envelope's bounds under ``cfg``; b_phys (the plant's braking, not a kernel parameter) is taken
    at its least admissible value b_ego, the weakest brake the proof allows."""
    return EnvelopeParams(dt=cfg.dt, b_ego=cfg.envelope_b_ego, B_lead=cfg.envelope_B_lead, a_max=cfg.envelope_a_max,
                          margin=cfg.envelope_margin, b_phys=cfg.envelope_b_ego)


IDM_PAPER: dict[str, float] = idm_params(_PAPER_CFG)
"""Paper IDM parameters (SPEC §4), read from `KernelConfig.paper()`."""
ENVELOPE = envelope_params(_SHIPPED_CFG)
"""The envelope's bounds of `KernelConfig()` (dt = 0.05 s, b_ego = b_phys = B_lead = 8 m/s², a_max = 4 m/s²,
margin = 0.5 m)."""
EPS = _SHIPPED_CFG.epsilon
"""ε of SPEC §3 (stall: speed < ε), from `KernelConfig()`."""
HORIZON = 60
"""Frames of the worst-case search (3 s at 20 Hz)."""
V0_CEX = _PAPER_CFG.idm_v0_factor * 30.0
"""IDM desired speed of the raw-IDM counterexample: 0.72 × a 30 m/s speed limit (SPEC §4)."""
V_LEAD_MAX = 50.0
"""Leader speed bound of F-c.no-stall (m/s): without one, a leader receding at thousands of m/s makes
s* negative and the IDM brake (the z3 counterexample of the unbounded variant)."""
S_GO = math.ceil(restart_gap(s0=IDM_PAPER["s0"], a=IDM_PAPER["a"], dt=ENVELOPE.dt, eps=EPS) * 100.0) / 100.0
"""No-stall gap (m): s0 / √(1 − ε/(a·dt)) = 4.4222… for the paper's IDM, rounded up to 4.43."""
V0_MIN = 1.0
"""Smallest IDM desired speed of F-c.no-stall (m/s), i.e. a speed limit ≥ 1.39 m/s."""

_TIMEOUT_MS = 30_000

# ----------------------------------------------------------------------------------------------------------
# the sources the proofs translate: the shipped kernel functions, and the model of plant and leader
# ----------------------------------------------------------------------------------------------------------

PLANT_SPEED = '''
def speed(v, u, tau):
    """v′ of dynamics.step_distance: v + u·τ, or 0 (the stop)."""
    w = v + u * tau
    if w < 0:
        return 0
    return w
'''

PLANT_DISTANCE = '''
def distance(v, u, tau, d):
    """d is the displacement of dynamics.step_distance: v·τ + u·τ²/2, or v²/(−2u) after a stop."""
    if v + u * tau < 0:
        return -2 * u * d == v * v
    return 2 * d == 2 * v * tau + u * tau * tau
'''

ACTUATOR = '''
def actuator(c, v, u, *, dt, b_phys, a_max):
    """u = clip((c − v)/dt, −b_phys, a_max), envelope.actuator_acceleration (times dt)."""
    if c - v >= a_max * dt:
        return u == a_max
    if c - v <= -b_phys * dt:
        return u == -b_phys
    return u * dt == c - v
'''

LEADER = '''
def leader(v_lead, v_next, d_lead, d_brake, *, B_lead):
    """Any leader braking at most B_lead, over a time step (docs/mitigator-verification.md#background):
    displacement at least the maximum-braking displacement d_brake, speed ≥ 0, stopping point x + v²/(2B)
    never decreases."""
    return v_next >= 0 and d_lead >= d_brake and 2 * B_lead * d_lead + v_next * v_next >= v_lead * v_lead
'''

DOMAIN = '''
def domain(*, dt, b_ego, B_lead, b_phys, a_max, margin):
    """The bounds of SPEC §5 F-c: B_lead ≥ b_phys ≥ b_ego > 0 (Loos et al.: B is every car's maximum
    braking, b the follower's guaranteed one), a_max ≥ 0, margin ≥ 0, dt > 0."""
    return dt > 0 and b_ego > 0 and b_phys >= b_ego and B_lead >= b_phys and a_max >= 0 and margin >= 0
'''


@dataclass(frozen=True)
class Sources:
    """Source texts one F-c.envelope proof is about (the shipped ones, or a wrong variant's)."""

    committed: str
    phi: str
    radicand: str
    select: str
    speed: str
    ego_speed: str
    ego_distance: str
    leader_speed: str
    leader_distance: str
    actuator: str
    leader: str
    domain: str


def shipped_sources() -> Sources:
    """The shipped `argus_kernel.envelope` functions and the plant/leader model above."""
    e = envelope_module
    return Sources(
        committed=method_source(e.committed_safe), phi=method_source(e.phi_safe),
        radicand=method_source(e.envelope_radicand), select=method_source(e.envelope_select),
        speed=method_source(e.envelope_speed), ego_speed=PLANT_SPEED, ego_distance=PLANT_DISTANCE,
        leader_speed=PLANT_SPEED, leader_distance=PLANT_DISTANCE, actuator=ACTUATOR, leader=LEADER,
        domain=DOMAIN,
    )


@dataclass(frozen=True)
class Variant:
    """A deliberately wrong variant: string replacements in the shipped sources (each must occur once)."""

    name: str
    description: str
    replacements: tuple[tuple[str, str, str], ...]  # (Sources field, old, new)

    def sources(self, base: Sources | None = None) -> Sources:
        """`base` (default: `shipped_sources()`) with the replacements applied; ValueError when an `old` text does
        not occur exactly once in its field."""
        src = base or shipped_sources()
        for fld, old, new in self.replacements:
            text = getattr(src, fld)
            if text.count(old) != 1:
                raise ValueError(f"variant {self.name}: {old!r} occurs {text.count(old)} times in {fld}")
            src = replace(src, **{fld: text.replace(old, new)})
        return src


VARIANTS: tuple[Variant, ...] = (
    Variant("no_latency_term", "the envelope without the latency frame (as if the command acted at once)",
            (("radicand", "pending = v * dt + _HALF * a_max * dt * dt", "pending = 0 * dt"),
             ("radicand", "v_end = v + a_max * dt", "v_end = v"))),
    Variant("leader_brakes_less", "B_lead < b_ego allowed (leader braking bound below the ego's)",
            (("domain", "B_lead >= b_phys", "B_lead > 0"),)),
    Variant("ego_brakes_harder_than_leader", "b_phys > B_lead allowed (Loos et al.'s B bounds every car)",
            (("domain", "B_lead >= b_phys", "B_lead >= b_ego"),)),
    Variant("forward_euler", "forward-Euler ego position update x += v·dt with a clamped speed",
            (("ego_distance", "return -2 * u * d == v * v", "return d == v * tau"),
             ("ego_distance", "return 2 * d == 2 * v * tau + u * tau * tau", "return d == v * tau"))),
    Variant("no_quantum_term", "the invariant without the b·dt²/8 term of the speed-command stop",
            (("committed", "4 * B_lead * w * w + quantum", "4 * B_lead * w * w"),)),
    Variant("select_trusts_sqrt", "the envelope returns root − b·dt/2 without the exact admissibility test",
            (("select", "if B_lead * (c + half_brake) * (c + half_brake) <= radicand:", "if True:"),)),
)

# ----------------------------------------------------------------------------------------------------------
# helpers: rationals, dimensions, one proof context
# ----------------------------------------------------------------------------------------------------------

def _q(x: float | int | str | Fraction) -> Any:
    """Exact z3 rational (a float is taken at its exact binary value)."""
    f = Fraction(x)
    return z3.RealVal(f"{f.numerator}/{f.denominator}")


_NUM_CONSTS: dict[str, Any] = {"_HALF": _q(envelope_module._HALF), "_ZERO": _q(envelope_module._ZERO),
                               "_SLACK": _q(envelope_module._SLACK)}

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
        tr = translate(source, {}, pos, consts, must_return=True)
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
    envelope_radicand, envelope_select (translated) and sqrt_ratio (modelled), arguments names."""
    tree = ast.parse(ctx.src.speed)
    fn = next(n for n in tree.body if isinstance(n, ast.FunctionDef))
    env: dict[str, Any] = dict(args)
    known = {**ctx.p}
    helpers = {"envelope_radicand": ctx.src.radicand, "envelope_select": ctx.src.select}

    def value(node: ast.expr) -> Any:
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


# ----------------------------------------------------------------------------------------------------------
# the claims
# ----------------------------------------------------------------------------------------------------------

def _assumptions(prm: EnvelopeParams = ENVELOPE) -> list[str]:
    return [
        "Frame period dt; piecewise-constant (zero-order-hold) acceleration; ego and leader move by the exact "
        "update with a stop of argus_kernel.dynamics.step_distance (v + u·τ ≥ 0: d = v·τ + u·τ²/2; else the "
        "car stops after v²/(−2u)).",
        "One frame of latency: the speed command c decided at frame t (from the state measured at t) acts "
        "during frame t+1 as u = clip((c − v_{t+1})/dt, −b_phys, a_max); during frame t the previously "
        "decided acceleration acts (any value in [−b_phys, a_max]; the envelope assumes a_max).",
        "Leader: any behaviour with braking ≤ B_lead, abstracted per (sub-)frame as displacement ≥ its "
        "maximum-braking displacement, speed ≥ 0, stopping point x_l + v_l²/(2B_lead) never decreasing.",
        "B_lead ≥ b_phys ≥ b_ego > 0 (Loos et al.: B bounds every car's braking), a_max ≥ 0, margin ≥ 0; "
        "proved for every dt > 0 and b_ego > 0 by the dimensional normalisation to dt = 1/20 s, b_ego = 8.",
        f"Defaults shipped (EnvelopeParams): dt = {prm.dt} s, b_ego = {prm.b_ego}, b_phys = {prm.b_phys}, "
        f"B_lead = {prm.B_lead} m/s², a_max = {prm.a_max} m/s², margin = {prm.margin} m.",
        "Real arithmetic: floating-point rounding of the runtime is not modelled (the square root is: any "
        "value is sound, envelope_select tests the result exactly).",
    ]


def _claim_envelope(keep_smt2: bool, progress: Progress) -> ClaimResult:
    t0 = time.perf_counter()
    queries: list[SmtQuery] = []
    if progress:
        progress("F-c.envelope: z3 lemmas E0–E9 on the translated envelope source")
    main = prove_envelope(keep_smt2=keep_smt2, queries=queries)
    witness, wmodel = _run(_witness_query(shipped_sources()), queries, keep_smt2)
    runtime = ENVELOPE.envelope(10.0, 20.0, 8.0)
    agrees = wmodel is not None and abs(wmodel["envelope"] - runtime) < 1e-9
    cross = plant_cross_check()
    cexs: list[dict[str, Any]] = []
    details = [f"{k}: {v}" for k, v in main["results"].items()]
    details.append(f"non-vacuity: {witness} ({'premise satisfiable' if witness == 'sat' else 'NOT satisfiable'})"
                   + (f"; the translated envelope there is {wmodel['envelope']:.9f} m/s, the runtime's "
                      f"envelope_speed(10, 20, 8) = {runtime:.9f} m/s" if wmodel else ""))
    details.append(f"model cross-check on {cross['samples']} random floats: plant sources vs "
                   f"dynamics.step_distance residual {cross['plant']:.1e}, actuator source vs "
                   f"envelope.actuator_acceleration residual {cross['actuator']:.1e}")
    variants_ok = True
    for var in VARIANTS:
        if progress:
            progress(f"F-c.envelope: wrong variant {var.name}")
        res = prove_envelope(var.sources(), queries=queries, keep_smt2=keep_smt2, stop_at_first_failure=True,
                             tightness=False, prefix=f"F-c.envelope[{var.name}]")
        fail = res["failure"]
        rejected = fail is not None and fail["answer"] == "sat"
        variants_ok = variants_ok and rejected
        details.append(f"wrong variant {var.name} ({var.description}): "
                       + (f"rejected by {fail['lemma']}" if rejected else f"NOT rejected ({fail})"))
        if fail is not None:
            cexs.append({"variant": var.name, "description": var.description, "lemma": fail["lemma"],
                         "counterexample": fail.get("model")})
    ok = main["proved"] and witness == "sat" and agrees and variants_ok and cross["ok"]
    status: Status = "PROVED" if ok else ("REFUTED" if main["failure"] and main["failure"]["answer"] == "sat"
                                          else "UNKNOWN")
    if main["failure"]:
        cexs.insert(0, {"variant": "shipped", **main["failure"]})
    return ClaimResult(
        id="F-c.envelope",
        statement="Φ_safe is forward-invariant under the envelope: from any state in Φ_safe (any pending "
                  "acceleration), every speed command in [0, envelope_speed] keeps the invariant J at the "
                  "next frame for every leader braking ≤ B_lead, the gap stays ≥ margin at every instant, "
                  "and every larger reachable command can lose J (the envelope is the largest).",
        status=status, expected="PROVED", seconds=time.perf_counter() - t0,
        bound="every state; dt > 0, b_ego > 0 (normalised), B_lead ≥ b_phys ≥ b_ego, a_max ≥ 0, margin ≥ 0 "
              "symbolic; one frame, hence every frame by induction",
        assumptions=_assumptions(),
        method="z3 nonlinear real arithmetic on proofs.translate of committed_safe / phi_safe / "
               "envelope_radicand / envelope_select and the composed envelope_speed; lemmas E0–E9 "
               "(docs/mitigator-verification.md); wrong variants through the same code path",
        counterexamples=cexs, details=details, queries=queries,
        artifacts=["argus_kernel/envelope.py", "proofs/fc_proofs.py", "proofs/translate.py"],
    )


def _raw_idm_facts(queries: list[SmtQuery], keep_smt2: bool) -> list[dict[str, Any]]:
    facts: list[dict[str, Any]] = []
    a = float(paper_idm(8.0, 4.06, 8.0 - 0.1, 10.0))
    side: list[Any] = []
    v, s, vl, v0 = z3.Reals("v gap v_lead v0")
    acc = _idm_z3(v, s, v - vl, v0, side)
    res, model = _solve("F-c.raw-idm fact: a_IDM < −30 m/s² near s = 4.06, v = 8", [
        *side, v == 8, v0 == 10, s >= 4, s <= _q("4.1"), vl >= 0, vl <= _q("0.2"), acc < -30],
        queries, keep_smt2, {"v": v, "gap": s, "v_lead": vl, "a_idm": acc})
    facts.append({"fact": "IDM demands braking far beyond physical limits", "float": {
        "v": 8.0, "gap": 4.06, "v_lead": 0.1, "v0": 10.0, "a_idm": a}, "z3": res, "z3_model": model})
    side = []
    acc = _idm_z3(v, s, v - vl, v0, side)
    dt = _q(ENVELOPE.dt)
    res, model = _solve("F-c.raw-idm fact: forward Euler v + dt·a_IDM < 0", [
        *side, v >= 0, v <= 10, s >= _q("0.5"), s <= 10, vl >= 0, vl <= 10, v0 == _q(V0_CEX),
        v + dt * acc < 0], queries, keep_smt2, {"v": v, "gap": s, "v_lead": vl, "a_idm": acc})
    ae = float(paper_idm(1.0, 1.0, 1.0, V0_CEX))
    facts.append({"fact": "forward Euler v + dt·a_IDM goes negative (SPEC §4 clamps it with max(0, ·))",
                  "float": {"v": 1.0, "gap": 1.0, "v_lead": 0.0, "v0": V0_CEX, "a_idm": ae,
                            "euler_speed": 1.0 + ENVELOPE.dt * ae}, "z3": res, "z3_model": model})
    return facts


def _claim_raw_idm(keep_smt2: bool, progress: Progress) -> tuple[ClaimResult, dict[str, Any]]:
    t0 = time.perf_counter()
    queries: list[SmtQuery] = []
    if progress:
        progress(f"F-c.raw-idm: IPOPT multistart worst-case leader, v0 = {V0_CEX:.1f} m/s, 3 s")
    worst = worst_case_search(V0_CEX, with_envelope=False)
    gaps = worst["gaps"]
    coll = next((k for k, g in enumerate(gaps) if g < 0), None)
    details = [f"{worst['starts']} IPOPT starts; worst float min gap {worst['min_gap']:.4f} m"]
    cexs: list[dict[str, Any]] = []
    exact_ok = False
    unavoid = None
    if coll is not None:
        if progress:
            progress("F-c.raw-idm: exact interval replay and z3 confirmation")
        ivs = replay_intervals(worst["v"], worst["gap"], worst["v_lead"], worst["u0"], worst["leader_acc"],
                               v0=V0_CEX)
        G = ivs[coll][1]
        exact_ok = G.hi < 0
        unavoid = _unavoidable(ivs[:coll + 1], worst["leader_acc"], ENVELOPE, queries, keep_smt2)
        verdict = "< 0: collision confirmed exactly" if exact_ok else "NOT < 0"
        details.append(f"interval replay: gap at frame {coll} ∈ [{float(G.lo):.9f}, {float(G.hi):.9f}] m "
                       f"(width {float(G.hi - G.lo):.2e}) — {verdict}")
        if unavoid:
            details.append(f"z3: from frame {unavoid['frame']} the leader stands and the collision is unavoidable "
                           f"for any ego braking ≤ {ENVELOPE.b_phys} m/s²")
        cexs.append({
            "initial_state": {"v": worst["v"], "gap": worst["gap"], "v_lead": worst["v_lead"],
                              "pending_acceleration": worst["u0"], "phi_safe": worst["phi_safe_initially"],
                              "phi_safe_threshold_gap": phi_gap(worst["v"], worst["v_lead"])},
            "idm": {**IDM_PAPER, "v0": V0_CEX}, "b_phys": ENVELOPE.b_phys, "a_max": ENVELOPE.a_max,
            "B_lead": ENVELOPE.B_lead, "dt": ENVELOPE.dt,
            "leader_acceleration": worst["leader_acc"], "collision_frame": coll,
            "gap_at_collision": gaps[coll], "min_gap": worst["min_gap"],
            "gaps": gaps[:coll + 1], "ego_speeds": worst["speeds"][:coll + 1],
            "interval_gap_at_collision": [float(G.lo), float(G.hi)], "z3_unavoidable": unavoid,
        })
    facts = _raw_idm_facts(queries, keep_smt2)
    cexs += facts
    for f in facts:
        details.append(f"{f['fact']}: float {f['float']}, z3 {f['z3']}")
    refuted = coll is not None and exact_ok and all(f["z3"] == "sat" for f in facts)
    status: Status = "REFUTED" if refuted else "UNKNOWN"
    res = ClaimResult(
        id="F-c.raw-idm",
        statement="The paper's raw IDM mitigator (a = 11, b = 20, s0 = 4, T = 0.25, δ = 4, v0 = 0.72 × speed "
                  "limit; SPEC §4 speed max(0, v + dt·a_IDM)) keeps Φ_safe / avoids rear-end collisions with "
                  "any leader braking ≤ B_lead, for an ego braking ≤ 8 m/s².",
        status=status, expected="REFUTED", seconds=time.perf_counter() - t0,
        bound=f"{HORIZON}-frame (3 s) horizon, speed limit 30 m/s (v0 = {V0_CEX:.1f}), initial states 0.1 m "
              "inside Φ_safe, leader acceleration per frame in [−B_lead, a_max]",
        assumptions=[*_assumptions()[:3], f"Ego: b_phys = {ENVELOPE.b_phys}, a_max = {ENVELOPE.a_max} m/s²; "
                     f"leader B_lead = {ENVELOPE.B_lead} m/s²; initial pending acceleration 0."],
        method="casadi/IPOPT multistart (soft-min of the gap, rollout from idm_acceleration and step_distance "
               "with the CASADI backend); float replay; outward-rounded rational interval replay of the same "
               "functions; z3 for the collision's unavoidability and the IDM facts",
        counterexamples=cexs, details=details, queries=queries,
        artifacts=["argus_kernel/idm.py", "argus_kernel/dynamics.py", "proofs/fc_proofs.py"],
    )
    return res, worst


def _claim_envelope_idm(envelope_claim: ClaimResult, raw_claim: ClaimResult, keep_smt2: bool,
                        progress: Progress) -> ClaimResult:
    t0 = time.perf_counter()
    queries: list[SmtQuery] = []
    # the clamp is a command in [0, envelope] for any IDM value
    c_idm, e = z3.Reals("c_idm envelope")
    clamp = z3.If(z3.If(c_idm >= 0, c_idm, 0) <= e, z3.If(c_idm >= 0, c_idm, 0), e)
    res, _m = _solve("F-c.envelope-idm: 0 ≤ min(max(0, c_IDM), envelope) ≤ envelope", [
        e >= 0, z3.Not(z3.And(clamp >= 0, clamp <= e))], queries, keep_smt2)
    runs = []
    for v0, speeds in ((V0_CEX, (1.0, 0.75, 0.5)), (0.72 * 8.33, (1.0, 0.5))):
        if progress:
            progress(f"F-c.envelope-idm: IPOPT multistart with the envelope, v0 = {v0:.1f} m/s")
        w = worst_case_search(v0, with_envelope=True, speeds=speeds, inside=1e-3, u0=ENVELOPE.a_max)
        runs.append({"v0": v0, "starts": w["starts"], "min_gap": w["min_gap"],
                     "min_gap_after_start": w["min_gap_after_start"], "initial_state": {
            "v": w["v"], "gap": w["gap"], "v_lead": w["v_lead"], "pending_acceleration": w["u0"]}})
    min_gap = min(r["min_gap"] for r in runs)
    consistent = min_gap >= ENVELOPE.margin - 1e-9
    variant_rejected = raw_claim.status == "REFUTED"  # the wrong variant "no clamp" is the raw IDM
    ok = envelope_claim.status == "PROVED" and res == "unsat" and consistent and variant_rejected
    status: Status = "PROVED" if ok else ("REFUTED" if not consistent else "UNKNOWN")
    return ClaimResult(
        id="F-c.envelope-idm",
        statement="The mitigator with the envelope clamp, min(IDM speed, envelope_speed), keeps Φ_safe's "
                  "invariant and the gap ≥ margin for every leader braking ≤ B_lead, from any state in Φ_safe.",
        status=status, expected="PROVED", seconds=time.perf_counter() - t0,
        bound="as F-c.envelope (every frame, every state, the stated bounds); NLP evidence over 3 s",
        assumptions=_assumptions(),
        method="PROVED as a corollary of F-c.envelope (min(max(0, c_IDM), envelope) ∈ [0, envelope], z3 "
               f"{res}); EVIDENCED numerically by the same IPOPT worst-case search (pending acceleration a_max, "
               "initial states 1 mm inside Φ_safe)",
        details=[f"NLP v0 = {r['v0']:.2f}: {r['starts']} starts, min gap {r['min_gap']:.6f} m (frames 1…"
                 f"{HORIZON}: {r['min_gap_after_start']:.6f} m; margin {ENVELOPE.margin} m), worst start "
                 f"{r['initial_state']}" for r in runs]
                + ["non-vacuity: the premise (a state in Φ_safe) is satisfiable (the NLP starts); the wrong "
                   "variant without the clamp (the raw IDM) is " + ("rejected by the F-c.raw-idm counterexample"
                                                                    if variant_rejected else "NOT rejected")],
        counterexamples=[] if consistent else runs, queries=queries,
        artifacts=["argus_kernel/envelope.py", "proofs/fc_proofs.py"],
    )


PRESETS: dict[str, Callable[[], KernelConfig]] = {
    "KernelConfig()": KernelConfig, "KernelConfig.paper()": KernelConfig.paper,
    "KernelConfig.argus_release()": KernelConfig.argus_release,
}
"""The shipped configurations whose constants the F-c and G0 proofs read (docs/proofs.md "presets")."""


def _no_stall_presets(keep_smt2: bool, queries: list[SmtQuery], details: list[str]) -> tuple[bool, list[str]]:
    """F-c.no-stall for the IDM parameters of every shipped preset and leader kind (`idm_params`), each with
    its restart gap s0/√(1 − ε/(a·dt)) rounded up; a preset outside the proof's domain (ε ≥ a·dt, an
    envelope outside its bounds) fails the claim, so `verify` fails."""
    ok, covered, done = True, [], set()
    for label, make in PRESETS.items():
        cfg = make()
        try:
            prm = envelope_params(cfg)
        except ValueError as exc:
            ok = False
            details.append(f"preset {label}: the envelope's bounds leave the proof's domain: {exc}")
            continue
        for kind in IDM_GAP_KINDS:
            idm = idm_params(cfg, kind)
            key = (tuple(sorted(idm.items())), prm, cfg.epsilon)
            if key in done:
                continue
            done.add(key)
            if cfg.epsilon != EPS:
                ok = False
                details.append(f"preset {label}: ε = {cfg.epsilon} differs from the ε = {EPS} the claim states")
                continue
            try:
                gap = math.ceil(restart_gap(s0=idm["s0"], a=idm["a"], dt=prm.dt, eps=EPS) * 100.0) / 100.0
            except ValueError as exc:
                ok = False
                details.append(f"preset {label}, {kind}: outside the no-stall domain ({exc})")
                continue
            r = prove_no_stall(gap, keep_smt2=keep_smt2, queries=queries, idm=idm, prm=prm, pin_margin=True,
                               prefix=f"F-c.no-stall[{label} {kind}]")
            ok = ok and r["proved"]
            covered.append(f"{label} {kind} (s0 = {idm['s0']:g}, T = {idm['T']:g}, a = {idm['a']:g}, "
                           f"b = {idm['b']:g}): restart gap {gap} m, {'PROVED' if r['proved'] else 'NOT PROVED'}")
            details.append(f"preset {label}, {kind}: gap ≥ {gap} m restarts: "
                           + ("proved" if r["proved"] else f"NOT proved ({r['failure']})"))
    return ok, covered


def _claim_no_stall(keep_smt2: bool, progress: Progress) -> ClaimResult:
    t0 = time.perf_counter()
    if progress:
        progress("F-c.no-stall: z3 over idm_acceleration on z3 terms")
    queries: list[SmtQuery] = []
    main = prove_no_stall(keep_smt2=keep_smt2, queries=queries)
    details = [f"{k}: {v}" for k, v in main["results"].items()]
    presets_ok, covered = _no_stall_presets(keep_smt2, queries, details)
    cexs: list[dict[str, Any]] = []
    variants_ok = True
    for name, s_go, vmax, desc in (
        ("gap_below_derived_bound", 4.42, V_LEAD_MAX, "restart gap 4.42 m < s0/√(1 − ε/(a·dt)) = 4.4222 m"),
        ("gap_below_s0", 3.9, V_LEAD_MAX, "restart gap 3.9 m < s0 (the IDM reverses at standstill)"),
        ("unbounded_leader_speed", S_GO, None, "no bound on the leader's speed (s* < 0 for a receding leader)"),
    ):
        r = prove_no_stall(s_go, queries=queries, v_lead_max=vmax, prefix=f"F-c.no-stall[{name}]",
                           keep_smt2=keep_smt2)
        fail = r["failure"]
        rejected = fail is not None and fail["answer"] == "sat"
        variants_ok = variants_ok and rejected
        details.append(f"wrong variant {name} ({desc}): " + ("rejected" if rejected else f"NOT rejected ({fail})"))
        if fail is not None:
            cexs.append({"variant": name, "description": desc, "lemma": fail["lemma"],
                         "counterexample": fail.get("model")})
    ok = main["proved"] and variants_ok and presets_ok
    status: Status = "PROVED" if ok else "UNKNOWN"
    return ClaimResult(
        id="F-c.no-stall",
        statement=f"If at frame t the ego's speed is ≤ ε = {EPS} m/s and every leader is at a net gap ≥ "
                  f"{S_GO} m (s0/√(1 − ε/(a·dt)) rounded up) moving at 0 … {V_LEAD_MAX:.0f} m/s, or the road is "
                  "free, the mitigator's command min(IDM, envelope) exceeds ε at frame t and the ego's speed "
                  "exceeds ε at frame t + 2 (k = 2 frames: one of latency, one of acceleration).",
        status=status, expected="PROVED", seconds=time.perf_counter() - t0,
        bound=f"v ∈ [0, ε], IDM v0 ≥ {V0_MIN} m/s, leader speed ∈ [0, {V_LEAD_MAX:.0f}] m/s, gap ≥ {S_GO} m, "
              "margin ∈ [0, 2] m, the envelope's other bounds at their defaults, a_max·dt > ε",
        assumptions=[f"IDM paper parameters {IDM_PAPER}, dt = {ENVELOPE.dt} s, ε = {EPS} m/s; and, each with its "
                     f"own derived restart gap, every (preset, leader kind) parameter set: {'; '.join(covered)}.",
                     "SPEC §4 speed per leader max(0, v + dt·a_IDM), minimum over leaders, then the envelope.",
                     *_assumptions()[1:2]],
        method="z3 over argus_kernel.idm.idm_acceleration / idm_free_acceleration executed on z3 terms "
               "(sqrt(a·b) as r ≥ 0, r² = a·b), the composed envelope_speed (exact root) and the actuator",
        counterexamples=cexs, details=details, queries=queries,
        artifacts=["argus_kernel/idm.py", "argus_kernel/envelope.py", "proofs/fc_proofs.py"],
    )


def static_leader_runs() -> list[dict[str, Any]]:
    """A static leader 50 m ahead, from standstill: the paper's update (SPEC §4 IDM acceleration through
    `step_distance`, no actuator limit) and the kernel model (latency, actuator, envelope)."""
    out = []
    for v0, model in ((10.0, "paper"), (0.72 * 8.33, "paper"), (10.0, "kernel")):
        v, gap, u = 0.0, 50.0, 0.0
        stop_frame = None
        for k in range(1200):
            a = float(paper_idm(v, gap, v, v0))
            if model == "paper":
                v1, d = step_distance(v, a, ENVELOPE.dt, MATH)
            else:
                c = min(max(0.0, v + ENVELOPE.dt * a), ENVELOPE.envelope(v, gap, 0.0))
                v1, d = step_distance(v, u, ENVELOPE.dt, MATH)
                u = ENVELOPE.actuator(v1, c)
            gap, moving = gap - d, v > 0.0
            v = v1
            if moving and v == 0.0 and stop_frame is None:
                stop_frame = k + 1
        out.append({"model": model, "v0": v0, "initial_gap": 50.0, "final_gap": gap, "final_speed": v,
                    "stop_frame": stop_frame, "frames": 1200})
    return out


def _claim_static_stall(keep_smt2: bool, progress: Progress) -> ClaimResult:
    t0 = time.perf_counter()
    if progress:
        progress("F-c.static-leader-stall: simulation and z3 (standstill below s0 is absorbing)")
    queries: list[SmtQuery] = []
    runs = static_leader_runs()
    side: list[Any] = []
    s, v0 = z3.Reals("gap v0")
    acc = _idm_z3(z3.RealVal(0), s, z3.RealVal(0), v0, side)
    res, _m = _solve("F-c.static-leader-stall: v = 0, 0 < s ≤ s0 ⇒ max(0, dt·a_IDM) = 0", [
        *side, v0 > 0, s > 0, s <= _q(IDM_PAPER["s0"]), z3.Not(acc <= 0)], queries, keep_smt2)
    stalled = all(r["final_speed"] == 0.0 and r["final_gap"] < IDM_PAPER["s0"] for r in runs)
    status: Status = "REFUTED" if stalled and res == "unsat" else "UNKNOWN"
    return ClaimResult(
        id="F-c.static-leader-stall",
        statement="Behind a static leader the IDM mitigator does not stall (its speed exceeds ε again within "
                  "a bounded number of frames).",
        status=status, expected="REFUTED", seconds=time.perf_counter() - t0,
        bound="static leader 50 m ahead, 1200 frames (60 s); z3 for every gap in (0, s0] and every v0 > 0",
        assumptions=[f"IDM paper parameters {IDM_PAPER}, dt = {ENVELOPE.dt} s; static leader (v_l = 0)."],
        method="float simulation through idm_acceleration / step_distance; z3: at standstill with 0 < s ≤ s0 "
               "the IDM acceleration is ≤ 0, so the command max(0, dt·a_IDM) is 0 for ever (absorbing)",
        counterexamples=runs,
        details=[f"{r['model']} update, v0 = {r['v0']:.2f}: stops at frame {r['stop_frame']} with gap "
                 f"{r['final_gap']:.4f} m < s0 = 4 m and stays (speed {r['final_speed']})" for r in runs]
                + [f"z3 absorbing standstill: {res}",
                   "By the paper's definition (speed < ε for N frames outside a stop region) this is a stall; "
                   "moving on is left to rerouting (SPEC §4: the blockage becomes a leader)."],
        queries=queries, artifacts=["argus_kernel/idm.py", "proofs/fc_proofs.py"],
    )


def run_fc_claims(*, keep_smt2: bool = False, progress: Progress = None) -> list[ClaimResult]:
    """All F-c claims (SPEC §5) with their expected outcomes; `progress(str)` reports each stage."""
    envelope_claim = _claim_envelope(keep_smt2, progress)
    raw, _worst = _claim_raw_idm(keep_smt2, progress)
    out = [envelope_claim, raw, _claim_envelope_idm(envelope_claim, raw, keep_smt2, progress),
           _claim_no_stall(keep_smt2, progress), _claim_static_stall(keep_smt2, progress)]
    if progress:
        progress("F-c: done")
    return out

