"""z3 proofs of the takeover-gate claims G1–G9 (SPEC §2) about the shipped `TakeoverGate` source.

How (see docs/proofs.md):

* The transition is `proofs.translate.translate` applied to the *source text* of `TakeoverGate.step`;
  the initial state and the parameter domain are the same translation of `TakeoverGate.__init__`, with
  its calls of `gate_domain_violation` and `_reset` translated from their sources: the claims hold for
  the gates the constructor builds, so a domain rule dropped from the code is a counterexample (mutants
  ``domain_check_dropped``, ``domain_rule_dropped``). Nothing here re-models the gate.
* The specification is SPEC §2's mathematical model, carried as ghost state computed from the inputs
  (and, for the trace claims, from the dispatched controller): the sliding windows of the last
  min(k, M) collision / signal pushes (newest first), the unbounded trailing-ones run of the stall stream
  ("Bst full of ones" ⇔ run ≥ N), the hazard-free run since the takeover step ("Br full of zeros" ⇔ run
  ≥ R), the dwell of the current takeover and "no flag since the last return".
* Each claim is proved by 1-induction with one strengthening invariant `_invariant` (the refinement
  relation of G7 plus lemmas such as "trailing zeros bound the window counts"): Init ⇒ Inv,
  Inv ∧ T ⇒ Inv′, and Inv ∧ T ⇒ claim, for every window size M = 1 … M_MAX (the ring buffers are
  concrete lists of M cells) and *symbolic, unbounded* N, R, l that the constructor accepts.
* Deliberately wrong variants of the source (`MUTANTS`) go through the same translation; bounded model
  checking from the initial state gives each a concrete counterexample trace, which is replayed on the
  compiled mutant and judged by the independent reference `proofs.gate_reference`.
"""

from __future__ import annotations

import multiprocessing
import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from typing import Any

import z3
from argus_kernel.proofs.claims import ClaimResult, SmtQuery, Status, smt2_of
from argus_kernel.proofs.gate_concrete import SAMPLE, compiled_gate, concrete_counterexample, differential
from argus_kernel.proofs.gate_model import _CONSTS as _CONSTS  # re-exported: the gate's users read them here
from argus_kernel.proofs.gate_model import GateCode as GateCode
from argus_kernel.proofs.gate_model import _construct as _construct
from argus_kernel.proofs.gate_model import _params as _params
from argus_kernel.proofs.gate_model import _Step as _Step
from argus_kernel.proofs.gate_model import _sym_state as _sym_state
from argus_kernel.proofs.gate_model import _transition as _transition
from argus_kernel.proofs.gate_model import constructed as constructed
from argus_kernel.proofs.gate_model import shipped_code as shipped_code
from argus_kernel.proofs.gate_reference import ReferenceGate, trace_violations
from argus_kernel.proofs.translate import TranslationError

from argus_kernel.control import Control, HazardFlags
from argus_kernel.gate import STATE_SLOTS, TakeoverGate

__all__ = [
    "CLAIMS",
    "MUTANTS",
    "M_MAX",
    "GateCode",
    "Mutant",
    "bmc_counterexample",
    "run_gate_claims",
    "shipped_code",
]

M_MAX = 32
CLAIMS: dict[str, str] = {
    "G1": "Zero-latency takeover: ADS before the step and condition 3 met ⇒ the step returns MITIGATOR.",
    "G2": "No spurious takeover: ADS → MITIGATOR only when condition 3 (on the sliding windows) holds or "
          "the imminent flag is set (step 3a).",
    "G3": "Guarded return: MITIGATOR → ADS only after R consecutive hazard-free steps after the takeover step "
          "(no collision, signal, stall or imminent flag).",
    "G4": "Minimum dwell: every takeover dispatches the mitigator for at least R steps.",
    "G5": "Inductive invariant: control = ADS ⇒ condition 3 is false after the step.",
    "G6": "No chatter: after a return to ADS, no takeover happens while no new hazard flag (imminent "
          "included) is set.",
    "G7": "Refinement: Bc, Bs equal the last min(k, M) pushes; the counts, the stall run and the recovery "
          "run equal the sliding-window statistics SPEC §2 uses.",
    "G8": "Determinism and totality: step is a function of (snapshot, flags) only, never indexes out of "
          "bounds, always returns; restore(snapshot()) continues identically.",
    "G9": "Immediate switch (revision 2): ADS before the step and the imminent flag set ⇒ the step returns "
          "MITIGATOR, whatever the buffers say.",
}


# --------------------------------------------------------------------------------------------------------
# symbolic state, transition, ghost specification
# --------------------------------------------------------------------------------------------------------

