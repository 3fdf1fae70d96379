"""F-c (SPEC §5; issue 4 item 3): the claims have their expected outcomes, the wrong variants are rejected,
the raw-IDM counterexample replays to a collision, and the closed loop min(IDM, envelope) never collides
from inside Φ_safe (leader braking ≤ 8 m/s², ego braking ≤ 8 m/s²)."""

from __future__ import annotations

import math
import random
from fractions import Fraction
from typing import Any

import pytest
import z3
from argus_kernel.proofs import fc_proofs as fc
from argus_kernel.proofs.claims import ClaimResult

from argus_kernel.dynamics import MATH, step_distance
from argus_kernel.envelope import EnvelopeParams, envelope_radicand, envelope_speed, phi_safe, restart_gap

EXPECTED = {
    "F-c.envelope": "PROVED",
    "F-c.raw-idm": "REFUTED",
    "F-c.envelope-idm": "PROVED",
    "F-c.no-stall": "PROVED",
    "F-c.static-leader-stall": "REFUTED",
}


@pytest.fixture(scope="module")
def claims() -> dict[str, ClaimResult]:
    messages: list[str] = []
    out = fc.run_fc_claims(progress=messages.append)
    assert messages and messages[-1] == "F-c: done"
    return {c.id: c for c in out}


def test_every_claim_has_its_expected_status(claims: dict[str, ClaimResult]) -> None:
    assert set(claims) == set(EXPECTED)
    for cid, status in EXPECTED.items():
        c = claims[cid]
        assert c.expected == status, cid
        assert c.status == status, (cid, c.status, c.details)
        assert c.holds
        assert c.statement and c.assumptions and c.bound
        c.to_json()  # JSON-serialisable record


def test_refutations_carry_counterexamples(claims: dict[str, ClaimResult]) -> None:
    for cid in ("F-c.raw-idm", "F-c.static-leader-stall"):
        assert claims[cid].counterexamples, cid


def test_envelope_lemmas_all_unsat(claims: dict[str, ClaimResult]) -> None:
    shipped = [q for q in claims["F-c.envelope"].queries if q.name.startswith("F-c.envelope E")]
    assert len(shipped) == 10
    assert all(q.result == "unsat" for q in shipped), [(q.name, q.result) for q in shipped]


def test_each_wrong_variant_is_rejected(claims: dict[str, ClaimResult]) -> None:
    rejected = {c["variant"]: c for c in claims["F-c.envelope"].counterexamples}
    for var in fc.VARIANTS:
        assert var.name in rejected, var.name
        assert rejected[var.name]["counterexample"], var.name
    stall_variants = {c["variant"] for c in claims["F-c.no-stall"].counterexamples}
    assert stall_variants == {"gap_below_derived_bound", "gap_below_s0", "unbounded_leader_speed"}


def test_variant_rejected_by_the_same_code_path() -> None:
    euler = next(v for v in fc.VARIANTS if v.name == "forward_euler")
    res = fc.prove_envelope(euler.sources(), stop_at_first_failure=True, tightness=False)
    assert not res["proved"] and res["failure"]["answer"] == "sat"
    with pytest.raises(ValueError):
        fc.Variant("bad", "token absent", (("committed", "no such text", "x"),)).sources()


def test_raw_idm_counterexample_replays_to_a_collision(claims: dict[str, ClaimResult]) -> None:
    cex = claims["F-c.raw-idm"].counterexamples[0]
    st = cex["initial_state"]
    assert st["phi_safe"] and phi_safe(st["v"], st["gap"], st["v_lead"], dt=0.05, b_ego=8.0, B_lead=8.0,
                                       a_max=4.0, margin=0.5)
    assert all(-8.0 <= a <= 4.0 for a in cex["leader_acceleration"])
    run = fc.replay_floats(st["v"], st["gap"], st["v_lead"], st["pending_acceleration"],
                          cex["leader_acceleration"], v0=fc.V0_CEX, with_envelope=False)
    k = cex["collision_frame"]
    assert run["gap"][k] < 0 and all(g >= 0 for g in run["gap"][:k])
    assert run["gap"][k] == cex["gap_at_collision"]
    lo, hi = cex["interval_gap_at_collision"]  # the exact (real-arithmetic) gap, enclosed
    assert hi < 0 and lo - 1e-9 <= run["gap"][k] <= hi + 1e-9
    # the same start with the envelope clamp does not collide
    safe = fc.replay_floats(st["v"], st["gap"], st["v_lead"], st["pending_acceleration"],
                           cex["leader_acceleration"], v0=fc.V0_CEX, with_envelope=True)
    assert min(safe["gap"]) >= 0.5 - 1e-9


def test_raw_idm_known_facts(claims: dict[str, ClaimResult]) -> None:
    facts = {c["fact"]: c for c in claims["F-c.raw-idm"].counterexamples if "fact" in c}
    hard = next(f for k, f in facts.items() if "beyond physical" in k)
    assert hard["float"]["a_idm"] < -30 and hard["z3"] == "sat"
    euler = next(f for k, f in facts.items() if "Euler" in k)
    assert euler["float"]["euler_speed"] < 0 and euler["z3"] == "sat"


def test_static_leader_stall_counterexample() -> None:
    runs = fc.static_leader_runs()
    paper = next(r for r in runs if r["model"] == "paper" and r["v0"] == 10.0)
    assert paper["final_speed"] == 0.0 and 3.2 < paper["final_gap"] < 3.3
    assert all(r["final_gap"] < 4.0 and r["final_speed"] == 0.0 for r in runs)


