"""Stateful hypothesis test of the shipped `TakeoverGate` against SPEC §2's sliding-window model.

Use it in your own suite (it is what `tests/test_gate_properties.py` runs):

    from argus_kernel.properties.gate_machine import GateMachine
    TestTakeoverGate = GateMachine.TestCase

Each run draws admissible (M, N, R, l), then interleaves steps with arbitrary flags and
snapshot/restore round trips. After every step the gate's output, windows, counts and condition equal
those of `proofs.gate_reference.ReferenceGate`, and the trace so far violates none of G1–G6.
"""

from __future__ import annotations

from argus_kernel.proofs.gate_reference import ReferenceGate, trace_violations
from argus_kernel.properties.strategies import gate_params, hazard_flags
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule

from argus_kernel.control import Control, HazardFlags
from argus_kernel.gate import TakeoverGate

__all__ = ["GateMachine"]



class GateMachine(RuleBasedStateMachine):
    """G1–G9 checked on random runs (the stateful counterpart of the z3 proofs)."""

    gate: TakeoverGate
    ref: ReferenceGate

    def __init__(self) -> None:
        super().__init__()
        self.flags: list[HazardFlags] = []
        self.outputs: list[Control] = []
        self.params = (1, 1, 1, 1)

    @initialize(params=gate_params())
    def start(self, params: tuple[int, int, int, int]) -> None:
        """A fresh shipped gate and the SPEC reference model with the same (M, N, R, l)."""
        self.params = params
        self.gate = TakeoverGate(*params)
        self.ref = ReferenceGate(*params)

    @rule(flags=hazard_flags())
    def step(self, flags: HazardFlags) -> None:
        """One step of both with the same flags: the shipped gate must dispatch what the model does (G7)."""
        out = self.gate.step(flags)
        expected = self.ref.step(flags)
        assert out is expected, f"G7: gate dispatched {out}, the SPEC model {expected}"
        self.flags.append(flags)
        self.outputs.append(out)

    @rule(n=st.integers(1, 30))
    def quiet(self, n: int) -> None:
        """``n`` hazard-free steps (the hand-back path)."""
        for _ in range(n):
            self.step(HazardFlags())

    @rule(n=st.integers(1, 30), which=st.sampled_from(["collision", "signal", "stall", "imminent"]))
    def burst(self, n: int, which: str) -> None:
        """``n`` steps with one hazard flag (``which``) set (the takeover path)."""
        for _ in range(n):
            self.step(HazardFlags(**{which: True}))

    @rule()
    def snapshot_restore(self) -> None:
        """Continue from ``restore(snapshot())``: it must equal the snapshot, hash included (G8)."""
        snap = self.gate.snapshot()
        restored = TakeoverGate.restore(snap)
        assert restored.snapshot() == snap and hash(restored.snapshot()) == hash(snap), "G8: restore"
        self.gate = restored

    @invariant()
    def refines_the_model(self) -> None:
        """After every step the windows, condition 3 and the controller equal the model's (G7)."""
        if not hasattr(self, "gate"):
            return
        assert self.gate.windows() == self.ref.windows(), "G7: windows differ from the SPEC model"
        assert self.gate.condition() == self.ref.condition(), "G7: condition 3 differs"
        assert self.gate.control is self.ref.control

    @invariant()
    def trace_claims_hold(self) -> None:
        """The whole trace so far satisfies the gate claims G1–G6 and G9 (`trace_violations`)."""
        M, N, R, l = self.params
        bad = trace_violations(M, N, R, l, self.flags, self.outputs)
        assert not bad, f"{bad[0].claim} violated at step {bad[0].step}: {bad[0].detail}"