def _sym_ghost(M: int, tag: str) -> dict[str, Any]:
    return {
        "gc": [z3.Bool(f"gc{a}_{tag}") for a in range(M)],
        "gs": [z3.Bool(f"gs{a}_{tag}") for a in range(M)],
        "strun": z3.Int(f"strun_{tag}"), "z": z3.Int(f"z_{tag}"), "since": z3.Int(f"since_{tag}"),
        "dwell": z3.Int(f"dwell_{tag}"), "q": z3.Bool(f"q_{tag}"),
    }


def _ghost_init(M: int) -> dict[str, Any]:
    f, zero = z3.BoolVal(False), z3.IntVal(0)
    return {"gc": [f] * M, "gs": [f] * M, "strun": zero, "z": zero, "since": zero, "dwell": zero, "q": f}


def _init(code: GateCode, M: int, N: Any, R: Any, l: Any) -> tuple[dict[str, Any], list[Any]]:
    """The state `TakeoverGate(M, N, R, l)` builds, and the condition that it builds one (`_construct`)."""
    state, ok = _construct(code, M, N, R, l)
    return state, [ok]


def _ghost_step(g: dict[str, Any], mit_pre: Any, out: Any, c: Any, s: Any, st: Any, im: Any) -> dict[str, Any]:
    zf = z3.Not(z3.Or(c, s, st, im))  # hazard-free: imminent counts as a hazard (SPEC §2 step 3a)
    takeover = z3.And(z3.Not(mit_pre), out)
    ret = z3.And(mit_pre, z3.Not(out))
    return {
        "gc": [c, *g["gc"][:-1]],
        "gs": [s, *g["gs"][:-1]],
        "strun": z3.If(st, g["strun"] + 1, 0),
        "z": z3.If(zf, g["z"] + 1, 0),
        "since": z3.If(takeover, 0, z3.If(mit_pre, z3.If(zf, g["since"] + 1, 0), g["since"])),
        "dwell": z3.If(takeover, 1, z3.If(z3.And(mit_pre, out), g["dwell"] + 1, g["dwell"])),
        "q": z3.If(ret, True, z3.If(mit_pre, False, z3.And(g["q"], zf))),
    }


def _count(bits: Iterable[Any]) -> Any:
    return z3.Sum([z3.If(b, 1, 0) for b in bits])


def _cond3(g: dict[str, Any], N: Any, l: Any) -> Any:
    """SPEC §2 condition 3 on the mathematical model."""
    return z3.Or(_count(g["gc"]) >= l, _count(g["gs"]) >= l, g["strun"] >= N)


def _rotated(cells: list[Any], i: Any, a: int) -> Any:
    M = len(cells)
    result = cells[(M - 1 - 1 - a) % M]
    for i0 in range(M - 2, -1, -1):
        result = z3.If(i == i0, cells[(i0 - 1 - a) % M], result)
    return result


def _refinement(st: dict[str, Any], g: dict[str, Any], M: int) -> Any:
    """G7: the implementation state equals the model's sliding windows and statistics."""
    N, R = st["_N"], st["_R"]
    parts = [st["_i"] >= 0, st["_i"] < M]
    for a in range(M):
        parts.append(_rotated(st["_bc"], st["_i"], a) == g["gc"][a])
        parts.append(_rotated(st["_bs"], st["_i"], a) == g["gs"][a])
    parts += [
        st["_nc"] == _count(g["gc"]), st["_ns"] == _count(g["gs"]),
        st["_run"] == z3.If(g["strun"] >= N, N, g["strun"]),
        z3.If(st["_mit"], st["_clean"] == g["since"], st["_clean"] == 0),
        z3.Implies(st["_mit"], g["since"] < R),
    ]
    return z3.And(parts)


def _invariant(st: dict[str, Any], g: dict[str, Any], M: int) -> Any:
    R = st["_R"]
    parts = [
        _refinement(st, g, M),
        g["strun"] >= 0, g["z"] >= 0, g["since"] >= 0, g["dwell"] >= 0,
        z3.Implies(g["z"] > 0, g["strun"] == 0),
        z3.Implies(st["_mit"], z3.And(g["since"] <= g["z"], g["dwell"] >= g["since"] + 1)),
        z3.Implies(z3.And(z3.Not(st["_mit"]), g["q"]), g["z"] >= R),
    ]
    for a in range(M):  # trailing hazard-free steps are zeros in both windows
        parts.append(z3.Implies(g["z"] > a, z3.And(z3.Not(g["gc"][a]), z3.Not(g["gs"][a]))))
    return z3.And(parts)


