"""Every verification claim `argus-kernel verify` runs, in report order (SPEC §2, §5 requirement ids)."""

from __future__ import annotations

import inspect
from collections.abc import Callable

from proofs.claims import ClaimResult
from proofs.gate_proofs import run_gate_claims
from proofs.monitor_claims import run_monitor_claims

__all__ = ["Provider", "providers", "run_all"]

Provider = Callable[..., list[ClaimResult]]


def providers() -> list[tuple[str, Provider]]:
    """(name, function) for each group of claims; each function takes keep_smt2= and progress=."""
    from proofs.enlargement import run_enlargement_claim
    from proofs.fa_claim import run_fa_claim
    from proofs.fc_proofs import run_fc_claims
    from proofs.fd_claim import run_fd_claim

    return [
        ("takeover gate G1–G9", run_gate_claims),
        ("initial state F-a", run_fa_claim),
        ("hazard monitor F-b", run_monitor_claims),
        ("enlargement sufficiency F-b.enlargement", run_enlargement_claim),
        ("mitigator F-c", run_fc_claims),
        ("gate latency F-d", run_fd_claim),
    ]


def run_all(*, keep_smt2: bool = False, progress: Callable[[str], None] | None = None) -> list[ClaimResult]:
    results: list[ClaimResult] = []
    for _name, fn in providers():
        if "previous" in inspect.signature(fn).parameters:
            results += fn(keep_smt2=keep_smt2, progress=progress, previous=list(results))
        else:
            results += fn(keep_smt2=keep_smt2, progress=progress)
    return results
