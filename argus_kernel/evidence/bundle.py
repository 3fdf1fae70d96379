"""`argus-kernel evidence`: run every source of evidence and write the bundle (issue 7; docs/evidence.md).

Steps (each shows progress on stderr):

1. ``claims``: every provider of `proofs.registry` (G1–G9, F-a, F-b.*, F-c.*, F-d) with the SMT-LIB 2 text of
   every z3 query kept (`smt2/<claim>/NNN-<query>.smt2`, with its result and the solver version).
2. ``tests``: the pytest suite (unit tests and the hypothesis property suites; profile "ci", ``--full``:
   "thorough") with ``--junitxml``; requirement ids are JUnit properties (tests/conftest.py).
3. ``sim``: a closed-loop subset (the paper's four case studies × every ADS stand-in × bare / privileged /
   perturbed; ``--full``: the whole `argus-kernel simulate` default run).
4. ``bench``: every shipped benchmark.

Then: the traceability matrix (requirement → proofs, property suites, tests; an untested requirement is an
error), ``evidence.json`` (validated against ``evidence.schema.json``), ``report.md`` and a self-contained
``report.html`` (plots embedded), and ``manifest.json`` (versions, git commit, SHA-256 of every artifact
and of every source file the claims are about). Exit status 1 when a claim does not have its expected
outcome (a REFUTED that was not expected, an UNKNOWN), a test fails, a requirement is untested, or a
step did not run; 0 otherwise.

Reproducibility: everything measured (durations, benchmark numbers, F-d's step times) sits under keys
named ``timings``; the only other varying field is ``generated_at``. Two runs on the same commit give the
same ``evidence.json`` once those are removed (tests/test_evidence.py).
"""

from __future__ import annotations

import hashlib
import inspect
import json
import os
import platform
import re
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib import metadata, resources
from pathlib import Path
from typing import Any

from argus_kernel.evidence.requirements import REQUIREMENTS, claim_requirement, ids_in_text

__all__ = ["CASE_STUDIES", "STEPS", "EvidenceOptions", "check_manifest", "run_evidence", "strip_varying"]

STEPS = ("claims", "tests", "sim", "bench")
CASE_STUDIES = ("cs1_red_light_runner", "cs2_pedestrian_behind_parked_car", "cs3_stop_sign_ignored",
                "cs4_parked_car_lane_change")
SCHEMA_NAME = "evidence.schema.json"
ROOT = Path(__file__).resolve().parents[2]  # the checkout (tests/, proofs/, docs/ live here)
_VARYING = ("timings", "generated_at")


@dataclass
class EvidenceOptions:
    """What one invocation does. ``steps``: a subset of `STEPS` (a partial bundle reports the rest as not
    run and exits 1). ``providers``: substrings selecting claim providers (None: all)."""

    out: Path
    full: bool = False
    steps: tuple[str, ...] = STEPS
    providers: Sequence[str] | None = None
    sim_scenarios: Sequence[str] | None = None
    jobs: int | None = None
    quiet: bool = False
    progress: Callable[[str], None] | None = None
    extra_pytest_args: Sequence[str] = field(default_factory=tuple)


def strip_varying(obj: Any) -> Any:
    """``obj`` without the keys that may differ between two runs of the same commit."""
    if isinstance(obj, dict):
        return {k: strip_varying(v) for k, v in obj.items() if k not in _VARYING}
    if isinstance(obj, list):
        return [strip_varying(v) for v in obj]
    return obj


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _slug(text: str, n: int = 48) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-")[:n] or "query"


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def _z3_version() -> str:
    import z3

    return str(z3.get_version_string())


def _git() -> dict[str, Any]:
    def git(*args: str) -> str | None:
        try:
            out = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, timeout=30)
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout.strip() if out.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    status = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit, "dirty": bool(status) if status is not None else None}


# --------------------------------------------------------------------------------------------------- claims