_DOMAIN_TEXT = ("all N, R, l (unbounded ints) for which TakeoverGate(M, N, R, l) returns a gate: the translated "
                "source of its constructor and of gate_domain_violation (today N, R ≥ 1, 1 ≤ l ≤ M, R ≥ M − l + 1)")
_BOUND_TEXT = {
    "G5": f"every M ≤ 32; {_DOMAIN_TEXT}; exact: the shipped step fails G5 for every R ≤ M − l",
    "G6": f"every M ≤ 32; {_DOMAIN_TEXT}; exact: the shipped step fails G6 for every R < M − l",
}


def _claim(cid: str, pre: dict[str, Any], step: _Step, g: dict[str, Any], g2: dict[str, Any],
           inputs: tuple[Any, Any, Any, Any], M: int) -> Any:
    c, s, st, im = inputs
    N, R, l = pre["_N"], pre["_R"], pre["_l"]
    mit, out = pre["_mit"], step.out
    zf = z3.Not(z3.Or(c, s, st, im))
    if cid == "G1":
        return z3.Implies(z3.And(z3.Not(mit), _cond3(g2, N, l)), out)
    if cid == "G2":
        return z3.Implies(z3.And(z3.Not(mit), out), z3.Or(_cond3(g2, N, l), im))
    if cid == "G9":
        return z3.Implies(z3.And(z3.Not(mit), im), out)
    if cid == "G3":
        return z3.Implies(z3.And(mit, z3.Not(out)), g2["since"] >= R)
    if cid == "G4":
        return z3.Implies(z3.And(mit, z3.Not(out)), g2["dwell"] >= R)
    if cid == "G5":
        return z3.Implies(z3.Not(out), z3.Not(_cond3(g2, N, l)))
    if cid == "G6":
        return z3.Implies(z3.And(z3.Not(mit), g["q"], zf), z3.Not(out))
    if cid == "G7":
        return _refinement(step.post, g2, M)
    if cid == "G8":
        return z3.And(step.obligations) if step.obligations else z3.BoolVal(True)
    raise KeyError(cid)


def _antecedent(cid: str, pre: dict[str, Any], step: _Step, g: dict[str, Any],
                inputs: tuple[Any, Any, Any, Any]) -> Any:
    """The situation a claim speaks about; it must be satisfiable under the invariant (non-vacuity)."""
    c, s, st, im = inputs
    mit, out = pre["_mit"], step.out
    return {
        "G1": z3.And(z3.Not(mit), out), "G2": z3.And(z3.Not(mit), out),
        "G3": z3.And(mit, z3.Not(out)), "G4": z3.And(mit, z3.Not(out)),
        "G5": z3.And(mit, z3.Not(out)), "G6": z3.And(z3.Not(mit), g["q"], z3.Not(z3.Or(c, s, st, im))),
        "G7": z3.And(mit, z3.Not(out)), "G8": z3.And(z3.Not(mit), out),
        "G9": z3.And(z3.Not(mit), im, z3.Not(_cond3(_ghost_step(g, mit, out, c, s, st, im), pre["_N"],
                                                       pre["_l"]))),
    }[cid]


# --------------------------------------------------------------------------------------------------------
# induction proof of the shipped code
# --------------------------------------------------------------------------------------------------------

def _free_consts(terms: Iterable[Any]) -> set[str]:
    seen: set[int] = set()
    names: set[str] = set()
    stack = [t for t in terms if z3.is_expr(t)]
    while stack:
        t = stack.pop()
        if t.get_id() in seen:
            continue
        seen.add(t.get_id())
        if z3.is_const(t) and t.decl().kind() == z3.Z3_OP_UNINTERPRETED:
            names.add(t.decl().name())
        stack.extend(t.children())
    return names


