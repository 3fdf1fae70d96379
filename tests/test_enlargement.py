"""Enlargement sufficiency (issue 3 item 5; SPEC §3 enlargement, SPEC §5 F-b): a reduced, fast run of
`proofs.enlargement` — the optimiser is at least as strong as obvious candidates, its answer replays in numpy,
zero bounds are covered, and the claim record is well formed."""

from __future__ import annotations

import numpy as np
import pytest
from argus_kernel.proofs.enlargement import (
    AGREE_TOL,
    CLAIM_ID,
    FrameResult,
    LimitQuery,
    Scenario,
    closed_form_da,
    coverage_limit,
    margin_numpy,
    run_enlargement_claim,
    vehicle,
    worst_at_frame,
)

from argus_kernel.dynamics import MATH, kbm_step
from argus_kernel.prediction import enlargement

H, DT = 60, 0.05
SC = vehicle("vehicle v0=10 Δa=1 Δδ=0.02", 10.0, 1.0, 0.02)
FRAMES = (30, 60)


@pytest.fixture(scope="module")
def worst() -> dict[int, FrameResult]:
    return {i: worst_at_frame(SC, i, starts=1, rng=np.random.default_rng([7, i]), horizon=H, dt=DT)
            for i in FRAMES}


def _constant(sc: Scenario, frame: int, u: float, w: float) -> np.ndarray:
    return np.vstack([np.full(frame, u), np.full(frame, w)])


def _candidates(sc: Scenario, frame: int) -> dict[str, np.ndarray]:
    (lo_a, hi_a), (lo_d, hi_d) = sc.control_bounds()
    return {
        "full braking": _constant(sc, frame, lo_a, 0.0),
        "full acceleration": _constant(sc, frame, hi_a, 0.0),
        "full steering": _constant(sc, frame, 0.0, hi_d),
        "braking and steering": _constant(sc, frame, lo_a, hi_d),
        "acceleration and steering": _constant(sc, frame, hi_a, lo_d),
    }


@pytest.mark.parametrize("frame", FRAMES)
def test_optimiser_not_weaker_than_hand_picked_sequences(worst: dict[int, FrameResult], frame: int) -> None:
    r = worst[frame]
    for name, seq in _candidates(SC, frame).items():
        m = margin_numpy(SC, frame, seq, horizon=H, dt=DT)[0]
        # up to IPOPT's convergence tolerance (an interior point stops ~1e-9 short of a bang-bang optimum)
        assert r.margin <= m + AGREE_TOL, f"{name}: hand-picked margin {m} beats IPOPT's {r.margin}"


def test_full_braking_matches_closed_form() -> None:
    # Δδ = 0, no stop: e_lon = −Δa t²/2, so the margin is (f_i − 1)·L/2 − Δa t²/2 (−2.05 m at t = 3 s).
    seq = _candidates(SC, H)["full braking"]
    m, lon, lat = margin_numpy(SC, H, seq, horizon=H, dt=DT)
    f = float(enlargement(SC.k, H)[H])
    assert lon == pytest.approx((f - 1.0) * SC.length / 2 - SC.du * (H * DT) ** 2 / 2, abs=1e-9)
    assert lat == pytest.approx((f - 1.0) * SC.width / 2, abs=1e-12)
    assert m == pytest.approx(-2.05, abs=1e-9)


@pytest.mark.parametrize("frame", FRAMES)
def test_numpy_replay_agrees_with_ipopt(worst: dict[int, FrameResult], frame: int) -> None:
    r = worst[frame]
    assert r.controls.shape == (2, frame)
    (lo_a, hi_a), (lo_d, hi_d) = SC.control_bounds()
    assert np.all((r.controls[0] >= lo_a) & (r.controls[0] <= hi_a))
    assert np.all((r.controls[1] >= lo_d) & (r.controls[1] <= hi_d))
    # an independent replay: the float kbm_step frame by frame, then the criterion written out again
    x, y, th, v = 0.0, 0.0, 0.0, SC.v0
    for a, d in r.controls.T:
        x, y, th, v = kbm_step(x, y, th, v, float(a), float(d), SC.length, DT, MATH)
    px = SC.v0 * frame * DT  # the constant-control prediction from (a0, δ0) = (0, 0): straight, constant speed
    f = float(enlargement(SC.k, H)[frame])
    c, s = abs(np.cos(th)), abs(np.sin(th))
    lon = f * SC.length / 2 - abs(x - px) - SC.length / 2 * c - SC.width / 2 * s
    lat = f * SC.width / 2 - abs(y) - SC.length / 2 * s - SC.width / 2 * c
    assert min(lon, lat) == pytest.approx(r.margin, abs=1e-9)
    assert abs(r.objective - r.margin) <= AGREE_TOL
    assert r.margin < 0.0  # these bounds are not covered at frames 30 and 60


def test_zero_bounds_are_covered_everywhere() -> None:
    sc = vehicle("zero", 10.0, 0.0, 0.0)
    for frame in (1, 10, 60):
        r = worst_at_frame(sc, frame, starts=1, rng=np.random.default_rng(frame), horizon=H, dt=DT)
        exact = (float(enlargement(sc.k, H)[frame]) - 1.0) * min(sc.length, sc.width) / 2
        assert r.margin >= 0.0
        assert r.margin == pytest.approx(exact, abs=1e-9)


def test_coverage_limit_matches_closed_form() -> None:
    base = vehicle("vehicle v0=10", 10.0, 0.0, 0.0)
    closed = closed_form_da(base.k, base.length, H, DT)
    assert closed == pytest.approx(4.9 / 9.0)
    lim = coverage_limit(LimitQuery("Δa", base, "du", 1.0, closed), frames=(30, 60), horizon=H, dt=DT)
    assert lim.covered <= closed + 1e-6 <= lim.not_covered + 2e-6
    assert lim.not_covered - lim.covered <= 1e-3 * lim.not_covered
    assert lim.worst_not_covered is not None and lim.worst_not_covered.frame == 60


def test_claim_record() -> None:
    seen: list[str] = []
    (res,) = run_enlargement_claim(scenarios=[SC], limits=[], frames=(20, 60), starts=1, jobs=1,
                                   progress=seen.append)
    assert res.id == CLAIM_ID == "F-b.enlargement"
    assert res.status == "EVIDENCED" and res.expected == "EVIDENCED" and res.holds
    assert "not a proof" in res.statement
    text = " ".join(res.assumptions)
    for needle in ("Δa", "Δδ", "dt = 0.05", "H = 60", "IPOPT", "local", "Coverage criterion", "starts"):
        assert needle in text, needle
    assert res.counterexamples and all(c["margin_m"] < 0.0 for c in res.counterexamples)
    cex = res.counterexamples[0]
    assert cex["frame"] == 60 and len(cex["controls"]["a"]) == 60 and cex["controls_summary"]
    assert any(SC.name in d and "not covered" in d for d in res.details)
    assert seen and res.to_json()["holds"] is True
