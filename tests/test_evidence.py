"""Issue 7: the evidence bundle — reproducibility, a broken gate, the manifest, the schema, the
traceability rule, the JUnit requirement properties and the safety-case document.

The full `argus-kernel evidence` run (all claims, the whole test suite, the closed-loop subset, the
benchmarks) is not a test (it runs this suite); these tests run the same code on restricted steps."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import jsonschema
import pytest
from argus_kernel.proofs.gate_proofs import MUTANTS

from argus_kernel.cli import main
from argus_kernel.evidence import safety_case
from argus_kernel.evidence.bundle import (
    ROOT,
    EvidenceOptions,
    _traceability,
    check_manifest,
    run_evidence,
    strip_varying,
)
from argus_kernel.evidence.requirements import ids_in_name, ids_in_text
from argus_kernel.gate import TakeoverGate

QUICK = dict(steps=("claims", "sim"), providers=["F-a", "F-c"], sim_scenarios=["cs3_stop_sign_ignored"], jobs=1,
             quiet=True)


@pytest.fixture(scope="module")
def bundle(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("evidence") / "a"
    run_evidence(EvidenceOptions(out=out, **QUICK))  # type: ignore[arg-type]
    return out


def _load(out: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads((out / "evidence.json").read_text(encoding="utf-8"))
    return data


def test_two_runs_give_the_same_evidence_apart_from_timings(bundle: Path, tmp_path: Path) -> None:
    run_evidence(EvidenceOptions(out=tmp_path / "b", **QUICK))  # type: ignore[arg-type]
    a, b = _load(bundle), _load(tmp_path / "b")
    assert a["generated_at"] and a["timings"]  # what may differ is there …
    assert strip_varying(a) == strip_varying(b)  # … and nothing else differs
    assert {c["id"] for c in a["claims"]} >= {"F-a", "F-c.envelope", "F-c.raw-idm"}


def test_partial_bundle_is_not_ok_and_says_why(bundle: Path) -> None:
    ev = _load(bundle)
    assert not ev["outcome"]["ok"]
    assert "step not run: tests" in ev["outcome"]["problems"]
    assert all(c["holds"] for c in ev["claims"])


def test_every_z3_query_has_its_smt2_file_with_result_and_solver(bundle: Path) -> None:
    ev = _load(bundle)
    files = [q for c in ev["claims"] for q in c["queries"] if q.get("file")]
    assert files
    for q in files:
        text = (bundle / q["file"]).read_text(encoding="utf-8")
        assert f"; result: {q['result']}" in text and "; solver: z3 " in text
        assert "(check-sat)" in text or "check-sat" in text


def test_manifest_verifies_and_catches_a_one_byte_edit(bundle: Path, tmp_path: Path) -> None:
    assert check_manifest(bundle) == []
    assert main(["evidence", "--check", str(bundle)]) == 0
    man = json.loads((bundle / "manifest.json").read_text(encoding="utf-8"))
    assert "evidence.json" in man["artifacts"] and "report.html" in man["artifacts"]
    assert "argus_kernel/gate.py" in man["sources"] and man["versions"]["z3"]
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(bundle, copy)
    p = copy / "report.md"
    data = bytearray(p.read_bytes())
    data[10] ^= 1
    p.write_bytes(bytes(data))
    assert check_manifest(copy) == ["report.md: SHA-256 differs"]
    assert main(["evidence", "--check", str(copy)]) == 1


def test_evidence_json_follows_its_schema_and_the_schema_bites(bundle: Path) -> None:
    ev = _load(bundle)
    schema = json.loads((bundle / "evidence.schema.json").read_text(encoding="utf-8"))
    jsonschema.validate(ev, schema)
    ev["claims"][0]["status"] = "MAYBE"
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(ev, schema)


def test_report_html_is_self_contained_and_shows_every_claim(bundle: Path) -> None:
    html = (bundle / "report.html").read_text(encoding="utf-8")
    assert html.startswith("<!DOCTYPE html>") and 'src="plots/' not in html and "data:image/png;base64," in html
    for c in _load(bundle)["claims"]:
        assert f"{c['id']}: {c['status']}" in html
    assert "class=\"gsn\"" in html and "Traceability matrix" in html


def _broken_gate_module(tmp_path: Path) -> Any:
    """The shipped gate with mutant `strict_threshold` (G1's wrong variant) as a real source file."""
    mutant = next(m for m in MUTANTS if m.name == "strict_threshold")
    src = mutant.code().step_src
    path = tmp_path / "broken_gate.py"
    path.write_text(src, encoding="utf-8")
    spec = importlib.util.spec_from_file_location("broken_gate", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    module.__dict__.update({k: v for k, v in vars(sys.modules["argus_kernel.gate"]).items()
                            if not k.startswith("__")})
    spec.loader.exec_module(module)
    return module


def test_a_broken_gate_makes_evidence_fail_and_the_report_shows_the_counterexample(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    broken = _broken_gate_module(tmp_path)
    monkeypatch.setattr(TakeoverGate, "step", broken.step)
    out = tmp_path / "ev"
    code = run_evidence(EvidenceOptions(out=out, steps=("claims",), providers=["gate"], quiet=True))
    assert code == 1
    ev = _load(out)
    g1 = next(c for c in ev["claims"] if c["id"] == "G1")
    assert g1["status"] == "REFUTED" and not g1["holds"]
    cex = g1["counterexamples"][0]
    assert cex["flags"] and cex["outputs"] and "violates G1" in cex["description"]
    assert "claim G1: REFUTED (expected PROVED)" in ev["outcome"]["problems"]
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "G1: REFUTED" in html and "violates G1" in html and "&quot;flags&quot;" in html


def test_an_untested_requirement_is_an_error() -> None:
    tests = {"ran": True, "cases": [{"classname": "tests.t", "name": "test_G1_x", "outcome": "passed",
                                     "requirements": ["G1"]},
                                    {"classname": "tests.t", "name": "test_G2_y", "outcome": "failed",
                                     "requirements": ["G2"]}]}
    rows = {r["id"]: r["status"] for r in _traceability(None, tests)}
    assert rows["G1"] == "covered" and rows["G2"] == "failing" and rows["F-d"] == "untested"


def test_requirement_ids_from_names_and_prose() -> None:
    assert ids_in_name("test_G3_G4_return_after") == ["G3", "G4"]
    assert ids_in_name("test_Fc_no_rear_end") == ["F-c"]
    assert ids_in_name("test_Gate_and_Fcx") == []
    assert ids_in_text("the trace-level claims G1–G6 and F-b") == ["G1", "G2", "G3", "G4", "G5", "G6", "F-b"]


def test_junit_carries_requirement_ids_as_properties(tmp_path: Path) -> None:
    junit = tmp_path / "j.xml"
    subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"--junitxml={junit}",
                    "tests/test_gate.py", "-k", "G3_G4"], cwd=ROOT, check=True, capture_output=True)
    text = junit.read_text(encoding="utf-8")
    assert '<property name="requirement" value="G3"' in text and '<property name="requirement" value="G4"' in text


def test_safety_case_document_is_the_rendered_goal_structure() -> None:
    doc = (ROOT / "docs" / "safety-case.md").read_text(encoding="utf-8")
    assert doc == safety_case.markdown(), "docs/safety-case.md is stale: regenerate it from safety_case.markdown()"
    claims_named = {c for _d, n in safety_case._walk(safety_case.ROOT) for c in n.claims}
    assert {"G1", "F-a", "F-b", "F-c.envelope", "F-c.raw-idm", "F-d"} <= claims_named