def _run_claims(opts: EvidenceOptions, say: Callable[[str], None]) -> list[Any]:
    from argus_kernel.proofs.registry import providers

    chosen = [(n, f) for n, f in providers()
              if not opts.providers or any(p.lower() in n.lower() for p in opts.providers)]
    results: list[Any] = []
    for name, fn in chosen:
        say(f"claims: {name}")
        if "previous" in inspect.signature(fn).parameters:
            results += fn(keep_smt2=True, progress=say, previous=list(results))
        else:
            results += fn(keep_smt2=True, progress=say)
    from argus_kernel.proofs import recheck

    say("claims: independent re-check of every SMT-LIB file by cvc5")
    items = [(r.id, q.name, q.result, q.smt2) for r in results for q in r.queries]
    recheck.apply(results, recheck.recheck(items, progress=say))
    return results


def canonical_smt2(text: str) -> str:
    """z3's SMT-LIB 2 text with its let-variables (``$x123``, ``?x45``) and fresh constants (``sqrt!194``),
    which z3 numbers from process-wide counters, renumbered by first appearance, so the same query gives
    the same file in every run (the text is printed in a fresh context already, `proofs.claims.smt2_of`)."""
    names: dict[str, str] = {}
    counts: dict[str, int] = {}

    def rename(m: re.Match[str]) -> str:
        tok = m.group(0)
        if tok not in names:
            stem = tok[0] + "x" if tok[0] in "$?" else tok.rsplit("!", 1)[0] + "!"
            counts[stem] = counts.get(stem, 0) + 1
            names[tok] = f"{stem}{counts[stem]}"
        return names[tok]

    return re.sub(r"[$?]x\d+\b|\b[A-Za-z_][\w.]*!\d+\b", rename, text)


def _write_smt2(results: list[Any], out: Path, solver: str) -> dict[str, list[dict[str, Any]]]:
    index: dict[str, list[dict[str, Any]]] = {}
    for res in results:
        rows: list[dict[str, Any]] = []
        for k, q in enumerate(res.queries):
            row: dict[str, Any] = {"name": q.name, "result": q.result, "cvc5": q.second or None,
                                   "timings": {"seconds": q.seconds}}
            if q.smt2:
                rel = Path("smt2") / _slug(res.id, 32) / f"{k:03d}-{_slug(q.name)}.smt2"
                path = out / rel
                path.parent.mkdir(parents=True, exist_ok=True)
                header = (f"; claim: {res.id}\n; query: {q.name}\n; result: {q.result}\n; solver: z3 {solver}\n"
                          f"; re-check: cvc5 answered {q.second or 'nothing (not re-checked)'}\n"
                          f"; replay: z3 {rel.name}  (expect '{q.result}')\n")
                body = canonical_smt2(q.smt2)
                path.write_text(header + body + ("" if body.endswith("\n") else "\n"), encoding="utf-8")
                row["file"] = rel.as_posix()
                row["sha256"] = _sha256(path)
            rows.append(row)
        index[res.id] = rows
    return index


def _claim_json(res: Any, queries: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        "id": res.id, "requirement": claim_requirement(res.id), "statement": res.statement,
        "status": res.status, "expected": res.expected, "holds": res.holds, "bound": res.bound,
        "assumptions": list(res.assumptions), "method": res.method,
        "counterexamples": json.loads(json.dumps(res.counterexamples, default=str)),
        "details": list(res.details), "artifacts": list(res.artifacts), "queries": queries,
        "timings": {"seconds": res.seconds, **({"measurements": res.measurements} if res.measurements else {})},
    }


# ---------------------------------------------------------------------------------------------------- tests

def _property_files() -> set[str]:
    """Test modules that run the hypothesis property suites (they import `properties` or hypothesis)."""
    out: set[str] = set()
    for f in sorted((ROOT / "tests").glob("test_*.py")):
        src = f.read_text(encoding="utf-8")
        if "from properties" in src or "import properties" in src or "hypothesis" in src:
            out.add(f"tests.{f.stem}")
    return out


