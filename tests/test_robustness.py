"""Embedded robustness (issue 13, docs/specification.md §6 revision 2): never raising in the default mode
whatever happens (inputs, arithmetic, I/O), InputError only in strict mode, a fail-safe stop from what is
known, decisions that own their trajectories, serialised concurrent steps."""

from __future__ import annotations

import contextlib
import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from argus_kernel import ArgusKernel, InputError
from argus_kernel.control import Control
from argus_kernel.replay import replay
from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory

BOUNDS = (np.array([[-100.0, -5.25], [400.0, -5.25]]), np.array([[-100.0, 8.75], [400.0, 8.75]]))


def frame(t: int, x: float = 0.0, v: float = 8.0, ego: Any = None, ads: Any = None, scene: Any = None) -> Frame:
    ego = ego if ego is not None else EgoState(x, 0.0, 0.0, v)
    ads = ads if ads is not None else Trajectory([(x + 2.0 * (k + 1), 0.0) for k in range(20)], v)
    scene = scene if scene is not None else Scene((), (), BOUNDS, 13.9)
    return Frame(t, ego, ads, scene, NavPoint(x + 35.0, 0.0, 0.0))


class _Hostile:
    """An object whose every attribute read raises (a broken perception adapter)."""

    def __getattr__(self, name: str) -> Any:
        raise RuntimeError(f"sensor fault reading {name}")


class _BadFloat(float):
    def __float__(self) -> float:
        raise TypeError("no float for you")

    def __hash__(self) -> int:
        raise TypeError("unhashable")


@pytest.mark.parametrize("bad", ["ego", "scene", "actor", "trajectory"])
def test_hostile_objects_never_raise_in_the_default_mode_and_raise_InputError_in_strict(bad: str) -> None:
    kw: dict[str, Any] = {}
    if bad == "ego":
        kw["ego"] = _Hostile()
    elif bad == "scene":
        kw["scene"] = _Hostile()
    elif bad == "actor":
        kw["scene"] = Scene((_Hostile(),), (), BOUNDS, 13.9)  # type: ignore[arg-type]
    else:
        kw["ads"] = _Hostile()
    d = ArgusKernel().step(frame(0, **kw))
    assert d.controller is Control.MITIGATOR and d.record["input_errors"] and d.record["reasons"]
    assert np.isfinite(d.trajectory.waypoints).all()
    with pytest.raises(InputError):
        ArgusKernel(strict=True).step(frame(0, **kw))


def test_nan_heading_alone_stops_at_the_ego_not_at_the_origin() -> None:
    k = ArgusKernel()
    k.step(frame(0, x=100.0))
    d = k.step(frame(1, ego=EgoState(100.4, 0.0, float("nan"), 8.0)))
    assert d.controller is Control.MITIGATOR
    first = d.trajectory.waypoints[0]
    assert abs(first[0] - 101.4) < 1e-9 and abs(first[1]) < 1e-9  # from (100.4, 0) along the last good heading 0
    assert set(d.trajectory.speeds().tolist()) == {0.0}


def test_the_dispatched_trajectory_is_owned_by_the_decision() -> None:
    wps = np.array([(2.0 * (k + 1), 0.0) for k in range(20)])
    speeds = np.full(20, 8.0)
    d = ArgusKernel().step(frame(0, ads=Trajectory(wps, speeds)))
    assert d.controller is Control.ADS
    before = d.trajectory.waypoints.copy()
    wps[:] = 1e3
    speeds[:] = 40.0
    assert np.array_equal(d.trajectory.waypoints, before) and set(d.trajectory.speeds().tolist()) == {8.0}
    with pytest.raises(ValueError):
        d.trajectory.waypoints[0, 0] = 5.0


def test_an_audit_write_failure_costs_no_decision_and_what_was_written_replays(tmp_path: Path) -> None:
    path = tmp_path / "drive.jsonl"
    k = ArgusKernel(audit_path=str(path))
    for t in range(5):
        k.step(frame(t, x=0.4 * t))
    log = k._log
    assert log is not None and log._fh is not None

    def full(_text: str) -> int:
        raise OSError(28, "No space left on device")

    log._fh.write = full  # type: ignore[method-assign]
    d = k.step(frame(5, x=2.0))
    assert d.controller is Control.ADS and d.record.get("audit_ok") is False and not k.audit_ok
    assert any("audit log: OSError" in r for r in d.record["reasons"])
    for t in range(6, 9):  # the kernel keeps deciding, without a log
        assert k.step(frame(t, x=0.4 * t)).controller is Control.ADS
    k.close()
    res = replay(str(path))
    assert res.outcome == "unsealed" and res.frames == 5, res.message


