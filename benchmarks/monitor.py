"""Benchmark of `HazardMonitor.evaluate` (issue 3): 4, 16, 64, 256 actors at H = 60, beside a naive
reference that intersects shapely polygons pair by pair and frame by frame (same predictions), and the
paper's 3.85 ms (RQ2, hazard monitor per frame).

Run: `argus-kernel bench monitor` or `python -m argus_kernel.benchmarks.monitor`. Scenes come from a seeded
`np.random.default_rng`; times are medians over repeated frames (time.perf_counter_ns).
"""

from __future__ import annotations

import math
import statistics
import time
from typing import Any

import numpy as np

from argus_kernel.config import KernelConfig
from argus_kernel.monitor import HazardMonitor
from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory

PAPER_MONITOR_MS = 3.85


def scene_frames(n_actors: int, frames: int, seed: int = 0) -> list[Frame]:
    """A two-way road scene: the ego at 10 m/s, actors of every kind around it, moving consistently."""
    rng = np.random.default_rng(seed)
    kinds = rng.choice([0, 0, 1, 2], size=n_actors)
    pos = np.column_stack([rng.uniform(-20, 80, n_actors), rng.uniform(-10, 10, n_actors)])
    head = rng.uniform(-math.pi, math.pi, n_actors)
    speed = np.where(kinds == 0, rng.uniform(0, 15, n_actors), np.where(kinds == 1, rng.uniform(0, 2, n_actors), 0))
    yaw = rng.uniform(-0.05, 0.05, n_actors)
    out = []
    for t in range(frames):
        ego = EgoState(0.5 * t, 0.0, 0.0, 10.0)
        plan = Trajectory([(ego.x + 2.0 * (k + 1), 0.0) for k in range(20)], 10.0)
        actors = []
        for j in range(n_actors):
            h = head[j] + yaw[j] * t
            x = pos[j, 0] + speed[j] * 0.05 * t * math.cos(h)
            y = pos[j, 1] + speed[j] * 0.05 * t * math.sin(h)
            kind = (ActorKind.VEHICLE, ActorKind.PEDESTRIAN, ActorKind.STATIC)[kinds[j]]
            size = (4.9, 2.1) if kinds[j] == 0 else ((0.6, 0.6) if kinds[j] == 1 else (2.0, 2.0))
            actors.append(Actor(j, kind, x, y, h, float(speed[j]), *size))
        out.append(Frame(t, ego, plan, Scene(tuple(actors)), NavPoint(ego.x + 50.0, 0.0, 0.0)))
    return out


def shapely_reference(monitor: HazardMonitor, frame: Frame) -> int | None:
    """Naive C^t: the same predictions, then one shapely polygon intersection per (actor, frame) pair."""
    import shapely

    r = monitor.evaluate(frame)  # reuse the predictions only
    ego, act = r.ego, r.actors

    def poly(x: float, y: float, c: float, s: float, hl: float, hw: float) -> Any:
        return shapely.Polygon([(x + c * dl - s * dw, y + s * dl + c * dw)
                                for dl, dw in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))])

    n_frames = ego.x.shape[-1]
    first: int | None = None
    for i in range(n_frames):  # every pair and frame: the monitor also needs every collider (SPEC §4)
        pe = poly(ego.x[i], ego.y[i], ego.c[i], ego.s[i], ego.hl[i], ego.hw[i])
        for j in range(act.x.shape[0]):
            pa = poly(act.x[j, i], act.y[j, i], act.c[j, i], act.s[j, i], act.hl[j, i], act.hw[j, i])
            if pe.intersects(pa) and first is None:
                first = frame.t + i
    return first


def _median_ms(fn: Any, frames: list[Frame], repeat: int) -> list[float]:
    times = []
    for _ in range(repeat):
        for f in frames:
            t0 = time.perf_counter_ns()
            fn(f)
            times.append((time.perf_counter_ns() - t0) / 1e6)
    return times


def run(sizes: tuple[int, ...] = (4, 16, 64, 256), frames: int = 20, repeat: int = 10,
        reference: bool = True) -> dict[str, Any]:
    """Time `HazardMonitor.evaluate` for each actor count in ``sizes`` (median and max over ``frames``, each the
    least of ``repeat``); ``reference``: also time the shapely reference check, for the speed-up."""
    cfg = KernelConfig()
    result: dict[str, Any] = {"paper_ms": PAPER_MONITOR_MS, "horizon": cfg.horizon, "rows": []}
    for n in sizes:
        fr = scene_frames(n, frames)
        mon = HazardMonitor(cfg)
        times = _median_ms(mon.evaluate, fr, repeat)
        row: dict[str, Any] = {"actors": n, "median_ms": statistics.median(times), "max_ms": max(times)}
        if reference:
            ref_mon = HazardMonitor(cfg)
            ref_frames = fr[: max(2, frames // 4)]
            # the reference evaluates once for the predictions, then the naive intersection loop
            t_pred = statistics.median(_median_ms(ref_mon.evaluate, ref_frames, 1))
            ref = statistics.median(_median_ms(lambda f, m=ref_mon: shapely_reference(m, f), ref_frames, 1))
            row["shapely_ms"] = ref
            row["shapely_intersection_only_ms"] = max(ref - t_pred, 0.0)
            row["speedup"] = ref / row["median_ms"]
        result["rows"].append(row)
    return result


def report(result: dict[str, Any]) -> str:
    """The result of `run` as the text table `argus-kernel bench` prints."""
    lines = [f"HazardMonitor.evaluate, H = {result['horizon']} (median over frames; paper: {result['paper_ms']} ms)",
             f"{'actors':>7} {'median ms':>10} {'max ms':>8} {'shapely ms':>11} {'speed-up':>9} {'vs paper':>9}"]
    for r in result["rows"]:
        ref = f"{r['shapely_ms']:11.2f} {r['speedup']:8.1f}×" if "shapely_ms" in r else f"{'-':>11} {'-':>9}"
        lines.append(f"{r['actors']:7d} {r['median_ms']:10.3f} {r['max_ms']:8.3f} {ref} "
                     f"{result['paper_ms'] / r['median_ms']:8.1f}×")
    lines.append("The shapely reference reuses the monitor's predictions and tests every (actor, frame) pair "
                 "with shapely polygons, as the monitor does with the vectorised separating-axis test.")
    return "\n".join(lines)


if __name__ == "__main__":
    from argus_kernel.benchmarks import main

    raise SystemExit(main(run, report))
