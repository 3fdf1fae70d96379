"""The per-frame cost of composed safety (issue 12: ≤ 0.1 ms median at 16 actors): `ArgusKernel.step` with
`KernelConfig()` (the switch and the assumption monitors on) against the same configuration with
``composed_safety=False``, on the frames of `benchmarks.kernel`, in one run.

Run: `argus-kernel bench switch` or `python -m argus_kernel.benchmarks.switch`. Method (a measurement on a
shared machine):
the two configurations alternate, `rounds` times; each run is `benchmarks.kernel.run` (each frame the least of
its repetitions, the median over the frames of a mode); per configuration and mode the least median over the
rounds is kept, and the report gives their difference and ratio. The mitigator rows compare frames in which
the mitigator drives under either configuration; the switch can change *which* frames those are (it takes
over earlier), so that row measures the same scene, not the same frames.
"""

from __future__ import annotations

from typing import Any

from argus_kernel.benchmarks.kernel import run as kernel_run

from argus_kernel.config import KernelConfig


def run(frames: int = 200, actors: int = 16, repeat: int = 3, rounds: int = 4) -> dict[str, Any]:
    """The kernel benchmark with composed safety on and off, alternating ``rounds`` times (module docstring)."""
    on = KernelConfig()
    off = on.replace(composed_safety=False)
    best: dict[str, dict[str, float]] = {"on": {}, "off": {}}
    switch_ms: dict[str, float] = {}
    for _ in range(rounds):
        for name, cfg in (("off", off), ("on", on)):
            res = kernel_run(frames=frames, sizes=(actors,), repeat=repeat, config=cfg, modes=("ADS", "MITIGATOR"))
            for row in res["rows"]:
                mode = row["control"]
                med = float(row["step_ms"]["median"])
                best[name][mode] = min(med, best[name].get(mode, med))
                if name == "on" and "composed_ms" in row:
                    c = float(row["composed_ms"]["median"])
                    switch_ms[mode] = min(c, switch_ms.get(mode, c))
    rows = []
    for mode in ("ADS", "MITIGATOR"):
        a, b = best["on"][mode], best["off"][mode]
        rows.append({"control": mode, "on_ms": a, "off_ms": b, "difference_ms": a - b, "ratio": a / b,
                     "switch_ms": switch_ms.get(mode)})
    return {"actors": actors, "frames": frames, "repeat": repeat, "rounds": rounds, "rows": rows,
            "bound_ms": 0.1}


def report(result: dict[str, Any]) -> str:
    """The result of `run` as the text table `argus-kernel bench` prints."""
    lines = [f"composed safety cost, {result['actors']} actors ({result['rounds']} alternating rounds, each frame the "
             f"least of {result['repeat']} repetitions; median step in ms)",
             f"{'control':>10} {'on':>8} {'off':>8} {'on - off':>9} {'on/off':>7} {'switch':>8}"]
    for r in result["rows"]:
        sw = f"{r['switch_ms']:.3f}" if r["switch_ms"] is not None else "-"
        lines.append(f"{r['control']:>10} {r['on_ms']:8.3f} {r['off_ms']:8.3f} {r['difference_ms']:9.3f} "
                     f"{r['ratio']:7.3f} {sw:>8}")
    lines.append(f"'switch': the median of record['timings']['composed_ms'] (leader search, envelopes, assumption "
                 f"monitors); issue 12's bound on the extra work: {result['bound_ms']} ms")
    return "\n".join(lines)


if __name__ == "__main__":
    from argus_kernel.benchmarks import main

    raise SystemExit(main(run, report))