def test_reset_and_close_never_raise_on_io_errors(tmp_path: Path) -> None:
    k = ArgusKernel(audit_path=str(tmp_path / "a.jsonl"))
    k.step(frame(0))
    assert k._log is not None and k._log._fh is not None

    def broken(*_a: object) -> None:
        raise OSError(5, "I/O error")

    k._log._fh.write = broken  # type: ignore[assignment,method-assign]
    k.reset()
    k.close()
    assert not k.audit_ok


def test_concurrent_steps_on_one_kernel_are_serialised(tmp_path: Path) -> None:
    path = tmp_path / "threads.jsonl"
    k = ArgusKernel(audit_path=str(path))
    errors: list[BaseException] = []
    decisions: list[Any] = []

    def drive(ts: range) -> None:
        try:
            for t in ts:
                decisions.append(k.step(frame(t, x=0.4 * t)))
        except BaseException as err:  # pragma: no cover - the assertion below reports it
            errors.append(err)

    threads = [threading.Thread(target=drive, args=(range(i, 200, 2),)) for i in (0, 1)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    k.close()
    assert not errors and len(decisions) == 200
    accepted = [d for d in decisions if not d.record.get("rejected")]
    ts = [d.record["t"] for d in accepted]
    assert ts == sorted(ts) and len(set(ts)) == len(ts)  # accepted frames strictly increase
    assert replay(str(path)).ok


def test_bad_float_subclass_inputs_are_input_errors() -> None:
    d = ArgusKernel().step(frame(0, ego=EgoState(_BadFloat(1.0), 0.0, 0.0, 8.0)))
    assert d.controller is Control.MITIGATOR and d.record["input_errors"]


def test_a_rejected_frame_in_the_log_replays(tmp_path: Path) -> None:
    path = tmp_path / "dup.jsonl"
    with ArgusKernel(audit_path=str(path)) as k:
        for t in (0, 1, 2, 2, 3):
            k.step(frame(t, x=0.4 * t))
    assert replay(str(path)).ok


class _BadId:
    def __hash__(self) -> int:
        raise TypeError("unhashable id")

    def __eq__(self, other: object) -> bool:
        raise TypeError("incomparable id")


def test_an_actor_id_whose_hash_raises_never_escapes_in_the_default_mode() -> None:
    scene = Scene((Actor(_BadId(), ActorKind.VEHICLE, 20.0, 0.0, 0.0, 5.0, 4.9, 2.1),), (), BOUNDS, 13.9)  # type: ignore[arg-type]
    d = ArgusKernel().step(frame(0, scene=scene))
    assert d.controller is Control.MITIGATOR and d.record["input_errors"]
    with pytest.raises(InputError):
        ArgusKernel(strict=True).step(frame(0, scene=scene))


@pytest.mark.parametrize("case", ["actor_speed", "ego_length", "ego_speed", "nav_far", "many_waypoints",
                                  "speed_limit", "many_actors"])
def test_finite_but_absurd_values_are_input_errors_from_the_declared_ranges(case: str) -> None:
    from argus_kernel.ranges import LIMITS

    veh = Actor(1, ActorKind.VEHICLE, 20.0, 0.0, 0.0, 1e5, 4.9, 2.1)
    f = {
        "actor_speed": lambda: frame(0, scene=Scene((veh,), (), BOUNDS, 13.9)),
        "ego_length": lambda: frame(0, ego=EgoState(0.0, 0.0, 0.0, 8.0, 1e300, 2.1)),
        "ego_speed": lambda: frame(0, ego=EgoState(0.0, 0.0, 0.0, 1e308)),
        "nav_far": lambda: Frame(0, EgoState(0.0, 0.0, 0.0, 8.0), Trajectory([(2.0, 0.0)], 8.0),
                                 Scene((), (), BOUNDS, 13.9), NavPoint(1e6 - 1.0, 0.0, 0.0)),
        "many_waypoints": lambda: frame(0, ads=Trajectory(np.column_stack(
            [np.linspace(1.0, 900.0, LIMITS.waypoints + 1), np.zeros(LIMITS.waypoints + 1)]), 8.0)),
        "speed_limit": lambda: frame(0, scene=Scene((), (), BOUNDS, 1e300)),
        "many_actors": lambda: frame(0, scene=Scene(tuple(Actor(j, ActorKind.STATIC, 50.0 + j, 30.0, 0.0, 0.0, 1.0, 1.0)
                                                        for j in range(LIMITS.actors + 1)), (), BOUNDS, 13.9)),
    }[case]()
    d = ArgusKernel().step(f)
    assert d.controller is Control.MITIGATOR and d.record["input_errors"], case
    with pytest.raises(InputError):
        ArgusKernel(strict=True).step(f)


def test_a_non_finite_prediction_from_finite_inputs_counts_as_a_hazard(monkeypatch: pytest.MonkeyPatch) -> None:
    import argus_kernel.monitor as monitor

    real = monitor.predict_constant

    def poisoned(*args: Any, **kw: Any) -> Any:
        x, y, th, v = real(*args, **kw)
        return x * np.nan, y, th, v

    monkeypatch.setattr(monitor, "predict_constant", poisoned)
    d = ArgusKernel().step(frame(0, scene=Scene((Actor(1, ActorKind.VEHICLE, 60.0, 3.5, 0.0, 5.0, 4.9, 2.1),),
                                                (), BOUNDS, 13.9)))
    assert d.flags.collision and any("non-finite prediction" in r for r in d.record["reasons"])


def test_deadline_on_a_budget_overrun_returns_the_stop_and_replays_from_the_log(tmp_path: Path) -> None:
    """SPEC §6 revision 2 (issue 13): with `deadline`, a step over its budget skips the leader search
    (imminent, fail closed) and the plan (stop trajectory); the events are in the decision, and replay
    takes them from the log, not from the clock."""
    from argus_kernel.config import KernelConfig

    cfg = KernelConfig().replace(deadline=True, frame_budget_ms=1e-3)  # every step overruns 1 µs
    p = tmp_path / "d.jsonl"
    k = ArgusKernel(cfg, audit_path=str(p))
    decisions = [k.step(frame(t, x=0.4 * t)) for t in range(12)]
    k.close()
    for d in decisions:
        assert d.record["deadline"]["stages"] == ["composed", "plan"], d.record.get("deadline")
        assert d.controller is Control.MITIGATOR and d.flags.imminent
        assert d.trajectory.speed == 0.0 and d.record["source"] == "stop"
    assert replay(str(p)).outcome == "sealed"
    # the clock is not read on replay: a kernel told "no event" plans although it is over budget
    k2 = ArgusKernel(cfg)
    k2._replay_deadline = {}
    d2 = k2.step(frame(0))
    assert "deadline" not in d2.record and d2.record["source"] != "stop"
    # off (the default): the overrun is recorded and nothing else changes
    off = ArgusKernel(KernelConfig().replace(frame_budget_ms=1e-3)).step(frame(0))
    assert off.record["overrun"] is True and "deadline" not in off.record and off.controller is Control.ADS


HOSTILE_FRAMES = [0]


def _finite(decision: Any) -> None:
    traj = decision.trajectory
    speeds = np.atleast_1d(np.asarray(traj.speed, dtype=float))
    assert traj.waypoints.shape[0] > 0 and np.isfinite(traj.waypoints).all()
    assert np.isfinite(speeds).all() and (speeds >= 0).all()


from argus_kernel.properties.profiles import scaled_settings  # noqa: E402
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from argus_kernel.testing import HOSTILE_OBJECT_KINDS, frames, hostile_frames, hostile_object_frame  # noqa: E402


@st.composite
def _hostile_runs(draw: st.DrawFn) -> list[object]:
    """25 frames around one drawn valid frame: each step a hostile-object variant, a hostile value frame,
    the valid frame itself, or a duplicate / late / gapped t (few draws per step: long runs stay cheap)."""
    base = draw(frames(0))
    bad_values = [draw(hostile_frames(0)) for _ in range(2)]
    out: list[object] = []
    t = 0
    for _ in range(25):
        kind = draw(st.integers(0, HOSTILE_OBJECT_KINDS + 3))
        t += draw(st.sampled_from([1, 1, 1, 0, -1, 3]))
        tt = max(t, 0)
        if kind < HOSTILE_OBJECT_KINDS:
            out.append(hostile_object_frame(base, tt, kind, draw(st.integers(0, 8)),
                                            draw(st.sampled_from([1e300, 1e150, 1e5, 5e3]))))
        elif kind == HOSTILE_OBJECT_KINDS:
            out.append(bad_values[0])
        elif kind == HOSTILE_OBJECT_KINDS + 1:
            out.append(bad_values[1])
        else:
            out.append(Frame(tt, base.ego, base.ads, base.scene, base.nav_point))
    return out


@scaled_settings(ci_examples=800, thorough_examples=8000)
@given(_hostile_runs())
def test_hostile_frames_and_objects_never_escape_and_strict_raises_only_InputError(run: list[object]) -> None:
    """Issue 13 acceptance: ≥ 20,000 hostile frames and objects in CI (25 per example × 800): zero
    exceptions in the default mode, only InputError in strict mode, every decision finite, every non-ADS
    decision recorded with its reason."""
    k, s = ArgusKernel(), ArgusKernel(strict=True)
    for f in run:
        HOSTILE_FRAMES[0] += 1
        d = k.step(f)  # type: ignore[arg-type]
        _finite(d)
        if d.controller is Control.MITIGATOR:
            assert d.record["reasons"], d.record
        with contextlib.suppress(InputError):  # strict mode: InputError and nothing else
            s.step(f)  # type: ignore[arg-type]


def test_hostile_fuzz_covered_at_least_20000_frames() -> None:
    assert HOSTILE_FRAMES[0] >= 20_000, HOSTILE_FRAMES[0]
