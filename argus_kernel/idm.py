"""The intelligent driver model (paper §Intelligent Driver Model, Eq. IDM; SPEC §1, §4), written once.

    a_IDM = a · (1 − (v / v0)^δ − (s* / s)²),   s* = s0 + v·T + v·Δv / (2 √(a b))

with v the ego speed, s the net gap to the leader, Δv = v − v_leader. `idm_acceleration` runs on floats,
numpy arrays and casadi symbols (pass `ops`), so the verification in `proofs/` evaluates the runtime's
formula. Free road (no leader): `idm_free_acceleration`, the same formula without the interaction term.
"""

from __future__ import annotations

from typing import Any

from argus_kernel.dynamics import MATH, Ops

__all__ = ["idm_acceleration", "idm_desired_gap", "idm_free_acceleration"]

_MIN_GAP = 1e-6  # a net gap ≤ 0 is treated as 1 µm: the IDM then demands (very) hard braking


def idm_desired_gap(v: Any, dv: Any, *, s0: Any, T: Any, a: Any, b: Any, ops: Ops = MATH) -> Any:
    """s*(v, Δv) = s0 + v·T + v·Δv / (2 √(a b)) (paper Eq. IDM)."""
    return s0 + v * T + v * dv / (2.0 * ops.sqrt(a * b))


def idm_free_acceleration(v: Any, *, v0: Any, a: Any, delta: Any, ops: Ops = MATH) -> Any:
    """a · (1 − (v / v0)^δ): the IDM on a free road (v0 > 0)."""
    return a * (1.0 - (v / v0) ** delta)


def idm_acceleration(v: Any, s: Any, dv: Any, *, v0: Any, s0: Any, T: Any, a: Any, b: Any, delta: Any,
                     ops: Ops = MATH) -> Any:
    """IDM acceleration (m/s²) of the ego behind one leader (paper Eq. IDM; SPEC §1 public API).

    v: ego speed (m/s, ≥ 0), s: net gap (m), dv: ego speed minus leader speed (m/s); v0 > 0 desired
    speed, s0 standstill gap, T time headway, a maximum acceleration, b comfortable deceleration, δ the
    acceleration exponent. A gap s ≤ 0 is evaluated at 1 µm.
    """
    s_star = idm_desired_gap(v, dv, s0=s0, T=T, a=a, b=b, ops=ops)
    gap = ops.fmax(s, _MIN_GAP)
    return a * (1.0 - (v / v0) ** delta - (s_star / gap) ** 2)
