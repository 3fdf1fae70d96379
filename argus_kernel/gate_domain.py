"""The parameter domain of the takeover gate (SPEC §2; proved in `proofs/gate_proofs.py`).

The SPEC's domain is M, N, R ≥ 1 and 1 ≤ l ≤ M. Inside it the proofs derive two exact conditions:

* G6 (no chatter: right after a return to ADS, no takeover without new hazard flags) holds iff R ≥ M − l.
  For R < M − l a return can leave l ones in the older part of the collision window; the next hazard-free
  step completes the window and fires a takeover (witness trace in the evidence).
* G5 (control = ADS ⇒ condition 3 false after the step) holds iff R ≥ M − l + 1. At R = M − l the
  return step itself ends with count(Bc) = l while control is ADS (witness trace in the evidence).

The kernel accepts exactly the parameters for which every gate claim G1–G8 holds: R ≥ M − l + 1.
This is one value stricter than the exact G6 condition; the rejection message says which claim fails.
"""

from __future__ import annotations

__all__ = ["gate_domain_violation"]


def gate_domain_violation(M: object, N: object, R: object, l: object) -> tuple[str, str] | None:
    """Return (field, rule) for the first violated gate-domain rule, or None when (M, N, R, l) is admissible."""
    for name, value in (("M", M), ("N", N), ("R", R), ("l", l)):
        if isinstance(value, bool) or not isinstance(value, int):
            return name, f"{name} must be an int, got {type(value).__name__}"
    assert isinstance(M, int) and isinstance(N, int) and isinstance(R, int) and isinstance(l, int)
    for name, value in (("M", M), ("N", N), ("R", R)):
        if value < 1:
            return name, f"{name} must be ≥ 1 (SPEC §2), got {value}"
    if not 1 <= l <= M:
        return "l", f"l must satisfy 1 ≤ l ≤ M (SPEC §2), got l={l}, M={M}"
    if R < M - l:
        return "R", (
            f"R must be ≥ M − l = {M - l} or the gate chatters (G6: a return to ADS can be followed by a "
            f"takeover without new hazard flags), got R={R}"
        )
    if R < M - l + 1:
        return "R", (
            f"R must be ≥ M − l + 1 = {M - l + 1}, or the invariant G5 fails at the return step "
            f"(count(Bc) can still be ≥ l while control is ADS), got R={R}"
        )
    return None
