"""F-d gate latency (SPEC §5): G1 (zero-latency takeover, proved in the same `verify` run) together with
the measured worst-case `ArgusKernel.step` time against the 50 ms frame — EVIDENCED, with the machine."""

from __future__ import annotations

import time
from collections.abc import Callable

from argus_kernel.proofs.claims import ClaimResult, Status

__all__ = ["run_fd_claim"]


def run_fd_claim(*, keep_smt2: bool = False, progress: Callable[[str], None] | None = None,
                 previous: list[ClaimResult] | None = None) -> list[ClaimResult]:
    """F-d (SPEC §5): ONE `ClaimResult` "F-d", EVIDENCED when G1 is PROVED in `previous` (the claims run before)
    and the worst measured `ArgusKernel.step` time (benchmarks/kernel.py, 80 frames, least of 5 runs per frame) is
    ≤ 10 % of the 50 ms frame; else REFUTED. `keep_smt2` is accepted for the registry's interface."""
    from argus_kernel.benchmarks.kernel import FRAME_MS, run

    if progress:
        progress("F-d: measuring ArgusKernel.step (16 and 64 actors; the ADS in control, the mitigator rerouting, "
                 "the mitigator answering a crossing collider)")
    t0 = time.perf_counter()
    # every frame the least of five repetitions of the same deterministic computation: the worst frame of
    # the code path, without the time other processes and the scheduler add (benchmarks/kernel.py)
    bench = run(frames=80, repeat=5)
    rows: dict[tuple[int, str], dict[str, float]] = {}
    for r in bench["rows"]:
        if "step_ms" in r:
            rows[(int(r["actors"]), str(r["control"]))] = {k: float(r["step_ms"][k]) for k in ("median", "p99", "max")}
    worst = max(v["max"] for v in rows.values())
    g1 = next((r for r in previous or [] if r.id == "G1"), None)
    g1_ok = g1 is not None and g1.status == "PROVED"
    far_below = worst <= FRAME_MS / 10.0
    status: Status = "EVIDENCED" if g1_ok and far_below else "REFUTED"
    return [ClaimResult(
        id="F-d", statement="If the ADS drives and a takeover is necessary, the gate switches control in the "
        "same frame (G1) and the whole kernel step takes far less than one frame (≤ 10 % of 50 ms).",
        status=status, expected="EVIDENCED", seconds=time.perf_counter() - t0,
        bound=f"worst ArgusKernel.step time ≤ {FRAME_MS / 10.0:g} ms (10 % of the {FRAME_MS:g} ms frame) on the "
        "machine that ran the claim; the measured values are in `measurements`",
        assumptions=["G1 as proved in this run (" + (g1.status if g1 else "not run") + ").",
                     "Timing is a measurement on this machine, not a bound: 16 and 64 actors, 80 frames per mode, "
                     "the ADS in control (ADS), the mitigator rerouting around a parked car (MITIGATOR) and the "
                     "mitigator also answering a crossing car with the collider response, up to four candidate "
                     "predictions a frame (RESPONSE) (benchmarks/kernel.py); each frame's time is the least "
                     "of 5 repetitions of the same computation, the worst is the maximum over the frames.",
                     "Not covered: inputs the bench does not contain (hostile inputs have their own 50 ms bound, "
                     "`argus-kernel bench hostile`), other machines, a loaded machine."],
        method="z3 (G1) + measurement (argus-kernel bench kernel)",
        details=[f"{n} actors, {c}" for n, c in sorted(rows)],
        artifacts=["benchmarks/kernel.py", "argus_kernel/kernel.py"],
        measurements={"machine": bench["machine"], "worst_step_ms": worst, "repeat": bench["repeat"],
                      "float_path": bench["float_path"],
                      "frame_fraction": worst / FRAME_MS,
                      "rows": [{"actors": n, "control": c, **rows[(n, c)]} for n, c in sorted(rows)]},
    )]
