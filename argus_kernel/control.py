"""Who drives, and what the hazard monitor says (SPEC §1, §2).

`Control` names the controller whose trajectory is dispatched at a frame; `HazardFlags` is one frame's
hazard evaluation of the ADS trajectory (paper Eq. buffer: collision, stop-signal and stalling indicators).
Standard library only: the takeover gate imports nothing else.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

__all__ = ["Control", "HazardFlags"]


class Control(enum.Enum):
    """The controller whose trajectory is dispatched (SPEC §1)."""

    ADS = "ADS"
    MITIGATOR = "MITIGATOR"


@dataclass(frozen=True, slots=True)
class HazardFlags:
    """One frame's hazard indicators (paper Eq. buffer; SPEC §2 step 1).

    collision: I(C^t ≤ C^{t−1}) (SPEC §3), signal: I(SigVio), stall: I(Stalling). imminent (revision 2, the
    composed-safety switching condition of SPEC §2 step 3a): dispatching the ADS's command for this frame
    could leave the safe set; under ADS it makes the gate take over at once, whatever the buffers say, and
    in the recovery buffer it counts as a hazard. Old callers that give three flags keep working.
    """

    collision: bool = False
    signal: bool = False
    stall: bool = False
    imminent: bool = False

    def __post_init__(self) -> None:
        for name in ("collision", "signal", "stall", "imminent"):
            value = getattr(self, name)
            if not isinstance(value, bool):
                raise TypeError(f"HazardFlags.{name} must be a bool, got {type(value).__name__}")

    @property
    def any(self) -> bool:
        """collision ∨ signal ∨ stall ∨ imminent: the bit pushed into the recovery buffer (paper Eq.
        recovery; SPEC §2 step 2 with revision 2's imminent)."""
        return self.collision or self.signal or self.stall or self.imminent
