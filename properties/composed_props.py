"""G0 (composed safety) on runs: the kernel behind an adversarial ADS in a one-lane, longitudinal loop.

    from argus_kernel.properties.composed_props import LaneLoop, adversarial_runs

The loop is the plant the G0 proof assumes, built only from the kernel's own model functions: the speed
command dispatched at frame t acts during frame t + 1 as ``envelope.actuator_acceleration`` (one frame of
latency, braking ``b_phys = envelope_b_ego``), positions follow the exact update with a stop
(``dynamics.step_distance``); the leader accelerates at any value in ``[−B_lead, a_max]`` chosen by the
strategy. The ADS commands whatever the strategy says (pulses toward the leader, surges, rams). Property:
the net gap never drops below the envelope margin, and the state stays in J for the leader at every frame
(G0); a run that starts outside Φ_safe is not generated (G0's premise).
Deterministic: all choices come from hypothesis draws.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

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
            if not committed_safe(v, gap, vl, u, dt=dt, b_ego=b, B_lead=B, margin=cfg.envelope_margin):
                j_bad += 1
            wps = [(x + 2.0 + 2.0 * k, 0.0) for k in range(10)]
            frame = Frame(t, EgoState(x, 0.0, 0.0, v, _LEN, 2.1), Trajectory(wps, cmd),
                          Scene(actors=(Actor(1, ActorKind.VEHICLE, xl, 0.0, 0.0, vl, _LEN, 2.1),),
                                speed_limit=30.0), NavPoint(x + 30.0, 0.0, 0.0))
            d = kernel.step(frame)
            mit += d.controller.name == "MITIGATOR"
            imm += d.flags.imminent
            sent = max(float(s) for s in d.trajectory.speeds())
            # this frame: the pending acceleration acts; the leader's chosen acceleration acts
            v_next, dx = step_distance(v, u, dt, MATH)
            vl_next, dxl = step_distance(vl, max(-B, min(al, a_max)), dt, MATH)
            x, v, xl, vl = x + dx, v_next, xl + dxl, vl_next
            u = actuator_acceleration(v, sent, dt=dt, b_phys=b, a_max=a_max)  # acts during the next frame
        return {"min_gap": min_gap, "j_violations": j_bad, "mitigator_frames": mit, "imminent_frames": imm}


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
