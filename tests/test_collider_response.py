"""The mitigator's answer to predicted colliders the IDM does not brake for (issue 15, docs/mitigator.md
"Collider response", `KernelConfig.collider_response` and `KernelConfig.collider_hold`; a rule of the
mitigator under F-c: every candidate it dispatches is inside the braking envelope of every leader of the
path, so F-c and G0 keep holding)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from argus_kernel.config import KernelConfig
from argus_kernel.envelope import envelope_speed
from argus_kernel.mitigator import HazardMitigator, MitigatorPlan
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


def test_Fc_R1_response_brakes_for_an_oncoming_collider_the_idm_treats_as_standing() -> None:
    frame = _oncoming_frame()
    on, off = KernelConfig(), KernelConfig().replace(collider_response=False)
    result = HazardMonitor(on).evaluate(frame)
    assert result.colliders == ("oncoming",)
    plan = HazardMitigator(on).plan(frame, result)
    lead = next(lead for lead in plan.leaders if lead.id == "oncoming")
    assert lead.oncoming and lead.speed == 0.0  # the IDM sees a standing obstacle 40 m ahead
    assert plan.speed == 0.0 and plan.binding == "response:stop:oncoming"
    idm_only = HazardMitigator(off).plan(frame, result)
    assert idm_only.speed > 5.0 and idm_only.binding.startswith("idm:")
    assert plan.speed <= idm_only.speed  # only ever lowers the speed: inside every envelope


def test_Fc_R1_response_keeps_the_plan_without_such_a_collider() -> None:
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
def test_Fc_R1_response_oncoming_overtaker_closed_loop(response: bool, perception: str) -> None:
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


def _scenario(name: str) -> Any:
    return next(s for s in builtin_scenarios() if s.name == name)


def _saved_only_with(fixed: bool, scenario: str, ads: str, cfg: KernelConfig, *, brake_avoidable: bool) -> None:
    """Run ``scenario`` with ``ads`` behind the kernel (perturbed perception): the first takeover's "Brake"
    counterfactual is ``brake_avoidable``, and there is no collision when ``fixed``, else a mitigator one."""
    result: dict[str, Any] = runner.run(RunSpec(_scenario(scenario), ads, "perturbed", config=cfg))
    hits = [v for v in result["violations"] if str(v["kind"]).startswith("collision")]
    assert result["takeovers"] and result["takeovers"][0]["brake_avoidable"] is brake_avoidable
    if fixed:
        assert not hits, hits
    else:
        assert hits and hits[0]["controller"] == "MITIGATOR", result["violations"]


@pytest.mark.parametrize("response", [True, False])
def test_Fc_R1_R2_response_proceeds_past_a_crossing_car_it_can_no_longer_stop_before(
        response: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    """A crossing car from the right, the takeover at 12 m/s 6.5 m before its band: braking cannot stop
    before it (the run's "Brake" counterfactual says so), driving on clears it. Without the response the
    IDM brakes into the band (a collision the bare ADS does not have); with it the mitigator proceeds, and
    every command it dispatches is inside the envelope of every leader of its path (G0's premise)."""
    cfg = KernelConfig().replace(collider_response=response)
    plans: list[tuple[float, MitigatorPlan]] = []
    original = HazardMitigator.plan

    def spy(self: HazardMitigator, frame: Frame, *args: Any, **kwargs: Any) -> MitigatorPlan:
        made = original(self, frame, *args, **kwargs)
        plans.append((frame.ego.speed, made))
        return made

    monkeypatch.setattr(HazardMitigator, "plan", spy)
    result: dict[str, Any] = runner.run(RunSpec(_scenario("giveway_crossing_fast_approach"), "late-reactor",
                                                "perturbed", config=cfg))
    hits = [v for v in result["violations"] if str(v["kind"]).startswith("collision")]
    takeover = result["takeovers"][0]
    assert takeover["brake_avoidable"] is False and takeover["drive_avoidable"] is True
    if response:
        assert not hits, hits
        assert any(p.binding.startswith(("response:proceed", "response:hold")) for _, p in plans)
    else:
        assert hits and hits[0]["controller"] == "MITIGATOR", result["violations"]
    assert plans
    for v, p in plans:
        assert p.envelope_speed is None or p.speed <= p.envelope_speed
        for lead in p.leaders:
            assert p.speed <= envelope_speed(v, lead.gap, lead.speed, dt=cfg.dt, b_ego=cfg.envelope_b_ego,
                                             B_lead=cfg.envelope_B_lead, a_max=cfg.envelope_a_max,
                                             margin=cfg.envelope_margin), (p.binding, lead)


@pytest.mark.parametrize("hold", [4, 1])
def test_Fc_R3_collider_hold_keeps_braking_through_a_flickering_prediction(hold: int) -> None:
    """Perturbed perception drops the crossing car from the monitor's colliders every few frames; with
    collider_hold = 1 the IDM releases the brake on those frames and the ego runs into the band it could
    have stopped before (the run's "Brake" counterfactual: avoidable). With the default 4 frames, none."""
    _saved_only_with(hold > 1, "giveway_crossing_slow_approach", "late-reactor",
                     KernelConfig().replace(collider_hold=hold), brake_avoidable=True)


def test_Fc_R3_collider_hold_is_bounded_and_forgets() -> None:
    """The kernel's memory of colliders (`ArgusKernel._hold_colliders`) holds an id for collider_hold − 1
    frames after its last prediction and no longer; reset() clears it."""
    from argus_kernel.kernel import ArgusKernel

    k = ArgusKernel(KernelConfig().replace(collider_hold=3))
    assert k._hold_colliders(10, ("a", "b")) == ()
    assert k._hold_colliders(11, ("b",)) == ("a",)
    assert k._hold_colliders(12, ()) == ("a", "b")
    assert k._hold_colliders(13, ()) == ("b",)
    assert k._hold_colliders(14, ()) == ()
    k._hold_colliders(20, ("c",))
    k.reset()
    assert k._hold_colliders(21, ()) == ()
    assert ArgusKernel(KernelConfig().replace(collider_hold=1))._hold_colliders(0, ("a",)) == ()


@pytest.mark.parametrize("hold", [4, 1])
def test_Fc_R3_a_committed_response_is_not_abandoned_for_a_marginal_one(hold: int) -> None:
    """The pulser reaches the fast crossing at 10.7 m/s; full braking avoids the crosser (the run's "Brake"
    counterfactual). Perturbed perception makes the stop and the proceed trade places from frame to
    frame: without commitment (collider_hold = 1) the response alternates, executes neither, and hits the
    crosser at 12 m/s; with it (the default) it keeps the stop, and there is no collision."""
    _saved_only_with(hold > 1, "giveway_crossing_fast_approach", "pulser",
                     KernelConfig().replace(collider_hold=hold), brake_avoidable=True)


def test_Fc_R3_commitment_rule_in_isolation() -> None:
    """`collider_response` with ``committed``: the oncoming unit case answers with a stop; committed to a
    stop it stays; a committed candidate that is not among this frame's candidates is no constraint."""
    frame = _oncoming_frame()
    cfg = KernelConfig()
    result = HazardMonitor(cfg).evaluate(frame)
    mit = HazardMitigator(cfg)
    free = mit.plan(frame, result)
    assert free.binding.startswith("response:stop")
    assert mit.plan(frame, result, committed="stop").binding.startswith("response:stop")
    assert mit.plan(frame, result, committed="proceed").binding.startswith("response:stop")  # no proceed here


@pytest.mark.parametrize("speed", [0.0, 3.0, 6.0, 9.0])
@pytest.mark.parametrize("v0", [2.0, 8.0])
def test_Fc_R1_retimed_candidates_follow_the_tracking_prediction_of_their_own_speed(speed: float, v0: float) -> None:
    """The response predicts its fastest candidate by the tracking prediction and the others along that
    path at their own speeds (`_retimed`): on a path with a bend and a lane change, each must stay close to
    the tracking prediction made at its own speed (same speeds bit for bit; poses within 0.2 m and 0.03 rad),
    and the fastest is its own tracking prediction."""
    mit = HazardMitigator(KernelConfig())
    ego = EgoState(0.0, 0.0, 0.0, v0)
    s = np.arange(1, 40) * 1.0
    path = np.stack([s, np.where(s < 12.0, 0.0, 3.5 * (1.0 - np.cos(np.minimum(s - 12.0, 10.0) / 10.0 * np.pi)) / 2)
                     + 0.004 * np.maximum(s - 22.0, 0.0) ** 2], axis=1)
    wps = mit._check_points(np.vstack([[0.0, 0.0], path]))
    reference = mit._track(ego, wps, 12.0)
    table = mit._along(reference, np.array(mit._profile(ego, 12.0)[1]))
    got = mit._retimed(table, speed, ego)
    want = mit._track(ego, wps, speed)
    assert np.array_equal(got[3], want[3])
    assert float(np.max(np.hypot(got[0] - want[0], got[1] - want[1]))) < 0.2
    assert float(np.max(np.abs(got[2] - want[2]))) < 0.03
    same = mit._retimed(table, 12.0, ego)
    assert all(np.array_equal(p, q) for p, q in zip(same, reference, strict=True))
