"""Composed safety: the switching condition and what goes out (docs/specification.md §2 step 3a, G0).

Simplex-style runtime assurance on top of the takeover gate. At every frame the kernel asks, for every
leader along the ADS's path, whether dispatching the ADS's speed command could take the state out of the
envelope's invariant (`argus_kernel.envelope`, J with the pending acceleration; Φ_safe is its entry
condition): it could iff the command exceeds `envelope_speed` for that leader (the envelope is the
largest command that keeps the invariant, proved tight in `proofs/fc_proofs.py`, E5 and E9). That is
`switching_condition`, the `imminent` flag of `HazardFlags`.

The functions marked "translated" are written in the subset of `proofs.translate` and are proved about
in `proofs/g0_proofs.py` together with `ArgusKernel._dispatch`, the gate step and the envelope lemmas.

* `ads_command`: the 1-D abstraction of a trajectory's speed command: the largest speed it asks for (the
  vehicle controller may track any waypoint's speed, so the largest one is the worst case).
* `STOP_COMMAND`: the speed command of the kernel's fail-safe stop trajectory. 0 is admissible for every
  leader (the envelope is never below 0), so the stop keeps the invariant whatever the measurements.
* Sources of the dispatched trajectory: `FROM_ADS`, `FROM_PLAN` (the mitigator's plan), `FROM_STOP`.

Standard library only.
"""

from __future__ import annotations

import math
from typing import Final

__all__ = [
    "FROM_ADS",
    "FROM_PLAN",
    "FROM_STOP",
    "SOURCE_NAMES",
    "STOP_COMMAND",
    "ads_command",
    "switching_condition",
]

FROM_ADS: Final = 0
FROM_PLAN: Final = 1
FROM_STOP: Final = 2
SOURCE_NAMES: Final = ("ads", "mitigator", "stop")
STOP_COMMAND: Final = 0.0


def switching_condition(command: float, envelope: float) -> bool:
    """Translated. True when the speed ``command`` (the ADS's, for the next frame) exceeds the largest
    command that keeps the invariant for one leader (``envelope``, `envelope.envelope_speed`)."""
    return command > envelope


def ads_command(speeds: list[float] | float) -> float:
    """The ADS's speed command: the largest desired speed of its trajectory (m/s), given as the list of its
    speeds or its one scalar speed; +inf when a speed is not a number (fail closed: no envelope admits it)."""
    if isinstance(speeds, float):
        return speeds if math.isfinite(speeds) and speeds >= 0.0 else math.inf
    worst = 0.0
    for s in speeds:
        if not math.isfinite(s) or s != s:
            return math.inf
        if s > worst:
            worst = s
    return worst
