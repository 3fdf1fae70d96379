"""The worst case of hostile inputs (issue 13: worst hostile step ≤ 50 ms; memory flat over 50,000 frames
with a new stop-sign id every frame).

Run: `argus-kernel bench hostile` or `python -m argus_kernel.benchmarks.hostile`. Each hostile frame (the inputs that
used to blind, stall or crash the kernel: an actor at 1e5 m/s, an ego length of 1e300, a speed of 1e308, a
nav point 1,000 km away, 10^6 waypoints, a huge speed limit under `recovery_strict`, hostile objects, and an
in-range frame with every count at its declared limit at once) is
stepped `repeat` times on a fresh kernel after one valid frame; its time is the least of the repetitions
(a measurement on a shared machine). The memory row steps `frames` frames, the ego standing in the
region of a stop sign with a new id every frame, and reports the peak RSS growth between the first
tenth and the end (`resource.getrusage`, Linux: KiB).
"""

from __future__ import annotations

import platform
import resource
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from argus_kernel.config import KernelConfig
from argus_kernel.kernel import ArgusKernel
from argus_kernel.scene import (
    Actor,
    ActorKind,
    EgoState,
    Frame,
    NavPoint,
    Scene,
    SignalKind,
    SignalState,
    StopSignal,
    Trajectory,
)
from argus_kernel.testing import HostileObject

BOUNDS = (np.array([[-100.0, -5.25], [400.0, -5.25]]), np.array([[-100.0, 8.75], [400.0, 8.75]]))


def _frame(t: int, **kw: Any) -> Frame:
    ego = kw.get("ego", EgoState(0.0, 0.0, 0.0, 8.0))
    ads = kw.get("ads", Trajectory([(2.0 * (k + 1), 0.0) for k in range(20)], 8.0))
    scene = kw.get("scene", Scene((Actor(1, ActorKind.VEHICLE, 30.0, 0.0, 0.0, 6.0, 4.9, 2.1),), (), BOUNDS, 13.9))
    return Frame(t, ego, ads, scene, kw.get("nav", NavPoint(35.0, 0.0, 0.0)))


def _at_limits() -> Frame:
    """An in-range frame with every count at its declared limit at once (argus_kernel/ranges.py): 256 actors,
    64 stop signs, 64 boundaries of 312 vertices, 1,000 curving waypoints; deterministic."""
    from argus_kernel.ranges import LIMITS

    rng = np.random.default_rng(0)
    bounds = tuple(np.column_stack([np.linspace(-200.0, 200.0, 312), -6.0 - 0.01 * j + rng.normal(0.0, 0.3, 312)])
                   for j in range(LIMITS.boundaries))
    kinds = (ActorKind.VEHICLE, ActorKind.PEDESTRIAN, ActorKind.STATIC)
    actors = tuple(Actor(j, kinds[j % 3], float(rng.uniform(-40, 40)), float(rng.uniform(-5, 5)),
                         float(rng.uniform(-3, 3)), 0.0 if j % 3 == 2 else float(rng.uniform(0, 20)), 4.5, 2.0)
                   for j in range(LIMITS.actors))
    signs = tuple(StopSignal(j, SignalKind.STOP_SIGN, float(rng.uniform(0, 40)), float(rng.uniform(-3, 3)), 0.0)
                  for j in range(LIMITS.stop_signals))
    n = LIMITS.waypoints
    wps = np.column_stack([np.linspace(1.0, 900.0, n), 2.0 * np.sin(np.linspace(0.0, 30.0, n))])
    return Frame(1, EgoState(0.0, 0.0, 0.0, 10.0), Trajectory(wps, 20.0), Scene(actors, signs, bounds, 30.0),
                 NavPoint(4900.0, 0.0, 0.0))


