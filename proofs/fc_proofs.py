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
* ``F-c.envelope-idm`` (PROVED): the shipped `HazardMitigator.speed`, translated from its source
  (`proofs.mitigator_speed`), dispatches a command in [0, envelope] for every leader, so F-c.envelope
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

import math
import time
from collections.abc import Callable
from typing import Any

import z3
from argus_kernel.proofs.claims import ClaimResult, SmtQuery, Status
from argus_kernel.proofs.envelope_z3 import _NUM_CONSTS as _NUM_CONSTS
from argus_kernel.proofs.envelope_z3 import _compose as _compose
from argus_kernel.proofs.envelope_z3 import _Ctx as _Ctx  # re-exported: the claims' users read them from here
from argus_kernel.proofs.envelope_z3 import _envelope_queries as _envelope_queries
from argus_kernel.proofs.envelope_z3 import _fn_params as _fn_params
from argus_kernel.proofs.envelope_z3 import _obligations_query as _obligations_query
from argus_kernel.proofs.envelope_z3 import _q as _q
from argus_kernel.proofs.envelope_z3 import _Query as _Query
from argus_kernel.proofs.envelope_z3 import _run as _run
from argus_kernel.proofs.envelope_z3 import _state as _state
from argus_kernel.proofs.envelope_z3 import _tightness_query as _tightness_query
from argus_kernel.proofs.envelope_z3 import _witness_query as _witness_query
from argus_kernel.proofs.envelope_z3 import prove_envelope as prove_envelope
from argus_kernel.proofs.fc_model import _PAPER_CFG as _PAPER_CFG
from argus_kernel.proofs.fc_model import _SHIPPED_CFG as _SHIPPED_CFG
from argus_kernel.proofs.fc_model import _TIMEOUT_MS as _TIMEOUT_MS
from argus_kernel.proofs.fc_model import ACTUATOR as ACTUATOR  # re-exported: the claims' users read them from here
from argus_kernel.proofs.fc_model import DOMAIN as DOMAIN
from argus_kernel.proofs.fc_model import ENVELOPE as ENVELOPE
from argus_kernel.proofs.fc_model import EPS as EPS
from argus_kernel.proofs.fc_model import HORIZON as HORIZON
from argus_kernel.proofs.fc_model import IDM_PAPER as IDM_PAPER
from argus_kernel.proofs.fc_model import LEADER as LEADER
from argus_kernel.proofs.fc_model import PLANT_DISTANCE as PLANT_DISTANCE
from argus_kernel.proofs.fc_model import PLANT_SPEED as PLANT_SPEED
from argus_kernel.proofs.fc_model import S_GO as S_GO
from argus_kernel.proofs.fc_model import V0_CEX as V0_CEX
from argus_kernel.proofs.fc_model import V0_MIN as V0_MIN
from argus_kernel.proofs.fc_model import V_LEAD_MAX as V_LEAD_MAX
from argus_kernel.proofs.fc_model import VARIANTS as VARIANTS
from argus_kernel.proofs.fc_model import Sources as Sources
from argus_kernel.proofs.fc_model import Variant as Variant
from argus_kernel.proofs.fc_model import envelope_params as envelope_params
from argus_kernel.proofs.fc_model import idm_params as idm_params
from argus_kernel.proofs.fc_model import shipped_sources as shipped_sources
from argus_kernel.proofs.fc_search import (  # re-exported: the claims' users read them from here
    _casadi_search as _casadi_search,
)
from argus_kernel.proofs.fc_search import _residual_fn as _residual_fn
from argus_kernel.proofs.fc_search import _unavoidable as _unavoidable
from argus_kernel.proofs.fc_search import idm_speed as idm_speed
from argus_kernel.proofs.fc_search import phi_gap as phi_gap
from argus_kernel.proofs.fc_search import plant_cross_check as plant_cross_check
from argus_kernel.proofs.fc_search import replay_floats as replay_floats
from argus_kernel.proofs.fc_search import replay_intervals as replay_intervals
from argus_kernel.proofs.fc_search import worst_case_search as worst_case_search
from argus_kernel.proofs.idm_z3 import _idm_z3 as _idm_z3  # re-exported: the claims' users read them from here
from argus_kernel.proofs.idm_z3 import _solve as _solve
from argus_kernel.proofs.idm_z3 import _z3_ops as _z3_ops
from argus_kernel.proofs.idm_z3 import paper_idm as paper_idm
from argus_kernel.proofs.idm_z3 import prove_no_stall as prove_no_stall
from argus_kernel.proofs.mitigator_speed import MAX_LEADERS as SPEED_MAX_LEADERS
from argus_kernel.proofs.mitigator_speed import VARIANTS as SPEED_VARIANTS
from argus_kernel.proofs.mitigator_speed import prove_speed
from argus_kernel.proofs.units import ACC as ACC
from argus_kernel.proofs.units import LEN as LEN
from argus_kernel.proofs.units import TIME as TIME
from argus_kernel.proofs.units import VEL as VEL
from argus_kernel.proofs.units import Dim as Dim
from argus_kernel.proofs.units import dimension_check as dimension_check
from argus_kernel.proofs.units import numeral as numeral

