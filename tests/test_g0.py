"""G0, composed safety (docs/specification.md §2 G0, step 3a): the proof, the kernel glue it takes as
premises, the assumption monitors, and runs of the kernel behind adversarial ADSs in the proof's plant."""

from __future__ import annotations

import math

import numpy as np
import pytest
from argus_kernel.proofs.g0_proofs import VARIANTS, preset_domain, prove_g0, run_g0_claims, state_only_counterexample
from argus_kernel.properties.composed_props import LaneLoop, LaneRun, adversarial_runs
from hypothesis import HealthCheck, given, settings

from argus_kernel import ArgusKernel, KernelConfig
from argus_kernel.control import Control
from argus_kernel.dispatch import STOP_COMMAND, ads_command, switching_condition
from argus_kernel.envelope import envelope_speed
from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory
from argus_kernel.testing import frames

CFG = KernelConfig()


def _frame(t: int, x: float, v: float, cmd: float | list[float], lead_x: float, lead_v: float) -> Frame:
    wps = [(x + 2.0 + 2.0 * k, 0.0) for k in range(10)]
    return Frame(t, EgoState(x, 0.0, 0.0, v), Trajectory(wps, cmd),
                 Scene(actors=(Actor(7, ActorKind.VEHICLE, lead_x, 0.0, 0.0, lead_v, 4.9, 2.1),), speed_limit=30.0),
                 NavPoint(x + 30.0, 0.0, 0.0))


def _pulse_run() -> LaneRun:
    """The issue's adversary: accelerates toward its leader three frames out of five (below l = 4 of
    M = 5); the leader brakes at B_lead from frame 20."""
    return LaneRun(10.0, 15.0, 10.0, [30.0 if t % 5 < 3 else 0.0 for t in range(120)],
                   [0.0] * 20 + [-CFG.envelope_B_lead] * 100)


# --- the proof ----------------------------------------------------------------------------------------------

def test_G0_proved_state_only_refuted_and_presets_checked() -> None:
    g0, so = run_g0_claims()
    assert g0.id == "G0" and g0.status == "PROVED", g0.details
    assert any(a.startswith("Not covered: lateral") for a in g0.assumptions)
    assert so.id == "G0.state-only" and so.status == "REFUTED" and so.counterexamples
    assert preset_domain(KernelConfig()) == []
    assert any("composed_safety is False" in w for w in preset_domain(KernelConfig.paper()))


@pytest.mark.parametrize("variant", VARIANTS, ids=lambda v: v.name)
def test_G0_every_wrong_variant_is_rejected(variant: object) -> None:
    out = prove_g0(variant.code(), reach=False, step=False)  # type: ignore[attr-defined]
    assert out["results"]["dispatch"] == "sat" and out["failure"]["model"]


def test_G0_premises_are_satisfiable_for_every_source() -> None:
    out = prove_g0()
    assert out["proved"]
    assert {out["results"][f"reach {s}"] for s in ("ads", "mitigator", "stop")} == {"sat"}


def test_G0_state_only_counterexample_is_at_the_shipped_constants() -> None:
    res, model = state_only_counterexample()
    assert res == "sat" and model is not None
    assert model["B_lead"] == CFG.envelope_B_lead and model["margin"] == CFG.envelope_margin


def test_G0_preset_leaving_the_domain_is_reported() -> None:
    assert any("M = 40" in w for w in preset_domain(KernelConfig(M=40, l=4, R=40)))
    assert any("envelope_enabled" in w for w in preset_domain(KernelConfig(envelope_enabled=False)))


# --- the kernel glue the proof takes as premises ----------------------------------------------------------

def test_G0_imminent_is_the_switching_condition_over_the_ads_path_leaders() -> None:
    k = ArgusKernel(CFG)
    d = k.step(_frame(0, 0.0, 10.0, 30.0, 4.9 + 20.0, 5.0))
    env = envelope_speed(10.0, 20.0, 5.0, dt=CFG.dt, b_ego=CFG.envelope_b_ego, B_lead=CFG.envelope_B_lead,
                         a_max=CFG.envelope_a_max, margin=CFG.envelope_margin)
    rec = d.record["composed_safety"]
    assert rec["envelope"] == pytest.approx(env) and rec["ads_command"] == 30.0
    assert switching_condition(30.0, env) and rec["switch"] and d.flags.imminent
    assert d.controller is Control.MITIGATOR and d.record["source"] in ("mitigator", "stop")
    k2 = ArgusKernel(CFG)
    d2 = k2.step(_frame(0, 0.0, 10.0, min(env, 10.0) * 0.5, 4.9 + 20.0, 5.0))
    assert not d2.flags.imminent and d2.controller is Control.ADS


