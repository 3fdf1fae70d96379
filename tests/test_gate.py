"""Unit tests of the takeover gate (SPEC §2), named by the requirement they exercise."""

from __future__ import annotations

import pytest
from argus_kernel.properties.gate_reference import ReferenceGate

from argus_kernel import Control, HazardFlags, KernelConfig, TakeoverGate

C = HazardFlags(collision=True)
S = HazardFlags(signal=True)
ST = HazardFlags(stall=True)
Q = HazardFlags()
ADS, MIT = Control.ADS, Control.MITIGATOR


def run(gate: TakeoverGate, flags: list[HazardFlags]) -> list[Control]:
    return [gate.step(f) for f in flags]


def test_G1_takeover_at_the_lth_collision_flag_within_M() -> None:
    gate = TakeoverGate(M=5, N=200, R=20, l=4)
    assert run(gate, [C, Q, C, C]) == [ADS] * 4
    assert gate.step(C) is MIT  # window [C, Q, C, C, C] has 4 ones: count ≥ l fires in the same step


def test_G1_signal_window_and_stall_window_fire() -> None:
    gate = TakeoverGate(M=5, N=200, R=20, l=4)
    assert run(gate, [S, S, S, S])[-1] is MIT
    gate = TakeoverGate(M=5, N=3, R=20, l=4)
    assert run(gate, [ST, ST, ST]) == [ADS, ADS, MIT]


def test_G2_no_takeover_when_ones_leave_the_window() -> None:
    gate = TakeoverGate(M=5, N=200, R=20, l=4)
    assert run(gate, [C, C, C, Q, Q, C, C, Q, Q, Q]) == [ADS] * 10  # never 4 ones among the last 5


def test_G2_stall_needs_a_full_buffer_of_ones() -> None:
    gate = TakeoverGate(M=5, N=4, R=20, l=4)
    assert run(gate, [ST, ST, ST, Q, ST, ST, ST]) == [ADS] * 7
    assert gate.step(ST) is MIT


def test_G3_G4_return_after_exactly_R_clean_steps_after_the_takeover_step() -> None:
    gate = TakeoverGate(M=5, N=200, R=3, l=4)
    assert run(gate, [C, C, C, C]) == [ADS, ADS, ADS, MIT]
    assert run(gate, [Q, Q]) == [MIT, MIT]
    assert gate.step(Q) is ADS


def test_G3_a_flag_during_takeover_restarts_the_recovery_run() -> None:
    gate = TakeoverGate(M=3, N=200, R=3, l=1)
    assert run(gate, [C, Q, Q, ST, Q, Q]) == [MIT] * 6  # the stall flag also counts (paper Eq. recovery)
    assert gate.step(Q) is ADS


def test_G6_no_chatter_after_return_with_paper_defaults() -> None:
    gate = TakeoverGate.from_config(KernelConfig.paper())
    run(gate, [C] * 4 + [Q] * 20)
    assert gate.control is ADS
    assert run(gate, [Q] * 50) == [ADS] * 50


def test_G6_chatter_is_real_outside_the_domain() -> None:
    gate = TakeoverGate._unchecked(M=5, N=200, R=1, l=2)  # R < M − l
    outs = run(gate, [C, C, Q, Q])
    assert outs == [ADS, MIT, ADS, MIT]  # returns at step 3, retakes at step 4 without any new flag


def test_G6_G5_config_rejects_parameters_outside_the_proved_domain() -> None:
    with pytest.raises(ValueError, match="G6"):
        TakeoverGate(M=5, N=200, R=1, l=2)
    with pytest.raises(ValueError, match="G5"):
        TakeoverGate(M=5, N=200, R=3, l=2)
    TakeoverGate(M=5, N=200, R=4, l=2)  # R = M − l + 1 is admissible


def test_G7_windows_are_the_last_M_pushes_newest_first() -> None:
    gate = TakeoverGate(M=3, N=200, R=20, l=3)
    run(gate, [C, Q, S, C])
    bc, bs = gate.windows()
    assert bc == (True, False, False) and bs == (False, True, False)
    ref = ReferenceGate(3, 200, 20, 3)
    for f in [C, Q, S, C]:
        ref.step(f)
    assert ref.windows() == (bc, bs)


def test_G8_snapshot_restore_continues_identically() -> None:
    a = TakeoverGate(M=5, N=6, R=4, l=3)
    flags = [C, Q, ST, C, C, Q, S, S, S, Q, Q, Q, Q, ST] * 3
    run(a, flags[:17])
    b = TakeoverGate.restore(a.snapshot())
    assert b.snapshot() == a.snapshot() and hash(b.snapshot()) == hash(a.snapshot())
    assert run(a, flags[17:]) == run(b, flags[17:])
    assert a.snapshot() == b.snapshot()


def test_G8_restore_rejects_inconsistent_snapshots() -> None:
    snap = TakeoverGate(M=3, N=4, R=4, l=2).snapshot()
    with pytest.raises(ValueError):
        TakeoverGate.restore(snap._replace(count_c=2))
    with pytest.raises(ValueError):
        TakeoverGate.restore(snap._replace(ring_index=3))


def test_gate_reset_and_repr() -> None:
    gate = TakeoverGate(M=5, N=200, R=20, l=4)
    run(gate, [C] * 4)
    assert gate.control is MIT and "MITIGATOR" in repr(gate)
    gate.reset()
    assert gate.snapshot() == TakeoverGate(M=5, N=200, R=20, l=4).snapshot()


def test_G8_snapshot_fields_cover_every_state_slot() -> None:
    from argus_kernel.gate import STATE_SLOTS, GateSnapshot

    gate = TakeoverGate(M=3, N=4, R=4, l=2)
    gate.step(C)
    snap = gate.snapshot()
    assert len(GateSnapshot._fields) == len(STATE_SLOTS) == len(TakeoverGate.__slots__)
    for slot, value in zip(STATE_SLOTS, snap, strict=True):
        raw = getattr(gate, slot)
        assert (tuple(raw) if isinstance(raw, list) else raw) == value, slot


IM = HazardFlags(imminent=True)


def test_G9_imminent_takes_over_in_the_same_frame_whatever_the_buffers_say() -> None:
    gate = TakeoverGate(M=5, N=200, R=20, l=4)
    assert gate.step(Q) is ADS and gate.condition() is False
    assert gate.step(IM) is MIT  # no window holds l ones: only step 3a can have fired
    assert ReferenceGate(5, 200, 20, 4).step(IM) is MIT


def test_G3_G9_imminent_counts_as_a_hazard_in_the_recovery_buffer() -> None:
    gate = TakeoverGate(M=5, N=200, R=3, l=4)
    assert run(gate, [IM, Q, Q, IM, Q, Q]) == [MIT] * 6  # the imminent frame restarts the clean run
    assert gate.step(Q) is ADS  # three clean frames after the last imminent one


def test_G9_three_flag_callers_keep_working() -> None:
    old = HazardFlags(True, False, False)
    assert old.imminent is False and old == HazardFlags(collision=True)
    assert HazardFlags(imminent=True).any and not HazardFlags().any
    with pytest.raises(TypeError):
        HazardFlags(imminent=1)  # type: ignore[arg-type]
