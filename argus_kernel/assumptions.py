"""Assumption monitors (ModelPlex-style model monitors; docs/specification.md §2 G0, "assumption monitors").

G0 (`proofs/g0_proofs.py`) holds for a run only while the plant and the traffic behave as the proof
assumes. Each frame, `check` compares the observed transition previous frame → this frame with the model:

* ``ego_tracking``: the actuator model (`envelope.actuator_acceleration`, one frame of latency). The command
  acting during the last frame is the one dispatched two frames ago, ``c``; the model allows at most
  ``v_t ≤ min(v_{t−1} + a_max·dt, max(c, v_{t−1} − b_ego·dt))`` (the ego accelerates at most ``a_max``, tracks
  a lower command braking at least ``b_ego``).
* ``leader_braking``: every vehicle seen in both frames (any of them can become a leader) decelerated by at
  most ``B_lead``: ``(v_{l,t−1} − v_{l,t}) / dt ≤ B_lead``. Pedestrians are not checked: they can stop at
  once, and G0 does not cover them as leaders (they are crossing actors for the monitor, F-b).
* ``frame_period``: the ego's displacement over the last frame is one a frame of ``dt`` allows:
  ``|p_t − p_{t−1}| ≤ v_{t−1}·dt + a_max·dt²/2`` (a longer period, or a pose jump, moves it farther).

Each comparison allows `KernelConfig.assumption_accel_tolerance` (m/s², applied as ``tol·dt`` to speeds)
or `KernelConfig.assumption_position_tolerance` (m, to the displacement), plus 1 % relative, for
measurement noise: violations smaller than that are not detected, which the evidence states. A violation
is recorded (``record["assumptions"]``, with the observed ``value`` for the two accelerations, which the
mitigator's envelope then uses for that frame where it exceeds the bound) and makes the kernel take over
(the frame is `imminent`): the premise of the proof failed, so only the mitigator's braking envelope is
trusted. Standard library only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = ["Observation", "check"]


@dataclass(frozen=True)
class Observation:
    """What one frame leaves for the next frame's check."""

    t: int
    x: float
    y: float
    speed: float
    command: float | None  # the speed command dispatched at this frame (None: nothing dispatched yet)
    leaders: tuple[tuple[int | str, float], ...]  # (id, speed) of the vehicles seen at this frame


def check(prev: Observation | None, prev2_command: float | None, now: Observation, actor_speeds: dict[int | str, float],
          *, dt: float, a_max: float, b_ego: float, B_lead: float, tol: float,
          pos_tol: float) -> list[dict[str, Any]]:
    """The violated assumptions of the transition ``prev`` → ``now`` (module docstring); ``prev2_command``:
    the command dispatched two frames before ``now`` (acting during the last frame), if known.
    ``actor_speeds``: this frame's actor speeds by id."""
    if prev is None or now.t != prev.t + 1:
        return []
    out: list[dict[str, Any]] = []
    rel = 1.01
    if prev2_command is not None:
        bound = min(prev.speed + a_max * dt, max(prev2_command, prev.speed - b_ego * dt))
        if now.speed > bound * rel + tol * dt:
            out.append({"id": "ego_tracking", "value": (now.speed - prev.speed) / dt,
                        "detail": f"ego speed {now.speed:.3f} m/s above the actuator model's {bound:.3f} m/s "
                                  f"(command {prev2_command:.3f} m/s, previous speed {prev.speed:.3f} m/s)"})
    for lid, v_prev in prev.leaders:
        v_now = actor_speeds.get(lid)
        if v_now is None:
            continue
        decel = (v_prev - v_now) / dt
        if decel > B_lead * rel + tol:
            out.append({"id": "leader_braking", "value": decel,
                        "detail": f"vehicle {lid!r} decelerated at {decel:.2f} m/s² > B_lead = {B_lead:g} m/s²"})
    moved = math.hypot(now.x - prev.x, now.y - prev.y)
    reach = prev.speed * dt + 0.5 * a_max * dt * dt
    if moved > reach * rel + pos_tol:
        out.append({"id": "frame_period",
                    "detail": f"the ego moved {moved:.3f} m in one frame, more than {reach:.3f} m a frame of "
                              f"dt = {dt:g} s allows"})
    return out