def _split_check(name: str, assertions: list[Any], i: Any, M: int, keep_smt2: bool,
                 queries: list[SmtQuery], timeout_ms: int, *, want: z3.CheckSatResult) -> z3.CheckSatResult:
    """Decide `assertions` by a case split on the ring index i ∈ {0, …, M−1}.

    Each case substitutes i := i0 and simplifies, which collapses the index-selection chains the
    translation produced; the cases cover 0 ≤ i < M, which the invariant requires. The answer is unsat
    iff every case is unsat, sat iff some case is sat. The recorded SMT-LIB script is the unsplit query
    followed by one (push)(assert (= i i0))(check-sat)(pop) block per case.
    """
    t0 = time.perf_counter()
    answers: list[z3.CheckSatResult] = []
    for i0 in range(M):
        solver = z3.Solver()
        solver.set("timeout", timeout_ms)
        solver.add(*[z3.simplify(z3.substitute(a, (i, z3.IntVal(i0)))) for a in assertions])
        answers.append(solver.check())
        if want == z3.sat and answers[-1] == z3.sat:
            break
    if z3.sat in answers:
        res = z3.sat
    elif all(a == z3.unsat for a in answers):
        res = z3.unsat
    else:
        res = z3.unknown
    smt2 = ""
    if keep_smt2:
        whole = z3.Solver()
        whole.add(*assertions)
        cases = "".join(f"(push 1)\n(assert (= {i.sexpr()} {i0}))\n(check-sat) ; {a}\n(pop 1)\n"
                        for i0, a in enumerate(answers))
        smt2 = f"; {name}\n; z3 {z3.get_version_string()}, answer {res}\n{smt2_of(whole, sexpr=True)}{cases}"
    queries.append(SmtQuery(name, str(res), time.perf_counter() - t0, smt2))
    return res


@dataclass
class _SizeResult:
    ok: dict[str, bool]
    notes: list[str]


def _prove_size(code: GateCode, M: int, keep_smt2: bool, queries: list[SmtQuery],
                timeout_ms: int) -> _SizeResult:
    N, R, l = _params()
    notes: list[str] = []
    ok = {cid: True for cid in CLAIMS}
    dom = constructed(code, M, N, R, l)

    init, init_obl = _init(code, M, N, R, l)
    base = z3.Solver()
    base.set("timeout", timeout_ms)
    base.add(dom, z3.Not(z3.And(_invariant(init, _ghost_init(M), M), *init_obl)))
    t0 = time.perf_counter()
    res0 = base.check()
    queries.append(SmtQuery(f"M={M} base: Init ⇒ Inv", str(res0), time.perf_counter() - t0,
                            smt2_of(base) if keep_smt2 else ""))
    if res0 != z3.unsat:
        notes.append(f"M={M}: the initial state does not satisfy the invariant")
        return _SizeResult({cid: False for cid in CLAIMS}, notes)

    pre = _sym_state(M, N, R, l, "pre")
    g = _sym_ghost(M, "pre")
    c, s, st, im = z3.Bools("c s st im")
    step = _transition(code, pre, c, s, st, im)
    g2 = _ghost_step(g, pre["_mit"], step.out, c, s, st, im)
    i = pre["_i"]
    premise = [dom, _invariant(pre, g, M)]
    args = (i, M, keep_smt2, queries, timeout_ms)
    if _split_check(f"M={M} step: Inv ∧ T ⇒ Inv′", [*premise, z3.Not(_invariant(step.post, g2, M))],
                    *args, want=z3.unsat) != z3.unsat:
        notes.append(f"M={M}: the invariant is not inductive")
        return _SizeResult({cid: False for cid in CLAIMS}, notes)

    for cid in CLAIMS:
        claim_premise = premise
        witness = _split_check(f"M={M} {cid}: non-vacuity (premise satisfiable)",
                               [*claim_premise, _antecedent(cid, pre, step, g, (c, s, st, im))],
                               *args, want=z3.sat)
        res = _split_check(f"M={M} {cid}: Inv ∧ T ⇒ {cid}",
                           [*claim_premise, z3.Not(_claim(cid, pre, step, g, g2, (c, s, st, im), M))],
                           *args, want=z3.unsat)
        if res != z3.unsat:
            ok[cid] = False
            notes.append(f"M={M}: {cid} query answered {res}")
        if witness != z3.sat:
            ok[cid] = False
            notes.append(f"M={M}: {cid} is vacuous (its premise is unsatisfiable: {witness})")

    # G8, structural part: the step reads and writes only the snapshot's slots, and its result depends on
    # nothing but the pre-state, the parameters and the flags (no hidden state, clock or randomness).
    touched = step.reads | step.writes
    if not touched <= set(STATE_SLOTS):
        ok["G8"] = False
        notes.append(f"M={M}: step touches attributes outside the snapshot: {sorted(touched - set(STATE_SLOTS))}")
    allowed = _free_consts([*_flatten(pre), c, s, st, im, N, R, l])
    used = _free_consts([*_flatten(step.post), step.out])
    if not used <= allowed:
        ok["G8"] = False
        notes.append(f"M={M}: step depends on {sorted(used - allowed)}")
    return _SizeResult(ok, notes)


def _flatten(state: dict[str, Any]) -> list[Any]:
    out: list[Any] = []
    for v in state.values():
        out.extend(v if isinstance(v, list) else [v])
    return [x for x in out if z3.is_expr(x)]


