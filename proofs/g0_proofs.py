"""G0, composed safety of `ArgusKernel.step` (docs/specification.md §2 G0, §5; docs/proofs.md "G0").

The claim: for every ADS command sequence, every leader whose braking stays within ``B_lead`` and an
initial state in Φ_safe, after every step the state is in the envelope's invariant J (`argus_kernel.envelope`,
Φ_safe with the committed acceleration of the frame of latency) for every leader the kernel tracks; J
implies gap ≥ margin at every instant of every frame (F-c E4, E6, E7), so no rear-end.

How, about the code that runs (nothing here restates a kernel formula):

* The composed step is `proofs.translate.translate` applied to the *source* of `ArgusKernel._dispatch`;
  its call ``self.gate.step(flags)`` is executed by the translation of the *source* of `TakeoverGate.step`
  on a symbolic gate state (every slot free: no reachability invariant is needed), ``plan()`` is a free
  boolean (the mitigator may or may not produce a usable plan). The switching condition (the ``imminent``
  flag the kernel sets) is the translation of `dispatch.switching_condition` applied to the ADS's command
  and the leader's envelope; the envelope is `envelope_speed` composed from its source as in F-c
  (``admissible`` is what F-c E1 proves of it); the model of plant and leader is F-c's (exact
  zero-order-hold update with a stop, one frame of latency, actuator clip, any leader braking ≤ B_lead).
* Kernel glue the proof takes as premises, each checked elsewhere: the kernel sets ``imminent`` when the
  switching condition holds for some leader of the ADS's path on a frame without input errors, except on a
  frame where the mitigator is in control and another flag is set (the search is skipped then; the
  translated gate shows it does not matter) (`ArgusKernel.step`, the loop in `ArgusKernel._composed`;
  `tests/test_g0.py`); the mitigator's plan commands a speed in [0, envelope] for
  every leader of its path (F-c.envelope-idm); the trajectory that goes out for source FROM_ADS / FROM_PLAN /
  FROM_STOP commands the ADS's speed / the plan's / `dispatch.STOP_COMMAND` (`tests/test_g0.py`).
  On a frame with input errors nothing measured is trusted: no premise links the flags or the plan to the
  true state then.
* Queries (normalised to dt = 1/20 s, b_ego = 8 m/s² after the dimension check of F-c, which makes them
  cover every dt, b_ego > 0; B_lead ≥ b_phys ≥ b_ego, a_max ≥ 0, margin ≥ 0 symbolic; the gate's N, R, l
  symbolic, M that of each shipped preset):
  ``G0 step``: J(s, u) ∧ one kernel step ⇒ J(s′, u′) (the induction step); ``G0 base``: Φ_safe ⇒ J for every
  pending u; ``G0 reach``: each source (ADS, plan, stop) is possible under the premises (non-vacuity).
* ``G0.state-only`` (REFUTED, expected): the literal reading "the measured state stays in Φ_safe" is false
  under one frame of latency: z3 gives a step from J with a command inside the envelope whose next state
  is outside Φ_safe (yet in J). G0 therefore holds for J, the latency-aware form of Φ_safe.
* Wrong variants (`VARIANTS`): each must make ``G0 step`` satisfiable (a counterexample is kept).
* Presets (`preset_domain`): the constants of `KernelConfig()` and every preset are read and checked
  against the proofs' domain (gate M ≤ `gate_proofs.M_MAX`, the envelope's DOMAIN, the switching on);
  `verify` fails when a preset that claims composed safety leaves it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import z3
from argus_kernel.proofs import fc_proofs as fc
from argus_kernel.proofs import gate_proofs as gp
from argus_kernel.proofs.claims import ClaimResult, SmtQuery, smt2_of
from argus_kernel.proofs.translate import TranslationError, merge_state, method_source, translate
from argus_kernel.proofs.units import LEN, VEL, dimension_check, numeral

from argus_kernel import dispatch as dispatch_module
from argus_kernel.config import KernelConfig
from argus_kernel.dispatch import switching_condition
from argus_kernel.gate import TakeoverGate
from argus_kernel.kernel import ArgusKernel

__all__ = ["PRESETS", "VARIANTS", "G0Code", "G0Variant", "preset_domain", "prove_g0", "run_g0_claims", "shipped",
           "state_only_counterexample"]

Progress = Callable[[str], None] | None

PRESETS = fc.PRESETS
"""The shipped configurations whose constants the proofs read (shared with F-c)."""

_TIMEOUT_MS = 60_000


@dataclass(frozen=True)
class G0Code:
    """The sources one G0 proof is about: the shipped ones or a wrong variant's."""

    name: str
    dispatch: str  # ArgusKernel._dispatch
    switch: str  # dispatch.switching_condition
    gate: gp.GateCode  # TakeoverGate.step / _reset
    control: str  # TakeoverGate.control (the property's getter)


