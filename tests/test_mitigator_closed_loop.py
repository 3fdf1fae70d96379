"""Issue 4 acceptance: a kernel that takes over inside Φ_safe never rear-ends a leader braking at up to
8 m/s² while the ego brakes at most 8 m/s² — closed loop through `HazardMitigator.speed` (the runtime
speed law: min over leaders of the IDM speed, then the verified envelope)."""

from __future__ import annotations

import itertools

import pytest

from argus_kernel.config import KernelConfig
from argus_kernel.dynamics import MATH, step_distance
from argus_kernel.envelope import actuator_acceleration, phi_safe
from argus_kernel.leaders import Leader
from argus_kernel.mitigator import HazardMitigator

CFG = KernelConfig()
DT = CFG.dt
ENV = dict(dt=DT, b_ego=CFG.envelope_b_ego, B_lead=CFG.envelope_B_lead, a_max=CFG.envelope_a_max,
           margin=CFG.envelope_margin)


def min_safe_gap(v: float, v_lead: float) -> float:
    lo, hi = 0.0, 500.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if phi_safe(v, mid, v_lead, **ENV) else (mid, hi)
    return hi


def closed_loop(mit: HazardMitigator, v: float, gap: float, v_lead: float, brake: float,
                pending: float, frames: int = 300, speed_limit: float = 30.0) -> float:
    """Leader brakes at `brake` to a stop; the ego follows the mitigator's command with one frame of
    latency through the clipped actuator (braking ≤ 8, accel ≤ 4). Returns the smallest gap seen."""
    worst = gap
    u = pending  # acceleration decided before the takeover, acting during the first frame
    for _ in range(frames):
        cmd, *_ = mit.speed(v, [Leader("lead", "vehicle", gap, v_lead, "corridor")], speed_limit)
        v1, d_ego = step_distance(v, u, DT, MATH)
        vl1, d_lead = step_distance(v_lead, -brake, DT, MATH)
        gap += d_lead - d_ego
        worst = min(worst, gap)
        v, v_lead = v1, vl1
        u = actuator_acceleration(v, cmd, dt=DT, b_phys=8.0, a_max=4.0)
    return worst


@pytest.mark.parametrize("brake", [2.0, 4.0, 6.0, 8.0])
def test_Fc_no_rear_end_from_inside_phi_safe_paper_idm_with_envelope(brake: float) -> None:
    mit = HazardMitigator(CFG)
    for v, v_lead, extra, pending in itertools.product([0.0, 5.0, 10.0, 15.0, 20.0], [0.0, 5.0, 10.0, 20.0],
                                                      [0.0, 0.5, 3.0, 10.0], [4.0, 0.0, -8.0]):
        gap = min_safe_gap(v, v_lead) + extra
        assert phi_safe(v, gap, v_lead, **ENV)
        worst = closed_loop(mit, v, gap, v_lead, brake, pending)
        assert worst > 0.0, (v, v_lead, gap, brake, pending, worst)


def test_Fc_the_raw_idm_alone_does_collide_somewhere_on_the_same_grid() -> None:
    """Without the envelope the paper's IDM is not safe (F-c.raw-idm): the same loop finds a collision."""
    raw = HazardMitigator(CFG.replace(envelope_enabled=False))
    hits = []
    for v, v_lead, extra in itertools.product([10.0, 15.0, 20.0], [0.0, 10.0, 20.0], [0.0, 0.5]):
        gap = min_safe_gap(v, v_lead) + extra
        if closed_loop(raw, v, gap, v_lead, 8.0, 4.0) <= 0.0:
            hits.append((v, v_lead, gap))
    assert hits, "expected the raw IDM to rear-end the leader from some state inside Φ_safe"


@pytest.mark.parametrize(("v", "v_lead"), [(0.0, 0.0), (10.0, 0.0), (20.0, 10.0), (5.0, 25.0)])
def test_phi_safe_min_gap_is_the_boundary_of_phi_safe(v: float, v_lead: float) -> None:
    from argus_kernel.envelope import phi_safe_min_gap

    g = phi_safe_min_gap(v, v_lead, **ENV)
    assert phi_safe(v, g, v_lead, **ENV) and not phi_safe(v, g - 1e-6, v_lead, **ENV)
    assert g == pytest.approx(min_safe_gap(v, v_lead), abs=1e-9)