# --------------------------------------------------------------------------------------------------------
# exactness of the G5 / G6 parameter conditions: witness traces on the shipped gate
# --------------------------------------------------------------------------------------------------------

def _witness(M: int, N: int, R: int, l: int) -> tuple[list[HazardFlags], list[Control]]:
    """l collision flags (takeover), R clean steps (return), one more clean step."""
    gate = TakeoverGate._unchecked(M, N, R, l)
    flags = [HazardFlags(collision=True)] * l + [HazardFlags()] * (R + 1)
    return flags, [gate.step(f) for f in flags]


def _exactness(max_m: int) -> tuple[dict[str, bool], dict[str, dict[str, Any]]]:
    """For every M ≤ max_m, l ≤ M and R outside the claim's condition, the shipped gate violates it."""
    ok = {"G5": True, "G6": True}
    example: dict[str, dict[str, Any]] = {}
    for M in range(1, max_m + 1):
        for l in range(1, M + 1):
            for R in range(1, M - l + 1):
                for N in (1, 200):
                    flags, outs = _witness(M, N, R, l)
                    found = {v.claim for v in trace_violations(M, N, R, l, flags, outs)}
                    for cid, bad in (("G5", True), ("G6", R < M - l)):
                        if bad and cid not in found:
                            ok[cid] = False
                        if bad and cid in found and cid not in example and M == 5:
                            example[cid] = _trace_json(M, N, R, l, flags, outs, cid)
    return ok, example


def _trace_json(M: int, N: int, R: int, l: int, flags: list[HazardFlags], outs: list[Control],
                cid: str) -> dict[str, Any]:
    return {
        "claim": cid, "params": {"M": M, "N": N, "R": R, "l": l},
        "flags": [[int(f.collision), int(f.signal), int(f.stall), int(f.imminent)] for f in flags],
        "outputs": [o.name for o in outs],
        "violations": [v.__dict__ for v in trace_violations(M, N, R, l, flags, outs) if v.claim == cid],
    }


# --------------------------------------------------------------------------------------------------------
# deliberately wrong variants and bounded model checking
# --------------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Mutant:
    """A wrong gate: `old` replaced by `new` (each exactly once) in the source of `method`."""

    name: str
    target: str  # the claim whose proof must reject it
    description: str
    method: str  # "step" or "_reset"
    edits: tuple[tuple[str, str], ...]

    def code(self) -> GateCode:
        """The mutant's `GateCode`: the shipped source of `method` ("step", "_reset", "__init__" or "domain",
        `gate_domain_violation`) with `edits` applied (ValueError unless each `old` occurs exactly once), the
        other sources unchanged."""
        base = shipped_code()
        field_of = {"step": "step_src", "_reset": "reset_src", "__init__": "init_src", "domain": "domain_src"}
        src = getattr(base, field_of[self.method])
        for old, new in self.edits:
            if src.count(old) != 1:
                raise ValueError(f"mutant {self.name}: {old!r} occurs {src.count(old)} times")
            src = src.replace(old, new)
        return replace(base, name=self.name, **{field_of[self.method]: src})

    def gate_class(self) -> type[TakeoverGate]:
        """The mutant compiled into a real gate class (same module globals as the shipped gate)."""
        return compiled_gate(self.code())


