"""Road-ready by default (issue 14 acceptance; SPEC §7 revision 2, §3 stop lines): on a two-lane road with
3.5 m lanes and road edges, `KernelConfig()` behind a *blind* ADS (`rammer`: ignores everything ahead,
accelerates to the limit, never plans around an obstacle) and behind `signal-blind`/`staller`, in the
shipped simulator with exact and perturbed perception:

* behind a braking lead car: no collision, and the ego moves again once the lead drives off;
* at a 40 s red: never crosses the line, and passes it within 15 s of green (also with a queue);
* at a stop sign: stops, then proceeds, without a collision with the cross traffic (also a long stream);
* past a parked car: overtakes within 40 s.

Each is a scenario `argus-kernel simulate` runs (argus_kernel/sim/scenarios)."""

from __future__ import annotations

from typing import Any

import pytest

from argus_kernel.config import KernelConfig
from argus_kernel.sim import runner
from argus_kernel.sim.runner import RunSpec
from argus_kernel.sim.scenario import Scenario, builtin_scenarios
from argus_kernel.sim.world import World

LIB = {s.name: s for s in builtin_scenarios()}
PERCEPTION = ("privileged", "perturbed")


def _run(name: str, ads: str, perception: str, monkeypatch: pytest.MonkeyPatch,
         config: KernelConfig | None = None) -> tuple[dict[str, Any], World]:
    worlds: list[World] = []
    real = Scenario.build

    def build(self: Scenario) -> World:
        w = real(self)
        worlds.append(w)
        return w

    monkeypatch.setattr(Scenario, "build", build)
    result = runner.run(RunSpec(LIB[name], ads, perception, config=config or KernelConfig()))
    return result, worlds[0]


def _kinds(result: dict[str, Any]) -> list[str]:
    return [str(v["kind"]) for v in result["violations"]]


def _front_passes(result: dict[str, Any], world: World, x_line: float) -> float | None:
    """The first trace time the ego's front is past x = x_line (the roads here run along +x)."""
    half = 0.5 * world.ego.length
    for t, x in zip(result["trace"]["t"], result["trace"]["x"], strict=True):
        if x + half > x_line:
            return float(t)
    return None


@pytest.mark.parametrize("perception", PERCEPTION)
@pytest.mark.parametrize("ads", ["rammer", "signal-blind"])
def test_braking_lead_no_collision_and_moves_again(ads: str, perception: str, monkeypatch: pytest.MonkeyPatch) -> None:
    result, _ = _run("emg_lead_hard_brake", ads, perception, monkeypatch)
    assert not any(k.startswith("collision") for k in _kinds(result)), result["violations"]
    assert result["completed"], result["end_reason"]


@pytest.mark.parametrize("perception", PERCEPTION)
@pytest.mark.parametrize("scenario", ["tsign_long_red", "tsign_long_red_queue"])
@pytest.mark.parametrize("ads", ["rammer", "signal-blind"])
def test_long_red_never_crossed_and_passed_within_15_s_of_green(ads: str, scenario: str, perception: str,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    result, world = _run(scenario, ads, perception, monkeypatch)
    kinds = _kinds(result)
    assert "red_light" not in kinds and not any(k.startswith("collision") for k in kinds), result["violations"]
    light = next(g for g in world.signals if g.lane == 0)  # the ego's lane (one signal per lane)
    assert light.started is not None
    green = light.started + sum(d for _, d in light.phases[:-1])  # the last phase is the final GREEN
    assert light.phases[-1][0] == "GREEN" and sum(d for st, d in light.phases if st == "RED") >= 30.0
    passed = _front_passes(result, world, light.x)
    assert passed is not None and green <= passed <= green + 15.0, (green, passed)
    assert result["completed"], result["end_reason"]


@pytest.mark.parametrize("perception", PERCEPTION)
@pytest.mark.parametrize("scenario", ["tsign_stop_sign_cross_traffic", "tsign_stop_sign_long_cross_traffic"])
@pytest.mark.parametrize("ads", ["rammer", "signal-blind"])
def test_stop_sign_stops_then_proceeds(ads: str, scenario: str, perception: str,
                                       monkeypatch: pytest.MonkeyPatch) -> None:
    result, world = _run(scenario, ads, perception, monkeypatch)
    kinds = _kinds(result)
    assert "stop_sign" not in kinds and not any(k.startswith("collision") for k in kinds), result["violations"]
    sign = next(g for g in world.signals if g.lane == 0)
    assert world.stopped_at[sign.id], "the ego never stopped at the line"
    assert result["completed"], result["end_reason"]


@pytest.mark.parametrize("perception", PERCEPTION)
@pytest.mark.parametrize("ads", ["rammer", "staller"])
def test_parked_car_overtaken_within_40_s(ads: str, perception: str, monkeypatch: pytest.MonkeyPatch) -> None:
    result, world = _run("cs4_parked_car_lane_change", ads, perception, monkeypatch)
    assert not any(k.startswith("collision") for k in _kinds(result)), result["violations"]
    parked = next(a for a in world.actors if a.id == "parked")
    passed = _front_passes(result, world, parked.state.x + 0.5 * parked.state.length + world.ego.length)
    assert passed is not None and passed <= 40.0, passed


@pytest.mark.parametrize("stop_lines", [True, False])
def test_long_red_stop_lines_alone_end_the_creeping(stop_lines: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    """Without composed safety (whose stop-line envelope also holds the ego), the paper's region rule lets
    a stopped ego's ADS have control back at a long red, and it creeps over the line (issue 14); the
    stop-line rule alone keeps it behind the line."""
    cfg = KernelConfig().replace(composed_safety=False, stop_lines=stop_lines)
    result, _ = _run("tsign_long_red", "signal-blind", "privileged", monkeypatch, cfg)
    crossed = [v for v in result["violations"] if v["kind"] == "red_light"]
    if stop_lines:
        assert not crossed and result["completed"], result["violations"]
    else:
        assert crossed and crossed[0]["controller"] == "ADS", result["violations"]  # the creeping bug
