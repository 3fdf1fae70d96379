"""G0 (composed safety) on runs: the kernel behind an adversarial ADS in a one-lane, longitudinal loop.

    from argus_kernel.properties.composed_props import LaneLoop, adversarial_runs

The loop is the plant the G0 proof assumes, built only from the kernel's own model functions: the speed
command dispatched at frame t acts during frame t + 1 as ``envelope.actuator_acceleration`` (one frame of
latency, braking ``b_phys = envelope_b_ego``), positions follow the exact update with a stop
(``dynamics.step_distance``); the leader accelerates at any value in ``[−B_lead, a_max]`` chosen by the
strategy. The ADS commands whatever the strategy says (pulses toward the leader, surges, rams). Property:
the net gap never drops below the envelope margin, and every step keeps J (G0's induction step, about the
kernel as it runs): from the state the kernel measured at frame t, the exact successor under the command it
dispatched (rational arithmetic: `_exact_successor`) is in J, judged by `committed_safe` on rationals. The
loop itself runs in floats, so J is judged of its successor, not of its float state, whose rounding (1e-13)
is the plant's and not the kernel's. A run that starts outside Φ_safe is not generated (G0's premise).
Deterministic: all choices come from hypothesis draws.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

from hypothesis import strategies as st

from argus_kernel.config import KernelConfig
from argus_kernel.dynamics import MATH, step_distance
from argus_kernel.envelope import actuator_acceleration, committed_safe, phi_safe
from argus_kernel.kernel import ArgusKernel
from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory

__all__ = ["LaneLoop", "LaneRun", "adversarial_runs"]

_LEN = 4.9


@dataclass
class LaneRun:
    """One run's inputs: initial state, the ADS's command per frame, the leader's acceleration per frame."""

    v: float
    gap: float
    v_lead: float
    commands: list[float]
    leader_acc: list[float]


@dataclass
class LaneLoop:
    """The plant of the module docstring around one kernel."""

    config: KernelConfig = field(default_factory=KernelConfig)

    def run(self, spec: LaneRun) -> dict[str, object]:
        """Run ``spec``; returns {"min_gap", "j_violations", "mitigator_frames", "imminent_frames"}."""
        cfg = self.config
        dt, b, B, a_max = cfg.dt, cfg.envelope_b_ego, cfg.envelope_B_lead, cfg.envelope_a_max
        kernel = ArgusKernel(cfg)
        x, v = 0.0, spec.v
        xl, vl = _LEN + spec.gap, spec.v_lead  # leader centre; net gap = xl − x − length
        u = 0.0  # pending acceleration (acts during the current frame)
        min_gap, j_bad, mit, imm = math.inf, 0, 0, 0
        for t, (cmd, al) in enumerate(zip(spec.commands, spec.leader_acc, strict=True)):
            gap = xl - x - _LEN
            min_gap = min(min_gap, gap)
            wps = [(x + 2.0 + 2.0 * k, 0.0) for k in range(10)]
            frame = Frame(t, EgoState(x, 0.0, 0.0, v, _LEN, 2.1), Trajectory(wps, cmd),
                          Scene(actors=(Actor(1, ActorKind.VEHICLE, xl, 0.0, 0.0, vl, _LEN, 2.1),),
                                speed_limit=30.0), NavPoint(x + 30.0, 0.0, 0.0))
            d = kernel.step(frame)
            mit += d.controller.name == "MITIGATOR"
            imm += d.flags.imminent
            sent = max(float(s) for s in d.trajectory.speeds())
            a_lead = max(-B, min(al, a_max))
            if t == 0 and not committed_safe(*map(Fraction, (v, gap, vl, u)), dt=Fraction(dt), b_ego=Fraction(b),
                                             B_lead=Fraction(B), margin=Fraction(cfg.envelope_margin)):
                j_bad += 1
            succ = _exact_successor(v, gap, vl, u, a_lead, sent, dt=dt, b=b, a_max=a_max)
            if not committed_safe(*succ, dt=Fraction(dt), b_ego=Fraction(b), B_lead=Fraction(B),
                                  margin=Fraction(cfg.envelope_margin)):
                j_bad += 1
            # this frame: the pending acceleration acts; the leader's chosen acceleration acts
            v_next, dx = step_distance(v, u, dt, MATH)
            vl_next, dxl = step_distance(vl, a_lead, dt, MATH)
            x, v, xl, vl = x + dx, v_next, xl + dxl, vl_next
            u = actuator_acceleration(v, sent, dt=dt, b_phys=b, a_max=a_max)  # acts during the next frame
        return {"min_gap": min_gap, "j_violations": j_bad, "mitigator_frames": mit, "imminent_frames": imm}


def _exact_step(v: Fraction, a: Fraction, dt: Fraction) -> tuple[Fraction, Fraction]:
    """(v′, distance) of one frame under a constant acceleration with a stop at 0, in exact rationals."""
    w = v + a * dt
    if w >= 0:
        return w, v * dt + a * dt * dt / 2
    return Fraction(0), v * v / (-2 * a)


def _exact_successor(v: float, gap: float, vl: float, u: float, a_lead: float, sent: float, *, dt: float,
                     b: float, a_max: float) -> tuple[Fraction, Fraction, Fraction, Fraction]:
    """(v′, gap′, v_l′, u′) one frame later, exactly: the pending u acts on the ego, a_lead on the leader,
    and the dispatched command `sent` becomes the next pending acceleration through the actuator."""
    q = Fraction
    v1, d = _exact_step(q(v), q(u), q(dt))
    vl1, dl = _exact_step(q(vl), q(a_lead), q(dt))
    u1 = min(max((q(sent) - v1) / q(dt), -q(b)), q(a_max))
    return v1, q(gap) + dl - d, vl1, u1


@st.composite
def adversarial_runs(draw: st.DrawFn, frames: int = 120, config: KernelConfig | None = None) -> LaneRun:
    """An initial state inside Φ_safe and an adversarial ADS: pulsing toward the leader k frames out of
    every M (k < the gate's l: below the l-of-M threshold), surging, ramming, or random commands; the
    leader's accelerations in [−B_lead, a_max], with hard-braking bursts."""
    cfg = config or KernelConfig()
    v = draw(st.floats(0.0, 25.0))
    v_lead = draw(st.floats(0.0, 25.0))
    gap = draw(st.floats(2.0, 80.0))
    if not phi_safe(v, gap, v_lead, dt=cfg.dt, b_ego=cfg.envelope_b_ego, B_lead=cfg.envelope_B_lead,
                    a_max=cfg.envelope_a_max, margin=cfg.envelope_margin):
        gap = gap + (v * v) / (2 * cfg.envelope_b_ego) + 2 * v * cfg.dt + 1.0
    style = draw(st.sampled_from(["pulse", "surge", "ram", "random"]))
    high = draw(st.floats(5.0, 40.0))
    commands: list[float] = []
    for t in range(frames):
        if style == "pulse":
            commands.append(high if t % cfg.M < max(1, cfg.l - 1) else 0.0)
        elif style == "surge":
            commands.append(high if (t // 20) % 2 else 0.0)
        elif style == "ram":
            commands.append(high)
        else:
            commands.append(draw(st.floats(0.0, 40.0)))
    B = cfg.envelope_B_lead
    leader = draw(st.lists(st.one_of(st.just(-B), st.floats(-B, cfg.envelope_a_max)), min_size=frames,
                           max_size=frames))
    return LaneRun(v, gap, v_lead, commands, leader)