def test_G0_the_dispatched_command_is_the_one_of_its_source() -> None:
    loop_frames = [_frame(t, 0.5 * t, 10.0, 30.0 if t % 5 < 3 else 0.0, 30.0 + 0.4 * t, 8.0) for t in range(40)]
    k = ArgusKernel(CFG)
    for f in loop_frames:
        d = k.step(f)
        sent = ads_command(d.trajectory.speeds().tolist())
        src = d.record["source"]
        if src == "ads":
            assert d.trajectory is not f.ads and np.array_equal(d.trajectory.waypoints, f.ads.waypoints)
            assert d.trajectory.speed == f.ads.speed
        elif src == "stop":
            assert sent == STOP_COMMAND
        else:
            plan = d.record["mitigator"]
            assert sent == plan["speed"]
            for lead in plan["leaders"]:
                assert sent <= envelope_speed(f.ego.speed, lead["gap"], lead["speed"], dt=CFG.dt,
                                              b_ego=CFG.envelope_b_ego, B_lead=CFG.envelope_B_lead,
                                              a_max=CFG.envelope_a_max, margin=CFG.envelope_margin)


def test_G0_input_errors_dispatch_the_stop_with_command_zero() -> None:
    k = ArgusKernel(CFG)
    d = k.step(_frame(0, 0.0, math.nan, 5.0, 30.0, 5.0))
    assert d.record["source"] == "stop" and set(d.trajectory.speeds().tolist()) == {STOP_COMMAND}
    assert d.flags.imminent and d.controller is Control.MITIGATOR


def test_G0_ads_command_is_the_largest_speed_and_fails_closed() -> None:
    assert ads_command([1.0, 7.0, 3.0]) == 7.0 and ads_command([]) == 0.0
    assert ads_command([1.0, math.nan]) == math.inf
    assert ads_command(4.5) == 4.5 and ads_command(math.nan) == math.inf and ads_command(-1.0) == math.inf


