"""F-b, monitor completeness (SPEC §5): what holds, what does not, and the evidence for each.

* `F-b` (SPEC wording: "every ego box intersection within the horizon is flagged no later than the frame at
  which it is first predictable") is REFUTED for the paper's collision rule I(C^t ≤ C^{t−1}): a concrete
  scene with exact prediction, found by the hypothesis suite and replayed here through the shipped
  `HazardMonitor`, where an earlier predicted collision recedes (C^{t_p−1} < C^{t_p}) and suppresses the
  flag at the first predictable frame t_p of a true contact.
* `F-b.prediction` (EVIDENCED): with exact prediction the monitor *predicts* every true contact at frame j
  from its first predictable frame on (C^t ≠ None and C^t ≤ j for t ∈ [t_p, j]); checked on a
  derandomised sample of the property suite's exact scenes (CI runs ≥ 2,000, `thorough` 20,000).
* `F-b.eventual` (PROVED, z3, about the translated `collision_rule`): given F-b.prediction, the flag is set
  at some frame in [t_p, j] — unless the ego is in contact at every frame t_p − 1 … j (a collision already
  in progress). Proved for every span j − t_p ≤ H with t_p symbolic.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import z3
from argus_kernel.proofs.claims import ClaimResult, SmtQuery, Status, smt2_of
from argus_kernel.proofs.translate import method_source, translate

from argus_kernel.config import KernelConfig
from argus_kernel.monitor import collision_rule
from argus_kernel.prediction import enlargement
from argus_kernel.scene import ActorKind

__all__ = ["ALWAYS_RULE_MUTANT", "COUNTEREXAMPLE_SCENE", "prove_eventual_flag", "run_monitor_claims"]

# Found by `properties.monitor_props` (hypothesis, derandomised); floats are exact reprs.
COUNTEREXAMPLE_SCENE: dict[str, Any] = {
    "ego_speed": 5.960464477539063e-08,
    "ego_heading": -5.730441469660113e-235,
    "actors": [
        ("VEHICLE", 48.85240410030068, 2.0, 2.0967684867837795, 13.587886373808875, 1.1589080958583367,
         -0.04805620917850606, 4.530382338957197, 1.6926704859574695),
        ("STATIC", 18.705799104876057, -2.494503912782238, -1.424323851940003e-103, 0.0, 0.0, 0.0,
         1.743853982671178, 3.579084828032575),
        ("PEDESTRIAN", 38.138570947741286, -2.1855084855251104e-233, 1.3, 2.0, 0.0, 0.0, 0.4329314734351726,
         0.4329314734351726),
        ("PEDESTRIAN", 6.0, 3.797269590501907, -2.5519821961329296, 1.3, 0.0, 0.0, 0.4, 0.4),
    ],
}

_ASSUMPTIONS_EXACT = [
    "Exact prediction: vehicles follow the KBM step with constant (a, δ) and keep moving (so the two-frame "
    "estimate of SPEC §3 is exact from the second frame on), pedestrians walk at constant velocity, static "
    "obstacles stay, the ego drives straight at constant speed along a straight ADS plan.",
    "Frame 0 has no history; contacts are judged from t_p = max(1, j − H), flags from t_p ≥ 2.",
    "Enlargement factors ≥ 1 (paper defaults 1.3 / 2.0 / 1.5 / 1.0), H = 60, dt = 0.05 s.",
]


def _replay_counterexample() -> dict[str, Any]:
    from argus_kernel.proofs.exact_scenes import ExactActor, ExactScene, run_exact_scene

    sc = COUNTEREXAMPLE_SCENE
    scene = ExactScene(sc["ego_speed"], sc["ego_heading"],
                       tuple(ExactActor(ActorKind[a[0]], *a[1:]) for a in sc["actors"]))
    out = run_exact_scene(scene)
    return {
        "scene": sc,
        "first_frame_failures": [{"actor": a, "true_contact_frame": j, "first_predictable_frame": tp}
                                 for a, j, tp in out.first_frame_failures],
        "collision_frames": out.collision_frames,
        "collision_flags": out.flags,
        "explanation": "C^t rises by one frame each frame (the predicted collision recedes as the enlarged "
                       "boxes shrink), so C^t > C^{t−1} and the paper's rule does not flag at the first "
                       "frame at which the true contact is predictable; it flags on the next frame.",
    }


def _sample_prediction(n_examples: int) -> dict[str, Any]:
    from argus_kernel.proofs.exact_scenes import exact_scenes, run_exact_scene
    from hypothesis import HealthCheck, given, settings

    stats = {"examples": 0, "with_contacts": 0, "contacts": 0, "prediction_failures": 0,
             "eventual_failures": 0, "first_frame_failures": 0}
    bad: list[Any] = []

    @settings(max_examples=n_examples, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(exact_scenes())
    def run(scene: Any) -> None:
        out = run_exact_scene(scene)
        stats["examples"] += 1
        stats["with_contacts"] += bool(out.true_intersections)
        stats["contacts"] += len(out.true_intersections)
        stats["prediction_failures"] += len(out.prediction_failures)
        stats["eventual_failures"] += len(out.eventual_failures)
        stats["first_frame_failures"] += len(out.first_frame_failures)
        if (out.prediction_failures or out.eventual_failures) and len(bad) < 3:
            bad.append({"scene": repr(scene), "prediction": out.prediction_failures[:3],
                        "eventual": out.eventual_failures[:3]})

    run()
    return {"stats": stats, "failures": bad}


def prove_eventual_flag(source: str | None = None, horizon: int = 60, keep_smt2: bool = False,
                        queries: list[SmtQuery] | None = None) -> tuple[bool, dict[str, Any] | None]:
    """z3: no flag in [t_p, j] and C^t ≤ j on [t_p, j] ⇒ C^t = t on [t_p − 1, j], for every j − t_p ≤ H.

    `source` defaults to the shipped `collision_rule`; a wrong variant's source can be passed instead.
    Returns (proved, counterexample or None)."""
    src = source or method_source(collision_rule)
    queries = queries if queries is not None else []
    tp, window = z3.Int("tp"), z3.Int("window")
    for n in range(horizon + 1):
        frames = list(range(-1, n + 1))  # τ = tp + k for k = −1 … n; j = tp + n
        has = {k: z3.Bool(f"has_{k}") for k in frames}
        c = {k: z3.Int(f"c_{k}") for k in frames}
        j = tp + n
        premise = [tp >= 1, window >= -1]
        for k in frames:
            tau = tp + k
            premise.append(z3.Implies(has[k], z3.And(c[k] >= tau, c[k] <= tau + horizon)))
        for k in range(0, n + 1):
            premise.append(z3.And(has[k], c[k] <= j))  # F-b.prediction
        no_flag = []
        for k in range(0, n + 1):
            tr = translate(src, {}, {"has_c": has[k], "c": c[k], "has_prev": has[k - 1], "prev": c[k - 1],
                                     "t": tp + k, "window": window}, {}, must_return=True)
            no_flag.append(z3.Not(tr.returned))
        goal = z3.And([z3.And(has[k], c[k] == tp + k) for k in frames])
        solver = z3.Solver()
        solver.add(*premise, *no_flag, z3.Not(goal))
        t0 = time.perf_counter()
        res = solver.check()
        queries.append(SmtQuery(f"F-b.eventual span {n}", str(res), time.perf_counter() - t0,
                                smt2_of(solver) if keep_smt2 else ""))
        if res == z3.sat:
            m = solver.model()
            cex = {"span": n, "tp": m.eval(tp, model_completion=True).as_long(),
                   "C": [m.eval(c[k], model_completion=True).as_long()
                         if z3.is_true(m.eval(has[k], model_completion=True)) else None for k in frames]}
            return False, cex
        if res != z3.unsat:
            return False, {"span": n, "answer": str(res)}
        # non-vacuity: the premise (F-b.prediction and no flag on the span) is satisfiable, so the
        # implication says something (the exception it allows, continuous contact, is reachable)
        premise_solver = z3.Solver()
        premise_solver.add(*premise, *no_flag)
        t0 = time.perf_counter()
        reach = premise_solver.check()
        queries.append(SmtQuery(f"F-b.eventual span {n} premise satisfiable", str(reach), time.perf_counter() - t0,
                                smt2_of(premise_solver) if keep_smt2 else ""))
        if reach != z3.sat:
            return False, {"span": n, "vacuous": True, "answer": str(reach)}
    return True, None


#: A deliberately wrong rule (strict inequality) that the F-b.eventual proof must reject.
STRICT_RULE_MUTANT = method_source(collision_rule).replace("if c <= prev:", "if c < prev:")
#: A rule that flags whenever a collision is predicted: with it no run of the premise has no flag, so the
#: implication would hold vacuously; the non-vacuity check must reject it.
ALWAYS_RULE_MUTANT = method_source(collision_rule).replace("if not has_prev:\n        return True\n    if c <= prev:",
                                                           "if not has_prev:\n        return True\n    if True:")


def _front_crosses(ex: Any, ey: Any, eth: Any, half_length: float, half_width: float, line: tuple[float, ...],
                   size: float) -> bool:
    """An oracle for `crosses_stop_line`, written apart from it: walk the predicted poses and look for the
    first step whose front-centre segment goes from not past the line to past it (by the sign of the
    cross product with the line's direction), then check the lateral reach at that pose."""
    lx, ly, lh = line
    ux, uy = math.cos(lh), math.sin(lh)
    fronts = [(float(x) + half_length * math.cos(float(h)), float(y) + half_length * math.sin(float(h)))
              for x, y, h in zip(ex, ey, eth, strict=True)]
    side = [(fx - lx) * ux + (fy - ly) * uy > 0.0 for fx, fy in fronts]
    if side[0]:
        return False  # already past the line at t
    for i in range(1, len(fronts)):
        if side[i]:
            fx, fy = fronts[i]
            return abs(-(fx - lx) * uy + (fy - ly) * ux) <= 0.5 * size + half_width
    return False


def _sample_stop_lines(n_examples: int) -> dict[str, Any]:
    """F-b.stopline on a derandomised sample: ego poses and speeds before (and a little past) a traffic line
    in every state, plans from 0 to 14 m/s; the shipped monitor's flag against `_front_crosses` on its own
    predicted poses, and the paper rule's flag on the stopped egos whose plan crosses a red line."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from argus_kernel.monitor import HazardMonitor
    from argus_kernel.scene import EgoState, Frame, NavPoint, Scene, SignalKind, SignalState, StopSignal, Trajectory

    cfg, paper = KernelConfig(), KernelConfig.paper()
    stats = {"examples": 0, "flagged": 0, "crossing_red_stopped": 0, "paper_misses": 0, "mismatches": 0}
    failures: list[dict[str, Any]] = []
    paper_cex: list[dict[str, Any]] = []

    @settings(max_examples=n_examples, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(gap=st.floats(-1.0, 40.0), lateral=st.floats(-4.0, 4.0), heading=st.floats(-0.3, 0.3),
           v=st.sampled_from([0.0, 0.0, 0.05, 2.0, 8.0, 13.0]), plan_v=st.floats(0.0, 14.0),
           state=st.sampled_from(list(SignalState)))
    def check(gap: float, lateral: float, heading: float, v: float, plan_v: float, state: SignalState) -> None:
        L, W = 4.9, 2.1
        ego = EgoState(20.0 - gap - 0.5 * L, lateral, heading, v, L, W)
        c, s_ = math.cos(heading), math.sin(heading)
        plan = Trajectory([(ego.x + 2.0 * k * c, ego.y + 2.0 * k * s_) for k in range(1, 26)], plan_v)
        light = StopSignal("tl", SignalKind.TRAFFIC_LIGHT, 20.0, 0.0, 0.0, state)
        frame = Frame(0, ego, plan, Scene((), (light,)), NavPoint(ego.x + 30.0 * c, ego.y + 30.0 * s_, heading))
        r = HazardMonitor(cfg).evaluate(frame)
        binding = "tl" in r.active_signals
        oracle = binding and _front_crosses(r.ego.x, r.ego.y, r.ego.heading, 0.5 * L, 0.5 * W, (20.0, 0.0, 0.0),
                                            cfg.stop_region_size)
        stats["examples"] += 1
        stats["flagged"] += int(r.flags.signal)
        if r.flags.signal != oracle:
            stats["mismatches"] += 1
            if len(failures) < 3:
                failures.append({"gap": gap, "lateral": lateral, "heading": heading, "v": v, "plan_v": plan_v,
                                 "state": state.name, "flag": r.flags.signal, "oracle": oracle})
        if oracle and state is SignalState.RED and v < cfg.epsilon:
            stats["crossing_red_stopped"] += 1
            if not HazardMonitor(paper).evaluate(frame).flags.signal:
                stats["paper_misses"] += 1
                if len(paper_cex) < 1:
                    paper_cex.append({"rule": "paper (stop_lines=False)", "ego_front_gap_m": gap,
                                      "ego_speed": v, "plan_speed": plan_v, "light": "RED",
                                      "flag": False, "plan_crosses_line": True})

    check()
    return {"stats": stats, "failures": failures, "paper_counterexample": paper_cex}


def run_monitor_claims(*, keep_smt2: bool = False, progress: Callable[[str], None] | None = None,
                       n_examples: int = 300) -> list[ClaimResult]:
    """The four F-b claims (SPEC §5, module docstring): F-b (REFUTED expected), F-b.prediction and F-b.stopline
    (EVIDENCED), F-b.eventual (PROVED). `n_examples`: hypothesis examples per sample (≥ 1; the wrong variants get
    at most 150); `keep_smt2` keeps the SMT-LIB text of the F-b.eventual queries; `progress(str)` reports each stage."""
    out: list[ClaimResult] = []
    cfg = KernelConfig()
    if progress:
        progress("F-b: replaying the counterexample scene")
    t0 = time.perf_counter()
    cex = _replay_counterexample()
    refuted = bool(cex["first_frame_failures"])
    status: Status = "REFUTED" if refuted else "UNKNOWN"
    out.append(ClaimResult(
        id="F-b", statement="With exact prediction, every ego box intersection within the horizon is flagged no "
        "later than the frame at which it is first predictable (SPEC §5, as written).",
        status=status, expected="REFUTED", seconds=time.perf_counter() - t0,
        bound="one concrete scene (counterexample)", assumptions=_ASSUMPTIONS_EXACT,
        method="replay of a hypothesis-found scene through the shipped HazardMonitor",
        counterexamples=[cex] if refuted else [],
        details=["The paper's false-positive filter I(C^t ≤ C^{t−1}) suppresses the flag when an earlier "
                 "predicted collision recedes. What holds instead: F-b.prediction (the hazard is predicted at "
                 "t_p) and F-b.eventual (the flag is set by the contact frame unless the ego is already in "
                 "contact since t_p − 1). With the rule 'flag = C^t ≠ None' F-b holds as written (it is then "
                 "F-b.prediction)."],
        artifacts=["argus_kernel/monitor.py", "proofs/exact_scenes.py", "proofs/monitor_claims.py"],
    ))

    if progress:
        progress(f"F-b.prediction: {n_examples} exact scenes (derandomised)")
    t0 = time.perf_counter()
    sample = _sample_prediction(n_examples)
    st = sample["stats"]
    from unittest import mock

    with mock.patch("argus_kernel.monitor.estimate_vehicle_controls", lambda *args: (0.0, 0.0)):
        wrong = _sample_prediction(min(n_examples, 150))["stats"]  # a monitor that ignores vehicle history
    caught = wrong["prediction_failures"] > 0
    good = (st["prediction_failures"] == 0 and st["eventual_failures"] == 0 and st["with_contacts"] > 0
            and caught)
    status = "EVIDENCED" if good else "REFUTED"
    out.append(ClaimResult(
        id="F-b.prediction", statement="With exact prediction, every true contact at frame j is predicted "
        "(C^t ≠ None, C^t ≤ j) at every frame t from its first predictable frame max(1, j − H) to j.",
        status=status, expected="EVIDENCED", seconds=time.perf_counter() - t0,
        bound=f"{st['examples']} derandomised exact scenes here ({st['contacts']} contact frames); CI runs ≥ 2,000",
        assumptions=[*_ASSUMPTIONS_EXACT, "Tested, not proved: hypothesis scenes of 1–4 actors, 21 frames."],
        method="hypothesis property over proofs.exact_scenes (run_exact_scene; the suite properties.monitor_props)",
        counterexamples=sample["failures"],
        details=[f"examples {st['examples']}, with contacts {st['with_contacts']}, contact frames {st['contacts']}, "
                 f"prediction failures {st['prediction_failures']}, eventual-flag failures "
                 f"{st['eventual_failures']}, first-frame flag failures (the F-b refutation) "
                 f"{st['first_frame_failures']}",
                 f"wrong variant (vehicle (a, δ) never estimated): {wrong['prediction_failures']} prediction "
                 f"failures on {wrong['examples']} scenes — " + ("rejected" if caught else "NOT rejected")],
        artifacts=["proofs/exact_scenes.py", "properties/monitor_props.py"],
    ))

    if progress:
        progress(f"F-b.stopline: {n_examples} stop-line scenes (derandomised)")
    t0 = time.perf_counter()
    sl = _sample_stop_lines(n_examples)
    st_sl = sl["stats"]
    from unittest import mock

    import argus_kernel.monitor as monitor_module

    def _narrow(x: Any, y: Any, c: Any, s_: Any, hl: float, hw: float, *line: Any) -> bool:
        return real_crosses(x, y, c, s_, hl, 0.0, *line)  # a wrong variant: forgets the ego's half width

    real_crosses = monitor_module.crosses_stop_line
    with mock.patch.object(monitor_module, "crosses_stop_line", _narrow):
        wrong_sl = _sample_stop_lines(min(n_examples, 150))["stats"]
    caught_sl = wrong_sl["mismatches"] > 0
    good = (st_sl["mismatches"] == 0 and st_sl["flagged"] > 0 and st_sl["crossing_red_stopped"] > 0
            and caught_sl)
    out.append(ClaimResult(
        id="F-b.stopline", statement="With stop lines (the default preset), the signal flag is set at frame t "
        "exactly when the predicted ego front crosses a binding line (RED; YELLOW while the ego can still stop "
        "before it; a stop sign not yet obeyed) within the horizon, whatever the ego's speed now. With G3 "
        "(return only after R flag-free steps) control never goes back to an ADS whose plan crosses a binding "
        "line.",
        status="EVIDENCED" if good else "REFUTED", expected="EVIDENCED", seconds=time.perf_counter() - t0,
        bound=f"{st_sl['examples']} derandomised scenes (one traffic light, every state, the ego up to 40 m "
        "before and 1 m past the line, ±4 m across, ±0.3 rad, 0–13 m/s, plans 0–14 m/s)",
        assumptions=["Exact prediction of the ego along its plan (the monitor's own, SPEC §3); the line's "
                     "position and the light's state are as perceived.",
                     "Tested, not proved: the flag against an oracle written apart from `crosses_stop_line`, "
                     "on the shipped monitor's predicted poses.",
                     "Not covered: stop signs (the same predicate; their binding is the obeyed-region rule), "
                     "curved approaches beyond ±0.3 rad."],
        method="hypothesis sample through the shipped HazardMonitor (proofs.monitor_claims._sample_stop_lines)",
        counterexamples=sl["failures"] + sl["paper_counterexample"],
        details=[f"examples {st_sl['examples']}, flagged {st_sl['flagged']}, mismatches {st_sl['mismatches']}",
                 f"the paper's rule (stop_lines=False) misses {st_sl['paper_misses']} of the "
                 f"{st_sl['crossing_red_stopped']} scenes where a stopped ego's plan crosses a red line "
                 "(the creeping over a long red, kept as a counterexample for the paper's rule)",
                 f"wrong variant (the line's reach forgets the ego's half width): {wrong_sl['mismatches']} "
                 f"mismatches on "
                 f"{wrong_sl['examples']} scenes — " + ("rejected" if caught_sl else "NOT rejected")],
        artifacts=["argus_kernel/monitor.py", "proofs/monitor_claims.py"],
    ))

    if progress:
        progress("F-b.eventual: z3 over the translated collision_rule")
    t0 = time.perf_counter()
    queries: list[SmtQuery] = []
    proved, cex_ev = prove_eventual_flag(horizon=cfg.horizon, keep_smt2=keep_smt2, queries=queries)
    mutant_proved, mutant_cex = prove_eventual_flag(STRICT_RULE_MUTANT, horizon=8)
    vacuous_proved, vacuous_why = prove_eventual_flag(ALWAYS_RULE_MUTANT, horizon=8)
    exact_now = bool(math.isclose(float(enlargement(2.0, cfg.horizon)[0]), 1.0))
    ok = proved and not mutant_proved and not vacuous_proved and exact_now
    status = "PROVED" if ok else ("REFUTED" if cex_ev else "UNKNOWN")
    out.append(ClaimResult(
        id="F-b.eventual", statement="Given F-b.prediction, the collision flag is set at some frame in [t_p, j] "
        "for every true contact at frame j, unless the ego is in contact at every frame t_p − 1 … j.",
        status=status, expected="PROVED", seconds=time.perf_counter() - t0,
        bound=f"every span j − t_p ≤ H = {cfg.horizon}, t_p ≥ 1 symbolic, any release time window",
        assumptions=["F-b.prediction (C^t ≤ j on [t_p, j]).",
                     "C^t ∈ [t, t + H] (definition); C^t = t iff the current boxes touch (enlargement is 1 "
                     "at i = t, checked on the shipped schedule)."],
        method="z3 on the translated source of argus_kernel.monitor.collision_rule",
        counterexamples=([{"variant": "strict rule c < prev", **(mutant_cex or {})}] if mutant_cex else []),
        details=["The wrong variant 'C^t < C^{t−1}' is rejected with a counterexample."
                 if not mutant_proved else "The wrong variant was NOT rejected: proof too weak.",
                 "Non-vacuity: for every span the premise (F-b.prediction and no flag) is satisfiable (z3 'sat', "
                 "the queries '… premise satisfiable'); a rule that flags every predicted collision, whose premise "
                 "is unsatisfiable, is " + ("rejected as vacuous." if not vacuous_proved and vacuous_why
                                            and vacuous_why.get("vacuous") else "NOT rejected: check too weak.")],
        queries=queries, artifacts=["argus_kernel/monitor.py", "proofs/monitor_claims.py"],
    ))
    return out
