"""The float fast path (argus_kernel/floatpath.py): the compiled loops return the source loops' floats bit
for bit, they are compiled (not the fallback), the calls they inline are gone, and a compile that cannot
be made falls back to the source function."""

from __future__ import annotations

import math

import numpy as np
import pytest

from argus_kernel import dynamics, prediction
from argus_kernel.dynamics import MATH, Ops, speed_control, step_distance
from argus_kernel.floatpath import float_compiled


def _bits(values: object) -> bytes:
    return np.asarray(values, dtype=np.float64).tobytes()  # bit patterns: 0.0 and −0.0 differ


def test_float_path_is_compiled_for_both_loops() -> None:
    """Both scalar loops of the kernel run compiled; their generated source calls none of the inlined
    generic functions and none of the backend's operations through the backend object."""
    for compiled, gone in ((dynamics.SPEED_PROFILE, ("speed_control(", "step_distance(")),
                           (prediction.PREDICT_EGO_TRACKING, ("pursuit_controls(", "kbm_step(", "sinc(",
                                                              "step_distance(", "speed_control("))):
        assert compiled.fallback is None, compiled.fallback
        assert compiled.call is not compiled.source_fn
        assert not any(g in compiled.source for g in gone), compiled.source
        assert "MATH." not in compiled.source and "ops." not in compiled.source
    assert dynamics.speed_profile is dynamics.SPEED_PROFILE.call
    assert prediction.predict_ego_tracking is prediction.PREDICT_EGO_TRACKING.call
    assert dynamics.speed_profile.__name__ == "speed_profile"


@pytest.mark.parametrize("seed", range(4))
def test_compiled_speed_profile_equals_its_source_bit_for_bit(seed: int) -> None:
    """Random controller gains and speeds, including a standstill start, a target of 0 (the stop inside a
    step) and targets reached exactly (the fixed-point exit)."""
    rng = np.random.default_rng(seed)
    for k in range(600):
        v = 0.0 if k % 7 == 0 else float(rng.uniform(0.0, 40.0))
        tv = (0.0, v, float(rng.uniform(0.0, 40.0)))[k % 3]
        args = (v, tv, float(rng.uniform(0.1, 20.0)), -float(rng.uniform(0.5, 12.0)), float(rng.uniform(0.5, 6.0)),
                float(rng.choice([0.05, 0.1, 0.01])), int(rng.integers(0, 90)))
        got, want = dynamics.speed_profile(*args), dynamics.speed_profile_source(*args)
        assert _bits(got[0]) == _bits(want[0]) and _bits(got[1]) == _bits(want[1]), args


@pytest.mark.parametrize("seed", range(4))
def test_compiled_tracking_prediction_equals_its_source_bit_for_bit(seed: int) -> None:
    """Random paths (bends, reversals, a single waypoint), speeds including 0 (the fixed-point exit), a
    near-zero curvature (sinc's Taylor branch) and steering beyond the clip."""
    rng = np.random.default_rng(100 + seed)
    for k in range(150):
        n = int(rng.integers(1, 24))
        if k % 5 == 0:
            wps = np.column_stack([np.arange(1, n + 1) * 2.0, np.full(n, 1e-7)])  # nearly straight
        else:
            wps = np.cumsum(rng.normal(0.0, 2.5, (n, 2)) + np.array([1.0, 0.0]), axis=0)
        speeds = np.zeros(n) if k % 4 == 0 else rng.uniform(0.0, 20.0, n)
        args = (float(rng.normal(0, 2)), float(rng.normal(0, 2)), float(rng.uniform(-math.pi, math.pi)),
                0.0 if k % 6 == 0 else float(rng.uniform(0.0, 20.0)), wps, speeds, float(rng.uniform(2.0, 12.0)),
                0.05, int(rng.integers(0, 80)), float(rng.uniform(1.0, 10.0)), float(rng.uniform(0.2, 4.0)),
                float(rng.uniform(0.1, 0.7)), -float(rng.uniform(1.0, 10.0)), float(rng.uniform(0.5, 5.0)))
        got = prediction.predict_ego_tracking(*args)
        want = prediction.predict_ego_tracking_source(*args)
        assert all(_bits(p) == _bits(q) for p, q in zip(got, want, strict=True)), k


def _wrong_profile(v: float, tv: float, kp: float, a_min: float, a_max: float, dt: float,
                   steps: int) -> tuple[list[float], list[float]]:
    """A deliberately wrong variant (the limits swapped): the differential check must tell it apart."""
    speeds, dist = [v], [0.0]
    driven = 0.0
    for _ in range(steps):
        a = speed_control(v, tv, kp, a_min, a_max, MATH)
        v, ds = step_distance(v, -a, dt, MATH)
        driven += ds
        speeds.append(v)
        dist.append(driven)
    return speeds, dist


def test_the_bit_for_bit_check_rejects_a_wrong_loop() -> None:
    """Non-vacuity of the equality tests above: a compiled wrong variant differs from the source loop."""
    wrong = float_compiled(_wrong_profile, MATH, "MATH", inline=(speed_control, step_distance), methods=Ops)
    assert wrong.fallback is None
    args = (8.0, 12.0, 1.0, -8.0, 4.0, 0.05, 60)
    assert _bits(wrong.call(*args)[1]) != _bits(dynamics.speed_profile_source(*args)[1])
    assert _bits(wrong.call(*args)[1]) == _bits(_wrong_profile(*args)[1])


def test_a_loop_without_source_falls_back_to_itself() -> None:
    """Fail-safe: a function whose source cannot be read (here: built by exec) is used as it is."""
    namespace: dict[str, object] = {}
    exec("def loop(v, a, dt):\n    return step_distance(v, a, dt, MATH)\n",  # a test fixture
         {"step_distance": step_distance, "MATH": MATH}, namespace)
    fn = namespace["loop"]
    assert callable(fn)
    got = float_compiled(fn, MATH, "MATH", inline=(step_distance,))
    assert got.fallback is not None and got.call is fn
    assert got.call(3.0, -1.0, 0.05) == step_distance(3.0, -1.0, 0.05, MATH)
