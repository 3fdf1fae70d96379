"""The same decisions, bit for bit, before and after a change that should not alter behaviour (issue 21).

The four paper case studies run in closed loop with both perception modes; every `Decision.record` the
kernel returns (timings left out: they are measurements, not decisions) is hashed, frame by frame, with the
floats of the dispatched trajectory at full precision (JSON `repr`). The digests are compared with
`tests/golden/case_studies.json`. A change that is meant to alter behaviour regenerates the file with
``ARGUS_REGEN_GOLDEN=1 pytest tests/test_golden_decisions.py`` and says in its commit which runs changed and why.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import pytest

from argus_kernel.decision import Decision
from argus_kernel.kernel import ArgusKernel
from argus_kernel.scene import Frame
from argus_kernel.sim import runner
from argus_kernel.sim.runner import EVAL_CONFIG, RunSpec
from argus_kernel.sim.scenario import load_scenarios

GOLDEN = Path(__file__).parent / "golden" / "case_studies.json"
CASES = (("cs1_red_light_runner", "late-reactor"), ("cs2_pedestrian_behind_parked_car", "late-reactor"),
         ("cs3_stop_sign_ignored", "signal-blind"), ("cs4_parked_car_lane_change", "staller"))
MODES = ("privileged", "perturbed")


def _run_digest(scenario: str, ads: str, mode: str, monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    h = hashlib.sha256()
    frames = 0

    class HashingKernel(ArgusKernel):
        def step(self, frame: Frame) -> Decision:
            nonlocal frames
            d = super().step(frame)
            rec = {k: v for k, v in d.record.items() if k not in ("timings", "overrun")}
            h.update(json.dumps(rec, sort_keys=True, default=str).encode())
            frames += 1
            return d

    monkeypatch.setattr(runner, "ArgusKernel", HashingKernel)
    lib = {s.name: s for s in load_scenarios(None)}
    res = runner.run(RunSpec(lib[scenario], ads, mode, config=EVAL_CONFIG))
    summary = {k: v for k, v in res.items() if k != "timing"}
    return {"frames": frames, "decisions": h.hexdigest(),
            "result": hashlib.sha256(json.dumps(summary, sort_keys=True).encode()).hexdigest()}


def test_case_study_decisions_are_bit_identical_to_the_golden_file(monkeypatch: pytest.MonkeyPatch) -> None:
    got = {f"{s}/{a}/{m}": _run_digest(s, a, m, monkeypatch) for s, a in CASES for m in MODES}
    if os.environ.get("ARGUS_REGEN_GOLDEN"):
        GOLDEN.write_text(json.dumps(got, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    want = json.loads(GOLDEN.read_text(encoding="utf-8"))
    changed = sorted(k for k in want if got.get(k) != want[k])
    assert not changed and set(got) == set(want), f"decisions changed in: {changed}"
