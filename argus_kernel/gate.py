"""The takeover gate (paper §Takeover Gate; SPEC §2, normative).

One `step(flags)` per frame, in SPEC §2 order:

1. push the collision / signal / stall bits into Bc (length M), Bs (length M), Bst (length N);
2. under MITIGATOR, push collision ∨ signal ∨ stall into Br (length R);
3. under ADS, take over when count(Bc) ≥ l, count(Bs) ≥ l, or Bst is full of ones; Br := empty;
3a. (revision 2) under ADS, take over when ``flags.imminent`` is set, whatever the buffers say; Br := empty
   (imminent also counts as a hazard in Br, so control never returns while it is set);
4. under MITIGATOR, return to ADS when Br is full of zeros;
5. return the controller.

Representation (all O(1) per step, no buffer is re-summed):

* Bc and Bs are ring buffers of bits sharing one write index (both have length M), each with a running
  count of its ones. An empty slot holds 0, so the count of the last min(k, M) pushes needs no fill level.
* Bst and Br are represented by their sufficient statistics: `_run`, the trailing run of ones of the stall
  stream saturated at N ("Bst full and all 1" ⇔ run = N), and `_clean`, the trailing run of hazard-free
  pushes since the last reset of Br, saturated at R ("Br full and all 0" ⇔ clean = R). The gate never
  reads anything else of these two buffers.

`proofs/gate_proofs.py` translates the source of `_reset` and `step` below into z3 terms (it does not
re-model them) and proves G1–G9 about exactly this code; keep both methods in the translator's subset
(assignments, `if`, comparisons, + and −, `and`/`or`/`not`, list indexing, `return`).
"""

from __future__ import annotations

from typing import Final, NamedTuple

from argus_kernel.control import Control, HazardFlags
from argus_kernel.gate_domain import gate_domain_violation

__all__ = ["STATE_SLOTS", "GateSnapshot", "TakeoverGate"]

_ADS: Final = Control.ADS
_MITIGATOR: Final = Control.MITIGATOR


class GateSnapshot(NamedTuple):
    """The complete gate state: immutable, hashable, equality-comparable (SPEC §1, G8)."""

    M: int
    N: int
    R: int
    l: int
    mitigating: bool
    bc: tuple[bool, ...]
    bs: tuple[bool, ...]
    ring_index: int
    count_c: int
    count_s: int
    stall_run: int
    clean_run: int

    def to_json(self) -> dict[str, object]:
        """JSON form for the audit record (field order fixed)."""
        d = self._asdict()
        d["bc"] = [int(b) for b in self.bc]
        d["bs"] = [int(b) for b in self.bs]
        return d


#: The gate's state, slot by slot, in `GateSnapshot` field order.
STATE_SLOTS: Final = ("_M", "_N", "_R", "_l", "_mit", "_bc", "_bs", "_i", "_nc", "_ns", "_run", "_clean")