def shipped() -> G0Code:
    """The shipped sources G0 is about: `ArgusKernel._dispatch`, `dispatch.switching_condition`, the gate's
    (`gate_proofs.shipped_code`) and the getter of `TakeoverGate.control`."""
    prop = TakeoverGate.__dict__["control"]
    assert isinstance(prop, property) and prop.fget is not None
    getter = prop.fget
    return G0Code("shipped", method_source(ArgusKernel._dispatch), method_source(switching_condition),
                  gp.shipped_code(), method_source(getter))


@dataclass(frozen=True)
class G0Variant:
    """A deliberately wrong kernel: string edits of the dispatch or switching source, or a gate mutant."""

    name: str
    description: str
    dispatch_edits: tuple[tuple[str, str], ...] = ()
    switch_edits: tuple[tuple[str, str], ...] = ()
    gate_mutant: str | None = None

    def code(self) -> G0Code:
        """The variant's `G0Code`: the shipped sources with its edits (ValueError unless each `old` occurs exactly
        once) and, with `gate_mutant`, the gate of that `gate_proofs.MUTANTS` entry."""
        base = shipped()
        d, s = base.dispatch, base.switch
        for old, new in self.dispatch_edits:
            if d.count(old) != 1:
                raise ValueError(f"variant {self.name}: {old!r} occurs {d.count(old)} times in _dispatch")
            d = d.replace(old, new)
        for old, new in self.switch_edits:
            if s.count(old) != 1:
                raise ValueError(f"variant {self.name}: {old!r} occurs {s.count(old)} times")
            s = s.replace(old, new)
        gate = base.gate
        if self.gate_mutant is not None:
            gate = next(m for m in gp.MUTANTS if m.name == self.gate_mutant).code()
        return replace(base, name=self.name, dispatch=d, switch=s, gate=gate)


VARIANTS: tuple[G0Variant, ...] = (
    G0Variant("ads_on_imminent", "the ADS is dispatched on an imminent frame (the gate's step 3a left out)",
              gate_mutant="imminent_ignored"),
    G0Variant("hand_back_unchecked", "control returns after R clean frames without asking whether the ADS's "
              "command keeps the safe set (imminent not counted in Br)", gate_mutant="recovery_ignores_imminent"),
    G0Variant("stale_gate_output", "the dispatch uses the gate's output of the previous frame",
              dispatch_edits=(("    control = self.gate.step(flags)\n",
                               "    control = self.gate.control\n    self.gate.step(flags)\n"),)),
    G0Variant("ads_on_input_errors", "the ADS drives on a frame with input errors",
              dispatch_edits=(("    if input_errors:\n        return FROM_STOP\n", ""),)),
    G0Variant("switch_ignores_envelope", "the switching condition compares with twice the envelope",
              switch_edits=(("return command > envelope", "return command > envelope + envelope"),)),
)


# ----------------------------------------------------------------------------------------------------------
# the composed step
# ----------------------------------------------------------------------------------------------------------

