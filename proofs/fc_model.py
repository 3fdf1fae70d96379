"""F-c's model and its wrong variants (docs/mitigator-verification.md#background): the parameters the proofs
read from the configuration (never restated), the plant and leader model the proofs translate, the
sources of one F-c.envelope proof (`Sources`: the shipped envelope functions, or a mutant's) and the
deliberately wrong variants (`VARIANTS`), each of which `verify` must refute."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from argus_kernel.proofs.translate import method_source

from argus_kernel import envelope as envelope_module
from argus_kernel.config import KernelConfig
from argus_kernel.envelope import EnvelopeParams, restart_gap

__all__ = [
    "ACTUATOR",
    "DOMAIN",
    "ENVELOPE",
    "EPS",
    "HORIZON",
    "IDM_PAPER",
    "LEADER",
    "PLANT_DISTANCE",
    "PLANT_SPEED",
    "S_GO",
    "V0_CEX",
    "V0_MIN",
    "VARIANTS",
    "V_LEAD_MAX",
    "Sources",
    "Variant",
    "envelope_params",
    "idm_params",
    "shipped_sources",
]


_PAPER_CFG = KernelConfig.paper()
_SHIPPED_CFG = KernelConfig()


def idm_params(cfg: KernelConfig, kind: str = "vehicle") -> dict[str, float]:
    """The IDM parameters the mitigator uses behind a leader of ``kind`` under ``cfg`` (SPEC §4, §7:
    `KernelConfig.idm_gap_for`), as the proofs take them: read from the configuration, never restated."""
    s0, T = cfg.idm_gap_for(kind)
    return {"s0": s0, "T": T, "a": cfg.idm_a, "b": cfg.idm_b, "delta": float(cfg.idm_delta)}


def envelope_params(cfg: KernelConfig) -> EnvelopeParams:
    """The envelope's bounds under ``cfg``; b_phys (the plant's braking, not a kernel parameter) is taken
    at its least admissible value b_ego, the weakest brake the proof allows."""
    return EnvelopeParams(dt=cfg.dt, b_ego=cfg.envelope_b_ego, B_lead=cfg.envelope_B_lead, a_max=cfg.envelope_a_max,
                          margin=cfg.envelope_margin, b_phys=cfg.envelope_b_ego)


IDM_PAPER: dict[str, float] = idm_params(_PAPER_CFG)
"""Paper IDM parameters (SPEC §4), read from `KernelConfig.paper()`."""
ENVELOPE = envelope_params(_SHIPPED_CFG)
"""The envelope's bounds of `KernelConfig()` (dt = 0.05 s, b_ego = b_phys = B_lead = 8 m/s², a_max = 4 m/s²,
margin = 0.5 m)."""
EPS = _SHIPPED_CFG.epsilon
"""ε of SPEC §3 (stall: speed < ε), from `KernelConfig()`."""
HORIZON = 60
"""Frames of the worst-case search (3 s at 20 Hz)."""
V0_CEX = _PAPER_CFG.idm_v0_factor * 30.0
"""IDM desired speed of the raw-IDM counterexample: 0.72 × a 30 m/s speed limit (SPEC §4)."""
V_LEAD_MAX = 50.0
"""Leader speed bound of F-c.no-stall (m/s): without one, a leader receding at thousands of m/s makes
s* negative and the IDM brake (the z3 counterexample of the unbounded variant)."""
S_GO = math.ceil(restart_gap(s0=IDM_PAPER["s0"], a=IDM_PAPER["a"], dt=ENVELOPE.dt, eps=EPS) * 100.0) / 100.0
"""No-stall gap (m): s0 / √(1 − ε/(a·dt)) = 4.4222… for the paper's IDM, rounded up to 4.43."""
V0_MIN = 1.0
"""Smallest IDM desired speed of F-c.no-stall (m/s), i.e. a speed limit ≥ 1.39 m/s."""

_TIMEOUT_MS = 30_000


# ----------------------------------------------------------------------------------------------------------
# the sources the proofs translate: the shipped kernel functions, and the model of plant and leader
# ----------------------------------------------------------------------------------------------------------

PLANT_SPEED = '''
def speed(v, u, tau):
    """v′ of dynamics.step_distance: v + u·τ, or 0 (the stop)."""
    w = v + u * tau
    if w < 0:
        return 0
    return w
'''

PLANT_DISTANCE = '''
def distance(v, u, tau, d):
    """d is the displacement of dynamics.step_distance: v·τ + u·τ²/2, or v²/(−2u) after a stop."""
    if v + u * tau < 0:
        return -2 * u * d == v * v
    return 2 * d == 2 * v * tau + u * tau * tau
'''

