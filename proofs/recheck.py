"""Independent re-check of every SMT query by a second solver, cvc5 (docs/proofs.md "independent re-check";
the proof-trust issue, item 4).

Every query a claim ran keeps its SMT-LIB 2 text (the file the evidence bundle ships). This module hands
each text, unchanged but for the logic declaration cvc5 needs (the narrowest: QF_LIA, QF_NRA or ALL) and
two rewrites of z3's dialect (`(+ x)` with one argument is `x`; `(to_real 2)` of a numeral is `2.0`), to
cvc5 through its own SMT-LIB parser, with a deterministic resource limit per check, and compares the
verdicts:

* ``agree``: cvc5 gives z3's answer (for a text with several ``check-sat``, the combined answer: sat if any
  case is sat, unsat if every case is);
* ``disagree``: cvc5 gives the opposite definite answer. The claim's status becomes UNKNOWN, so `verify`
  fails;
* ``undecided``: cvc5 answers unknown, runs out of its time limit, or cannot parse the text; reported as
  not re-checked, with the count per claim (an honest gap, not a pass).

The two solvers share no code; their agreement on the same file is evidence that neither a z3 bug nor the
way a query was built decides a verdict alone.
"""

from __future__ import annotations

import multiprocessing
import os
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = ["RESOURCE_LIMIT", "Verdict", "apply", "recheck", "recheck_one"]

RESOURCE_LIMIT = 400_000
"""cvc5's resource limit per check-sat (``rlimit-per``): deterministic, unlike a time limit, so the same
query gets the same verdict on every machine and under any load (about 0.5–4 s on the reference machine)."""
SAFETY_TIME_MS = 3_000
"""A time limit per check besides the resource limit, for procedures that do not count resources."""

_REAL_NUMERAL = re.compile(r"\(to_real (\d+)\)")
_UNARY_PLUS = re.compile(r"\(\+ ((?:[^()\s]+)|(?:\((?:[^()]|\([^()]*\))*\)))\)")


@dataclass(frozen=True)
class Verdict:
    """cvc5's answer on one query, compared with z3's."""

    claim: str
    query: str
    z3: str
    cvc5: str  # "sat" | "unsat" | "unknown" | "error: …"
    seconds: float

    @property
    def outcome(self) -> str:
        """"agree", "disagree" or "undecided"."""
        definite = {"sat", "unsat"}
        if self.cvc5 in definite and self.z3 in definite:
            return "agree" if self.cvc5 == self.z3 else "disagree"
        return "undecided"


def _prepare(smt2: str) -> str:
    text = smt2
    for _ in range(3):  # nested unary plus, innermost first
        text = _UNARY_PLUS.sub(r"\1", text)
    text = _REAL_NUMERAL.sub(r"\1.0", text)  # (to_real 2) of a numeral is the real numeral 2.0
    if "(set-logic" not in text:  # the narrowest logic the text needs: cvc5 picks its procedures by it
        ints = re.search(r"\(\)\s+Int\)", text) is not None or "to_real" in text
        reals = "Real" in text
        logic = ("ALL" if ints else "QF_NRA") if reals else "QF_LIA"
        text = f"(set-logic {logic})\n" + text
    if "(check-sat)" not in text:
        text += "\n(check-sat)\n"
    return text


