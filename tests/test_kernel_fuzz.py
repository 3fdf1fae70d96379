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