def test_no_stall_in_floats() -> None:
    prm = EnvelopeParams()
    for gap in (fc.S_GO, 5.0, 12.0):
        for v0 in (fc.V0_MIN, 6.0, 21.6):
            for v_start, u0 in ((0.0, 0.0), (0.05, -8.0), (0.1, 4.0)):
                v, u = v_start, u0
                c = min(fc.idm_speed(v, gap, 0.0, v0), prm.envelope(v, gap, 0.0))
                assert c > fc.EPS
                v1, _ = step_distance(v, u, prm.dt, MATH)
                v2, _ = step_distance(v1, prm.actuator(v1, c), prm.dt, MATH)
                assert v2 > fc.EPS
    assert math.isclose(restart_gap(s0=4.0, a=11.0, dt=0.05, eps=0.1), 4.0 / math.sqrt(1 - 0.1 / 0.55))
    assert fc.S_GO == 4.43


def test_keep_smt2_attaches_the_queries() -> None:
    queries: list[Any] = []
    res = fc.prove_no_stall(keep_smt2=True, queries=queries)
    assert res["proved"]
    assert queries and all("(check-sat)" in q.smt2 for q in queries)


def test_envelope_closed_form_and_admissibility() -> None:
    rnd = random.Random(11)
    prm = EnvelopeParams()
    kw = {"dt": prm.dt, "b_ego": prm.b_ego, "B_lead": prm.B_lead, "a_max": prm.a_max, "margin": prm.margin}
    for _ in range(3000):
        v, gap, vl = rnd.uniform(0, 40), rnd.uniform(-1, 120), rnd.uniform(0, 40)
        e = envelope_speed(v, gap, vl, **kw)
        room = prm.b_ego * (2 * (gap - prm.margin) - 3 * v * prm.dt - 2 * prm.a_max * prm.dt ** 2) \
            + prm.b_ego / prm.B_lead * vl * vl
        closed = max(0.0, math.sqrt(room) - prm.b_ego * prm.dt / 2) if room > 0 else 0.0
        assert math.isclose(e, closed, rel_tol=1e-8, abs_tol=1e-8)  # ≤ 1e-9·(1 + e) rounding step-back
        if e > 0:  # the test of envelope_select holds exactly, on the rationals of the float inputs
            N = envelope_radicand(*map(Fraction, (v, gap, vl)), **{k: Fraction(x) for k, x in kw.items()})
            assert Fraction(prm.B_lead) * (Fraction(e) + Fraction(prm.b_ego) * Fraction(prm.dt) / 2) ** 2 <= N
        assert envelope_speed(v, gap + 1.0, vl, **kw) >= e


def test_phi_gap_is_the_boundary_of_phi_safe() -> None:
    prm = EnvelopeParams()
    for v in (0.0, 3.0, 12.0, 30.0):
        for vl in (0.0, 5.0, 30.0):
            g = fc.phi_gap(v, vl)
            assert prm.safe(v, g + 1e-9, vl)
            assert not prm.safe(v, g - 1e-6, vl)


def test_dimension_check() -> None:
    x, y = z3.Reals("x y")
    dims = {"x": fc.LEN, "y": fc.LEN}
    assert fc.dimension_check([x + y >= 0, x * y >= x * x], dims) is None
    assert fc.dimension_check([x + 1 >= 0], dims) is not None
    assert fc.dimension_check([x * x >= y], dims) is not None


def test_envelope_params_reject_bad_bounds() -> None:
    for bad in ({"B_lead": 6.0}, {"b_phys": 7.0}, {"b_phys": 9.0}, {"dt": 0.0}, {"margin": -1.0}):
        with pytest.raises(ValueError):
            EnvelopeParams(**bad)


def _leader_profiles() -> list[tuple[str, list[float]]]:
    n = 160
    out = [(f"brake {b} from {k0}", [0.0] * k0 + [-b] * (n - k0)) for b in (2.0, 5.0, 8.0) for k0 in (0, 20)]
    out.append(("stop and go", ([-8.0] * 15 + [4.0] * 15) * (n // 30) + [-8.0] * (n % 30)))
    return out


def test_closed_loop_min_idm_envelope_never_collides() -> None:
    """Grid of initial speeds, gaps (on and inside the Φ_safe boundary), leader speeds, leader braking
    levels ≤ 8 m/s², pending accelerations; ego braking ≤ 8 m/s² (actuator), one frame of latency."""
    prm = EnvelopeParams()
    worst = math.inf
    runs = 0
    for v0 in (21.6, 0.72 * 8.33):
        for v in (0.0, 5.0, 10.0, 15.0, 20.0, 28.0):
            for ratio in (0.0, 0.5, 1.0, 1.3):
                vl = ratio * v
                for extra in (1e-9, 0.5, 5.0):
                    gap = fc.phi_gap(v, vl) + extra
                    assert prm.safe(v, gap, vl)
                    for u0 in (0.0, prm.a_max):
                        for _name, acc in _leader_profiles():
                            run = fc.replay_floats(v, gap, vl, u0, acc, v0=v0, with_envelope=True)
                            low = min(run["gap"])
                            worst = min(worst, low)
                            runs += 1
                            assert low > 0.0
                            assert low >= prm.margin - 1e-9, (v0, v, vl, gap, u0, _name, low)
    assert runs == 2 * 6 * 4 * 3 * 2 * 7
    assert worst >= prm.margin - 1e-9
