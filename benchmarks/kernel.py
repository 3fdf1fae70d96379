"""Benchmark of `ArgusKernel.step` (issue 5): per-component and whole-step times with the ADS in control
and with the mitigator in control, for 16 and 64 actors, median and worst case, against the 50 ms frame.

Run: `argus-kernel bench kernel` or `python -m benchmarks.kernel`. The per-component times come from the
audit record's `timings` (monitor, gate, mitigator, whole step).
"""

from __future__ import annotations

import math
import platform
import statistics
from typing import Any

import numpy as np

from argus_kernel.config import KernelConfig
from argus_kernel.control import Control
from argus_kernel.kernel import ArgusKernel
from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory

FRAME_MS = 50.0


def _frames(n_actors: int, hazard: bool, frames: int, seed: int = 0) -> list[Frame]:
    """A 4-lane road, the ego at 8 m/s in lane 2. `hazard`: a parked car 25 m ahead in the ego's lane, so
    the gate takes over after l frames and the mitigator drives (reroutes around it)."""
    rng = np.random.default_rng(seed)
    bounds = (np.array([[-100.0, -5.25], [400.0, -5.25]]), np.array([[-100.0, 8.75], [400.0, 8.75]]))
    lanes = np.array([-3.5, 3.5, 7.0])  # traffic in the other lanes, same direction
    xs = rng.uniform(-40, 120, n_actors)
    ys = lanes[rng.integers(0, 3, n_actors)]
    vs = rng.uniform(6, 10, n_actors)
    out = []
    for t in range(frames):
        ego = EgoState(0.4 * t, 0.0, 0.0, 8.0)
        actors = [Actor(j, ActorKind.VEHICLE, float(xs[j] + vs[j] * 0.05 * t), float(ys[j]), 0.0, float(vs[j]),
                        4.9, 2.1) for j in range(n_actors)]
        if hazard:
            actors[0] = Actor(0, ActorKind.STATIC, 25.0, 0.0, 0.0, 0.0, 4.5, 2.0)
        plan = Trajectory([(ego.x + 2.0 * (k + 1), 0.0) for k in range(20)], 8.0)
        out.append(Frame(t, ego, plan, Scene(tuple(actors), (), bounds, 13.9), NavPoint(ego.x + 35.0, 0.0, 0.0)))
    return out


def run(frames: int = 200, sizes: tuple[int, ...] = (16, 64)) -> dict[str, Any]:
    cfg = KernelConfig()
    result: dict[str, Any] = {"frame_ms": FRAME_MS, "machine": f"{platform.machine()}, Python "
                              f"{platform.python_version()}, {platform.system()}", "rows": []}
    for n in sizes:
        for mode, hazard in (("ADS", False), ("MITIGATOR", True)):
            kernel = ArgusKernel(cfg)
            per: dict[str, list[float]] = {"step_ms": [], "monitor_ms": [], "gate_ms": [], "mitigator_ms": []}
            for f in _frames(n, hazard, frames):
                d = kernel.step(f)
                if (d.controller is Control.MITIGATOR) != (mode == "MITIGATOR"):
                    continue  # only frames in the intended mode (the first l frames of a takeover run are ADS)
                for k in per:
                    if k in d.record["timings"]:
                        per[k].append(d.record["timings"][k])
            row: dict[str, Any] = {"actors": n, "control": mode, "frames": len(per["step_ms"])}
            for k, v in per.items():
                if v:
                    row[k] = {"median": statistics.median(v), "max": max(v)}
            result["rows"].append(row)
    result["worst_step_ms"] = max(r["step_ms"]["max"] for r in result["rows"] if "step_ms" in r)
    return result


def report(result: dict[str, Any]) -> str:
    lines = [f"ArgusKernel.step on {result['machine']} (frame: {result['frame_ms']} ms)",
             f"{'actors':>6} {'control':>10} {'frames':>6} {'step med':>9} {'step max':>9} {'monitor':>8} "
             f"{'gate':>7} {'mitigator':>9}"]
    for r in result["rows"]:
        def med(key: str, row: dict[str, Any] = r) -> str:
            return f"{row[key]['median']:.3f}" if key in row else "-"
        step = r.get("step_ms", {"median": math.nan, "max": math.nan})
        lines.append(f"{r['actors']:6d} {r['control']:>10} {r['frames']:6d} {step['median']:9.3f} "
                     f"{step['max']:9.3f} {med('monitor_ms'):>8} {med('gate_ms'):>7} {med('mitigator_ms'):>9}")
    lines.append(f"worst step: {result['worst_step_ms']:.3f} ms = {result['worst_step_ms'] / result['frame_ms']:.1%} "
                 "of a frame (times in ms, medians unless 'max')")
    return "\n".join(lines)


if __name__ == "__main__":
    from benchmarks import main

    raise SystemExit(main(run, report))
