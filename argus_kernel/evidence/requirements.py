"""The requirements the evidence traces (SPEC §2 G0–G9, §5 F-a…F-d) and how names refer to them.

A proof refers to a requirement by its claim id (``G1``, ``F-c.envelope`` → F-c). A test refers to one by
its name: tokens ``G0`` … ``G9`` and ``Fa`` … ``Fd`` between underscores (``test_G3_G4_return_…``,
``test_Fc_no_rear_end_…``), or explicitly with ``@pytest.mark.requirement("F-d")``. A property suite refers
to one in its module docstring (``properties/*.py``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["REQUIREMENTS", "Requirement", "claim_requirement", "ids_in_name", "ids_in_text"]


@dataclass(frozen=True)
class Requirement:
    """One requirement the evidence traces: its id (G0…G9, F-a…F-d), a title and where it is specified."""
    id: str
    title: str
    spec: str


REQUIREMENTS: tuple[Requirement, ...] = (
    Requirement("G0", "Composed safety: the kernel keeps every tracked leader's state in J (no rear-end) "
                "(revision 2)", "SPEC §2"),
    Requirement("G1", "Zero-latency takeover", "SPEC §2"),
    Requirement("G2", "No spurious takeover", "SPEC §2"),
    Requirement("G3", "Guarded return after R clean steps", "SPEC §2"),
    Requirement("G4", "Minimum dwell of R steps", "SPEC §2"),
    Requirement("G5", "Inductive invariant: ADS ⇒ condition 3 false", "SPEC §2"),
    Requirement("G6", "No chatter after a return", "SPEC §2"),
    Requirement("G7", "Ring buffers refine the sliding-window model", "SPEC §2"),
    Requirement("G8", "Determinism, totality, snapshot/restore", "SPEC §2"),
    Requirement("G9", "Immediate switch: imminent under ADS ⇒ takeover at once (revision 2)", "SPEC §2"),
    Requirement("F-a", "Initial safety s_0 ∈ Φ_safe (assumption, checked at the first frame)", "SPEC §5"),
    Requirement("F-b", "Monitor completeness under exact prediction", "SPEC §5"),
    Requirement("F-c", "Mitigator forward invariance: no rear-end, no stall, under stated bounds", "SPEC §5"),
    Requirement("F-d", "Gate latency: G1 plus the worst-case step time far below a frame", "SPEC §5"),
)
_IDS = {r.id for r in REQUIREMENTS}
_NAME_TOKEN = re.compile(r"(?<![A-Za-z0-9])(G[0-9]|F[a-d])(?![A-Za-z0-9])")
_TEXT_TOKEN = re.compile(r"(?<![A-Za-z0-9-])(G[0-9]|F-[a-d])(?![A-Za-z0-9])")


def claim_requirement(claim_id: str) -> str:
    """``F-c.envelope`` → ``F-c``; ``G5`` → ``G5``."""
    return claim_id.split(".", 1)[0]


def ids_in_name(name: str) -> list[str]:
    """Requirement ids in a test name (underscore-separated tokens ``G0`` … ``G9``, ``Fa`` … ``Fd``)."""
    out: list[str] = []
    for tok in _NAME_TOKEN.findall(name.replace("_", " ")):
        rid = tok if tok.startswith("G") else f"F-{tok[1]}"
        if rid in _IDS and rid not in out:
            out.append(rid)
    return out


def ids_in_text(text: str) -> list[str]:
    """Requirement ids written in prose (``G0`` … ``G9``, ``F-a`` … ``F-d``; ``G1–G9`` means all nine)."""
    out: list[str] = []
    for a, b in re.findall(r"G([0-9])\s*[–-]\s*G([0-9])", text):
        for k in range(int(a), int(b) + 1):
            if f"G{k}" not in out:
                out.append(f"G{k}")
    for tok in _TEXT_TOKEN.findall(text):
        if tok in _IDS and tok not in out:
            out.append(tok)
    return sorted(out, key=[r.id for r in REQUIREMENTS].index)