@dataclass
class _Composed:
    ctx: Any  # fc._Ctx: the variables and their dimensions
    premise: list[Any]  # what the kernel glue guarantees (module docstring), and the translation's obligations
    source: Any  # z3 Int: FROM_ADS / FROM_PLAN / FROM_STOP
    command: Any  # the dispatched speed command
    envelope: Any  # one tracked leader's envelope
    show: dict[str, Any]  # variables to report in a counterexample


def _consts() -> dict[str, Any]:
    d = dispatch_module
    return {"FROM_ADS": z3.IntVal(d.FROM_ADS), "FROM_PLAN": z3.IntVal(d.FROM_PLAN),
            "FROM_STOP": z3.IntVal(d.FROM_STOP),
            "Control": {"ADS": gp._CONSTS["_ADS"], "MITIGATOR": gp._CONSTS["_MITIGATOR"]}}


def _compose(code: G0Code, M: int, tag: str) -> _Composed:
    """The dispatch of one kernel step on symbolic inputs, gate state and envelope (module docstring)."""
    ctx = fc._Ctx(fc.shipped_sources(), tag, normalized=True)
    env_v = ctx.var("envelope", VEL)
    ads_cmd, plan_cmd = ctx.var("ads_command", VEL), ctx.var("plan_command", VEL)
    errors, plan_ok = z3.Bool(f"{tag}.input_errors"), z3.Bool(f"{tag}.plan_usable")
    c, s, st, im = (z3.Bool(f"{tag}.{n}") for n in ("collision", "signal", "stall", "imminent"))
    N, R, l = gp._params(f"_{tag}")
    pre = gp._sym_state(M, N, R, l, tag)
    for val in pre.values():  # the gate's counters are dimensionless
        for x in (val if isinstance(val, list) else [val]):
            if z3.is_expr(x) and z3.is_int(x):
                ctx.dims[str(x)] = (0, 0)
    obligations: list[Any] = []

    def gate_step(args: list[Any], alive: Any, ex: Any) -> Any:
        tr = translate(code.gate.step_src, ex.state["gate"], {"flags": args[0]}, gp._CONSTS, must_return=True)
        obligations.extend(o.formula for o in tr.obligations)
        ex.state["gate"] = merge_state(alive, tr.state, ex.state["gate"])
        return tr.returned

    def gate_control(args: list[Any], alive: Any, ex: Any) -> Any:
        return translate(code.control, ex.state["gate"], {}, gp._CONSTS, must_return=True).returned

    calls = {"self.gate.step": gate_step, "self.gate.control": gate_control,
             "plan": lambda args, alive, ex: plan_ok}
    flags = {"collision": c, "signal": s, "stall": st, "imminent": im}
    tr = translate(code.dispatch, {"gate": pre}, {"flags": flags, "input_errors": errors, "plan": plan_ok},
                   _consts(), must_return=True, calls=calls)
    obligations.extend(o.formula for o in tr.obligations)
    source = tr.returned
    switch = translate(code.switch, {}, {"command": ads_cmd, "envelope": env_v}, {}, must_return=True).returned
    # the kernel sets imminent when the switching condition holds for a leader, on every frame without input
    # errors except one on which the mitigator is in control and another flag is set (the gate keeps the
    # mitigator then whatever imminent says, so the kernel skips the leader search)
    imminent_premise = z3.Implies(z3.And(z3.Not(errors), z3.Not(z3.And(pre["_mit"], z3.Or(c, s, st)))),
                                  z3.Implies(switch, im))
    d = dispatch_module
    stop = fc._q(d.STOP_COMMAND)
    command = z3.If(source == d.FROM_ADS, ads_cmd, z3.If(source == d.FROM_PLAN, plan_cmd, stop))
    premise = [
        gp.constructed(code.gate, M, N, R, l),  # a gate TakeoverGate(M, N, R, l) builds (its source)
        env_v >= 0,  # envelope_speed never returns below 0 (its last branch is 0)
        ads_cmd >= 0,  # validated: ADS speeds are finite and ≥ 0 (else an input error)
        imminent_premise,  # the kernel's imminent flag (ArgusKernel.step, _composed)
        z3.Implies(z3.Not(errors), z3.And(plan_cmd >= 0, plan_cmd <= env_v)),  # F-c.envelope-idm
        *obligations,
    ]
    show = {"envelope": env_v, "ads_command": ads_cmd, "plan_command": plan_cmd, "command": command,
            "source": source, "imminent": im, "input_errors": errors, "plan_usable": plan_ok,
            "mitigating_before": pre["_mit"], "clean_run_before": pre["_clean"], "R": R}
    return _Composed(ctx, premise, source, command, env_v, show)


