"""Benchmark of `argus_kernel.rerouting.reroute` (paper Algorithm 1; SPEC §4): the whole rerouting of one
frame — Bézier reference, occupancy grid, walk + A*, smoothing — beside the paper's 12.2 ms for the hazard
mitigator (RQ2; that figure also covers the leading-actor augmentation and the IDM).

Run: `python -m argus_kernel.benchmarks.rerouting` (``--json`` for the raw result). Layouts (ego at 8 m/s, 4.9 × 2.1 m,
default `KernelConfig`: 1 m cells, 80 × 80 grid):

* "typical": straight two-lane road (3.5 m lanes, kerbs 2.5 m beyond the lane edges as two-point
  polylines), a parked car (static, 4.9 × 2.1 m) in the ego lane 20 m ahead, nav point 35 m ahead in the
  same lane: one lane change around the car and back (the target layout, ≤ 1 ms median);
* "typical, kerbs every 2 m": the same with map-like kerb polylines (a vertex every 2 m);
* "free road": the typical road without the car (reference traversable: no A*);
* "bend": a 40 m radius left bend (kerbs as 80-vertex arcs), a barrier in the ego lane, nav point around it;
* "dead end": a wall across the typical road (A* fails in its window, then on the whole grid);
* "maze": walls across a kerb-less area with alternating gaps (long detours, most of the grid expanded);
* "cage": the nav point inside a closed square of walls (every reachable cell expanded, twice: window,
  then whole grid) — the worst layout found.

Times are `time.perf_counter_ns` per call, after warm-up, the layouts timed round-robin in blocks, reported as
median, min and max over the repeats. Deterministic inputs (no random numbers). On a shared machine the
median moves with the load of the other cores (the min is the unloaded cost).
"""

from __future__ import annotations

import json
import math
import platform
import statistics
import sys
import time
from typing import Any

import numpy as np

from argus_kernel.config import KernelConfig
from argus_kernel.rerouting import reroute
from argus_kernel.scene import Actor, ActorKind, EgoState, NavPoint, Scene

PAPER_MITIGATOR_MS = 12.2  # paper RQ2: hazard mitigator time per frame (average over the target ADSs)
TARGET_MS = 1.0

EGO = EgoState(0.0, 0.0, 0.0, 8.0)


def _static(i: int, x: float, y: float, heading: float, length: float, width: float) -> Actor:
    return Actor(i, ActorKind.STATIC, x, y, heading, 0.0, length, width)


def _kerbs(step: float | None = None) -> tuple[np.ndarray, ...]:
    xs = np.array([-60.0, 60.0]) if step is None else np.arange(-60.0, 60.0 + 1e-9, step)
    return tuple(np.column_stack([xs, np.full_like(xs, y)]) for y in (-4.25, 7.75))


def _wall(i: int, x0: float, y0: float, x1: float, y1: float, thick: float = 0.5) -> Actor:
    return _static(i, 0.5 * (x0 + x1), 0.5 * (y0 + y1), math.atan2(y1 - y0, x1 - x0), math.hypot(x1 - x0, y1 - y0),
                   thick)


