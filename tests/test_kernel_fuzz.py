"""Robustness of ArgusKernel.step (issue 5): hypothesis fuzzing over valid and hostile frames (≥ 10,000
frames in the CI profile) and a long run with flat memory."""

from __future__ import annotations

import numpy as np
from argus_kernel.properties.profiles import load_profile, scaled_settings
from hypothesis import given
from hypothesis import strategies as st

from argus_kernel import ArgusKernel, Control, KernelConfig
from argus_kernel.testing import frame_sequences, hostile_frames

load_profile()
V_MAX = KernelConfig().max_speed  # no dispatched speed may exceed it
FRAMES = [0]  # frames stepped by the fuzz test (the issue asks for ≥ 10,000 in the CI profile)


def _check(decision: object) -> None:
    traj = decision.trajectory  # type: ignore[attr-defined]
    speeds = np.atleast_1d(np.asarray(traj.speed, dtype=float))
    assert traj.waypoints.shape[0] > 0 and np.isfinite(traj.waypoints).all()
    assert np.isfinite(speeds).all() and (speeds >= 0).all() and (speeds <= V_MAX).all()


@scaled_settings(ci_examples=700, thorough_examples=7000)
@given(frames=frame_sequences(max_frames=30), hostile=st.lists(st.tuples(st.integers(0, 19), hostile_frames()),
                                                                 max_size=3))
def test_step_never_raises_and_always_dispatches_a_finite_trajectory(frames: list, hostile: list) -> None:
    kernel = ArgusKernel()
    seq: list[object] = list(frames)
    for pos, bad in hostile:
        seq.insert(min(pos, len(seq)), bad)
    for f in seq:
        FRAMES[0] += 1
        d = kernel.step(f)  # type: ignore[arg-type]
        _check(d)
        if d.record["input_errors"]:
            assert d.controller is Control.MITIGATOR


def test_fuzz_covered_at_least_10000_frames() -> None:
    assert FRAMES[0] >= 10_000, FRAMES[0]


def test_long_run_memory_is_flat() -> None:
    """10,000 frames (16 actors, the mitigator in control most of the time): the peak RSS after the first
    1,000 frames does not grow by more than 5 MB over the remaining 9,000."""
    import resource

    from argus_kernel.benchmarks.monitor import scene_frames

    fr = scene_frames(16, 50)
    kernel = ArgusKernel(KernelConfig())
    peaks = []
    for rep in range(200):
        kernel.reset()
        for f in fr:
            kernel.step(f)
        if rep in (19, 199):
            peaks.append(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)  # KiB on Linux
    assert peaks[1] - peaks[0] < 5 * 1024, peaks


@scaled_settings(ci_examples=1000, thorough_examples=20000)
@given(f=st.one_of(hostile_frames(), frame_sequences(max_frames=2).map(lambda fs: fs[-1])))
def test_fast_input_screen_never_passes_a_frame_the_full_check_rejects(f: object) -> None:
    from argus_kernel.kernel import _fast_valid
    from argus_kernel.scene import Frame

    if isinstance(f, Frame) and _fast_valid(f):
        assert f.problems() == []


def test_fast_input_screen_reads_the_declared_rules() -> None:
    """Issue 19, 3: the fast screen's per-column rules are `Actor._FLOATS`' (the actor table's columns are
    those fields in order), so a rule declared once governs both `problems()` and the screen; a frame whose
    actor breaks each declared rule is rejected by both."""
    import dataclasses
    import math

    from argus_kernel.columns import INPUT_COLUMNS, ActorColumn
    from argus_kernel.kernel import _NONNEGATIVE, _POSITIVE, _fast_valid
    from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory

    assert [name for name, _ in Actor._FLOATS] == [c.name.lower() for c in ActorColumn][:INPUT_COLUMNS]
    assert _NONNEGATIVE == [j for j, (_, r) in enumerate(Actor._FLOATS) if r == ">=0"] and _NONNEGATIVE
    assert _POSITIVE == [j for j, (_, r) in enumerate(Actor._FLOATS) if r == ">0"] and _POSITIVE
    good = Actor(1, ActorKind.VEHICLE, 10.0, 0.0, 0.0, 5.0, 4.5, 2.0)

    def frame(actor: Actor) -> Frame:
        return Frame(0, EgoState(0.0, 0.0, 0.0, 5.0), Trajectory([(1.0, 0.0)], 5.0), Scene((actor,)),
                     NavPoint(20.0, 0.0, 0.0))

    assert _fast_valid(frame(good)) and frame(good).problems() == []
    for name, rule in Actor._FLOATS:
        bad = {"": math.nan, ">0": 0.0, ">=0": -1.0}[rule]
        f = frame(dataclasses.replace(good, **{name: bad}))
        assert not _fast_valid(f) and f.problems(), name
