"""Benchmark of `ArgusKernel.step` (issues 5, 21, 12): per-component (monitor, composed-safety switch and
assumption monitors, gate, mitigator) and whole-step times with the ADS in control
and with the mitigator in control — rerouting around a parked car (MITIGATOR), and with a crossing car the collider
response answers as well (RESPONSE) — for 16 and 64 actors: median, p99 and worst case, against the 50 ms frame.
The cost of the composed-safety switch alone: `argus-kernel bench switch` (`benchmarks/switch.py`).

Run: `argus-kernel bench kernel` or `python -m argus_kernel.benchmarks.kernel`. The per-component times come from the
audit record's `timings` (monitor, gate, mitigator, whole step).

Method (a measurement on a shared machine, stated with its conditions): the same frame sequence is run
`repeat` times, each time through a fresh kernel, so every frame is the same deterministic computation in
every repetition; a frame's time is the least of its repetitions (other processes and the scheduler can
only add time, never remove it), and the median, p99 and maximum are taken over the frames of a mode.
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
_KEYS = ("step_ms", "monitor_ms", "composed_ms", "gate_ms", "mitigator_ms")


def _frames(n_actors: int, hazard: bool, frames: int, seed: int = 0, crossing: bool = False) -> list[Frame]:
    """A 4-lane road, the ego at 8 m/s in lane 2. `hazard`: a parked car 25 m ahead in the ego's lane, so
    the gate takes over after l frames and the mitigator drives (reroutes around it). `crossing` (with
    `hazard`): the parked car 35 m ahead, and a car crossing the road 20 m ahead of the ego (67° to it,
    6 m/s, from 10 m to the right) that the IDM does not brake for: the collider response (docs/mitigator.md)
    predicts its candidates on most mitigator frames — at 64 actors, where traffic slows the plan below the
    current speed, all four (the plan, a stop, a hold and proceeding)."""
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
            actors[0] = Actor(0, ActorKind.STATIC, 35.0 if crossing else 25.0, 0.0, 0.0, 0.0, 4.5, 2.0)
        if hazard and crossing and n_actors > 1:
            actors[1] = Actor(1, ActorKind.VEHICLE, ego.x + 20.0, -10.0, 0.5 * math.pi - 0.45, 6.0, 4.5, 1.9)
        plan = Trajectory([(ego.x + 2.0 * (k + 1), 0.0) for k in range(20)], 8.0)
        out.append(Frame(t, ego, plan, Scene(tuple(actors), (), bounds, 13.9), NavPoint(ego.x + 35.0, 0.0, 0.0)))
    return out


def float_path_status() -> dict[str, str]:
    """Per compiled loop (`argus_kernel.floatpath`): "compiled", or why it runs as written (slower)."""
    from argus_kernel.dynamics import SPEED_PROFILE
    from argus_kernel.prediction import PREDICT_EGO_TRACKING

    return {c.source_fn.__name__: c.fallback or "compiled" for c in (SPEED_PROFILE, PREDICT_EGO_TRACKING)}


def step_calls(frames: list[Frame], config: KernelConfig | None = None) -> list[int]:
    """Per frame of ``frames`` (stepped in order through one fresh kernel), the number of Python and C
    function calls one `ArgusKernel.step` makes (`sys.setprofile`): a measure of the step's work that,
    unlike its time, does not depend on how busy the machine is (the same inputs and the same Python and
    numpy give the same counts)."""
    import sys

    kernel = ArgusKernel(config if config is not None else KernelConfig())
    count = [0]

    def tally(_frame: object, event: str, _arg: object) -> None:
        if event in ("call", "c_call"):
            count[0] += 1

    out = []
    for f in frames:
        count[0] = 0
        sys.setprofile(tally)
        try:
            kernel.step(f)
        finally:
            sys.setprofile(None)
        out.append(count[0])
    return out


def _stats(values: list[float]) -> dict[str, float]:
    return {"median": statistics.median(values), "p99": float(np.percentile(values, 99)), "max": max(values)}


MODES = {"ADS": (False, False), "MITIGATOR": (True, False), "RESPONSE": (True, True)}  # (hazard, crossing)


def run(frames: int = 200, sizes: tuple[int, ...] = (16, 64), repeat: int = 3,
        config: KernelConfig | None = None, modes: tuple[str, ...] = tuple(MODES)) -> dict[str, Any]:
    """The rows of the report (module docstring) for the ``modes`` (keys of `MODES`); ``config`` defaults
    to ``KernelConfig()``."""
    cfg = config if config is not None else KernelConfig()
    result: dict[str, Any] = {"frame_ms": FRAME_MS, "repeat": repeat, "config_digest": cfg.digest(),
                              "machine": f"{platform.machine()}, Python {platform.python_version()}, "
                              f"{platform.system()}", "float_path": float_path_status(), "rows": []}
    for n in sizes:
        for mode in modes:
            hazard, crossing = MODES[mode]
            sequence = _frames(n, hazard, frames, crossing=crossing)
            best: list[dict[str, float]] = [{} for _ in sequence]  # per frame: least time of each key
            in_mode = [False] * len(sequence)
            for _ in range(max(1, repeat)):
                kernel = ArgusKernel(cfg)
                for i, f in enumerate(sequence):
                    d = kernel.step(f)
                    # only frames in the intended mode (the first l frames of a takeover run are ADS)
                    in_mode[i] = (d.controller is Control.MITIGATOR) == (mode != "ADS")
                    for k in _KEYS:
                        if k in d.record["timings"]:
                            v = float(d.record["timings"][k])
                            best[i][k] = min(v, best[i].get(k, math.inf))
            per = {k: [b[k] for b, keep in zip(best, in_mode, strict=True) if keep and k in b] for k in _KEYS}
            row: dict[str, Any] = {"actors": n, "control": mode, "frames": len(per["step_ms"])}
            for k, values in per.items():
                if values:
                    row[k] = _stats(values)
            result["rows"].append(row)
    result["worst_step_ms"] = max(r["step_ms"]["max"] for r in result["rows"] if "step_ms" in r)
    return result


def report(result: dict[str, Any]) -> str:
    """The result of `run` as the text table `argus-kernel bench` prints."""
    lines = [f"ArgusKernel.step on {result['machine']} (frame: {result['frame_ms']} ms; each frame the least of "
             f"{result.get('repeat', 1)} repetitions)",
             f"{'actors':>6} {'control':>10} {'frames':>6} {'step med':>9} {'step p99':>9} {'step max':>9} "
             f"{'monitor':>8} {'switch':>7} {'gate':>7} {'mitigator':>9}"]
    for r in result["rows"]:
        def med(key: str, row: dict[str, Any] = r) -> str:
            return f"{row[key]['median']:.3f}" if key in row else "-"
        step = r.get("step_ms", {"median": math.nan, "p99": math.nan, "max": math.nan})
        lines.append(f"{r['actors']:6d} {r['control']:>10} {r['frames']:6d} {step['median']:9.3f} "
                     f"{step.get('p99', math.nan):9.3f} {step['max']:9.3f} {med('monitor_ms'):>8} "
                     f"{med('composed_ms'):>7} {med('gate_ms'):>7} {med('mitigator_ms'):>9}")
    lines.append(f"worst step: {result['worst_step_ms']:.3f} ms = {result['worst_step_ms'] / result['frame_ms']:.1%} "
                 "of a frame (times in ms, medians unless 'p99' or 'max')")
    return "\n".join(lines)


if __name__ == "__main__":
    from argus_kernel.benchmarks import main

    raise SystemExit(main(run, report))
