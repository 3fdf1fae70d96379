"""Every verification claim `argus-kernel verify` runs, in report order (SPEC §2, §5 requirement ids)."""

from __future__ import annotations

import inspect
from collections.abc import Callable

from argus_kernel.proofs.claims import ClaimResult
from argus_kernel.proofs.gate_proofs import run_gate_claims
from argus_kernel.proofs.monitor_claims import run_monitor_claims

__all__ = ["Provider", "claim_selects", "providers", "providers_for", "run_all"]

Provider = Callable[..., list[ClaimResult]]


def providers() -> list[tuple[str, Provider]]:
    """(name, function) for each group of claims; each function takes keep_smt2= and progress=."""
    from argus_kernel.proofs.enlargement import run_enlargement_claim
    from argus_kernel.proofs.fa_claim import run_fa_claim
    from argus_kernel.proofs.fc_proofs import run_fc_claims
    from argus_kernel.proofs.fd_claim import run_fd_claim
    from argus_kernel.proofs.g0_proofs import run_g0_claims

    return [
        ("takeover gate G1–G9", run_gate_claims),
        ("initial state F-a", run_fa_claim),
        ("hazard monitor F-b", run_monitor_claims),
        ("enlargement sufficiency F-b.enlargement", run_enlargement_claim),
        ("mitigator F-c", run_fc_claims),
        ("composed safety G0", run_g0_claims),
        ("gate latency F-d", run_fd_claim),
    ]


def claim_selects(selector: str, claim_id: str) -> bool:
    """Whether ``selector`` (an id such as ``G9``, ``F-c.envelope``, or a family such as ``F-c``) names the
    claim ``claim_id``."""
    return claim_id == selector or claim_id.startswith(selector + ".")


def _prefixes(sel: str) -> tuple[str, ...] | None:
    """The provider-name prefixes that report the claims ``sel`` selects (F-d needs G1 in the same run)."""
    if sel == "G0" or sel.startswith("G0."):
        return ("composed safety",)
    if len(sel) == 2 and sel[0] == "G" and sel[1] in "123456789":
        return ("takeover gate",)
    if sel == "F-a":
        return ("initial state",)
    if sel == "F-b":
        return ("hazard monitor", "enlargement")
    if sel == "F-b.enlargement":
        return ("enlargement",)
    if sel.startswith("F-b."):
        return ("hazard monitor",)
    if sel == "F-c" or sel.startswith("F-c."):
        return ("mitigator",)
    if sel == "F-d":
        return ("takeover gate", "gate latency")
    return None


def providers_for(selectors: list[str]) -> list[str]:
    """The names of the providers needed for ``selectors``; ValueError for a selector no claim can have."""
    names = [name for name, _ in providers()]
    need: set[str] = set()
    for sel in selectors:
        prefixes = _prefixes(sel)
        if prefixes is None:
            raise ValueError(f"unknown claim {sel!r}: give ids such as G0 … G9, F-a, F-b.eventual, F-c.envelope, "
                             "F-d, or a family such as F-b, F-c")
        need |= {n for n in names if n.startswith(prefixes)}
    return [n for n in names if n in need]


def run_all(*, keep_smt2: bool = False, progress: Callable[[str], None] | None = None,
            only: list[str] | None = None, recheck: bool = False) -> list[ClaimResult]:
    """Every claim (``only``: the providers of these names, in report order). With ``recheck``, every
    query's SMT-LIB text is kept and re-checked by cvc5 (`proofs.recheck`); a disagreement makes its claim
    UNKNOWN."""
    results: list[ClaimResult] = []
    keep = keep_smt2 or recheck
    for _name, fn in providers():
        if only is not None and _name not in only:
            continue
        if "previous" in inspect.signature(fn).parameters:
            results += fn(keep_smt2=keep, progress=progress, previous=list(results))
        else:
            results += fn(keep_smt2=keep, progress=progress)
    if recheck:
        from argus_kernel.proofs import recheck as second

        items = [(r.id, q.name, q.result, q.smt2) for r in results for q in r.queries]
        second.apply(results, second.recheck(items, progress=progress))
        if not keep_smt2:
            for r in results:
                for q in r.queries:
                    q.smt2 = ""
    return results