MUTANTS: tuple[Mutant, ...] = (
    Mutant("strict_threshold", "G1", "'exceeds l' read as count > l (`>` for `≥`) on the collision window",
           "step", (("nc >= self._l", "nc > self._l"),)),
    Mutant("threshold_minus_one", "G2", "takeover at count ≥ l − 1 on the signal window",
           "step", (("ns >= self._l", "ns >= self._l - 1"),)),
    Mutant("recovery_not_reset", "G3",
           "the recovery run is not reset at takeover (and kept at return), as if Br were never cleared",
           "step", (("            self._clean = 0\n            self._mit = False",
                     "            self._clean = clean\n            self._mit = False"),
                    ("        self._mit = True\n        self._clean = 0\n",
                     "        self._mit = True\n"))),
    Mutant("return_after_R_minus_1", "G4", "control returns after R − 1 clean steps",
           "step", (("clean >= self._R", "clean >= self._R - 1"),)),
    Mutant("recovery_ignores_stall", "G5", "the recovery buffer records collision ∨ signal ∨ imminent only",
           "step", (("if c or s or st or im:", "if c or s or im:"),)),
    Mutant("imminent_ignored", "G9", "step 3a left out: under ADS the imminent flag does not take over",
           "step", (("if im or nc >= self._l", "if nc >= self._l"),)),
    Mutant("recovery_ignores_imminent", "G3", "the recovery buffer does not count imminent as a hazard "
           "(control could return while the ADS's command would leave the safe set)",
           "step", (("if c or s or st or im:", "if c or s or st:"),)),
    Mutant("stall_run_sticky", "G6", "the stall run is not cleared on a stall-free frame",
           "step", (("    run = 0\n    if st:", "    run = self._run\n    if st:"),)),
    Mutant("count_not_decremented", "G7", "the running collision count never drops the oldest entry",
           "step", (("nc = self._nc + c - bc[i]", "nc = self._nc + c"),)),
    Mutant("stall_fires_non_full", "G2", "the stall condition fires one entry before Bst is full",
           "step", (("run >= self._N", "run >= self._N - 1"),)),
    Mutant("index_wrap_off_by_one", "G8", "the ring index wraps one slot late (out of bounds)",
           "step", (("if i == self._M:", "if i > self._M:"),)),
    Mutant("domain_check_dropped", "G5", "the constructor ignores the gate-domain check (any M, N, R, l)",
           "__init__", (("violation = gate_domain_violation(M, N, R, l)", "violation = None"),)),
    Mutant("alias_after_rebind", "G7", "Bc is rebound to a fresh list after its alias is taken, so the push "
           "lands in the old list (an alias the translator refuses; the concrete search refutes it)",
           "step", (("    bs = self._bs\n", "    bs = self._bs\n    self._bc = [False] * self._M\n"),)),
    Mutant("domain_rule_dropped", "G5", "the gate domain leaves out R ≥ M − l + 1 (only the G6 rule R ≥ M − l)",
           "domain", (("    if R < M - l + 1:", "    if False:"),)),
)


def bmc_counterexample(code: GateCode, cid: str, *, max_m: int = 5, depth: int = 14,
                       max_param: int = 6) -> dict[str, Any] | None:
    """Shortest trace from the initial state violating `cid` (M ≤ max_m, 0 ≤ N, R ≤ max_param, l ≥ 0, for
    the parameters the constructor of `code` accepts), or None."""
    for M in range(1, max_m + 1):
        N, R, l = _params("_bmc")
        solver = z3.Solver()
        solver.add(constructed(code, M, N, R, l), N <= max_param, R <= max_param,
                   N >= 0, R >= 0, l >= 0)  # a search: parameters the reference model can run
        state, _ = _init(code, M, N, R, l)
        g = _ghost_init(M)
        inputs: list[tuple[Any, Any, Any, Any]] = []
        outs: list[Any] = []
        for k in range(depth):
            c, s, st, im = z3.Bools(f"c_{k} s_{k} st_{k} im_{k}")
            step = _transition(code, state, c, s, st, im)
            g2 = _ghost_step(g, state["_mit"], step.out, c, s, st, im)
            bad = z3.Not(_claim(cid, state, step, g, g2, (c, s, st, im), M))
            inputs.append((c, s, st, im))
            outs.append(step.out)
            solver.push()
            solver.add(bad)
            if solver.check() == z3.sat:
                m = solver.model()
                params = {"M": M, **{n: m.eval(v, model_completion=True).as_long()
                                     for n, v in (("N", N), ("R", R), ("l", l))}}
                flags = [[int(z3.is_true(m.eval(x, model_completion=True))) for x in t] for t in inputs]
                return {"claim": cid, "variant": code.name, "params": params, "flags": flags,
                        "outputs": ["MITIGATOR" if z3.is_true(m.eval(o, model_completion=True)) else "ADS"
                                    for o in outs]}
            solver.pop()
            solver.add(z3.Not(bad))
            state, g = step.post, g2
    return None


def replay_counterexample(mutant: Mutant, cex: dict[str, Any]) -> list[str]:
    """Run the compiled mutant on the counterexample; return the claims the run concretely violates."""
    p = cex["params"]
    cls = mutant.gate_class()
    gate = cls.__new__(cls)
    gate._M, gate._N, gate._R, gate._l = p["M"], p["N"], p["R"], p["l"]
    gate._reset()
    ref = ReferenceGate(p["M"], p["N"], p["R"], p["l"])
    flags = [HazardFlags(*(bool(x) for x in bits)) for bits in cex["flags"]]
    outs: list[Control] = []
    found: set[str] = set()
    for f in flags:
        try:
            outs.append(gate.step(f))
        except IndexError:
            found.add("G8")
            break
        ref.step(f)
        if gate.windows() != ref.windows() or gate._nc != sum(ref.bc) or gate._ns != sum(ref.bs):
            found.add("G7")
    found |= {v.claim for v in trace_violations(p["M"], p["N"], p["R"], p["l"], flags[: len(outs)], outs)}
    return sorted(found)


