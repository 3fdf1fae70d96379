"""argus_kernel: a small, deterministic, formally verified runtime safety kernel for driving policies.

Public API (SPEC §1). The runtime modules import only the standard library and numpy; z3 and casadi are
used by `proofs/` only.
"""

from __future__ import annotations

from argus_kernel.config import ConfigError, KernelConfig
from argus_kernel.control import Control, HazardFlags
from argus_kernel.decision import Decision
from argus_kernel.gate import GateSnapshot, TakeoverGate
from argus_kernel.idm import idm_acceleration
from argus_kernel.kernel import ArgusKernel
from argus_kernel.scene import (
    Actor,
    ActorKind,
    EgoState,
    Frame,
    InputError,
    NavPoint,
    Scene,
    SignalKind,
    SignalState,
    StopSignal,
    Trajectory,
)
from argus_kernel.version import __version__ as __version__

__all__ = [
    "Actor",
    "ActorKind",
    "ArgusKernel",
    "ConfigError",
    "Control",
    "Decision",
    "EgoState",
    "Frame",
    "GateSnapshot",
    "HazardFlags",
    "InputError",
    "KernelConfig",
    "NavPoint",
    "Scene",
    "SignalKind",
    "SignalState",
    "StopSignal",
    "TakeoverGate",
    "Trajectory",
    "idm_acceleration",
]
