"""F-d gate latency (SPEC §5; docs/specification.md §5, §6 "bounded work"), in two parts.

The claim part, the same on every machine: G1 (zero-latency takeover, proved in the same `verify` run) and
the step's bounded work whatever the input (`fd_work`: declared counts, A*'s expansion budget). F-d is
EVIDENCED when both hold, REFUTED when either fails.

The measured part: the `ArgusKernel.step` time (benchmarks/kernel.py) per mode with median, p99 and worst,
the machine, its load average, the deterministic work per step (function calls, `step_calls`), and whether
the worst step met the 5 ms target (10 % of the 50 ms frame). A time on a shared machine varies with what
else the host runs (the same code measured 4.4 to 6.6 ms there), so it is reported, not judged: the status
does not depend on it. On the machine a user deploys on, `argus-kernel bench kernel --bound-ms 5` judges it
(exit 1 over the bound).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

from argus_kernel.proofs.claims import ClaimResult, Status

__all__ = ["run_fd_claim"]


def _load() -> list[float]:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:  # not every platform has it
        return []


def run_fd_claim(*, keep_smt2: bool = False, progress: Callable[[str], None] | None = None,
                 previous: list[ClaimResult] | None = None) -> list[ClaimResult]:
    """F-d (module docstring): ONE `ClaimResult` "F-d", EVIDENCED when G1 is PROVED in `previous` (the claims
    run before) and every bounded-work check holds, else REFUTED; the step times (80 frames per mode, each
    the least of 5 runs) are its `measurements`. `keep_smt2` is accepted for the registry's interface."""
    from argus_kernel.benchmarks.hostile import _at_limits
    from argus_kernel.benchmarks.kernel import FRAME_MS, MODES, _frames, run, step_calls
    from argus_kernel.proofs.fd_work import work_checks

    t0 = time.perf_counter()
    if progress:
        progress("F-d: bounded work per step (declared counts, A*'s expansion budget)")
    checks = work_checks()
    if progress:
        progress("F-d: measuring ArgusKernel.step (16 and 64 actors; the ADS in control, the mitigator rerouting, "
                 "the mitigator answering a crossing collider)")
    load_before = _load()
    # every frame the least of five repetitions of the same deterministic computation: the worst frame of
    # the code path, without the time other processes and the scheduler add (benchmarks/kernel.py)
    bench = run(frames=80, repeat=5)
    load_after = _load()
    rows: dict[tuple[int, str], dict[str, float]] = {}
    for r in bench["rows"]:
        if "step_ms" in r:
            rows[(int(r["actors"]), str(r["control"]))] = {k: float(r["step_ms"][k]) for k in ("median", "p99", "max")}
    calls = {(n, c): max(step_calls(_frames(n, MODES[c][0], 80, crossing=MODES[c][1]))) for n, c in rows}
    limits_calls = step_calls([_at_limits()])[0]
    worst = max(v["max"] for v in rows.values())
    target = FRAME_MS / 10.0
    g1 = next((r for r in previous or [] if r.id == "G1"), None)
    g1_ok = g1 is not None and g1.status == "PROVED"
    work_ok = all(c.holds for c in checks)
    status: Status = "EVIDENCED" if g1_ok and work_ok else "REFUTED"
    met = "met" if worst <= target else "EXCEEDED"
    return [ClaimResult(
        id="F-d", statement="If the ADS drives and a takeover is necessary, the gate switches control in the "
        "same frame (G1), and the kernel's work per step is bounded whatever the input (declared counts, A*'s "
        "expansion budget). The step time is measured against its target, far below one frame (≤ 10 % of "
        "50 ms), and reported with the machine it ran on.",
        status=status, expected="EVIDENCED", seconds=time.perf_counter() - t0,
        bound=f"status: G1 PROVED and every bounded-work check holds; measured (not part of the status): worst "
        f"step {worst:.2f} ms against the {target:g} ms target ({met}), p99 and median per mode in "
        "`measurements`",
        assumptions=["G1 as proved in this run (" + (g1.status if g1 else "not run") + ").",
                     "Bounded work: one frame over each declared count is rejected on its counts alone; a frame "
                     "with every count at its limit is processed; A* stops at its expansion budget "
                     "(proofs/fd_work.py).",
                     "Timing is a measurement on this machine, not a bound, and not part of the status: 16 and "
                     "64 actors, 80 frames per mode, the ADS in control (ADS), the mitigator rerouting around a "
                     "parked car (MITIGATOR) and the mitigator also answering a crossing car with the collider "
                     "response, up to four candidate predictions a frame (RESPONSE) (benchmarks/kernel.py); each "
                     "frame's time is the least of 5 repetitions of the same computation, the worst is the "
                     "maximum over the frames. On a shared machine it varies with the host's load; judge it on "
                     "the deployment machine with `argus-kernel bench kernel --bound-ms 5`.",
                     "Not covered: how long the bounded work takes on another machine; loops bounded by code "
                     "constants (horizon, smoothing passes, at most four response candidates) are bounded by "
                     "construction, not checked; hostile inputs have their own measurement (`argus-kernel bench "
                     "hostile`)."],
        method="z3 (G1) + bounded-work checks (shipped code) + measurement (argus-kernel bench kernel)",
        details=[f"{'holds' if c.holds else 'FAILS'}: {c.name}: {c.observed}" for c in checks]
        + [f"{n} actors, {c}: worst {rows[(n, c)]['max']:.3f} ms, {calls[(n, c)]} calls" for n, c in sorted(rows)],
        artifacts=["proofs/fd_work.py", "benchmarks/kernel.py", "argus_kernel/kernel.py"],
        measurements={"machine": bench["machine"], "cpus": os.cpu_count(), "load_average_before": load_before,
                      "load_average_after": load_after, "worst_step_ms": worst, "repeat": bench["repeat"],
                      "target_ms": target, "target_met": worst <= target,
                      "float_path": bench["float_path"], "frame_fraction": worst / FRAME_MS,
                      "calls_at_limits": limits_calls,
                      "work_checks": [{"check": c.name, "holds": c.holds, "observed": c.observed} for c in checks],
                      "rows": [{"actors": n, "control": c, **rows[(n, c)], "calls_max": calls[(n, c)]}
                               for n, c in sorted(rows)]},
    )]