def _decide(name: str, formulas: list[Any], normal: list[Any], dims: dict[str, Any], show: dict[str, Any],
            queries: list[SmtQuery], keep_smt2: bool) -> tuple[str, dict[str, float] | None]:
    bad = dimension_check(formulas, dims)
    if bad is not None:
        queries.append(SmtQuery(name, f"dimension: {bad}", 0.0))
        return f"dimension: {bad}", None
    s = z3.Solver()
    s.set("timeout", _TIMEOUT_MS)
    s.add(*formulas, *normal)
    t0 = time.perf_counter()
    res = s.check()
    queries.append(SmtQuery(name, str(res), time.perf_counter() - t0, smt2_of(s) if keep_smt2 else ""))
    if res != z3.sat:
        return str(res), None
    m = s.model()
    model: dict[str, float] = {}
    for k, x in show.items():
        val = m.eval(x, model_completion=True)
        model[k] = float(z3.is_true(val)) if z3.is_bool(val) else numeral(val)
    return "sat", model


def _e5() -> Any:
    """F-c's E5 (J ∧ 0 ≤ command ≤ envelope ⇒ J′) on the shipped sources: the step lemma G0 chains with."""
    return next(q for q in fc._envelope_queries(fc.shipped_sources()) if q.name.startswith("E5"))


def prove_g0(code: G0Code | None = None, *, M: int = 5, keep_smt2: bool = False,
             queries: list[SmtQuery] | None = None, reach: bool = True, step: bool = True) -> dict[str, Any]:
    """The G0 queries on ``code`` (default: shipped) for gate size M: {"proved", "results", "failure"}.

    The induction step is the chain of two lemmas with one interface, the dispatched command:
    ``dispatch`` (the composed kernel step sends a command in [0, envelope] for every tracked leader) and
    ``step`` (F-c E5 on the shipped envelope sources: J ∧ a command in [0, envelope] ⇒ J′)."""
    code = code or shipped()
    queries = queries if queries is not None else []
    results: dict[str, str] = {}
    failure: dict[str, Any] | None = None
    prefix = f"G0 M={M}"
    k = _compose(code, M, f"G0{code.name}M{M}")
    ctx = k.ctx
    res, model = _decide(f"{prefix} dispatch: the composed step sends a command in [0, envelope]",
                         [*k.premise, z3.Not(z3.And(k.command >= 0, k.command <= k.envelope))], [], ctx.dims,
                         k.show, queries, keep_smt2)
    results["dispatch"] = res
    if res != "unsat":
        failure = {"lemma": "dispatch", "answer": res, "model": model}
    if step:
        q = _e5()
        res, model = fc._run(q, queries, keep_smt2, prefix=prefix)
        results["step"] = res
        if res != "unsat" and failure is None:
            failure = {"lemma": "step", "answer": res, "model": model}
        # base: s0 ∈ Φ_safe ⇒ J(s0, u) for every pending u (F-c E8, again through the same translation)
        b = fc._Ctx(fc.shipped_sources(), f"G0base{code.name}", normalized=True)
        v, g, vl, u0, rng = fc._state(b)
        res, model = _decide(f"{prefix} base: Φ_safe ⇒ J for every pending acceleration",
                             [b.domain, *rng, b.phi(v, g, vl), z3.Not(b.J(v, g, vl, u0)), *b.side], b.normal,
                             b.dims, {"v": v, "gap": g, "v_lead": vl, "u0": u0}, queries, keep_smt2)
        results["base"] = res
        if res != "unsat" and failure is None:
            failure = {"lemma": "base", "answer": res, "model": model}
    if reach:
        d = dispatch_module
        for src_name, src_val in (("ads", d.FROM_ADS), ("mitigator", d.FROM_PLAN), ("stop", d.FROM_STOP)):
            res, _m = _decide(f"{prefix} reach: source {src_name} is possible",
                              [*k.premise, k.source == src_val], [], ctx.dims, {}, queries, keep_smt2)
            results[f"reach {src_name}"] = res
            if res != "sat" and failure is None:
                failure = {"lemma": f"reach {src_name}", "answer": res, "model": None}
    return {"proved": failure is None, "results": results, "failure": failure}


