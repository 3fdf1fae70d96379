"""F-a initial safety (SPEC §5): s_0 ∈ Φ_safe is an *assumption*; the kernel checks it at its first frame and
reports it in ``record["initial_state"]`` without acting on it. EVIDENCED: the check is run on a first
frame inside Φ_safe and on one outside it (a leader too close for the speed), and must say so, naming the
leader; a wrong check (one that always reports "holds") is rejected by the second scene."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from argus_kernel.proofs.claims import ClaimResult, Status

__all__ = ["run_fa_claim"]


def _first_record(gap: float, speed: float) -> dict[str, Any]:
    from argus_kernel.kernel import ArgusKernel
    from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory

    lead = Actor("lead", ActorKind.VEHICLE, 4.9 / 2 + gap + 4.6 / 2, 0.0, 0.0, 0.0, 4.6, 1.9)
    ego = EgoState(0.0, 0.0, 0.0, speed)
    plan = Trajectory([(2.0 * (k + 1), 0.0) for k in range(20)], speed)
    frame = Frame(0, ego, plan, Scene((lead,), (), (), 13.9), NavPoint(40.0, 0.0, 0.0))
    record: dict[str, Any] = ArgusKernel().step(frame).record["initial_state"]
    return record


def run_fa_claim(*, keep_smt2: bool = False, progress: Callable[[str], None] | None = None) -> list[ClaimResult]:
    """F-a (SPEC §5): ONE `ClaimResult` "F-a", EVIDENCED when the kernel's first-frame check reports s_0 ∈ Φ_safe
    for a first frame inside it (8 m/s, 40 m behind a stopped car) and not for one outside it (3 m), naming the
    leader; else REFUTED. `keep_smt2` is accepted for the registry's interface (no SMT queries here)."""
    if progress:
        progress("F-a: the first-frame check of s_0 ∈ Φ_safe")
    t0 = time.perf_counter()
    inside = _first_record(gap=40.0, speed=8.0)  # 8 m/s, 40 m behind a stopped car: in Φ_safe
    outside = _first_record(gap=3.0, speed=8.0)  # 3 m: not in Φ_safe
    ok_in = inside.get("checked") is True and inside.get("holds") is True
    ok_out = outside.get("checked") is True and outside.get("holds") is False and \
        outside.get("outside_phi_safe") == ["lead"]
    status: Status = "EVIDENCED" if ok_in and ok_out else "REFUTED"
    return [ClaimResult(
        id="F-a", statement="s_0 ∈ Φ_safe is an assumption: the kernel checks it at its first frame against every "
        "leader along the ADS path and reports it (record['initial_state']), without acting on it.",
        status=status, expected="EVIDENCED", seconds=time.perf_counter() - t0,
        bound="the check itself on two first frames (inside and outside Φ_safe); the assumption is the "
        "integrator's to meet",
        assumptions=["Φ_safe as in argus_kernel/envelope.py phi_safe with the configured b_ego, B_lead, a_max, "
                     "margin and dt."],
        method="execution of ArgusKernel.step on constructed first frames",
        counterexamples=[] if status == "EVIDENCED" else [{"inside": inside, "outside": outside}],
        details=[f"inside Φ_safe (8 m/s, 40 m gap to a stopped car): {inside}",
                 f"outside Φ_safe (8 m/s, 3 m gap): {outside}"],
        artifacts=["argus_kernel/kernel.py", "argus_kernel/envelope.py", "proofs/fa_claim.py"],
    )]
