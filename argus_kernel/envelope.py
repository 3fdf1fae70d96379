"""The verified braking envelope of the hazard mitigator (SPEC §4, §5 F-c; the facts it rests on:
docs/mitigator-verification.md#background, verified ACC and discrete time).

The mitigator dispatches ``min(IDM speed, envelope_speed(...))``. This module holds the envelope and the
safe set it keeps invariant; `proofs/fc_proofs.py` proves the claims below about *this source text* (via
`proofs.translate`), so the functions marked "translated" are written in the translator's subset:
assignments, ``if``/``else``, ``+ − *`` and division by a literal, single comparisons, ``and``/``or``/``not``,
``return``, integer literals, the named float constants ``_HALF``, ``_ZERO``, ``_SLACK`` and calls of
`exact` (which the proofs read as the identity: they reason in the reals that `exact` computes in).

Floats (docs/specification.md §5 F-c, "float soundness"): the admissibility test that decides the
envelope, B·(c + b·dt/2)² ≤ N, is evaluated in exact rationals (`exact`, Python's `fractions`) on the
float inputs, with N computed by the same `envelope_radicand` on those rationals. Only the candidate c
and its square root are floats; whatever they are, the command returned passes the exact test, so the
real-arithmetic proof holds of the float code for the state the kernel measured. Before this, the float
test passed where the exact one failed (by 1e-14 relative), and a run at the envelope left J by 1e-12.

Model (every assumption of the proof; docs/mitigator-verification.md):

* Frame period ``dt``. The ego's acceleration is piecewise constant per frame (zero-order hold) and its
  position/speed follow the exact update with a stop of `argus_kernel.dynamics.step_distance`.
* One frame of latency: the speed command ``c`` decided at frame t (from the state measured at t) acts
  during frame t + 1, as the acceleration ``u = clip((c − v_{t+1}) / dt, −b_phys, a_max)`` with ``v_{t+1}``
  the speed at the start of that frame (`actuator_acceleration`). During frame t the acceleration decided
  earlier (the *pending* acceleration, anything in ``[−b_phys, a_max]``) acts; the envelope does not need
  to know it: it assumes the worst case ``a_max``.
* Braking bounds: ``B_lead ≥ b_phys ≥ b_ego > 0``. The envelope relies on the ego braking with ``b_ego``;
  the ego can brake with up to ``b_phys``; ``B_lead`` bounds every car's braking, the leader's and the
  ego's (Loos et al. 2011). With ``B_lead < b_ego`` or ``b_phys > B_lead`` the gap can close inside a
  frame although the stopping points are ordered (the proof's wrong variants). Acceleration ``a_max ≥ 0``.
* Leader: any behaviour whose braking never exceeds ``B_lead``. Sound abstraction over any time step: its
  displacement is at least its maximum-braking displacement, its speed stays ≥ 0, and its stopping point
  ``x_l + v_l² / (2 B_lead)`` never decreases.

Let ``S(0) = 0`` and ``S(w) = w² / (2 b_ego) + b_ego dt² / 8`` for ``w > 0``: an upper bound on the distance
the ego needs to stop from speed ``w`` when it is commanded speed 0 every frame (a speed command ≥ 0 makes
the last frame of a stop decelerate only at ``w/dt``; ``b_ego dt²/8`` bounds the extra distance). The
invariant, over the state and the pending acceleration ``u`` acting during the current frame, is

    J(v, gap, v_l, u):  gap ≥ margin  and  gap − margin + v_l² / (2 B_lead) ≥ d(v, u) + S(v′(v, u))

with (v′, d) the exact update of one frame under u (`committed_safe`): after the current frame, stopping
ends at least ``margin`` behind the leader's stopping point. The safe set checked at takeover is J with the
worst pending acceleration ``u = a_max`` (`phi_safe`: RSS's d_min with response time ρ = dt, plus the
``b_ego dt²/8`` term):

    Φ_safe:  gap ≥ v·dt + a_max dt²/2 + (v + a_max dt)² / (2 b_ego) + b_ego dt²/8 − v_l² / (2 B_lead) + margin

(and gap ≥ margin); Φ_safe implies J for every pending acceleration. The envelope is the largest command
that keeps J for every pending acceleration and every leader: with
``R = 2(gap − margin) − 3 v dt − 2 a_max dt² + v_l² / B_lead``,

    envelope = sqrt(b_ego · R) − b_ego dt / 2      (0 if that is ≤ 0 or R ≤ 0).

Why the invariant carries the pending acceleration: under one frame of latency the next state is already
fixed by the command decided one frame earlier, so no state-only set can be shown forward-invariant one
frame at a time; J is, and Φ_safe is its entry condition.
The runtime uses only the standard library.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import TypeVar

__all__ = [
    "EnvelopeParams",
    "actuator_acceleration",
    "committed_safe",
    "envelope_radicand",
    "envelope_select",
    "envelope_speed",
    "exact",
    "phi_safe",
    "phi_safe_min_gap",
    "restart_gap",
    "sqrt_ratio",
]

_HALF = 0.5
_ZERO = 0.0
_SLACK = 1e-9  # relative step back when the float square root rounds above the exact envelope

Num = TypeVar("Num", float, Fraction)


_BEYOND = Fraction(10) ** 400  # larger than every float


def exact(x: float) -> Fraction:
    """The exact rational value of a float (not translated: the proofs read it as the identity, since they
    reason in the reals it computes in). Total, as the runtime must be: ±inf map beyond every float with
    their sign and nan to −`_BEYOND`, so that a non-finite gap, speed or candidate fails the admissibility
    test (the envelope is then the stop command 0) instead of raising."""
    if math.isfinite(x):
        return Fraction(x)
    return _BEYOND if x > 0 else -_BEYOND


@dataclass(frozen=True)
class EnvelopeParams:
    """Bounds the envelope relies on (SPEC §5 F-c "stated bounds"); defaults: paper dt, 8 m/s² braking
    for ego and leader (the issue's closed-loop bound, ad-rss-lib's b_max), 4 m/s² acceleration (issue 6
    actuator limit), 0.5 m margin."""

    dt: float = 0.05
    b_ego: float = 8.0
    B_lead: float = 8.0
    a_max: float = 4.0
    margin: float = 0.5
    b_phys: float = 8.0

    def __post_init__(self) -> None:
        checks = (
            (self.dt > 0.0, "dt > 0"),
            (self.b_ego > 0.0, "b_ego > 0"),
            (self.B_lead >= self.b_ego,
             "B_lead ≥ b_ego (docs/mitigator-verification.md#background: with B < b the invariant fails)"),
            (self.b_phys >= self.b_ego, "b_phys ≥ b_ego (the ego can brake at least as hard as relied on)"),
            (self.B_lead >= self.b_phys, "B_lead ≥ b_phys (Loos et al.: B bounds every car's braking)"),
            (self.a_max >= 0.0, "a_max ≥ 0"),
            (self.margin >= 0.0, "margin ≥ 0"),
        )
        for ok, rule in checks:
            if not (ok and all(math.isfinite(x) for x in (self.dt, self.b_ego, self.B_lead, self.a_max,
                                                          self.margin, self.b_phys))):
                raise ValueError(f"EnvelopeParams: {rule} violated by {self!r}")

    def envelope(self, v: float, gap: float, v_lead: float) -> float:
        """`envelope_speed` with these bounds."""
        return envelope_speed(v, gap, v_lead, dt=self.dt, b_ego=self.b_ego, B_lead=self.B_lead,
                              a_max=self.a_max, margin=self.margin)

    def safe(self, v: float, gap: float, v_lead: float) -> bool:
        """`phi_safe` with these bounds."""
        return phi_safe(v, gap, v_lead, dt=self.dt, b_ego=self.b_ego, B_lead=self.B_lead, a_max=self.a_max,
                        margin=self.margin)

    def actuator(self, v: float, v_cmd: float) -> float:
        """`actuator_acceleration` with these bounds."""
        return actuator_acceleration(v, v_cmd, dt=self.dt, b_phys=self.b_phys, a_max=self.a_max)


def committed_safe(v: float, gap: float, v_lead: float, u: float, *, dt: float, b_ego: float, B_lead: float,
                   margin: float) -> bool:
    """J(v, gap, v_l, u) (translated): the invariant, with u the acceleration acting during this frame.

    gap ≥ margin and gap − margin + v_l²/(2B) ≥ d + S(v′), multiplied by 8·b·B > 0; (v′, d) is the exact
    update with a stop (`dynamics.step_distance`): v′ = v + u·dt, d = v·dt + u·dt²/2 if v + u·dt ≥ 0, else
    v′ = 0, d = v²/(−2u) (then multiplied by −u > 0 as well).
    """
    base = 8 * b_ego * B_lead * (gap - margin) + 4 * b_ego * v_lead * v_lead
    quantum = b_ego * b_ego * B_lead * dt * dt
    w = v + u * dt
    if w > 0:
        ok = base >= 4 * b_ego * B_lead * (2 * v * dt + u * dt * dt) + 4 * B_lead * w * w + quantum
    elif w == 0:
        ok = base >= 4 * b_ego * B_lead * (2 * v * dt + u * dt * dt)
    else:
        ok = -u * base >= 4 * b_ego * B_lead * v * v
    return gap >= margin and ok


def phi_safe(v: float, gap: float, v_lead: float, *, dt: float, b_ego: float, B_lead: float, a_max: float,
             margin: float) -> bool:
    """Φ_safe (translated; SPEC §5 F-a/F-c): J with the worst pending acceleration a_max, i.e.

    gap ≥ margin and gap ≥ v·dt + a_max·dt²/2 + (v + a_max·dt)²/(2b) + b·dt²/8 − v_l²/(2B) + margin,
    multiplied by 8·b·B. The kernel may hand over to the mitigator safely in any state where it holds.
    """
    room = 8 * b_ego * B_lead * (gap - margin) + 4 * b_ego * v_lead * v_lead - b_ego * b_ego * B_lead * dt * dt
    w = v + a_max * dt
    return gap >= margin and room >= 4 * b_ego * B_lead * (2 * v * dt + a_max * dt * dt) + 4 * B_lead * w * w


def phi_safe_min_gap(v: float, v_lead: float, *, dt: float, b_ego: float, B_lead: float, a_max: float,
                     margin: float, hi: float = 1000.0, iterations: int = 60) -> float:
    """The least gap in Φ_safe for speeds (v, v_lead), by bisection on `phi_safe` itself (Φ_safe is
    monotone in the gap): for plots and reports, so they draw the set the proofs are about."""
    lo = 0.0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if phi_safe(v, mid, v_lead, dt=dt, b_ego=b_ego, B_lead=B_lead, a_max=a_max, margin=margin):
            hi = mid
        else:
            lo = mid
    return hi


def envelope_radicand(v: Num, gap: Num, v_lead: Num, *, dt: Num, b_ego: Num, B_lead: Num,
                      a_max: Num, margin: Num) -> Num:
    """N = B·b·R_w + b·v_l² (translated), so that the envelope is sqrt(N / B) − b·dt/2: in floats for the
    square root, in exact rationals for the admissibility test (`envelope_speed`).

    ``pending`` and ``v_end`` are the ego's displacement and speed after the latency frame at the worst
    pending acceleration a_max; R_w = 2(gap − margin − pending) − v_end·dt.
    """
    pending = v * dt + a_max * dt * dt / 2
    v_end = v + a_max * dt
    room = 2 * (gap - margin - pending) - v_end * dt
    return B_lead * b_ego * room + b_ego * v_lead * v_lead


def envelope_select(root: float, radicand: Fraction, *, dt: float, b_ego: float, B_lead: float) -> float:
    """The envelope from root ≈ sqrt(radicand / B) (translated); `radicand` is N in exact rationals.

    c = root − b·dt/2 is returned only if it passes the admissibility test B·(c + b·dt/2)² ≤ N, evaluated
    exactly (`exact`; the proof holds for *any* root, so a rounded square root cannot make the envelope
    unsound); one step back by a relative 1e-9 absorbs the root's rounding; else 0 (a stop command, always
    admissible).
    """
    half_brake = _HALF * b_ego * dt
    exact_half = exact(b_ego) * exact(dt) / 2
    c = root - half_brake
    if c <= 0:
        return _ZERO
    if exact(B_lead) * (exact(c) + exact_half) * (exact(c) + exact_half) <= radicand:
        return c
    c = c - _SLACK * (1 + c)
    if c > 0 and exact(B_lead) * (exact(c) + exact_half) * (exact(c) + exact_half) <= radicand:
        return c
    return _ZERO


def sqrt_ratio(num: float, den: float) -> float:
    """sqrt(num / den) for den > 0, 0 for num ≤ 0.

    Not translated: the proofs model it as an arbitrary real r (soundness does not depend on it, see
    `envelope_select`) and, for tightness, as the exact root r ≥ 0, r²·den = max(num, 0).
    """
    if num <= 0.0:
        return 0.0
    return math.sqrt(num / den)


def envelope_speed(v: float, gap: float, v_lead: float, *, dt: float, b_ego: float, B_lead: float,
                   a_max: float, margin: float) -> float:
    """The largest speed command for the next frame that keeps Φ_safe's invariant J (SPEC §5 F-c).

    v: ego speed (m/s), gap: net gap to the leader (m), v_lead: the leader's speed along the path (m/s),
    all measured at the current frame; the command acts one frame later (module docstring). Every command
    in [0, envelope_speed] keeps J for every leader braking at most B_lead; any larger command can lose it
    (proved tight in `proofs/fc_proofs.py`). Formula: sqrt(b·(2(gap − margin) − 3v·dt − 2a_max·dt²)
    + (b/B)·v_l²) − b·dt/2, or 0.
    """
    radicand = envelope_radicand(v, gap, v_lead, dt=dt, b_ego=b_ego, B_lead=B_lead, a_max=a_max, margin=margin)
    root = sqrt_ratio(radicand, B_lead)
    exact_radicand = envelope_radicand(exact(v), exact(gap), exact(v_lead), dt=exact(dt), b_ego=exact(b_ego),
                                       B_lead=exact(B_lead), a_max=exact(a_max), margin=exact(margin))
    return envelope_select(root, exact_radicand, dt=dt, b_ego=b_ego, B_lead=B_lead)


def actuator_acceleration(v: float, v_cmd: float, *, dt: float, b_phys: float, a_max: float) -> float:
    """The assumed plant: a speed command becomes the acceleration clip((v_cmd − v)/dt, −b_phys, a_max)
    over the frame it acts in (v = the speed at the start of that frame). Not kernel code: the model the
    F-c proofs, the casadi search and the closed-loop tests assume."""
    return min(max((v_cmd - v) / dt, -b_phys), a_max)


def restart_gap(*, s0: float, a: float, dt: float, eps: float) -> float:
    """F-c.no-stall: at standstill the IDM command dt·a·(1 − (s0/s)²) exceeds eps iff
    s > s0 / sqrt(1 − eps/(a·dt)) (needs eps < a·dt); returns that gap (m)."""
    if not (0.0 < eps < a * dt and s0 >= 0.0):
        raise ValueError("restart_gap needs 0 < eps < a·dt and s0 ≥ 0")
    return s0 / math.sqrt(1.0 - eps / (a * dt))