class TakeoverGate:
    """The takeover gate state machine of SPEC §2.

    Parameters: M collision/signal window length, N stall window length, R recovery window length,
    l takeover threshold ("exceeds l" read as count ≥ l, SPEC §2). Invalid parameters raise ValueError
    naming the rule (`KernelConfig` raises `ConfigError` for the same rules).
    """

    __slots__ = STATE_SLOTS

    def __init__(self, M: int, N: int, R: int, l: int) -> None:
        violation = gate_domain_violation(M, N, R, l)
        if violation is not None:
            raise ValueError(f"TakeoverGate.{violation[0]}: {violation[1]}")
        self._M = M
        self._N = N
        self._R = R
        self._l = l
        self._reset()

    @classmethod
    def from_config(cls, cfg: object) -> TakeoverGate:
        """Build the gate from a `KernelConfig` (fields M, N, R, l)."""
        return cls(getattr(cfg, "M"), getattr(cfg, "N"), getattr(cfg, "R"), getattr(cfg, "l"))  # noqa: B009

    def _reset(self) -> None:
        """All buffers empty, control with the ADS (SPEC §2 'all start empty')."""
        self._mit = False
        self._bc = [False] * self._M
        self._bs = [False] * self._M
        self._i = 0
        self._nc = 0
        self._ns = 0
        self._run = 0
        self._clean = 0

    def reset(self) -> None:
        """Return to the initial state (the parameters are kept)."""
        self._reset()

    def step(self, flags: HazardFlags) -> Control:
        """One frame of SPEC §2 (steps 1–5); returns the controller whose trajectory is dispatched."""
        c = flags.collision
        s = flags.signal
        st = flags.stall
        im = flags.imminent
        # Step 1: push into Bc and Bs (ring buffers with running counts) and into Bst (trailing-ones run).
        i = self._i
        bc = self._bc
        bs = self._bs
        nc = self._nc + c - bc[i]
        ns = self._ns + s - bs[i]
        bc[i] = c
        bs[i] = s
        i = i + 1
        if i == self._M:
            i = 0
        self._i = i
        self._nc = nc
        self._ns = ns
        run = 0
        if st:
            run = self._run + 1
            if run > self._N:
                run = self._N
        self._run = run
        if self._mit:
            # Step 2: push into Br (clean run since the takeover; imminent counts as a hazard);
            # step 4: return when Br is full of zeros.
            if c or s or st or im:
                self._clean = 0
                return _MITIGATOR
            clean = self._clean + 1
            if clean >= self._R:
                self._clean = 0
                self._mit = False
                return _ADS
            self._clean = clean
            return _MITIGATOR
        # Step 3a: imminent takes over at once; step 3: the condition on the buffers after this frame's push.
        if im or nc >= self._l or ns >= self._l or run >= self._N:
            self._mit = True
            self._clean = 0
            return _MITIGATOR
        return _ADS

    @property
    def control(self) -> Control:
        """The controller after the last step (ADS before the first)."""
        return _MITIGATOR if self._mit else _ADS

    @property
    def params(self) -> tuple[int, int, int, int]:
        """(M, N, R, l)."""
        return (self._M, self._N, self._R, self._l)

    def condition(self) -> bool:
        """SPEC §2 condition 3 on the current buffers (count(Bc) ≥ l ∨ count(Bs) ≥ l ∨ Bst full of ones)."""
        return self._nc >= self._l or self._ns >= self._l or self._run >= self._N

    def windows(self) -> tuple[tuple[bool, ...], tuple[bool, ...]]:
        """Bc and Bs as sliding windows, newest first: the last min(k, M) pushes (SPEC G7)."""
        M, i = self._M, self._i
        order = [(i - 1 - a) % M for a in range(M)]
        return tuple(self._bc[j] for j in order), tuple(self._bs[j] for j in order)

    def snapshot(self) -> GateSnapshot:
        """The complete state; `TakeoverGate.restore(s)` continues identically (G8).

        Every slot of the gate is in `STATE_SLOTS`, in `GateSnapshot` field order (a test checks the
        correspondence); the G8 proof checks that `step` reads and writes nothing else.
        """
        return GateSnapshot(
            self._M, self._N, self._R, self._l, self._mit, tuple(self._bc), tuple(self._bs),
            self._i, self._nc, self._ns, self._run, self._clean,
        )

    @classmethod
    def restore(cls, snapshot: GateSnapshot) -> TakeoverGate:
        """A gate in exactly the state of `snapshot`; rejects snapshots that violate the gate invariants."""
        gate = cls(snapshot.M, snapshot.N, snapshot.R, snapshot.l)
        M = snapshot.M
        if len(snapshot.bc) != M or len(snapshot.bs) != M or not 0 <= snapshot.ring_index < M:
            raise ValueError("GateSnapshot: buffer lengths must equal M and 0 ≤ index < M")
        if snapshot.count_c != sum(snapshot.bc) or snapshot.count_s != sum(snapshot.bs):
            raise ValueError("GateSnapshot: running counts must equal the number of ones in Bc, Bs")
        if not 0 <= snapshot.stall_run <= snapshot.N or not 0 <= snapshot.clean_run < snapshot.R:
            raise ValueError("GateSnapshot: 0 ≤ stall_run ≤ N and 0 ≤ clean_run < R required")
        if not snapshot.mitigating and snapshot.clean_run != 0:
            raise ValueError("GateSnapshot: clean_run must be 0 while the ADS is in control")
        for slot, value in zip(STATE_SLOTS, snapshot, strict=True):
            object.__setattr__(gate, slot, [bool(b) for b in value] if isinstance(value, tuple) else value)
        return gate

    @classmethod
    def _unchecked(cls, M: int, N: int, R: int, l: int) -> TakeoverGate:
        """A gate outside the admissible domain: only for the exactness witnesses of `proofs/`."""
        gate = cls.__new__(cls)
        gate._M, gate._N, gate._R, gate._l = M, N, R, l
        gate._reset()
        return gate

    def __repr__(self) -> str:
        M, N, R, l = self.params
        return f"TakeoverGate(M={M}, N={N}, R={R}, l={l}, control={self.control.name})"