def _run_tests(opts: EvidenceOptions, out: Path, say: Callable[[str], None]) -> dict[str, Any]:
    if not (ROOT / "tests").is_dir():
        return {"ran": False, "reason": f"no tests/ folder next to the package ({ROOT})", "cases": [],
                "summary": {"passed": 0, "failed": 0, "skipped": 0, "errors": 0}}
    import importlib.util

    missing = [m for m in ("shapely", "mypy", "ruff") if importlib.util.find_spec(m) is None]
    if missing:
        return {"ran": False, "reason": f"the test extra is not installed (missing {', '.join(missing)}): "
                "pip install -e '.[test]'", "cases": [], "summary": {"passed": 0, "failed": 0, "skipped": 0,
                                                                      "errors": 0}}
    junit = out / "junit.xml"
    env = dict(os.environ, ARGUS_HYPOTHESIS_PROFILE="thorough" if opts.full else "ci")
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"--junitxml={junit}",
           "-o", "junit_family=xunit2", *opts.extra_pytest_args, "tests"]
    say(f"tests: {' '.join(cmd[1:])} (hypothesis profile {env['ARGUS_HYPOTHESIS_PROFILE']})")
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert proc.stdout is not None
    tail: list[str] = []
    for line in proc.stdout:
        tail = ([*tail, line.rstrip("\n")])[-40:]
        if not opts.quiet:
            sys.stderr.write(line)
    code = proc.wait()
    seconds = time.perf_counter() - t0
    cases = _parse_junit(junit) if junit.exists() else []
    props = _property_files()
    for c in cases:
        c["suite"] = "property" if c["classname"] in props else "unit"
    summary = {k: sum(1 for c in cases if c["outcome"] == k) for k in ("passed", "failed", "skipped", "errors")}
    return {"ran": True, "exit_code": code, "summary": summary, "cases": cases,
            "profile": env["ARGUS_HYPOTHESIS_PROFILE"], "tail": tail if code else [],
            "timings": {"seconds": seconds}}


def _parse_junit(path: Path) -> list[dict[str, Any]]:
    cases: list[dict[str, Any]] = []
    for tc in ET.parse(path).getroot().iter("testcase"):
        outcome = "passed"
        message = ""
        for child in tc:
            if child.tag in ("failure", "error"):
                outcome = "failed" if child.tag == "failure" else "errors"
                message = (child.get("message") or "")[:500]
            elif child.tag == "skipped":
                outcome = "skipped"
        reqs = [p.get("value", "") for p in tc.iter("property") if p.get("name") == "requirement"]
        cases.append({"classname": tc.get("classname", ""), "name": tc.get("name", ""), "outcome": outcome,
                      "requirements": reqs, "message": message,
                      "timings": {"seconds": float(tc.get("time") or 0.0)}})
    cases.sort(key=lambda c: (c["classname"], c["name"]))
    return cases


# ------------------------------------------------------------------------------------------- closed loop