from argus_kernel import envelope as envelope_module
from argus_kernel.config import IDM_GAP_KINDS, KernelConfig
from argus_kernel.dynamics import MATH, step_distance
from argus_kernel.envelope import EnvelopeParams, restart_gap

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
    # the runtime's float envelope is never above the exact one (its admissibility test is exact) and at
    # most the declared step back (envelope._SLACK, relative) below it
    below = 2 * envelope_module._SLACK * (1 + runtime) + 1e-12
    agrees = wmodel is not None and -below <= runtime - wmodel["envelope"] <= 1e-12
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
    # the shipped HazardMitigator.speed dispatches a command in [0, envelope] for every leader (its source,
    # translated; any IDM value), and each wrong variant of it is refuted
    speed = prove_speed(keep_smt2=keep_smt2, queries=queries)
    res = "unsat" if speed["proved"] else "sat"
    speed_variants = []
    for var in SPEED_VARIANTS:
        r = prove_speed(var.source(), queries=queries, keep_smt2=keep_smt2,
                        prefix=f"F-c.envelope-idm[{var.name}]")
        speed_variants.append((var, not r["proved"] and r["counterexample"] is not None, r["counterexample"]))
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
    variants_ok = all(rejected for _v, rejected, _c in speed_variants)
    ok = envelope_claim.status == "PROVED" and speed["proved"] and consistent and variant_rejected and variants_ok
    status: Status = "PROVED" if ok else ("REFUTED" if not consistent else "UNKNOWN")
    return ClaimResult(
        id="F-c.envelope-idm",
        statement="The mitigator's speed as shipped (HazardMitigator.speed: the IDM speed clamped by "
                  "envelope_speed) keeps Φ_safe's invariant and the gap ≥ margin for every leader braking ≤ B_lead, "
                  "from any state in Φ_safe.",
        status=status, expected="PROVED", seconds=time.perf_counter() - t0,
        bound=f"as F-c.envelope (every frame, every state, the stated bounds), 0 … {SPEED_MAX_LEADERS} leaders; NLP "
              "evidence over 3 s",
        assumptions=_assumptions(),
        method="PROVED from F-c.envelope and z3 over the translated source of HazardMitigator.speed "
               f"(0 … {SPEED_MAX_LEADERS} leaders, every configuration value symbolic, any IDM value: the "
               f"dispatched speed is in [0, envelope] for every leader, with the configured bounds or larger "
               f"ones; {res}); EVIDENCED numerically by the same IPOPT worst-case search (pending acceleration "
               "a_max, initial states 1 mm inside Φ_safe)",
        details=[f"NLP v0 = {r['v0']:.2f}: {r['starts']} starts, min gap {r['min_gap']:.6f} m (frames 1…"
                 f"{HORIZON}: {r['min_gap_after_start']:.6f} m; margin {ENVELOPE.margin} m), worst start "
                 f"{r['initial_state']}" for r in runs]
                + [f"{k}: {v}" for k, v in speed["results"].items()]
                + [f"HazardMitigator.speed premise satisfiable (with an observation of the assumption monitors): "
                   f"{speed['witness']}"]
                + [f"wrong variant of HazardMitigator.speed {v.name} ({v.description}): "
                   + (f"rejected, counterexample {c}" if ok_ else "NOT rejected") for v, ok_, c in speed_variants]
                + ["non-vacuity: the premise (a state in Φ_safe) is satisfiable (the NLP starts); the wrong "
                   "variant without the clamp (the raw IDM) is " + ("rejected by the F-c.raw-idm counterexample"
                                                                    if variant_rejected else "NOT rejected")],
        counterexamples=([] if consistent else runs) + [
            {"variant": v.name, "description": v.description, "counterexample": c}
            for v, rejected, c in speed_variants if rejected],
        queries=queries,
        artifacts=["argus_kernel/envelope.py", "argus_kernel/mitigator.py", "proofs/fc_proofs.py",
                   "proofs/mitigator_speed.py"],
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
