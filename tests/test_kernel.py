"""ArgusKernel.step (SPEC §1, §6): the pipeline, fail-safe input handling, strict mode, audit log, replay."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from argus_kernel import (
    Actor,
    ActorKind,
    Control,
    EgoState,
    Frame,
    InputError,
    KernelConfig,
    NavPoint,
    Scene,
    Trajectory,
)
from argus_kernel.kernel import ArgusKernel
from argus_kernel.replay import replay

BOUNDS = (np.array([[-60.0, -5.25], [400.0, -5.25]]), np.array([[-60.0, 8.75], [400.0, 8.75]]))


def frame(t: int, x: float = 0.0, v: float = 8.0, actors: tuple[Actor, ...] = (), **over: object) -> Frame:
    ego = over.pop("ego", EgoState(x, 0.0, 0.0, v))
    ads = over.pop("ads", Trajectory([(x + 2.0 * (k + 1), 0.0) for k in range(20)], v))
    scene = over.pop("scene", Scene(actors, (), BOUNDS, 13.9))
    return Frame(t, ego, ads, scene, NavPoint(x + 35.0, 0.0, 0.0))  # type: ignore[arg-type]


OBSTACLE = Actor(1, ActorKind.STATIC, 20.0, 0.0, 0.0, 0.0, 4.5, 2.0)


def test_ads_in_control_dispatches_the_ads_trajectory() -> None:
    k = ArgusKernel()
    f = frame(0)
    d = k.step(f)
    assert d.controller is Control.ADS and d.trajectory == f.ads and not d.record["input_errors"]
    for key in ("input_digest", "flags", "collision_frame", "gate", "reasons", "timings", "controller"):
        assert key in d.record


def test_takeover_dispatches_the_mitigator_trajectory() -> None:
    k = ArgusKernel()
    controllers = [k.step(frame(t, x=0.4 * t, actors=(OBSTACLE,))).controller for t in range(6)]
    assert controllers[:3] == [Control.ADS] * 3 and controllers[3] is Control.MITIGATOR  # l = 4 flags
    d = k.step(frame(6, x=2.4, actors=(OBSTACLE,)))
    assert d.controller is Control.MITIGATOR and d.record["mitigator"] is not None
    assert "takeover gate: mitigator in control" in d.record["reasons"]


BAD_FRAMES = {
    "non-finite": lambda: frame(0, ego=EgoState(math.nan, 0.0, 0.0, 8.0)),
    "negative size": lambda: frame(0, actors=(Actor(1, ActorKind.VEHICLE, 20.0, 0.0, 0.0, 0.0, -4.0, 2.0),)),
    "unknown enum": lambda: frame(0, actors=(Actor(1, "TRUCK", 20.0, 0.0, 0.0, 0.0, 4.0, 2.0),)),  # type: ignore[arg-type]
    "duplicate ids": lambda: frame(0, actors=(OBSTACLE, Actor(1, ActorKind.STATIC, 40.0, 0.0, 0.0, 0.0, 1.0, 1.0))),
    "empty trajectory": lambda: frame(0, ads=Trajectory(np.zeros((0, 2)), 8.0)),
    "non-finite trajectory": lambda: frame(0, ads=Trajectory([(1.0, math.inf), (2.0, 0.0)], 8.0)),
    "negative speed": lambda: frame(0, ads=Trajectory([(1.0, 0.0), (2.0, 0.0)], -3.0)),
    "absurd coordinates": lambda: frame(0, ego=EgoState(5e7, 0.0, 0.0, 8.0)),
}


@pytest.mark.parametrize("name", sorted(BAD_FRAMES))
def test_bad_input_never_raises_and_the_mitigator_drives(name: str) -> None:
    d = ArgusKernel().step(BAD_FRAMES[name]())
    assert d.record["input_errors"], name
    assert d.controller is Control.MITIGATOR
    speeds = np.atleast_1d(np.asarray(d.trajectory.speed, dtype=float))
    assert np.isfinite(d.trajectory.waypoints).all() and np.isfinite(speeds).all() and (speeds >= 0).all()


@pytest.mark.parametrize("name", sorted(BAD_FRAMES))
def test_strict_mode_raises_InputError_naming_the_field(name: str) -> None:
    with pytest.raises(InputError) as err:
        ArgusKernel(strict=True).step(BAD_FRAMES[name]())
    assert "frame." in str(err.value)


def test_a_frame_not_after_the_last_accepted_is_rejected_without_changing_state() -> None:
    """SPEC §6 sequencing (issue 13): 0, 1, 2, 2, 3 — the duplicate gets the fail-safe stop, 3 is accepted."""
    k = ArgusKernel()
    for t in (0, 1, 2):
        assert k.step(frame(t)).controller is Control.ADS
    snap = (k.gate.snapshot(), k.monitor.state_json(), k._last_t)
    d = k.step(frame(2))
    assert d.record["rejected"] and d.controller is Control.MITIGATOR and "frame.t" in d.record["input_errors"][0]
    assert (k.gate.snapshot(), k.monitor.state_json(), k._last_t) == snap
    d = k.step(frame(3))
    assert d.controller is Control.ADS and not d.record["input_errors"]
    assert k.step(frame(1)).record["rejected"]  # late
    with pytest.raises(InputError, match=r"frame\.t"):
        s = ArgusKernel(strict=True)
        s.step(frame(0))
        s.step(frame(0))


def test_a_gap_is_accepted_recorded_and_restarts_the_histories() -> None:
    k = ArgusKernel()
    k.step(frame(0))
    d = k.step(frame(5))
    assert d.record["gap"] == 4 and not d.record["input_errors"] and d.controller is Control.ADS
    assert any("frame gap" in r for r in d.record["reasons"])
    s = ArgusKernel(strict=True)
    s.step(frame(0))
    assert s.step(frame(7)).record["gap"] == 6


def test_not_a_frame_at_all() -> None:
    d = ArgusKernel().step("garbage")  # type: ignore[arg-type]
    assert d.record["input_errors"] and d.controller is Control.MITIGATOR


def _drive(path: Path, n: int) -> None:
    with ArgusKernel(audit_path=str(path)) as k:
        x, v = 0.0, 8.0
        for t in range(n):
            d = k.step(frame(t, x=x, v=v, actors=(Actor(1, ActorKind.STATIC, 60.0, 0.0, 0.0, 0.0, 4.5, 2.0),)))
            v = float(np.atleast_1d(d.trajectory.speed)[0])
            x += v * 0.05


def test_audit_log_replays_bit_identically(tmp_path: Path) -> None:
    log = tmp_path / "audit.jsonl"
    _drive(log, 120)
    r = replay(str(log))
    assert r.ok and r.frames == 120, r


def test_audit_log_one_byte_edit_is_reported_at_that_record(tmp_path: Path) -> None:
    log = tmp_path / "audit.jsonl"
    _drive(log, 40)
    lines = log.read_text(encoding="utf-8").split("\n")
    target = 17  # 0-based line index: header is line 0
    i = lines[target].index('"controller":"') + len('"controller":"')
    lines[target] = lines[target][:i] + ("X" if lines[target][i] != "X" else "Y") + lines[target][i + 1:]
    log.write_text("\n".join(lines), encoding="utf-8")
    r = replay(str(log))
    assert not r.ok and r.line == target + 1, r


def test_audit_log_of_10000_frames_replays_bit_identically(tmp_path: Path) -> None:
    """Issue 5 acceptance: a 10,000-frame log replays bit-identically (a quiet road keeps this fast)."""
    log = tmp_path / "long.jsonl"
    with ArgusKernel(audit_path=str(log)) as k:
        for t in range(10_000):
            x = 0.4 * t
            k.step(frame(t, x=x, actors=(Actor(5, ActorKind.VEHICLE, x + 30.0, 3.5, 0.0, 8.0, 4.9, 2.1),)))
    r = replay(str(log))
    assert r.ok and r.frames == 10_000, r


def test_Fa_initial_state_is_checked_and_reported_at_the_first_frame() -> None:
    safe = ArgusKernel().step(frame(0, actors=(Actor(1, ActorKind.STATIC, 60.0, 0.0, 0.0, 0.0, 4.5, 2.0),)))
    assert safe.record["initial_state"] == {"claim": "F-a", "checked": True, "holds": True, "leaders": 1,
                                            "outside_phi_safe": []}
    close = ArgusKernel().step(frame(0, actors=(Actor(1, ActorKind.STATIC, 6.0, 0.0, 0.0, 0.0, 4.5, 2.0),)))
    check = close.record["initial_state"]
    assert check["holds"] is False and check["outside_phi_safe"] == ["1"]
    k = ArgusKernel()
    k.step(frame(0))
    assert "initial_state" not in k.step(frame(1, x=0.4)).record  # only at the first frame


def test_a_bad_frame_does_not_poison_the_monitor_memory() -> None:
    k = ArgusKernel()
    lead = Actor(3, ActorKind.VEHICLE, 20.0, 0.0, 0.0, 2.0, 4.9, 2.1)
    k.step(frame(0, actors=(lead,)))
    bad = k.step(frame(1, x=0.4, actors=(Actor(3, ActorKind.VEHICLE, 20.1, 0.0, 0.0, math.nan, 4.9, 2.1),)))
    assert bad.record["input_errors"] and bad.record["monitor"] is None
    good = k.step(frame(2, x=0.8, actors=(Actor(3, ActorKind.VEHICLE, 20.2, 0.0, 0.0, 2.0, 4.9, 2.1),)))
    assert not good.record["input_errors"] and good.collision_frame is not None  # still predicted


@pytest.mark.parametrize("l_", [1, 3, 4])
def test_Fd_takeover_in_the_frame_condition_3_is_met_with_the_mitigator_trajectory(l_: int) -> None:
    """F-d (SPEC §5): the frame in which the l-th collision flag enters the window is already dispatched by
    the mitigator (zero frames of gate latency, G1 at kernel level), and its step time is recorded against
    the frame budget (the measured worst case is F-d's measurement in `argus-kernel verify`)."""
    k = ArgusKernel(KernelConfig().replace(l=l_))
    flags = 0
    for t in range(8):
        f = frame(t, x=0.4 * t, actors=(OBSTACLE,))
        d = k.step(f)
        flags += d.flags.collision
        if flags < l_:
            assert d.controller is Control.ADS and d.trajectory == f.ads
        else:
            assert d.controller is Control.MITIGATOR and d.trajectory != f.ads and d.record["mitigator"]
            assert 0.0 < d.record["timings"]["step_ms"] and d.record["overrun"] is (
                d.record["timings"]["step_ms"] > KernelConfig().frame_budget_ms)
            break
    else:
        pytest.fail("no takeover")


def test_Fa_claim_rejects_a_check_that_always_holds(monkeypatch: pytest.MonkeyPatch) -> None:
    """F-a's evidence (proofs/fa_claim.py) fails on a wrong variant of the check: one that always reports
    s_0 ∈ Φ_safe."""
    from argus_kernel.proofs.fa_claim import run_fa_claim

    assert run_fa_claim()[0].status == "EVIDENCED"
    monkeypatch.setattr(ArgusKernel, "_initial_state_check",
                        lambda self, frame, result, errors: {"claim": "F-a", "checked": True, "holds": True,
                                                             "leaders": 1, "outside_phi_safe": []})
    res = run_fa_claim()[0]
    assert res.status == "REFUTED" and res.counterexamples