def _run_sim(opts: EvidenceOptions, out: Path, say: Callable[[str], None]) -> tuple[dict[str, Any], list[Any]]:
    from argus_kernel.sim.ads import ADS_NAMES
    from argus_kernel.sim.metrics import summarise
    from argus_kernel.sim.perception import PERCEPTION_MODES
    from argus_kernel.sim.report import write_report
    from argus_kernel.sim.scenario import load_scenarios
    from argus_kernel.sim.simulate import build_specs, run_specs
    from argus_kernel.sim.tables import markdown

    names = None if opts.full else list(opts.sim_scenarios or CASE_STUDIES)
    scenarios = load_scenarios(names)
    specs = build_specs(scenarios, list(ADS_NAMES), list(PERCEPTION_MODES))
    say(f"closed loop: {len(scenarios)} scenarios × {len(ADS_NAMES)} ADS → {len(specs)} runs")
    t0 = time.perf_counter()
    runs = run_specs(specs, jobs=opts.jobs, quiet=opts.quiet)
    seconds = time.perf_counter() - t0
    write_report(runs, out / "closed_loop", command="argus-kernel simulate" + ("" if opts.full else
                 " --scenarios " + " ".join(names or [])), plots=True, rollout_plots="all")
    summary = summarise(runs)
    fc = summary["mitigator_collisions"]
    return ({"scope": "full" if opts.full else "subset", "scenarios": [s.name for s in scenarios],
             "runs": len(runs), "summary": summary, "markdown": markdown(summary),
             "fc_premise_collisions": fc.get("count_fc_premise", 0) - fc.get(
                 "count_fc_premise_without_augmentation", 0),
             "timings": {"seconds": seconds, "wall_s_per_run": [r["timing"]["wall_s"] for r in runs]}}, runs)


# ------------------------------------------------------------------------------------------------- bench

def _run_bench(say: Callable[[str], None]) -> dict[str, Any]:
    import importlib

    from argus_kernel.benchmarks import BENCHMARKS

    results: dict[str, Any] = {}
    for name in BENCHMARKS:
        say(f"bench: {name}")
        results[name] = importlib.import_module(f"argus_kernel.benchmarks.{name}").run()
    return {"components": list(BENCHMARKS), "timings": results}


# -------------------------------------------------------------------------------------------- traceability

def _property_suites() -> dict[str, list[str]]:
    """properties/*.py module → the requirement ids its docstring names."""
    out: dict[str, list[str]] = {}
    for f in sorted((ROOT / "properties").glob("*.py")):
        if f.name == "__init__.py":
            continue
        src = f.read_text(encoding="utf-8")
        m = re.match(r'\s*(?:"""|\'\'\')(.*?)(?:"""|\'\'\')', src, re.S)
        out[f"properties/{f.name}"] = ids_in_text(m.group(1) if m else "")
    return out


def _traceability(claims: list[dict[str, Any]] | None, tests: dict[str, Any] | None) -> list[dict[str, Any]]:
    suites = _property_suites() if (ROOT / "properties").is_dir() else {}
    rows: list[dict[str, Any]] = []
    for req in REQUIREMENTS:
        proofs = [{"id": c["id"], "status": c["status"], "holds": c["holds"]}
                  for c in claims or [] if c["requirement"] == req.id]
        cases = [c for c in (tests or {}).get("cases", []) if req.id in c["requirements"]]
        passed = [f"{c['classname']}::{c['name']}" for c in cases if c["outcome"] == "passed"]
        failed = [f"{c['classname']}::{c['name']}" for c in cases if c["outcome"] in ("failed", "errors")]
        props = sorted(k for k, ids in suites.items() if req.id in ids)
        if tests is None or not tests.get("ran"):
            status = "not run"
        elif failed or any(not p["holds"] for p in proofs):
            status = "failing"
        elif not passed:
            status = "untested"
        else:
            status = "covered"
        rows.append({"id": req.id, "title": req.title, "spec": req.spec, "proofs": proofs,
                     "property_suites": props, "tests": {"passed": passed, "failed": failed}, "status": status})
    return rows


# ------------------------------------------------------------------------------------------------- manifest

def _source_files(claims: list[dict[str, Any]]) -> list[str]:
    files: set[str] = set()
    for pkg in ("argus_kernel", "proofs", "properties", "benchmarks"):
        files |= {p.relative_to(ROOT).as_posix() for p in (ROOT / pkg).rglob("*.py") if "__pycache__" not in p.parts}
    files |= {p.relative_to(ROOT).as_posix() for p in (ROOT / "argus_kernel" / "sim" / "scenarios").glob("*.toml")}
    for c in claims:
        for a in c.get("artifacts", []):
            if (ROOT / a).is_file():
                files.add(a)
    return sorted(files)