# --------------------------------------------------------------------------------------------------------
# the claims, as `argus-kernel verify` reports them
# --------------------------------------------------------------------------------------------------------

_ASSUMPTIONS = [
    "The flags are any booleans: no assumption on the hazard monitor.",
    "The gate code is CPython executing the translated subset (ints are unbounded, bools are 0/1).",
    "Window sizes M = 1 … 32 exhaustively (the ring buffers are concrete lists of M cells); N, R, l "
    "symbolic and unbounded, restricted only by what the translated constructor accepts.",
    "The constructor's arguments are ints (gate_domain_violation rejects any other type, bool included, "
    "before its rules: tests/test_gate.py); the translation reads isinstance by the term's sort.",
]


def _differential_job(code: GateCode, sample: int | None) -> dict[str, Any]:
    return differential(code, sample=SAMPLE if sample is None else sample)


def _concrete(code: GateCode) -> dict[str, Any] | None:
    return concrete_counterexample(code)


def _differential_text(diff: dict[str, Any]) -> str:
    if "refused" in diff:
        return f"translation validation: not run, the translator refuses the code ({diff['refused']})"
    sizes = ", ".join(f"M = {p['M']}: {p['cases']:,} {'(all)' if p['exhaustive'] else '(sampled)'}"
                      for p in diff["per_m"])
    bad = sum(p["disagreements"] for p in diff["per_m"])
    return (f"translation validation: the compiled step and its z3 translation {'agree' if diff['ok'] else 'DISAGREE'}"
            f" on {diff['cases']:,} (state, flags) cases ({sizes}; {bad} disagreements; the vectorised z3 "
            f"evaluator checked against z3's own on {diff['evaluator_checked']} cases, "
            f"{diff['evaluator_disagreements']} disagreements); the constructor's domain on "
            f"{diff['domain']['cases']:,} (M, N, R, l), {diff['domain']['disagreements']} disagreements")


def _prove_size_job(job: tuple[GateCode, int, bool, int]) -> tuple[int, _SizeResult, list[SmtQuery]]:
    code, M, keep_smt2, timeout_ms = job
    queries: list[SmtQuery] = []
    return M, _prove_size(code, M, keep_smt2, queries, timeout_ms), queries


