"""Hypothesis strategies for the takeover gate, importable by users' own suites.

    from argus_kernel.properties.strategies import gate_params, hazard_flags, flag_streams

All strategies are deterministic under hypothesis seeds (no global random state).
"""

from __future__ import annotations

from hypothesis import strategies as st

from argus_kernel.control import HazardFlags
from argus_kernel.testing import flag_streams  # the one flag_streams, re-exported

__all__ = ["flag_streams", "gate_params", "hazard_flags"]


def hazard_flags(
    collision: bool = True, signal: bool = True, stall: bool = True, imminent: bool = True
) -> st.SearchStrategy[HazardFlags]:
    """Any HazardFlags; a kind switched off (False) is never set."""

    def bit(on: bool) -> st.SearchStrategy[bool]:
        return st.booleans() if on else st.just(False)

    return st.builds(HazardFlags, bit(collision), bit(signal), bit(stall), bit(imminent))


@st.composite
def gate_params(draw: st.DrawFn, max_m: int = 8, max_n: int = 8, max_r: int = 10) -> tuple[int, int, int, int]:
    """(M, N, R, l) in the kernel's admissible domain: 1 ≤ l ≤ M, R ≥ max(1, M − l + 1)."""
    M = draw(st.integers(1, max_m))
    l = draw(st.integers(1, M))
    R = draw(st.integers(max(1, M - l + 1), max(max_r, M - l + 1)))
    N = draw(st.integers(1, max_n))
    return M, N, R, l
