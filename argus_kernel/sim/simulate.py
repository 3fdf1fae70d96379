"""`argus-kernel simulate`: the closed-loop evaluation (issue 6; the paper's RQ1, RQ3, RQ4, RQ5).

The default run is every scenario × every ADS stand-in (`argus_kernel.sim.ads.ADS_NAMES`: the four flawed
planners and the four adversaries of `argus_kernel.sim.adversarial`) × {bare, + kernel with perturbed
perception ("+Argus"), + kernel with privileged perception ("+Argus*")}. ``--ablation`` adds the paper's
RQ4 variants (IDM-only, without rerouting, without augmentation) with perturbed perception; ``--sweep
buffers`` and ``--sweep enlarge`` add the RQ5 rows (paper Table "Parameter Sensitivity"). Runs are
independent and deterministic (seeds derive from the run's names), so they go to a process pool; the
results are sorted by run before they are written, so the output does not depend on the number of
processes.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from argus_kernel.config import KernelConfig
from argus_kernel.sim.ads import ADS_NAMES
from argus_kernel.sim.perception import PERCEPTION_MODES
from argus_kernel.sim.runner import EVAL_CONFIG, RunSpec, run
from argus_kernel.sim.scenario import Scenario, load_scenarios

__all__ = ["ABLATIONS", "SWEEPS", "build_specs", "run_specs", "simulate"]

ABLATIONS: dict[str, dict[str, bool]] = {
    "idm-only": {"mitigator_rerouting": False, "mitigator_augmentation": False},
    "no-rerouting": {"mitigator_rerouting": False},
    "no-augmentation": {"mitigator_augmentation": False},
}
_BUFFERS = ((1, 1, 20), (3, 2, 20), (5, 3, 20), (5, 5, 20), (10, 8, 20), (5, 4, 10), (5, 4, 40), (5, 4, 20))
_ENLARGE = ((1.0, 1.0, 1.0), (1.6, 3.0, 2.0), (1.3, 2.0, 1.5))
SWEEPS: dict[str, dict[str, dict[str, Any]]] = {
    "buffers": {f"M={m},l={l_},R={r}": {"M": m, "l": l_, "R": r} for m, l_, r in _BUFFERS},
    "enlarge": {f"enlarge={e:g}/{v:g}/{p:g}": {"enlarge_ego": e, "enlarge_vehicle": v, "enlarge_pedestrian": p}
                for e, v, p in _ENLARGE},
}


def build_specs(scenarios: Sequence[Scenario], ads: Sequence[str], perception: Sequence[str], *, bare: bool = True,
                ablation: bool = False, sweeps: Sequence[str] = (), config: KernelConfig = EVAL_CONFIG,
                seed: int = 0) -> list[RunSpec]:
    """The runs of one invocation (module docstring)."""
    specs: list[RunSpec] = []
    for sc in scenarios:
        for name in ads:
            if bare:
                specs.append(RunSpec(sc, name, None, "bare", None, seed))
            for p in perception:
                specs.append(RunSpec(sc, name, p, "full", config, seed))
            extra: dict[str, dict[str, Any]] = {}
            if ablation:
                extra.update({k: dict(v) for k, v in ABLATIONS.items()})
            for sw in sweeps:
                extra.update(SWEEPS[sw])
            for variant, changes in extra.items():
                specs.append(RunSpec(sc, name, "perturbed", variant, config.replace(**changes), seed))
    return specs


def _progress(total: int, quiet: bool) -> Any:
    if quiet:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="run", file=sys.stderr, dynamic_ncols=True, mininterval=1.0)


def run_specs(specs: Sequence[RunSpec], *, jobs: int | None = None, quiet: bool = False) -> list[dict[str, Any]]:
    """Run every spec (in a process pool when ``jobs`` > 1) and return the results in spec order."""
    jobs = jobs or min(len(specs), os.cpu_count() or 1) or 1
    bar = _progress(len(specs), quiet)
    results: list[dict[str, Any]] = []
    try:
        if jobs <= 1:
            for spec in specs:
                results.append(run(spec))
                if bar is not None:
                    bar.update(1)
        else:
            with ProcessPoolExecutor(jobs) as pool:
                for res in pool.map(run, specs, chunksize=1):
                    results.append(res)
                    if bar is not None:
                        bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return results


def simulate(argv_scenarios: Sequence[str] | None, ads: Sequence[str] | None, perception: Sequence[str] | None, *,
             bare: bool, ablation: bool, sweeps: Sequence[str], out: str | Path, jobs: int | None, seed: int,
             plots: bool, quiet: bool, command: str) -> dict[str, Any]:
    """The whole command: build the runs, run them, write the report; returns the summary."""
    from argus_kernel.sim.metrics import summarise
    from argus_kernel.sim.report import write_report

    scenarios = load_scenarios(argv_scenarios)
    ads_names = list(ads or ADS_NAMES)
    modes = list(perception or PERCEPTION_MODES)
    specs = build_specs(scenarios, ads_names, modes, bare=bare, ablation=ablation, sweeps=sweeps, seed=seed)
    if not quiet:
        print(f"simulate: {len(scenarios)} scenarios × {len(ads_names)} ADS → {len(specs)} runs", file=sys.stderr)
    runs = run_specs(specs, jobs=jobs, quiet=quiet)
    write_report(runs, out, command=command, plots=plots, rollout_plots="all" if plots else "none")
    summary: dict[str, Any] = summarise(runs)
    return summary