def _manifest(out: Path, claims: list[dict[str, Any]], versions: dict[str, Any], git: dict[str, Any]) -> dict[str, Any]:
    artifacts = {p.relative_to(out).as_posix(): _sha256(p) for p in sorted(out.rglob("*"))
                 if p.is_file() and p.name != "manifest.json"}
    sources = {f: _sha256(ROOT / f) for f in _source_files(claims)}
    return {"schema": "argus-kernel-manifest/1", "generated_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "git": git, "versions": versions, "artifacts": artifacts, "sources": sources}


def check_manifest(out: str | Path) -> list[str]:
    """Every file the manifest of ``out`` lists, re-hashed: the mismatches (empty: all verify)."""
    out = Path(out)
    man = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    bad: list[str] = []
    for base, entries, label, why in ((out, man["artifacts"], "", ""),
                                      (ROOT, man["sources"], "source ",
                                       " (the checkout changed since the bundle was written)")):
        for rel, digest in entries.items():
            p = base / rel
            if not p.is_file():
                bad.append(f"{label}{rel}: missing")
            elif _sha256(p) != digest:
                bad.append(f"{label}{rel}: SHA-256 differs{why}")
    return bad


# ---------------------------------------------------------------------------------------------------- main

def run_evidence(opts: EvidenceOptions) -> int:
    """Run the steps, write the bundle into ``opts.out`` and return the exit status (module docstring)."""
    from argus_kernel.evidence.report import write_reports

    start = time.perf_counter()

    def say(msg: str) -> None:
        if opts.progress is not None:
            opts.progress(msg)
        elif not opts.quiet:
            print(f"[{time.perf_counter() - start:6.1f} s] {msg}", file=sys.stderr, flush=True)

    out = opts.out
    out.mkdir(parents=True, exist_ok=True)
    if (out / "smt2").is_dir():  # a previous bundle's queries must not survive into this one
        import shutil

        shutil.rmtree(out / "smt2")
    step_times: dict[str, float] = {}
    solver = _z3_version()
    claims: list[dict[str, Any]] | None = None
    if "claims" in opts.steps:
        t0 = time.perf_counter()
        results = _run_claims(opts, say)
        index = _write_smt2(results, out, solver)
        claims = [_claim_json(r, index[r.id]) for r in results]
        step_times["claims"] = time.perf_counter() - t0
    tests: dict[str, Any] | None = None
    if "tests" in opts.steps:
        t0 = time.perf_counter()
        tests = _run_tests(opts, out, say)
        step_times["tests"] = time.perf_counter() - t0
    closed: dict[str, Any] | None = None
    runs: list[Any] = []
    if "sim" in opts.steps:
        t0 = time.perf_counter()
        closed, runs = _run_sim(opts, out, say)
        step_times["sim"] = time.perf_counter() - t0
    bench: dict[str, Any] | None = None
    if "bench" in opts.steps:
        t0 = time.perf_counter()
        bench = _run_bench(say)
        step_times["bench"] = time.perf_counter() - t0

    trace = _traceability(claims, tests)
    problems: list[str] = [f"step not run: {s}" for s in STEPS if s not in opts.steps]
    if opts.providers and claims is not None:
        problems.append(f"claims restricted to providers {list(opts.providers)}")
    for c in claims or []:
        if not c["holds"]:
            problems.append(f"claim {c['id']}: {c['status']} (expected {c['expected']})")
    if tests is not None:
        if not tests.get("ran"):
            problems.append(f"tests did not run: {tests.get('reason')}")
        problems += [f"test failed: {c['classname']}::{c['name']}" for c in tests["cases"]
                     if c["outcome"] in ("failed", "errors")]
        if tests.get("ran") and tests.get("exit_code") not in (0, None) and not any(
                c["outcome"] in ("failed", "errors") for c in tests["cases"]):
            problems.append(f"pytest exited with {tests.get('exit_code')}")
    for row in trace:
        if row["status"] in ("untested", "failing"):
            problems.append(f"requirement {row['id']}: {row['status']}")
    if closed is not None and closed["fc_premise_collisions"]:
        problems.append(f"closed loop: {closed['fc_premise_collisions']} mitigator collisions with F-c's premise "
                        "holding (F-c contradicted in closed loop)")
    from argus_kernel.config import KernelConfig

    versions = {"python": platform.python_version(), "implementation": platform.python_implementation(),
                "platform": platform.platform(), "z3": solver,
                **{d: _version(d) for d in ("argus-kernel", "numpy", "casadi", "hypothesis", "pytest",
                                            "matplotlib", "jsonschema", "markdown")}}
    git = _git()
    evidence: dict[str, Any] = {
        "schema": "argus-kernel-evidence/1",
        "generated_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "command": {"full": opts.full, "steps": list(opts.steps), "providers": list(opts.providers or []),
                    "sim_scenarios": list(opts.sim_scenarios or [])},
        "git": git, "versions": versions,
        "config": {"paper": KernelConfig.paper().to_json(), "digest": KernelConfig.paper().digest()},
        "requirements": trace,
        "claims": claims,
        "tests": tests,
        "closed_loop": {k: v for k, v in closed.items() if k != "markdown"} if closed else None,
        "benchmarks": bench,
        "safety_case": _safety_case_json(claims, trace, closed),
        "outcome": {"ok": not problems, "problems": problems},
        "timings": {"steps": step_times, "total_seconds": time.perf_counter() - start},
    }
    _validate(evidence)
    (out / "evidence.json").write_text(json.dumps(evidence, indent=1, sort_keys=True, ensure_ascii=False) + "\n",
                                       encoding="utf-8")
    schema_src = resources.files("argus_kernel.evidence") / SCHEMA_NAME
    (out / SCHEMA_NAME).write_text(schema_src.read_text(encoding="utf-8"), encoding="utf-8")
    say("report: report.md, report.html")
    write_reports(evidence, closed.get("markdown") if closed else None, runs, out)
    manifest = _manifest(out, claims or [], versions, git)
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    say(f"{'OK' if not problems else 'FAILED'}: {len(problems)} problem(s); bundle in {out}")
    for p in problems:
        say(f"  - {p}")
    return 0 if not problems else 1