def layouts() -> dict[str, tuple[EgoState, NavPoint, Scene]]:
    """The benchmark layouts (module docstring)."""
    car = _static(1, 20.0, 0.0, 0.0, 4.9, 2.1)
    nav = NavPoint(35.0, 0.0, 0.0)
    rc = 40.0
    ang = np.linspace(-0.3, math.pi / 2 + 0.3, 80)
    bend = tuple(np.column_stack([r * np.sin(ang), rc - r * np.cos(ang)]) for r in (rc + 5.25, rc - 8.75))
    th, tn = 0.45, 0.85
    barrier = _static(2, rc * math.sin(th), rc - rc * math.cos(th), th, 3.0, 1.2)
    maze = [_wall(10 + k, x, -38.0 if k % 2 == 0 else -28.0, x, 28.0 if k % 2 == 0 else 38.0)
            for k, x in enumerate((8.0, 16.0, 24.0, 32.0))]
    cx, cy, h = 30.0, 0.0, 5.0
    cage = [_wall(20, cx - h, cy - h, cx + h, cy - h), _wall(21, cx + h, cy - h, cx + h, cy + h),
            _wall(22, cx + h, cy + h, cx - h, cy + h), _wall(23, cx - h, cy + h, cx - h, cy - h)]
    return {
        "typical": (EGO, nav, Scene([car], (), _kerbs())),
        "typical, kerbs every 2 m": (EGO, nav, Scene([car], (), _kerbs(2.0))),
        "free road": (EGO, nav, Scene((), (), _kerbs())),
        "bend": (EGO, NavPoint(rc * math.sin(tn), rc - rc * math.cos(tn), tn), Scene([barrier], (), bend)),
        "dead end": (EGO, nav, Scene([_static(3, 20.0, 1.75, math.pi / 2, 16.0, 1.0)], (), _kerbs())),
        "maze": (EGO, NavPoint(38.0, 0.0, 0.0), Scene(maze)),
        "cage": (EGO, NavPoint(cx, cy, 0.0), Scene(cage)),
    }


def run(*, repeats: int = 500, worst_repeats: int = 30) -> dict[str, Any]:
    """Time `reroute` on each layout; returns per-layout median / min / max in ms and the outcome.

    The layouts are timed round-robin in blocks of 25 consecutive calls, so a burst of load on the machine
    affects all of them alike while each block runs warm; layouts with ≥ 1000 A* expansions get
    ``worst_repeats`` calls, the others ``repeats``."""
    cfg = KernelConfig()
    out: dict[str, Any] = {"paper_ms": PAPER_MITIGATOR_MS, "target_ms": TARGET_MS, "python": sys.version.split()[0],
                           "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
                           "numpy": np.__version__, "layouts": {}}
    cases = layouts()
    results = {name: reroute(ego, nav, scene, cfg) for name, (ego, nav, scene) in cases.items()}
    rounds = {name: repeats if r.expansions < 1000 else worst_repeats for name, r in results.items()}
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(10):  # warm-up
        for ego, nav, scene in cases.values():
            reroute(ego, nav, scene, cfg)
    block = 25
    for k in range(0, max(rounds.values()), block):
        for name, (ego, nav, scene) in cases.items():
            for _ in range(max(0, min(block, rounds[name] - k))):
                t0 = time.perf_counter_ns()
                reroute(ego, nav, scene, cfg)
                times[name].append((time.perf_counter_ns() - t0) / 1e6)
    for name, r in results.items():
        t = times[name]
        out["layouts"][name] = {"median_ms": statistics.median(t), "min_ms": min(t), "max_ms": max(t),
                                "repeats": len(t), "blocked": r.blocked, "detours": r.detours,
                                "expansions": r.expansions, "waypoints": int(r.waypoints.shape[0])}
    return out


def report(result: dict[str, Any]) -> str:
    """The result of `run` as the text table `argus-kernel bench` prints."""
    lines = [f"reroute (Algorithm 1, 80 × 80 grid of 1 m), Python {result['python']}, numpy {result['numpy']} on "
             f"{result['machine']}; target ≤ {result['target_ms']:.1f} ms median (typical), paper mitigator "
             f"{result['paper_ms']:.1f} ms",
             f"{'layout':26} {'median ms':>10} {'min ms':>8} {'max ms':>8} {'÷ paper':>8} {'blocked':>8} "
             f"{'detours':>8} {'A* exp.':>8} {'runs':>5}"]
    for name, r in result["layouts"].items():
        lines.append(f"{name:26} {r['median_ms']:10.3f} {r['min_ms']:8.3f} {r['max_ms']:8.3f} "
                     f"{r['median_ms'] / result['paper_ms']:8.3f} {r['blocked']!s:>8} {r['detours']:8d} "
                     f"{r['expansions']:8d} {r['repeats']:5d}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print its report (``--json``: the result as JSON)."""
    args = argv if argv is not None else sys.argv[1:]
    result = run()
    print(json.dumps(result, indent=2) if "--json" in args else report(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
