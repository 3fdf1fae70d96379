"""Benchmark of `HazardMitigator.plan` (issue 4): rerouting on the 80×80 grid, leader augmentation and the
speed law, per frame, in a typical layout (one obstacle in the ego lane, lane change), in the worst layout we
could construct (a field of obstacles that makes A* expand most of the grid) and in the bounded worst case (a
wall with no gap: A* stops at its expansion budget), beside the paper's 12.2 ms. Times are medians and maxima
of repeated plans of the same frame.

Run: `argus-kernel bench mitigator` or `python -m argus_kernel.benchmarks.mitigator`.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from argus_kernel.config import KernelConfig
from argus_kernel.mitigator import HazardMitigator
from argus_kernel.monitor import HazardMonitor
from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory

PAPER_MITIGATOR_MS = 12.2


def typical_layout() -> Frame:
    """A straight 4-lane road (lane centres y = −3.5, 0, 3.5, 7; boundaries at −5.25 and 8.75), a parked car
    20 m ahead in the ego's lane; the nav point 35 m ahead in the same lane: the route changes lanes around
    it. (With SPEC §4's boundary inflation of half the ego length a lane change needs a free lane between
    the obstacle and the road edge.)"""
    ego = EgoState(0.0, 0.0, 0.0, 8.0)
    bounds = (np.array([[-60.0, -5.25], [160.0, -5.25]]), np.array([[-60.0, 8.75], [160.0, 8.75]]))
    scene = Scene((Actor(1, ActorKind.STATIC, 20.0, 0.0, 0.0, 0.0, 4.5, 2.0),), (), bounds, 13.9)
    return Frame(0, ego, Trajectory([(2.0 * (k + 1), 0.0) for k in range(20)], 8.0), scene, NavPoint(35.0, 0.0, 0.0))


def worst_layout(seed: int = 0) -> Frame:
    """A deterministic field of small obstacles between the ego and a nav point at the far corner."""
    rng = np.random.default_rng(seed)
    ego = EgoState(-35.0, -35.0, 0.0, 5.0)
    obstacles = []
    for k in range(60):
        x, y = rng.uniform(-30, 30), rng.uniform(-30, 30)
        obstacles.append(Actor(100 + k, ActorKind.STATIC, float(x), float(y), float(rng.uniform(0, 3)), 0.0,
                               float(rng.uniform(1, 4)), float(rng.uniform(1, 4))))
    scene = Scene(tuple(obstacles), (), (), 13.9)
    plan = Trajectory([(-35.0 + 2.0 * (k + 1), -35.0) for k in range(20)], 5.0)
    return Frame(0, ego, plan, scene, NavPoint(35.0, 35.0, 0.0))


def budget_layout() -> Frame:
    """A wall of static boxes across the whole grid between the ego and the nav point, with open road on
    both sides: no path exists and neither side is small, so the enclosure check cannot tell and A* runs
    until its expansion budget (`argus_kernel.rerouting._MAX_EXPANSIONS`) is spent — the bounded worst case."""
    ego = EgoState(-30.0, 0.0, 0.0, 5.0)
    wall = tuple(Actor(200 + k, ActorKind.STATIC, 0.0, -60.0 + 4.0 * k, 0.0, 0.0, 1.0, 4.2) for k in range(31))
    plan = Trajectory([(-30.0 + 2.0 * (k + 1), 0.0) for k in range(20)], 5.0)
    return Frame(0, ego, plan, Scene(wall, (), (), 13.9), NavPoint(30.0, 0.0, 0.0))


def _time(frame: Frame, repeat: int) -> dict[str, Any]:
    cfg = KernelConfig()
    monitor = HazardMonitor(cfg).evaluate(frame)
    mit = HazardMitigator(cfg)
    plan = mit.plan(frame, monitor)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter_ns()
        mit.plan(frame, monitor)
        times.append((time.perf_counter_ns() - t0) / 1e6)
    return {"median_ms": statistics.median(times), "max_ms": max(times), "blocked": plan.reroute.blocked,
            "detours": plan.reroute.detours, "expansions": plan.reroute.expansions, "speed": plan.speed,
            "binding": plan.binding}


def run(repeat: int = 200) -> dict[str, Any]:
    """Time `HazardMitigator.plan` on the typical and the worst layout (``repeat`` and ``repeat``/10 times)."""
    return {"paper_ms": PAPER_MITIGATOR_MS, "typical": _time(typical_layout(), repeat),
            "worst": _time(worst_layout(), max(20, repeat // 10)),
            "budget": _time(budget_layout(), max(20, repeat // 10))}


def report(result: dict[str, Any]) -> str:
    """The result of `run` as the text table `argus-kernel bench` prints."""
    lines = [f"HazardMitigator.plan on the 80×80 grid (paper: {result['paper_ms']} ms)",
             f"{'layout':10} {'median ms':>10} {'max ms':>8} {'A* expansions':>14} {'blocked':>8} {'vs paper':>9}"]
    for name in ("typical", "worst", "budget"):
        if name not in result:
            continue
        r = result[name]
        lines.append(f"{name:10} {r['median_ms']:10.3f} {r['max_ms']:8.3f} {r['expansions']:14d} "
                     f"{r['blocked']!s:>8} {result['paper_ms'] / r['median_ms']:8.1f}×")
    return "\n".join(lines)


if __name__ == "__main__":
    from argus_kernel.benchmarks import main

    raise SystemExit(main(run, report))