def state_only_counterexample(*, keep_smt2: bool = False,
                              queries: list[SmtQuery] | None = None) -> tuple[str, dict[str, float] | None]:
    """``G0.state-only``: a step from J with a command in [0, envelope] (what the kernel sends, G0 dispatch)
    whose next measured state is outside Φ_safe (sat expected)."""
    queries = queries if queries is not None else []
    c = fc._Ctx(fc.shipped_sources(), "G0so", normalized=True)
    v, g, vl, u0, rng = fc._state(c)
    env_v, cmd = c.var("envelope", VEL), c.var("command", VEL)
    v1, d1 = c.step(v, u0, c.p["dt"], "ego")
    u1 = c.actuator(cmd, v1, "u1")
    g1, vl1 = c.var("gap1", LEN), c.var("v_lead1", VEL)
    prem = [c.domain, *rng, c.J(v, g, vl, u0), c.admissible(env_v, c.radicand(v, g, vl)), cmd >= 0, cmd <= env_v,
            vl1 >= 0, g1 >= c.p["margin"], c.base(g1, vl1) >= c.base(g, vl) - 8 * c.p["b_ego"] * c.p["B_lead"] * d1,
            *c.side,
            # a non-degenerate situation: moving, with room, a margin and some acceleration bound
            v >= c.p["b_ego"] * c.p["dt"], g >= c.p["margin"] + c.p["b_ego"] * c.p["dt"] * c.p["dt"],
            c.p["margin"] > 0, c.p["a_max"] > 0]
    cfg = KernelConfig()
    pin: list[Any] = []
    if cfg.dt == 0.05 and cfg.envelope_b_ego == 8.0:  # the normalised units are the shipped ones: show the
        # counterexample at the shipped constants (b_phys = b_ego, the weakest brake the proof allows)
        pin = [c.p["B_lead"] == fc._q(repr(cfg.envelope_B_lead)), c.p["b_phys"] == c.p["b_ego"],
               c.p["a_max"] == fc._q(repr(cfg.envelope_a_max)), c.p["margin"] == fc._q(repr(cfg.envelope_margin))]
    show = {"v": v, "gap": g, "v_lead": vl, "u0": u0, "envelope": env_v, "command": cmd, "v1": v1, "gap1": g1,
            "v_lead1": vl1, "u1": u1, **c.p}
    return _decide("G0.state-only: J(s, u) ∧ command in [0, envelope] ∧ ¬Φ_safe(s′)",
                   [*prem, z3.Not(c.phi(v1, g1, vl1))], [*c.normal, *pin], c.dims, show, queries, keep_smt2)


# ----------------------------------------------------------------------------------------------------------
# presets
# ----------------------------------------------------------------------------------------------------------

