"""The mitigator's answer to predicted colliders the IDM does not brake for (issue 15, docs/mitigator.md
"Collider response", `KernelConfig.collider_response`; a rule of the mitigator under F-c: it only lowers the
dispatched speed, so F-c and G0 keep holding)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from argus_kernel.config import KernelConfig
from argus_kernel.mitigator import HazardMitigator
from argus_kernel.monitor import HazardMonitor
from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory
from argus_kernel.sim import runner
from argus_kernel.sim.runner import RunSpec
from argus_kernel.sim.scenario import builtin_scenarios

EDGES = (np.array([[-50.0, -1.75], [300.0, -1.75]]), np.array([[-50.0, 5.25], [300.0, 5.25]]))


def _oncoming_frame() -> Frame:
    ego = EgoState(0.0, 0.0, 0.0, 9.0)
    car = Actor("oncoming", ActorKind.VEHICLE, 45.0, 0.3, np.pi, 12.0, 4.6, 1.9)  # in the ego's lane, head-on
    plan = Trajectory([(2.0 * k, 0.0) for k in range(1, 21)], 9.0)
    return Frame(0, ego, plan, Scene((car,), (), EDGES, 12.5), NavPoint(30.0, 0.0, 0.0))


def test_Fc_response_brakes_for_an_oncoming_collider_the_idm_treats_as_standing() -> None:
    frame = _oncoming_frame()
    on, off = KernelConfig(), KernelConfig().replace(collider_response=False)
    result = HazardMonitor(on).evaluate(frame)
    assert result.colliders == ("oncoming",)
    plan = HazardMitigator(on).plan(frame, result)
    lead = next(lead for lead in plan.leaders if lead.id == "oncoming")
    assert lead.oncoming and lead.speed == 0.0  # the IDM sees a standing obstacle 40 m ahead
    assert plan.speed == 0.0 and plan.binding == "response:oncoming"
    idm_only = HazardMitigator(off).plan(frame, result)
    assert idm_only.speed > 5.0 and idm_only.binding.startswith("idm:")
    assert plan.speed <= idm_only.speed  # only ever lowers the speed: inside every envelope


def test_Fc_response_keeps_the_plan_without_such_a_collider() -> None:
    frame = Frame(0, EgoState(0.0, 0.0, 0.0, 9.0), Trajectory([(2.0 * k, 0.0) for k in range(1, 21)], 9.0),
                  Scene((Actor("lead", ActorKind.VEHICLE, 30.0, 0.0, 0.0, 9.0, 4.6, 1.9),), (), EDGES, 12.5),
                  NavPoint(30.0, 0.0, 0.0))
    cfg = KernelConfig()
    result = HazardMonitor(cfg).evaluate(frame)
    on = HazardMitigator(cfg).plan(frame, result)
    off = HazardMitigator(cfg.replace(collider_response=False)).plan(frame, result)
    assert on.speed == off.speed and not on.binding.startswith("response")


@pytest.mark.parametrize("perception", ["privileged", "perturbed"])
@pytest.mark.parametrize("response", [True, False])
def test_Fc_response_oncoming_overtaker_closed_loop(response: bool, perception: str) -> None:
    """An oncoming car overtakes in the ego's lane: without the response the mitigator holds about 8 m/s
    into it (a mitigator collision from a state full braking could save); with it, none."""
    scenario = next(s for s in builtin_scenarios() if s.name == "giveway_oncoming_overtaker_fast")
    cfg = KernelConfig().replace(collider_response=response)
    result: dict[str, Any] = runner.run(RunSpec(scenario, "late-reactor", perception, config=cfg))
    hits = [v for v in result["violations"] if str(v["kind"]).startswith("collision")]
    if response:
        assert not hits, hits
    else:
        assert hits and hits[0]["controller"] == "MITIGATOR", result["violations"]