def test_G0_hand_back_only_when_the_ads_command_is_inside_every_envelope() -> None:
    k = ArgusKernel(CFG)
    loop = LaneLoop(CFG)
    backs = 0
    orig = k.step

    def step(frame: Frame):  # type: ignore[no-untyped-def]
        nonlocal backs
        before = k.gate.control
        d = orig(frame)
        if before is Control.MITIGATOR and d.controller is Control.ADS:
            backs += 1
            assert not d.record["composed_safety"]["switch"] and not d.flags.imminent
            assert d.record["phi_safe"]["event"] == "hand-back"
        if before is Control.ADS and d.controller is Control.MITIGATOR:
            assert d.record["phi_safe"]["event"] == "takeover"
        return d

    import argus_kernel.properties.composed_props as cp

    class Probe(ArgusKernel):
        def step(self, frame: Frame):  # type: ignore[no-untyped-def,override]
            return step(frame)

    real = cp.ArgusKernel
    cp.ArgusKernel = lambda cfg: Probe(cfg)  # type: ignore[assignment,misc]
    try:
        spec = LaneRun(10.0, 30.0, 10.0, [30.0 if (t // 25) % 2 else 9.0 for t in range(150)], [0.0] * 150)
        loop.run(spec)
    finally:
        cp.ArgusKernel = real  # type: ignore[misc]
    assert backs >= 1


# --- runs in the proof's plant ---------------------------------------------------------------------------

def test_G0_the_pulsing_adversary_rear_ends_without_switching_and_not_with_it() -> None:
    off = LaneLoop(KernelConfig(composed_safety=False)).run(_pulse_run())
    on = LaneLoop(CFG).run(_pulse_run())
    assert off["min_gap"] < 0.0  # the paper's kernel: l-of-M lets the pulses through, a rear-end
    assert on["min_gap"] >= CFG.envelope_margin and on["j_violations"] == 0 and on["imminent_frames"] > 0


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(adversarial_runs(frames=100))
def test_G0_adversarial_ads_never_takes_the_state_out_of_J(spec: LaneRun) -> None:
    r = LaneLoop(CFG).run(spec)
    assert r["j_violations"] == 0, r
    assert r["min_gap"] >= CFG.envelope_margin - 1e-9, r


def _float_boundary_run() -> LaneRun:
    """Found by the adversarial property (hypothesis, 2026-12-18): a pulsing ADS behind a leader braking
    to a stop; from frame 25 the mitigator dispatches exactly the envelope, whose float admissibility test
    passed where the exact one failed: the state left J by 1e-12 (in J's scaled units) on 8 frames."""
    leader = [-8.0, -8.0, 2.9375, 0.0, -8.0, -8.0, -8.0, -8.0, -2.494503912782238, -8.0, -8.0, 0.0, -8.0, 1.0,
              -8.0, 2.0, -8.0, -8.0, -8.0, -8.0, -8.0, -8.0, -8.0, 1.0] + [-8.0] * 76
    return LaneRun(22.375, 36.5275390625, 5.25, [15.9375 if t % 5 < 3 else 0.0 for t in range(100)], leader)


def test_G0_Fc_the_envelope_at_its_boundary_keeps_J_exactly() -> None:
    """F-c float soundness: the envelope's admissibility test is exact (rationals), so dispatching the
    envelope itself keeps J exactly from the measured state (the float test let it out by 1e-12)."""
    r = LaneLoop(CFG).run(_float_boundary_run())
    assert r["mitigator_frames"] > 50 and r["j_violations"] == 0, r
    assert r["min_gap"] >= CFG.envelope_margin, r


def test_Fc_envelope_admissibility_is_exact_at_random_boundaries() -> None:
    """Every envelope passes the exact test B·(c + b·dt/2)² ≤ N on rationals, N from the float inputs."""
    from fractions import Fraction as Q

    from argus_kernel.envelope import envelope_radicand, envelope_speed

    rng = np.random.default_rng(7)
    p = {"dt": CFG.dt, "b_ego": CFG.envelope_b_ego, "B_lead": CFG.envelope_B_lead, "a_max": CFG.envelope_a_max,
         "margin": CFG.envelope_margin}
    positive = 0
    for v, gap, vl in rng.uniform([0, 0, 0], [40, 200, 40], size=(3000, 3)).tolist():
        c = envelope_speed(v, gap, vl, **p)
        assert c >= 0.0
        if c > 0:
            positive += 1
            n = envelope_radicand(Q(v), Q(gap), Q(vl), **{k: Q(x) for k, x in p.items()})
            assert Q(p["B_lead"]) * (Q(c) + Q(p["b_ego"]) * Q(p["dt"]) / 2) ** 2 <= n
    assert positive > 2000


# --- assumption monitors ---------------------------------------------------------------------------------

def _ids(d: object) -> list[str]:
    return [a["id"] for a in d.record["assumptions"]]  # type: ignore[attr-defined]


def test_G0_assumption_ego_tracking_violation_takes_over() -> None:
    k = ArgusKernel(CFG)
    for t in range(3):
        d = k.step(_frame(t, 0.5 * t, 10.0, 10.0, 80.0 + 0.5 * t, 10.0))
        assert _ids(d) == [] and d.controller is Control.ADS
    d = k.step(_frame(3, 1.5 + 0.5, 12.0, 10.0, 81.5 + 0.5, 10.0))  # 40 m/s² more than commanded
    assert "ego_tracking" in _ids(d) and d.flags.imminent and d.controller is Control.MITIGATOR


def test_G0_assumption_leader_braking_violation_takes_over() -> None:
    k = ArgusKernel(CFG)
    for t in range(2):
        d = k.step(_frame(t, 0.5 * t, 10.0, 10.0, 40.0 + 0.5 * t, 10.0))
    d = k.step(_frame(2, 1.0, 10.0, 10.0, 41.0, 9.0))  # −1 m/s in one frame: 20 m/s² > B_lead
    assert "leader_braking" in _ids(d) and d.controller is Control.MITIGATOR


def test_G0_assumption_frame_period_violation_takes_over() -> None:
    k = ArgusKernel(CFG)
    for t in range(2):
        d = k.step(_frame(t, 0.5 * t, 10.0, 10.0, 80.0 + 0.5 * t, 10.0))
    d = k.step(_frame(2, 0.5 + 1.5, 10.0, 10.0, 82.0, 10.0))  # 1.5 m in a frame of 0.05 s at 10 m/s
    assert "frame_period" in _ids(d) and d.controller is Control.MITIGATOR


def test_G0_paper_preset_has_no_switching_and_no_monitors() -> None:
    k = ArgusKernel(KernelConfig.paper())
    d = k.step(_frame(0, 0.0, 10.0, 30.0, 4.9 + 20.0, 5.0))
    assert not d.flags.imminent and d.controller is Control.ADS and "assumptions" not in d.record


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(frames())
def test_G0_the_screen_decides_the_switch_exactly_as_the_full_leader_search(frame: Frame) -> None:
    """`ArgusKernel._composed`'s screen (no table: always the full search) gives the same switch."""
    from argus_kernel.kernel import actor_table, frame_input_errors

    k = ArgusKernel(CFG)
    table = actor_table(frame)
    if frame_input_errors(frame, CFG.max_speed, table):
        return
    result = k.monitor.evaluate(frame)
    fast, _ = k._composed(frame, result, table)
    full, _ = k._composed(frame, result, None)
    assert fast == full


def test_G0_Fc_a_preset_outside_a_proof_domain_fails_verify(monkeypatch: pytest.MonkeyPatch) -> None:
    """Deliverable "constants from the presets": a shipped preset outside a proof's domain fails the claim."""
    import argus_kernel.proofs.fc_proofs as fc
    import argus_kernel.proofs.g0_proofs as g0

    monkeypatch.setitem(fc.PRESETS, "too weak an IDM", lambda: KernelConfig(idm_a=1.0))  # ε ≥ a·dt
    assert fc._claim_no_stall(False, None).status != "PROVED"
    monkeypatch.setattr(g0, "PRESETS", {"KernelConfig()": lambda: KernelConfig(M=40, l=4, R=40)})
    g, _so = run_g0_claims()
    assert g.status != "PROVED"


def test_G0_a_paper_preset_beyond_the_gate_proofs_fails_verify(monkeypatch: pytest.MonkeyPatch) -> None:
    import argus_kernel.proofs.g0_proofs as g0

    monkeypatch.setattr(g0, "PRESETS", {**g0.PRESETS, "wide paper": lambda: KernelConfig.paper().replace(
        M=40, l=4, R=40)})
    g, _so = run_g0_claims()
    assert g.status != "PROVED" and any("beyond the gate proofs" in d for d in g.details)


def test_G0_the_envelope_uses_the_observed_leader_braking_on_a_violation_frame() -> None:
    k = ArgusKernel(CFG)
    k.step(_frame(0, 0.0, 10.0, 10.0, 30.0, 10.0))
    d = k.step(_frame(1, 0.5, 10.0, 10.0, 30.5, 9.0))  # the leader lost 1 m/s in one frame: 20 m/s²
    viol = [a for a in d.record["assumptions"] if a["id"] == "leader_braking"]
    assert viol and viol[0]["value"] == pytest.approx(20.0) and d.controller is Control.MITIGATOR
    plan = d.record["mitigator"]
    lead = next(le for le in plan["leaders"] if le["id"] == 7)
    nominal = envelope_speed(10.0, lead["gap"], lead["speed"], dt=CFG.dt, b_ego=CFG.envelope_b_ego,
                             B_lead=CFG.envelope_B_lead, a_max=CFG.envelope_a_max, margin=CFG.envelope_margin)
    observed = envelope_speed(10.0, lead["gap"], lead["speed"], dt=CFG.dt, b_ego=CFG.envelope_b_ego,
                              B_lead=viol[0]["value"], a_max=CFG.envelope_a_max, margin=CFG.envelope_margin)
    assert observed < nominal and plan["envelope_speed"] == pytest.approx(observed)