ACTUATOR = '''
def actuator(c, v, u, *, dt, b_phys, a_max):
    """u = clip((c − v)/dt, −b_phys, a_max), envelope.actuator_acceleration (times dt)."""
    if c - v >= a_max * dt:
        return u == a_max
    if c - v <= -b_phys * dt:
        return u == -b_phys
    return u * dt == c - v
'''

LEADER = '''
def leader(v_lead, v_next, d_lead, d_brake, *, B_lead):
    """Any leader braking at most B_lead, over a time step (docs/mitigator-verification.md#background):
    displacement at least the maximum-braking displacement d_brake, speed ≥ 0, stopping point x + v²/(2B)
    never decreases."""
    return v_next >= 0 and d_lead >= d_brake and 2 * B_lead * d_lead + v_next * v_next >= v_lead * v_lead
'''

DOMAIN = '''
def domain(*, dt, b_ego, B_lead, b_phys, a_max, margin):
    """The bounds of SPEC §5 F-c: B_lead ≥ b_phys ≥ b_ego > 0 (Loos et al.: B is every car's maximum
    braking, b the follower's guaranteed one), a_max ≥ 0, margin ≥ 0, dt > 0."""
    return dt > 0 and b_ego > 0 and b_phys >= b_ego and B_lead >= b_phys and a_max >= 0 and margin >= 0
'''


@dataclass(frozen=True)
class Sources:
    """Source texts one F-c.envelope proof is about (the shipped ones, or a wrong variant's)."""

    committed: str
    phi: str
    radicand: str
    select: str
    speed: str
    ego_speed: str
    ego_distance: str
    leader_speed: str
    leader_distance: str
    actuator: str
    leader: str
    domain: str


def shipped_sources() -> Sources:
    """The shipped `argus_kernel.envelope` functions and the plant/leader model above."""
    e = envelope_module
    return Sources(
        committed=method_source(e.committed_safe), phi=method_source(e.phi_safe),
        radicand=method_source(e.envelope_radicand), select=method_source(e.envelope_select),
        speed=method_source(e.envelope_speed), ego_speed=PLANT_SPEED, ego_distance=PLANT_DISTANCE,
        leader_speed=PLANT_SPEED, leader_distance=PLANT_DISTANCE, actuator=ACTUATOR, leader=LEADER,
        domain=DOMAIN,
    )


@dataclass(frozen=True)
class Variant:
    """A deliberately wrong variant: string replacements in the shipped sources (each must occur once)."""

    name: str
    description: str
    replacements: tuple[tuple[str, str, str], ...]  # (Sources field, old, new)

    def sources(self, base: Sources | None = None) -> Sources:
        """`base` (default: `shipped_sources()`) with the replacements applied; ValueError when an `old` text does
        not occur exactly once in its field."""
        src = base or shipped_sources()
        for fld, old, new in self.replacements:
            text = getattr(src, fld)
            if text.count(old) != 1:
                raise ValueError(f"variant {self.name}: {old!r} occurs {text.count(old)} times in {fld}")
            src = replace(src, **{fld: text.replace(old, new)})
        return src


VARIANTS: tuple[Variant, ...] = (
    Variant("no_latency_term", "the envelope without the latency frame (as if the command acted at once)",
            (("radicand", "pending = v * dt + a_max * dt * dt / 2", "pending = 0 * dt"),
             ("radicand", "v_end = v + a_max * dt", "v_end = v"))),
    Variant("leader_brakes_less", "B_lead < b_ego allowed (leader braking bound below the ego's)",
            (("domain", "B_lead >= b_phys", "B_lead > 0"),)),
    Variant("ego_brakes_harder_than_leader", "b_phys > B_lead allowed (Loos et al.'s B bounds every car)",
            (("domain", "B_lead >= b_phys", "B_lead >= b_ego"),)),
    Variant("forward_euler", "forward-Euler ego position update x += v·dt with a clamped speed",
            (("ego_distance", "return -2 * u * d == v * v", "return d == v * tau"),
             ("ego_distance", "return 2 * d == 2 * v * tau + u * tau * tau", "return d == v * tau"))),
    Variant("no_quantum_term", "the invariant without the b·dt²/8 term of the speed-command stop",
            (("committed", "4 * B_lead * w * w + quantum", "4 * B_lead * w * w"),)),
    Variant("select_trusts_sqrt", "the envelope returns root − b·dt/2 without the exact admissibility test",
            (("select", "if exact(B_lead) * (exact(c) + exact_half) * (exact(c) + exact_half) <= radicand:",
              "if True:"),)),
)