def _safety_case_json(claims: list[dict[str, Any]] | None, trace: list[dict[str, Any]],
                      closed: dict[str, Any] | None) -> dict[str, Any]:
    from argus_kernel.evidence import safety_case as sc

    def node(n: sc.Node) -> dict[str, Any]:
        return {"id": n.id, "kind": n.kind, "text": n.text, "claims": list(n.claims), "artifact": n.artifact,
                "children": [node(c) for c in n.children]}

    return {"root": node(sc.ROOT), "assumptions": [{"id": a, "text": t} for a, t in sc.ASSUMPTIONS],
            "limitations": list(sc.LIMITATIONS), "status": evidence_status(claims, trace, closed)}


def evidence_status(claims: list[dict[str, Any]] | None, trace: list[dict[str, Any]],
                    closed: dict[str, Any] | None) -> dict[str, str]:
    """Status per evidence name of the safety case: claim ids, requirement ids without a claim of their own,
    and ``closed_loop``."""
    status = {c["id"]: c["status"] for c in claims or []}
    for row in trace:
        status.setdefault(row["id"], {"covered": "OK", "not run": "not run"}.get(row["status"], "FAILED"))
    if closed is not None:
        status["closed_loop"] = "OK" if not closed["fc_premise_collisions"] else "FAILED"
    return status


def _validate(evidence: dict[str, Any]) -> None:
    import jsonschema

    schema = json.loads((resources.files("argus_kernel.evidence") / SCHEMA_NAME).read_text(encoding="utf-8"))
    jsonschema.validate(json.loads(json.dumps(evidence, default=str)), schema)
