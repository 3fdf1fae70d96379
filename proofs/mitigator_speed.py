"""F-c.envelope-idm about the shipped `HazardMitigator.speed` (docs/proofs.md "F-c"; the proof-trust issue,
item 1): the speed the mitigator dispatches is in [0, envelope_speed] for every leader it is given.

How: `proofs.translate` executes the *source text* of `HazardMitigator.speed` on z3 terms, for 0 …
`MAX_LEADERS` leaders. Everything the method computes with is symbolic: every configuration field it reads
(only the declared range of ``max_speed`` is assumed), the ego speed, the speed limit, each leader's gap
and speed, and the observed bounds of the assumption monitors (present or not). Its calls are executed as:

* ``idm_free_acceleration`` / ``idm_acceleration``: a fresh, unconstrained real per call (the claim holds
  for any IDM value; F-c.no-stall is about the IDM itself);
* ``cfg.idm_gap_for`` / ``_GAP_KIND.get``: a fresh (s0, T) per call and an opaque kind;
* ``envelope_speed``: a fresh real e ≥ 0 per call (F-c.envelope E1: the envelope is 0 or admissible),
  with the arguments of the call recorded.

Goals (each under every path of the method, `cfg.envelope_enabled` true): the first returned value (the
dispatched speed) is ≥ 0 and ≤ every envelope computed; each envelope call is made with the ego speed
and that leader's gap and speed, the configured dt, b_ego and margin, and a leader braking bound and an
acceleration bound at least the configured ones (the assumption monitors may only raise them); every
obligation of the translation holds (no None used as a number, every name bound). On the path from the
envelope to the returned value there are only comparisons and copies, so the goal holds of the floats
exactly as of the reals (float comparisons are exact; envelope_speed never returns NaN).

Not covered: what the plan does with the speed (the dispatched trajectory's speed is the plan's:
tests/test_g0.py), the IDM's own value (F-c.no-stall), the envelope's value (F-c.envelope).
Wrong variants (`VARIANTS`), each a one-line edit of the shipped source, must each give a counterexample.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields
from typing import Any

import z3
from argus_kernel.proofs.claims import SmtQuery, smt2_of
from argus_kernel.proofs.translate import Opaque, Opt, TranslationError, method_source, translate

from argus_kernel.config import KernelConfig
from argus_kernel.mitigator import HazardMitigator

__all__ = ["MAX_LEADERS", "VARIANTS", "SpeedVariant", "prove_speed"]

MAX_LEADERS = 3
"""The proof is made for 0 … MAX_LEADERS leaders (the method's loops are unrolled)."""

_TIMEOUT_MS = 60_000


@dataclass(frozen=True)
class SpeedVariant:
    """A deliberately wrong `HazardMitigator.speed`: `old` replaced by `new` (each exactly once)."""

    name: str
    description: str
    edits: tuple[tuple[str, str], ...]

    def source(self) -> str:
        """The shipped source of `HazardMitigator.speed` with the edits applied."""
        src = method_source(HazardMitigator.speed)
        for old, new in self.edits:
            if src.count(old) != 1:
                raise ValueError(f"variant {self.name}: {old!r} occurs {src.count(old)} times")
            src = src.replace(old, new)
        return src


VARIANTS: tuple[SpeedVariant, ...] = (
    SpeedVariant("clamp_dropped", "the envelope is computed but does not clamp the IDM speed",
                 (("            if e < best:\n", "            if False:\n"),)),
    SpeedVariant("observed_lowers_bounds", "the observed leader braking can lower the envelope's B_lead",
                 (("max(B_lead, observed[0])", "min(B_lead, observed[0])"),)),
    SpeedVariant("max_speed_after_floor", "the speed cap replaces the envelope instead of bounding it",
                 (("if best > cfg.max_speed:", "if cfg.max_speed > 0:"),)),
)


def _max_speed_range() -> tuple[Any, Any, bool]:
    rng = next(f for f in fields(KernelConfig) if f.name == "max_speed").metadata["range"]
    return rng.low, rng.high, rng.low_open


def _query(source: str, n_leaders: int) -> tuple[list[Any], Any, list[Any], dict[str, Any]]:
    """(premise, goal, witness-only premise, shown terms) of `source` with `n_leaders` leaders."""
    cfg_fields = ("envelope_B_lead", "envelope_a_max", "dt", "idm_v0_factor", "idm_a", "idm_delta", "idm_b",
                  "envelope_b_ego", "envelope_margin", "max_speed")
    cfg: dict[str, Any] = {name: z3.Real(f"cfg.{name}") for name in cfg_fields}
    cfg["envelope_enabled"] = z3.Bool("cfg.envelope_enabled")
    v, limit = z3.Reals("v speed_limit")
    leaders = [{"gap": z3.Real(f"gap{k}"), "speed": z3.Real(f"v_lead{k}"), "kind": Opaque("kind"),
                "id": Opaque("id")} for k in range(n_leaders)]
    obs = Opt(z3.Bool("no_observation"), (z3.Real("observed_B_lead"), z3.Real("observed_a_max")))
    side: list[Any] = []
    envelopes: list[Any] = []
    call_goals: list[Any] = []
    fresh = [0]

    def new(name: str) -> Any:
        fresh[0] += 1
        return z3.Real(f"{name}#{fresh[0]}")

    def idm(args: list[Any], alive: Any, ex: Any, kwargs: dict[str, Any] | None = None) -> Any:
        return new("idm")

    def gap_for(args: list[Any], alive: Any, ex: Any) -> Any:
        return new("s0"), new("T")

    def envelope(args: list[Any], alive: Any, ex: Any, kwargs: dict[str, Any] | None = None) -> Any:
        kw = kwargs or {}
        e = new("envelope")
        side.append(e >= 0)  # F-c.envelope E1: 0, or an admissible (positive) command
        envelopes.append((alive, e))
        k = len(envelopes) - 1
        if len(args) != 3 or set(kw) != {"dt", "b_ego", "B_lead", "a_max", "margin"} or k >= n_leaders:
            raise TranslationError("envelope_speed called with other arguments than (v, gap, v_lead, *, dt, "
                                   "b_ego, B_lead, a_max, margin), or more often than once per leader")
        lead = leaders[k]
        call_goals.append(z3.Implies(alive, z3.And(
            args[0] == v, args[1] == lead["gap"], args[2] == lead["speed"], kw["dt"] == cfg["dt"],
            kw["b_ego"] == cfg["envelope_b_ego"], kw["margin"] == cfg["envelope_margin"],
            kw["B_lead"] >= cfg["envelope_B_lead"], kw["a_max"] >= cfg["envelope_a_max"])))
        return e

    calls = {"idm_free_acceleration": idm, "idm_acceleration": idm, "envelope_speed": envelope,
             "cfg.idm_gap_for": gap_for, "_GAP_KIND.get": lambda args, alive, ex: Opaque("gap kind")}
    tr = translate(source, {"config": cfg}, {"v": v, "leaders": leaders, "speed_limit": limit, "observed": obs},
                   {}, must_return=True, calls=calls)
    if not isinstance(tr.returned, tuple) or len(tr.returned) != 4:
        raise TranslationError("HazardMitigator.speed does not return (speed, idm speed, envelope, binding)")
    out = tr.returned[0]
    low, high, low_open = _max_speed_range()
    premise = [cfg["envelope_enabled"], (cfg["max_speed"] > low) if low_open else (cfg["max_speed"] >= low),
               cfg["max_speed"] <= high, *side]
    every_envelope = len(envelopes) == n_leaders
    goal = z3.And(out >= 0, *[z3.Implies(alive, out <= e) for alive, e in envelopes], *call_goals,
                  *[o.formula for o in tr.obligations], z3.BoolVal(every_envelope))
    show = {"dispatched": out, "ego_speed": v, **{f"envelope{k}": e for k, (_a, e) in enumerate(envelopes)},
            "max_speed": cfg["max_speed"], "observation": z3.Not(obs.none)}
    return premise, goal, [z3.Not(obs.none)], show


def prove_speed(source: str | None = None, *, keep_smt2: bool = False, queries: list[SmtQuery] | None = None,
                prefix: str = "F-c.envelope-idm") -> dict[str, Any]:
    """Prove the goals of the module docstring for `source` (default: the shipped `HazardMitigator.speed`)
    for 0 … MAX_LEADERS leaders. Returns {"proved", "results", "counterexample", "witness"}."""
    src = source if source is not None else method_source(HazardMitigator.speed)
    queries = [] if queries is None else queries
    results: dict[str, str] = {}
    cex: dict[str, Any] | None = None
    witness = "not run"
    for n in range(MAX_LEADERS + 1):
        name = f"{prefix} speed({n} leaders): 0 ≤ dispatched ≤ every envelope"
        try:
            premise, goal, extra, show = _query(src, n)
        except TranslationError as exc:
            results[name] = f"translation refused: {exc}"
            continue
        # solved in a fresh context: z3's model depends on everything its context built before, and the
        # evidence needs the same counterexample in every run
        ctx = z3.Context()
        s = z3.Solver(ctx=ctx)
        s.set("timeout", _TIMEOUT_MS)
        s.add(*[f.translate(ctx) for f in (*premise, z3.Not(goal))])
        t0 = time.perf_counter()
        res = s.check()
        queries.append(SmtQuery(name, str(res), time.perf_counter() - t0, smt2_of(s) if keep_smt2 else ""))
        results[name] = str(res)
        if res == z3.sat and cex is None:
            m = s.model()
            cex = {"leaders": n, **{k: str(m.eval(t.translate(ctx), model_completion=True))
                                    for k, t in show.items()}}
        if n == MAX_LEADERS:  # non-vacuity: the premise holds somewhere, with an observation as well
            w = z3.Solver()
            w.add(*premise, *extra)
            t0 = time.perf_counter()
            witness = str(w.check())
            queries.append(SmtQuery(f"{prefix} speed({n} leaders): premise satisfiable", witness,
                                    time.perf_counter() - t0, smt2_of(w) if keep_smt2 else ""))
    proved = all(r == "unsat" for r in results.values()) and witness == "sat"
    return {"proved": proved, "results": results, "counterexample": cex, "witness": witness}