def recheck_one(smt2: str, limit: int = RESOURCE_LIMIT) -> str:
    """cvc5's combined answer on one SMT-LIB text."""
    import cvc5

    tm = cvc5.TermManager()
    solver = cvc5.Solver(tm)
    solver.setOption("incremental", "true")
    solver.setOption("rlimit-per", str(limit))
    # a safety net: some of cvc5's nonlinear procedures do not count resources (a model search ran > 2 min);
    # a check stopped by it is reported as not decided, like one stopped by the resource limit
    solver.setOption("tlimit-per", str(SAFETY_TIME_MS))
    sm = cvc5.SymbolManager(tm)
    parser = cvc5.InputParser(solver, sm)
    answers: list[str] = []
    try:
        parser.setStringInput(cvc5.InputLanguage.SMT_LIB_2_6, _prepare(smt2), "query")
        while True:
            cmd = parser.nextCommand()
            if cmd.isNull():
                break
            out = cmd.invoke(solver, sm).strip()
            if str(cmd).startswith("(check-sat"):
                answers.append(out)
    except Exception as exc:  # the parser or solver refused the text: not re-checked
        return f"error: {str(exc).splitlines()[0][:160] if str(exc) else type(exc).__name__}"
    if not answers:
        return "error: no check-sat"
    if "sat" in answers:
        return "sat"
    if all(a == "unsat" for a in answers):
        return "unsat"
    return "unknown"


def _job(item: tuple[str, str, str, str, int]) -> Verdict:
    claim, name, z3_answer, smt2, limit = item
    t0 = time.perf_counter()
    answer = recheck_one(smt2, limit)
    return Verdict(claim, name, z3_answer, answer, time.perf_counter() - t0)


def recheck(items: Sequence[tuple[str, str, str, str]], *, limit: int = RESOURCE_LIMIT,
            jobs: int | None = None, progress: Callable[[str], None] | None = None) -> list[Verdict]:
    """cvc5 on every (claim id, query name, z3 answer, SMT-LIB text) with a text, in that order (a text
    that occurs more than once, e.g. a query two claims share, is solved once)."""
    items = [it for it in items if it[3]]
    unique: dict[str, int] = {}
    for _c, _n, _a, t in items:
        unique.setdefault(t, len(unique))
    texts = list(unique)
    work = [("", "", "", t, limit) for t in texts]
    workers = max(1, min(jobs if jobs is not None else (os.cpu_count() or 1), len(work) or 1))
    out: list[Verdict] = []
    if workers > 1:
        ctx = multiprocessing.get_context("spawn")
        with ctx.Pool(workers) as pool:
            for k, v in enumerate(pool.imap(_job, work, chunksize=4), 1):
                out.append(v)
                if progress and (k % 100 == 0 or k == len(work)):
                    progress(f"cvc5 re-check: {k}/{len(work)} queries")
    else:
        for k, item in enumerate(work, 1):
            out.append(_job(item))
            if progress and (k % 100 == 0 or k == len(work)):
                progress(f"cvc5 re-check: {k}/{len(work)} queries")
    return [Verdict(c, n, a, out[unique[t]].cvc5, out[unique[t]].seconds) for c, n, a, t in items]


def apply(results: list[Any], verdicts: Sequence[Verdict], *, limit: int = RESOURCE_LIMIT) -> None:
    """Attach the verdicts to each claim (a detail line, and the cvc5 answer on each query); a
    disagreement makes the claim UNKNOWN."""
    import cvc5

    by_claim: dict[str, list[Verdict]] = {}
    for v in verdicts:
        by_claim.setdefault(v.claim, []).append(v)
    for r in results:
        vs = by_claim.get(r.id, [])
        if not vs:
            continue
        answers = {(v.query, v.z3): v for v in vs}
        for q in r.queries:
            v = answers.get((q.name, q.result))
            if v is not None:
                q.second = v.cvc5
        counts = {k: sum(v.outcome == k for v in vs) for k in ("agree", "disagree", "undecided")}
        r.details.append(
            f"independent re-check: cvc5 {cvc5.__version__} on {len(vs)} SMT-LIB queries (resource limit "
            f"{limit:,} per check): {counts['agree']} agree with z3, {counts['disagree']} disagree, "
            f"{counts['undecided']} not decided by cvc5 in its limit (not re-checked)")
        bad = [v for v in vs if v.outcome == "disagree"]
        if bad:
            r.status = "UNKNOWN"
            r.details.insert(0, "z3 and cvc5 DISAGREE on: " + "; ".join(f"{v.query} (z3 {v.z3}, cvc5 {v.cvc5})"
                                                                       for v in bad[:5]))
