"""The record every verification claim produces (consumed by `argus-kernel verify` and the evidence bundle)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Literal

Status = Literal["PROVED", "REFUTED", "UNKNOWN", "EVIDENCED"]

__all__ = ["ClaimResult", "SmtQuery", "Status", "smt2_of"]


def smt2_of(solver: Any, *, sexpr: bool = False) -> str:
    """The SMT-LIB 2 text of ``solver``'s assertions, printed from a copy in a fresh z3 context: z3 decides
    which subterms to ``let``-bind from reference counts in the context, so printing in the proof's own
    context would make the text depend on everything the process built before (the evidence bundle needs
    the same file for the same query in every run)."""
    import z3

    ctx = z3.Context()
    fresh = z3.Solver(ctx=ctx)
    for a in solver.assertions():
        fresh.add(a.translate(ctx))
    return str(fresh.sexpr() if sexpr else fresh.to_smt2())


@dataclass
class SmtQuery:
    """One solver query, kept for the evidence bundle (SMT-LIB 2 text and the answer)."""

    name: str
    result: str  # "unsat" | "sat" | "unknown"
    seconds: float
    smt2: str = ""
    second: str = ""  # the independent re-check's answer (cvc5, `proofs.recheck`), "" if not re-checked


@dataclass
class ClaimResult:
    """The outcome of one requirement-level claim (SPEC §2, §5 ids: G1…G8, F-a, F-b, F-c.*, F-d).

    `expected` is the status the project expects; `holds` is True when the outcome matches it (a claim
    whose expected outcome is a refutation holds when it is REFUTED with a counterexample).
    """

    id: str
    statement: str
    status: Status
    expected: Status
    seconds: float
    bound: str
    assumptions: list[str]
    method: str = ""
    counterexamples: list[dict[str, Any]] = field(default_factory=list)
    details: list[str] = field(default_factory=list)
    queries: list[SmtQuery] = field(default_factory=list)
    artifacts: list[str] = field(default_factory=list)
    #: measured values (timings on the machine that ran the claim): kept apart from the deterministic
    #: fields so that two runs of the same commit give the same evidence apart from measurements
    measurements: dict[str, Any] = field(default_factory=dict)

    @property
    def holds(self) -> bool:
        """Whether the outcome is the expected one (``status == expected``)."""
        return self.status == self.expected

    def to_json(self, *, with_smt2: bool = False) -> dict[str, Any]:
        """The fields as a dict, plus ``holds``; each query's ``smt2`` text only when ``with_smt2``."""
        d = asdict(self)
        d["holds"] = self.holds
        d["queries"] = [
            {k: v for k, v in asdict(q).items() if with_smt2 or k != "smt2"} for q in self.queries
        ]
        return d