def preset_domain(cfg: KernelConfig) -> list[str]:
    """Why the proofs do not cover ``cfg`` (empty: covered): the gate size, the envelope's DOMAIN (evaluated
    through its translated source with the preset's constants; b_phys is the plant's, any value in
    [b_ego, B_lead]), the switching."""
    why: list[str] = []
    if cfg.M > gp.M_MAX:
        why.append(f"M = {cfg.M} > {gp.M_MAX}, the largest window the gate proofs cover")
    vals = {"dt": cfg.dt, "b_ego": cfg.envelope_b_ego, "B_lead": cfg.envelope_B_lead,
            "a_max": cfg.envelope_a_max, "margin": cfg.envelope_margin}
    b_phys = z3.Real("b_phys")
    kw = {k: fc._q(repr(x)) for k, x in vals.items()} | {"b_phys": b_phys}
    dom = translate(fc.DOMAIN, {}, {}, kw, must_return=True).returned
    s = z3.Solver()
    s.add(dom)
    if s.check() != z3.sat:
        why.append("the envelope's domain (B_lead ≥ b_phys ≥ b_ego > 0, a_max ≥ 0, margin ≥ 0, dt > 0) has no "
                   f"b_phys for {vals}")
    if not cfg.envelope_enabled:
        why.append("envelope_enabled is False: the mitigator's speed is not clamped by the envelope")
    if not cfg.composed_safety:
        why.append("composed_safety is False: no switching condition (the paper's kernel)")
    return why


# ----------------------------------------------------------------------------------------------------------
# the claims
# ----------------------------------------------------------------------------------------------------------

G0_STATEMENT = ("Composed safety: for every ADS command sequence, every leader braking at most B_lead and "
                "s0 ∈ Φ_safe, after every ArgusKernel.step the state is in J (Φ_safe with the committed "
                "acceleration) for every leader the kernel tracks, hence gap ≥ margin at every instant: no "
                "rear-end.")

G0_NOT_COVERED = [
    "Not covered: lateral and crossing actors (G0 is longitudinal, along the dispatched path; the monitor's "
    "collision flags, the rerouting and the collider response handle the rest, F-b; a crossing car at the "
    "ego's side or whose band the ego can no longer stop before is no leader of the mitigator's path, "
    "docs/mitigator.md 'Collider response').",
    "Not covered: a leader that becomes tracked already outside J (a cut-in, a path change, a late "
    "detection): the kernel records Φ_safe at every takeover and hand-back (record['phi_safe']) so the "
    "premise can be checked in the field, but cannot restore it.",
    "Not covered: perception error beyond the stated bounds: the gap and the speeds are the measured ones; "
    "the assumption monitors detect leader braking, ego tracking and frame-period violations larger than "
    "KernelConfig.assumption_accel_tolerance / assumption_position_tolerance, not smaller ones, and not a "
    "wrong gap.",
    "Not covered: leaders the kernel does not see, and frames with input errors beyond the stop they "
    "dispatch (command 0 keeps J whatever the state, but the state is then not measured).",
    "Not covered: floating-point rounding (the proof is over the reals; the envelope's own admissibility "
    "test is exact, see F-c.envelope).",
]


def _assumptions(cfg: KernelConfig) -> list[str]:
    return [
        "Kernel configuration with composed_safety and envelope_enabled (KernelConfig(): "
        f"dt = {cfg.dt:g} s, b_ego = {cfg.envelope_b_ego:g}, B_lead = {cfg.envelope_B_lead:g}, "
        f"a_max = {cfg.envelope_a_max:g} m/s², margin = {cfg.envelope_margin:g} m, M = {cfg.M}); the proof is "
        "symbolic in dt, b_ego > 0, B_lead ≥ b_phys ≥ b_ego, a_max ≥ 0, margin ≥ 0 and the gate's N, R, l.",
        "Plant: a speed command c acts one frame later as u = clip((c − v)/dt, −b_phys, a_max) (actuator model "
        "of F-c), exact zero-order-hold update with a stop; checked at run time by the ego_tracking and "
        "frame_period assumption monitors.",
        "Leaders: any behaviour braking at most B_lead (checked at run time by the leader_braking monitor).",
        "The ADS's command is the largest speed of its trajectory (dispatch.ads_command); the mitigator's "
        "plan commands at most the envelope of every leader of its path (F-c.envelope-idm; the collider "
        "response of issue 15 replaces that command by 0 or by a hold or proceed capped by the least envelope, "
        "tests/test_collider_response.py).",
        *G0_NOT_COVERED,
    ]


