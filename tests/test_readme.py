"""The README's ten-line loop (issue 14) runs as written, and does what the README says of it: the kernel
stops a blind ADS behind a car stopped 60 m ahead, without contact, and drives on once it has left."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

from argus_kernel import ArgusKernel, Control

README = Path(__file__).resolve().parents[1] / "README.md"


def _loop() -> str:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)
    return next(b for b in blocks if "for t in range" in b)


def test_readme_loop_stops_behind_the_stopped_car_and_drives_on(monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[tuple[float, float, Control]] = []
    real = ArgusKernel.step

    def step(self: ArgusKernel, frame: Any) -> Any:
        d = real(self, frame)
        lead = frame.scene.actors[0]
        seen.append((frame.ego.x, lead.x, d.controller))
        return d

    monkeypatch.setattr(ArgusKernel, "step", step)
    ns: dict[str, Any] = {}
    exec(compile(_loop(), str(README), "exec"), ns)  # the README's own code
    assert len(seen) == 600
    gaps = [lead - ego - 0.5 * (4.6 + 4.9) for ego, lead, _ in seen]
    assert min(gaps) > 0.5, f"contact or near contact with the stopped car: {min(gaps):.2f} m"
    stopped = [ego for ego, _, _ in seen[250:300]]
    assert max(stopped) - min(stopped) < 0.5, "the ego did not stand behind the stopped car"
    assert any(c is Control.MITIGATOR for *_, c in seen[:300])
    assert seen[-1][0] > 150.0 and ns["v"] > 5.0, "the ego did not drive on after the car left"
    assert any(c is Control.ADS for *_, c in seen[300:]), "control never went back to the ADS"
