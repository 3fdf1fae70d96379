"""Benchmark of `TakeoverGate.step` (issue 2): per-step time beside the paper's 3e-3 ms (RQ2).

Run: `argus-kernel bench gate` or `python -m argus_kernel.benchmarks.gate`. Flag streams are drawn from a seeded
`random.Random` (no global state); the timing is `time.perf_counter_ns` over batches of steps, reported as
the median and the worst batch mean, per step.
"""

from __future__ import annotations

import platform
import random
import statistics
import sys
import time
from typing import Any

from argus_kernel.config import KernelConfig
from argus_kernel.control import HazardFlags
from argus_kernel.gate import TakeoverGate

PAPER_GATE_MS = 3e-3  # paper RQ2: takeover gate time per frame


def _streams(seed: int, n: int) -> dict[str, list[HazardFlags]]:
    rng = random.Random(seed)
    return {
        "quiet (no hazard)": [HazardFlags()] * n,
        "random (p = 0.3, 0.1, 0.2)": [
            HazardFlags(rng.random() < 0.3, rng.random() < 0.1, rng.random() < 0.2) for _ in range(n)
        ],
        "takeover / recovery cycles": [HazardFlags(collision=(k % 60) < 5) for k in range(n)],
    }


def run(*, batch: int = 1000, batches: int = 300, seed: int = 0) -> dict[str, Any]:
    """Time the gate on each stream; returns per-stream median / worst batch mean in µs per step."""
    cfg = KernelConfig.paper()
    out: dict[str, Any] = {"paper_ms": PAPER_GATE_MS, "python": sys.version.split()[0],
                           "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
                           "batch": batch, "batches": batches, "streams": {}}
    for name, flags in _streams(seed, batch).items():
        gate = TakeoverGate.from_config(cfg)
        step = gate.step
        per_step: list[float] = []
        for _ in range(batches):
            t0 = time.perf_counter_ns()
            for f in flags:
                step(f)
            per_step.append((time.perf_counter_ns() - t0) / batch / 1000.0)
        out["streams"][name] = {"median_us": statistics.median(per_step), "worst_batch_us": max(per_step)}
    return out


def report(result: dict[str, Any]) -> str:
    """The result of `run` as the text table `argus-kernel bench` prints."""
    lines = [f"TakeoverGate.step (M=5, N=200, R=20, l=4), {result['batches']} batches × {result['batch']} steps,"
             f" Python {result['python']} on {result['machine']}",
             f"{'stream':32} {'median µs/step':>15} {'worst batch':>12} {'paper (µs)':>11} {'ratio':>7}"]
    paper_us = result["paper_ms"] * 1000.0
    for name, r in result["streams"].items():
        lines.append(f"{name:32} {r['median_us']:15.3f} {r['worst_batch_us']:12.3f} {paper_us:11.1f} "
                     f"{paper_us / r['median_us']:6.1f}×")
    return "\n".join(lines)


if __name__ == "__main__":
    from argus_kernel.benchmarks import main

    raise SystemExit(main(run, report))