def cases() -> dict[str, Callable[[], object]]:
    """The hostile frames by name, each a function that builds it (module docstring)."""
    n = 10**6
    many = np.column_stack([np.linspace(1.0, 1e5, n), np.zeros(n)])
    return {
        "actor at 1e5 m/s": lambda: _frame(1, scene=Scene(
            (Actor(1, ActorKind.VEHICLE, 30.0, 0.0, 0.0, 1e5, 4.9, 2.1),), (), BOUNDS, 13.9)),
        "ego length 1e300": lambda: _frame(1, ego=EgoState(0.0, 0.0, 0.0, 8.0, 1e300, 2.1)),
        "ego speed 1e308": lambda: _frame(1, ego=EgoState(0.0, 0.0, 0.0, 1e308)),
        "nav point 1,000 km away": lambda: _frame(1, nav=NavPoint(1e6 - 1.0, 0.0, 0.0)),
        "10^6 waypoints": lambda: _frame(1, ads=Trajectory(many, 8.0)),
        "speed limit 1e300": lambda: _frame(1, scene=Scene((), (), BOUNDS, 1e300)),
        "hostile ego object": lambda: _frame(1, ego=HostileObject()),
        "hostile scene object": lambda: _frame(1, scene=HostileObject()),
        "every count at its limit": _at_limits,
        "256 actors": lambda: _frame(1, scene=Scene(tuple(
            Actor(j, ActorKind.VEHICLE, -60.0 + 0.5 * j, 3.5 * ((j % 3) - 1), 0.0, 8.0, 4.9, 2.1)
            for j in range(256)), (), BOUNDS, 13.9)),
    }


def _peak_kib() -> int:
    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)


def run(repeat: int = 3, frames: int = 50_000) -> dict[str, Any]:
    """Time one step of a fresh kernel on each hostile case (the least of ``repeat``), and the memory after
    ``frames`` frames (module docstring)."""
    cfg = KernelConfig().replace(recovery_strict=True)
    rows = []
    for name, make in cases().items():
        best = float("inf")
        for _ in range(repeat):
            f = make()
            k = ArgusKernel(cfg)
            k.step(_frame(0))
            t0 = time.perf_counter()
            d = k.step(f)  # type: ignore[arg-type]
            best = min(best, (time.perf_counter() - t0) * 1e3)
        rows.append({"case": name, "step_ms": best, "controller": d.controller.name,
                     "reason": (d.record.get("input_errors") or d.record.get("reasons") or [""])[0][:80]})
    k = ArgusKernel(cfg)
    first = None
    for t in range(frames):
        sign = StopSignal(f"sign-{t}", SignalKind.STOP_SIGN, 3.0, 0.0, 0.0, SignalState.RED)
        k.step(_frame(t, ego=EgoState(0.0, 0.0, 0.0, 0.0), ads=Trajectory([(0.5, 0.0)], 0.0),
                      scene=Scene((), (sign,), BOUNDS, 13.9)))
        if t == frames // 10:
            first = _peak_kib()
    growth = _peak_kib() - (first or 0)
    return {"machine": f"{platform.machine()}, Python {platform.python_version()}", "rows": rows,
            "worst_ms": max(r["step_ms"] for r in rows), "bound_ms": 50.0, "memory_frames": frames,
            "memory_growth_kib": growth, "obeyed_remembered": len(k.monitor.state_json()["obeyed_stop_signs"])}


def report(result: dict[str, Any]) -> str:
    """The result of `run` as the text table `argus-kernel bench` prints."""
    lines = [f"hostile inputs on {result['machine']} (each the least of its repetitions; bound "
             f"{result['bound_ms']:g} ms)", f"{'case':28} {'step ms':>9}  controller  reason"]
    for r in result["rows"]:
        lines.append(f"{r['case']:28} {r['step_ms']:9.3f}  {r['controller']:10}  {r['reason']}")
    lines.append(f"worst hostile step: {result['worst_ms']:.3f} ms")
    lines.append(f"memory over {result['memory_frames']:,} frames with a new stop-sign id every frame: peak RSS "
                 f"grew {result['memory_growth_kib']:,} KiB after the first tenth; stop signs remembered: "
                 f"{result['obeyed_remembered']}")
    return "\n".join(lines)


if __name__ == "__main__":
    from argus_kernel.benchmarks import main

    raise SystemExit(main(run, report))
