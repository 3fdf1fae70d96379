"""The z3 gate proofs: they hold for the shipped code, and each one rejects its seeded wrong variant."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from argus_kernel.proofs import gate_proofs as gp
from argus_kernel.proofs.gate_concrete import concrete_counterexample
from argus_kernel.proofs.translate import TranslationError, translate


def test_G1_G9_proved_for_small_windows() -> None:
    results = gp.run_gate_claims(max_m=6, jobs=1)
    assert [r.id for r in results] == [f"G{k}" for k in range(1, 10)]
    for r in results:
        assert r.status == "PROVED", (r.id, r.details)
        assert r.counterexamples, f"{r.id} has no rejected wrong variant"


@pytest.mark.parametrize("mutant", gp.MUTANTS, ids=lambda m: f"{m.target}-{m.name}")
def test_each_mutant_is_rejected_with_a_concrete_counterexample(mutant: gp.Mutant) -> None:
    # the proof of the mutant's target claim fails ...
    results = {r.id: r for r in gp.run_gate_claims(max_m=4, jobs=1, code=mutant.code(), differential_sample=2000)}
    assert results[mutant.target].status != "PROVED"
    try:
        cex = gp.bmc_counterexample(mutant.code(), mutant.target)
    except TranslationError:  # refused by the translator: verify refutes it by the concrete search
        assert results[mutant.target].status == "REFUTED", results[mutant.target].details
        found = concrete_counterexample(mutant.code())
        assert found is not None and mutant.target in found["violates"], found
        return
    # ... with a trace from the initial state that the compiled mutant really produces,
    assert cex is not None
    # ... and that the independent reference judges to violate the claim.
    assert mutant.target in gp.replay_counterexample(mutant, cex), cex


def test_G5_G6_exactness_witnesses() -> None:
    ok, examples = gp._exactness(12)
    assert ok == {"G5": True, "G6": True}
    assert examples["G5"]["params"]["R"] <= examples["G5"]["params"]["M"] - examples["G5"]["params"]["l"]


def test_translator_refuses_code_outside_its_subset() -> None:
    for body in ("for k in range(3):\n        pass", "self._nc = len(self._bc)", "import os"):
        src = f"def step(self, flags):\n    {body}\n    return _ADS\n"
        with pytest.raises(TranslationError):
            state = {"_nc": 0, "_bc": [False]}
            translate(src, state, {"flags": {}}, {"_ADS": False}, must_return=True)


def test_translator_flags_unbound_locals_and_missing_return() -> None:
    import z3

    src = "def step(self, flags):\n    if flags.collision:\n        x = 1\n    self._nc = x\n"
    tr = translate(src, {"_nc": z3.Int("nc")}, {"flags": {"collision": z3.Bool("c")}}, {}, must_return=True)
    solver = z3.Solver()
    solver.add(z3.Not(z3.And([o.formula for o in tr.obligations])))
    assert solver.check() == z3.sat  # the unbound local and the missing return are caught


def test_verify_cli_json_reports_every_claim_with_its_expected_outcome() -> None:
    """Every proof claim has its expected status. F-d's status is G1 and its bounded-work checks; its step
    time is a measurement reported against the 5 ms target, so the test checks that it is computed and
    reported consistently, not which way the timing came out (and that the exit code does not hang on it)."""
    out = subprocess.run([sys.executable, "-m", "argus_kernel.cli", "verify", "--json", "--quiet"],
                         capture_output=True, text=True, check=False)
    claims = {c["id"]: c for c in json.loads(out.stdout)}
    fd = claims.pop("F-d")
    m = fd["measurements"]
    assert fd["expected"] == "EVIDENCED" and fd["assumptions"] and m["worst_step_ms"] > 0 and m["machine"]
    assert m["worst_step_ms"] == max(r["max"] for r in m["rows"])
    assert {(r["actors"], r["control"]) for r in m["rows"]} == {(n, c) for n in (16, 64)
                                                                for c in ("ADS", "MITIGATOR", "RESPONSE")}
    assert m["target_ms"] == 50.0 / 10.0 and m["target_met"] == (m["worst_step_ms"] <= m["target_ms"])
    assert ("met" if m["target_met"] else "EXCEEDED") in fd["bound"]
    assert all(r["calls_max"] > 0 for r in m["rows"]) and m["calls_at_limits"] > 0
    work_ok = bool(m["work_checks"]) and all(c["holds"] for c in m["work_checks"])
    assert fd["status"] == ("EVIDENCED" if work_ok and claims["G1"]["status"] == "PROVED" else "REFUTED")
    assert fd["status"] == "EVIDENCED" and out.returncode == 0, out.stderr[-2000:]
    for k in range(1, 10):
        c = claims[f"G{k}"]
        assert c["status"] == "PROVED" and c["assumptions"] and c["seconds"] >= 0
        assert "M ≤ 32" in c["bound"]
    expected = {"F-b": "REFUTED", "F-b.prediction": "EVIDENCED", "F-b.eventual": "PROVED",
                "F-b.enlargement": "EVIDENCED", "F-c.envelope": "PROVED", "F-c.raw-idm": "REFUTED",
                "F-c.envelope-idm": "PROVED", "F-c.no-stall": "PROVED", "F-c.static-leader-stall": "REFUTED",
                "F-a": "EVIDENCED"}
    for cid, status in expected.items():
        c = claims[cid]
        assert c["status"] == status == c["expected"] and c["holds"] and c["assumptions"], cid
    for cid in ("F-b", "F-c.raw-idm", "F-c.static-leader-stall"):
        assert claims[cid]["counterexamples"], f"the refutation {cid} must carry its counterexample"
    assert all(c["holds"] for c in claims.values())