def run_g0_claims(*, keep_smt2: bool = False, progress: Progress = None) -> list[ClaimResult]:
    """G0 (PROVED expected), G0.state-only (REFUTED expected) and the preset check (part of G0)."""
    say = progress or (lambda _m: None)
    t0 = time.perf_counter()
    cfg = KernelConfig()
    queries: list[SmtQuery] = []
    details: list[str] = []
    ok = True
    sizes: dict[int, list[str]] = {}
    for label, make in PRESETS.items():
        preset = make()
        why = preset_domain(preset)
        covered = not why
        if preset.M > gp.M_MAX:  # the gate claims G1–G9 are claimed for every preset, switching or not
            ok = False
            details.append(f"preset {label}: M = {preset.M} is beyond the gate proofs' M ≤ {gp.M_MAX}")
        if label == "KernelConfig()" and why:
            ok = False
            details.append(f"preset {label} claims composed safety but leaves the proofs' domain: {'; '.join(why)}")
        else:
            details.append(f"preset {label}: " + ("covered" if covered else "G0 not claimed: " + "; ".join(why)))
        if covered:
            sizes.setdefault(preset.M, []).append(label)
    counterexamples: list[dict[str, Any]] = []
    for M, labels in sorted(sizes.items()):
        say(f"G0: composed step, gate size M = {M} ({', '.join(labels)})")
        try:
            out = prove_g0(M=M, keep_smt2=keep_smt2, queries=queries)
        except TranslationError as exc:
            ok = False
            details.append(f"M = {M}: translation failed: {exc}")
            continue
        details.append(f"M = {M}: " + ", ".join(f"{k} {v}" for k, v in out["results"].items()))
        if not out["proved"]:
            ok = False
            counterexamples.append({"M": M, **(out["failure"] or {})})
    say("G0: wrong variants")
    for var in VARIANTS:
        out = prove_g0(var.code(), M=cfg.M, queries=queries, reach=False, step=False)
        rejected = out["results"]["dispatch"] == "sat"
        details.append(f"wrong variant {var.name} ({var.description}): "
                       + ("rejected, counterexample kept" if rejected
                          else f"NOT rejected ({out['results']['dispatch']})"))
        if rejected and out["failure"] is not None:
            counterexamples.append({"variant": var.name, "model": out["failure"]["model"]})
        ok = ok and rejected
    g0 = ClaimResult(
        id="G0", statement=G0_STATEMENT, status="PROVED" if ok else "UNKNOWN", expected="PROVED",
        seconds=round(time.perf_counter() - t0, 3),
        bound="all dt, b_ego > 0 (normalised, dimension-checked), B_lead ≥ b_phys ≥ b_ego, a_max ≥ 0, margin ≥ 0, "
              "every gate N, R, l TakeoverGate accepts (its translated constructor), M of each shipped preset that "
              "claims composed safety",
        assumptions=_assumptions(cfg),
        method="z3 over the translation of ArgusKernel._dispatch composed with TakeoverGate.step, "
               "dispatch.switching_condition, envelope_speed and F-c's plant and leader model; induction "
               "step, base case, non-vacuity of each source; wrong variants rejected",
        counterexamples=counterexamples, details=details, queries=list(queries))
    say("G0.state-only: is the state-only Φ_safe forward-invariant?")
    q2: list[SmtQuery] = []
    res, model = state_only_counterexample(keep_smt2=keep_smt2, queries=q2)
    so = ClaimResult(
        id="G0.state-only", status="REFUTED" if res == "sat" else "UNKNOWN", expected="REFUTED",
        statement="The measured state alone stays in Φ_safe after every step (the literal reading of G0).",
        seconds=round(sum(q.seconds for q in q2), 3), bound="as G0",
        assumptions=["as G0", "Holds instead: J (Φ_safe with the committed acceleration of the frame of latency) "
                     "is invariant (G0); Φ_safe is its entry condition (G0 base)."],
        method="z3: one composed kernel step from J with ¬Φ_safe of the next measured state",
        counterexamples=[model] if model else [], details=[f"answer: {res}"], queries=q2)
    return [g0, so]
