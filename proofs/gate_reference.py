"""The mathematical model of the takeover gate, written straight from SPEC §2 (sliding windows as deques).

This is the *specification* the shipped gate is checked against (G7 "the implementation refines the
mathematical model"); it is deliberately naive: bounded deques are the sliding-window definition
"the last min(k, size) pushes", and every condition is re-evaluated from the windows.

`trace_violations` checks a finished run (parameters, flags, dispatched controllers) against the
trace-level claims G1–G6 without looking inside any gate. The z3 proofs, the hypothesis state machine
and the replay of every mutant counterexample all use it.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

from argus_kernel.control import Control, HazardFlags

__all__ = ["ReferenceGate", "Violation", "trace_violations"]


@dataclass
class ReferenceGate:
    """SPEC §2 steps 1–5, literally."""

    M: int
    N: int
    R: int
    l: int
    control: Control = Control.ADS
    bc: deque[bool] = field(init=False)
    bs: deque[bool] = field(init=False)
    bst: deque[bool] = field(init=False)
    br: deque[bool] = field(init=False)

    def __post_init__(self) -> None:
        self.bc = deque(maxlen=self.M)
        self.bs = deque(maxlen=self.M)
        self.bst = deque(maxlen=self.N)
        self.br = deque(maxlen=self.R)

    def condition(self) -> bool:
        """Condition 3: count(Bc) ≥ l or count(Bs) ≥ l or (Bst full and every entry 1)."""
        stall_full = len(self.bst) == self.N and all(self.bst)
        return sum(self.bc) >= self.l or sum(self.bs) >= self.l or stall_full

    def step(self, flags: HazardFlags) -> Control:
        """One frame of SPEC §2 steps 1–5 (with revision 2's step 3a and imminent counted in Br); returns the
        controller dispatched at this frame."""
        self.bc.append(flags.collision)
        self.bs.append(flags.signal)
        self.bst.append(flags.stall)
        if self.control is Control.MITIGATOR:
            self.br.append(flags.collision or flags.signal or flags.stall or flags.imminent)
        if self.control is Control.ADS and (flags.imminent or self.condition()):
            self.control = Control.MITIGATOR
            self.br.clear()
        elif self.control is Control.MITIGATOR and len(self.br) == self.R and not any(self.br):
            self.control = Control.ADS
        return self.control

    def windows(self) -> tuple[tuple[bool, ...], tuple[bool, ...]]:
        """Bc and Bs newest first, padded with empty (False) slots to length M."""
        pad = (False,) * (self.M - len(self.bc))
        return tuple(reversed(self.bc)) + pad, tuple(reversed(self.bs)) + pad


@dataclass(frozen=True)
class Violation:
    """A claim that fails at step index `step` of a trace."""

    claim: str
    step: int
    detail: str


def trace_violations(
    M: int, N: int, R: int, l: int, flags: Sequence[HazardFlags], outputs: Sequence[Control]
) -> list[Violation]:
    """Every violation of G1–G6 and G9 in a run, judged from the inputs, the outputs and the window
    definitions (revision 2: imminent is a hazard, and under ADS it must take over at once)."""
    ref = ReferenceGate(M, N, R, l)
    out: list[Violation] = []
    before = Control.ADS
    since = 0  # hazard-free steps after the takeover step
    dwell = 0  # MITIGATOR outputs of the current takeover
    quiet = False  # True after a return while every step since had no flag
    for k, (f, ctrl) in enumerate(zip(flags, outputs, strict=True)):
        ref.bc.append(f.collision)
        ref.bs.append(f.signal)
        ref.bst.append(f.stall)
        cond = ref.condition()
        hazard = f.collision or f.signal or f.stall or f.imminent
        mit_before = before is Control.MITIGATOR
        mit_after = ctrl is Control.MITIGATOR
        if not mit_before and cond and not mit_after:
            out.append(Violation("G1", k, "condition 3 met under ADS but no takeover"))
        if not mit_before and mit_after and not (cond or f.imminent):
            out.append(Violation("G2", k, "takeover without condition 3 or imminent"))
        if not mit_before and f.imminent and not mit_after:
            out.append(Violation("G9", k, "imminent under ADS but no takeover"))
        clean_now = 0 if hazard else since + 1
        if mit_before and not mit_after and clean_now < R:
            out.append(Violation("G3", k, f"return after {clean_now} consecutive clean steps < R={R}"))
        if mit_before and not mit_after and dwell < R:
            out.append(Violation("G4", k, f"takeover lasted {dwell} < R={R} steps"))
        if not mit_after and cond:
            out.append(Violation("G5", k, "control is ADS while condition 3 holds"))
        if not mit_before and quiet and not hazard and mit_after:
            out.append(Violation("G6", k, "takeover after a return without any new hazard flag"))
        # ghost updates
        if not mit_before and mit_after:
            since, dwell = 0, 1
        elif mit_before:
            since = 0 if hazard else since + 1
            dwell += 1 if mit_after else 0
        if mit_before and not mit_after:
            quiet = True
        elif mit_before:
            quiet = False
        else:
            quiet = quiet and not hazard
        before = ctrl
    return out