def run_gate_claims(*, max_m: int = M_MAX, keep_smt2: bool = False, timeout_ms: int = 60_000,
                    progress: Callable[[str], None] | None = None,
                    code: GateCode | None = None, jobs: int | None = None,
                    differential_sample: int | None = None) -> list[ClaimResult]:
    """Prove G1–G9 for `code` (default: the shipped gate), validate the translation against CPython
    (`gate_concrete.differential`) and attach each claim's mutant evidence. Code the translator refuses gets
    no proof (UNKNOWN) and, where the concrete search finds one, a counterexample (REFUTED)."""
    code = code or shipped_code()
    queries: list[SmtQuery] = []
    ok = {cid: True for cid in CLAIMS}
    notes: list[str] = []
    seconds = {cid: 0.0 for cid in CLAIMS}
    sizes = list(range(max_m, 0, -1))  # largest first: better load balance
    workers = max(1, min(jobs if jobs is not None else (os.cpu_count() or 1), len(sizes)))
    per_size: list[tuple[int, _SizeResult, list[SmtQuery]]] = []
    refused: str | None = None  # the translator's refusal of the code under proof
    try:
        if workers > 1:
            ctx = multiprocessing.get_context("spawn")
            with ctx.Pool(workers) as pool:
                diff_job = pool.apply_async(_differential_job, (code, differential_sample))
                for done, item in enumerate(pool.imap(_prove_size_job, [(code, M, keep_smt2, timeout_ms)
                                                                          for M in sizes]), 1):
                    per_size.append(item)
                    if progress:
                        progress(f"gate proofs: window size M = {item[0]} done ({done}/{len(sizes)})")
                diff = diff_job.get()
        else:
            for done, M in enumerate(sizes, 1):
                per_size.append(_prove_size_job((code, M, keep_smt2, timeout_ms)))
                if progress:
                    progress(f"gate proofs: window size M = {M} done ({done}/{len(sizes)})")
            diff = _differential_job(code, differential_sample)
    except TranslationError as exc:
        refused = str(exc)
        per_size, diff = [], {"ok": False, "refused": refused}
        notes.append(f"the translator refuses the {code.name} gate ({refused}): nothing is proved about it")
        for cid in CLAIMS:
            ok[cid] = False
    if progress:
        progress("gate proofs: translation validation " + ("passed" if diff.get("ok") else "FAILED"))
    for _M, res, size_queries in sorted(per_size, key=lambda item: item[0]):
        queries += size_queries
        for q in size_queries:
            shared = " base" in q.name or " step" in q.name
            for cid in CLAIMS:
                if f" {cid}:" in q.name:
                    seconds[cid] += q.seconds
                elif shared:
                    seconds[cid] += q.seconds / len(CLAIMS)
        for cid, good in res.ok.items():
            ok[cid] = ok[cid] and good
        notes += res.notes

    t0 = time.perf_counter()
    exact_ok, exact_cex = _exactness(max_m)
    t_exact = time.perf_counter() - t0

    results: list[ClaimResult] = []
    own_concrete: list[dict[str, Any] | None] | None = None
    for cid, statement in CLAIMS.items():
        if progress:
            progress(f"gate mutants: {cid}")
        t1 = time.perf_counter()
        details = [n for n in notes if f" {cid} " in n or "invariant" in n or "initial" in n or
                   (cid == "G8" and "step " in n)]
        cexs: list[dict[str, Any]] = []
        for mut in MUTANTS:
            if mut.target != cid:
                continue
            try:
                mut_code = mut.code()
            except ValueError as err:  # the code under proof is not the one the mutants were written for
                ok[cid] = False
                details.append(f"mutant {mut.name} does not apply to the code under proof ({err}): the "
                               "mutation evidence is missing")
                continue
            try:
                cex = bmc_counterexample(mut_code, cid)
            except TranslationError as exc:  # refused: only a concrete run can show it wrong
                cex = _concrete(mut_code)
                if cex is not None and cid in cex["violates"]:
                    cex["refused"] = str(exc)
                else:
                    cex = None
            if cex is None:
                ok[cid] = False
                details.append(f"mutant {mut.name} ({mut.description}) was NOT rejected: proof too weak")
                continue
            cex["replay_violates"] = replay_counterexample(mut, cex)
            cex["description"] = mut.description
            cexs.append(cex)
            details.append(f"mutant {mut.name} rejected: {mut.description}")
        if cid in exact_ok:
            ok[cid] = ok[cid] and exact_ok[cid]
            if cid in exact_cex:
                cexs.append({**exact_cex[cid], "variant": "shipped gate outside the condition",
                             "description": "exactness witness: the condition cannot be weakened"})
            seconds[cid] += t_exact / 2
            details.append("exactness: the shipped gate violates the claim for every M ≤ "
                           f"{max_m}, l ≤ M and R outside the condition (witness traces)")
        details.append(_differential_text(diff))
        if not diff.get("ok"):
            ok[cid] = False
        status: Status = "PROVED" if ok[cid] else "UNKNOWN"
        if not ok[cid]:  # the code under proof fails: look for a concrete trace from the initial state
            if refused is None:
                own = bmc_counterexample(code, cid)
            else:
                if own_concrete is None:
                    own_concrete = [_concrete(code)]
                own = own_concrete[0] if own_concrete[0] and cid in own_concrete[0]["violates"] else None
            if own is not None:
                status = "REFUTED"
                own["description"] = f"the {code.name} gate violates {cid}: shortest trace from the initial state"
                cexs.insert(0, own)
                details.insert(0, f"REFUTED: the {code.name} gate violates {cid} (BMC trace of "
                                  f"{len(own['flags'])} steps, M = {own['params']['M']})")
        results.append(ClaimResult(
            id=cid, statement=statement, status=status, expected="PROVED",
            seconds=seconds[cid] + time.perf_counter() - t1,
            bound=_BOUND_TEXT.get(cid, f"every M ≤ {max_m}; {_DOMAIN_TEXT}"),
            assumptions=list(_ASSUMPTIONS),
            method="z3 1-induction over the translated source of TakeoverGate.step/_reset, for the gates the "
                   "translated TakeoverGate.__init__ / gate_domain_violation accept; BMC counterexamples for the "
                   "mutants",
            counterexamples=cexs, details=details,
            queries=[q for q in queries if f" {cid}:" in q.name] +
                    ([q for q in queries if " base" in q.name or " step" in q.name] if cid == "G7" else []),
            artifacts=["argus_kernel/gate.py", "argus_kernel/gate_domain.py", "proofs/gate_proofs.py",
                       "proofs/translate.py"],
        ))
    return results
