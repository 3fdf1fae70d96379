"""The independent re-check (proof-trust issue, item 4): cvc5 answers every SMT-LIB text of a claim, and a
disagreement with z3 fails the claim."""

from __future__ import annotations

import z3
from argus_kernel.proofs import recheck
from argus_kernel.proofs.claims import ClaimResult, SmtQuery, smt2_of
from argus_kernel.proofs.gate_proofs import run_gate_claims


def _text(*formulas: object) -> str:
    s = z3.Solver()
    s.add(*formulas)
    return smt2_of(s)


def test_cvc5_answers_z3_texts_with_the_dialect_rewritten() -> None:
    x, y = z3.Reals("x y")
    n = z3.Int("n")
    assert recheck.recheck_one(_text(x * x < 0)) == "unsat"
    assert recheck.recheck_one(_text(x * y > 2, x < 1, n > 3)) == "sat"
    assert "(+ x)" not in recheck._prepare("(assert (> (+ x) 1))") and "2.0" in recheck._prepare("(to_real 2)")
    assert recheck._prepare("(declare-fun b () Bool)").startswith("(set-logic QF_LIA)")


def _claim(answer: str, text: str) -> ClaimResult:
    return ClaimResult(id="G-test", statement="", status="PROVED", expected="PROVED", seconds=0.0, bound="",
                       assumptions=[], queries=[SmtQuery("q", answer, 0.0, text)])


def test_a_disagreement_between_the_solvers_fails_the_claim() -> None:
    x = z3.Real("x")
    text = _text(x * x < 0)  # unsat
    wrong = _claim("sat", text)  # a z3 verdict that cvc5 contradicts (as a z3 bug would)
    right = _claim("unsat", text)
    verdicts = recheck.recheck([("G-test", "q", "sat", text)], jobs=1)
    recheck.apply([wrong], verdicts)
    assert wrong.status == "UNKNOWN" and "DISAGREE" in wrong.details[0]
    recheck.apply([right], recheck.recheck([("G-test", "q", "unsat", text)], jobs=1))
    assert right.status == "PROVED" and right.queries[0].second == "unsat"
    assert "1 agree with z3, 0 disagree" in right.details[-1]


def test_G1_G9_every_gate_query_of_a_small_window_is_re_checked_and_agrees() -> None:
    results = run_gate_claims(max_m=3, jobs=1, keep_smt2=True, differential_sample=1000)
    items = [(r.id, q.name, q.result, q.smt2) for r in results for q in r.queries]
    verdicts = recheck.recheck(items, jobs=1)
    assert verdicts and all(v.outcome == "agree" for v in verdicts), [v for v in verdicts if v.outcome != "agree"]
