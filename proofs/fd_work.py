"""F-d's deterministic part: bounded work per step (docs/specification.md §6 "bounded work", §5 F-d).

The step's work depends on the input through counts and through one search: the declared counts (waypoints,
speeds, actors, stop signals, boundaries, boundary vertices; `argus_kernel.ranges.LIMITS`) bound every
per-item loop, and A*'s expansion budget (`argus_kernel.rerouting._MAX_EXPANSIONS`) bounds the search. The
checks run the shipped code and come out the same on every machine, loaded or not:

- one over each declared count: the frame is rejected on its counts alone (its contents, which would be range
  errors if read, are never read, and it is hashed and logged as its stand-in, not in full), the mitigator
  drives the conservative stop without rerouting, and nothing raises;
- every count at its declared limit at once: the frame is accepted and processed in full;
- a wall across the whole grid: A* stops at exactly its budget, the reroute is blocked and the wall becomes
  the leader the ego stops before (the safe fallback of SPEC §4).

Not covered: how long that bounded work takes on a given machine (F-d's measurement), and loops whose bound
is a constant of the code (horizon, smoothing passes, at most four response candidates).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["WorkCheck", "work_checks"]


@dataclass(frozen=True)
class WorkCheck:
    """One bounded-work check: its name, whether it held, and what was observed."""

    name: str
    holds: bool
    observed: str


def _over_count_frames() -> dict[str, object]:
    """One frame per declared count, one over it; the items carry values that are range errors if read."""
    from argus_kernel.ranges import LIMITS
    from argus_kernel.scene import (
        Actor,
        ActorKind,
        EgoState,
        Frame,
        NavPoint,
        Scene,
        SignalKind,
        StopSignal,
        Trajectory,
    )

    ego, nav = EgoState(0.0, 0.0, 0.0, 5.0), NavPoint(60.0, 0.0, 0.0)
    far = 10.0 * LIMITS.coordinate  # out of the coordinate range
    few = Trajectory(np.column_stack([np.linspace(1.0, 50.0, 20), np.zeros(20)]), 5.0)

    def frame(ads: Trajectory = few, scene: Scene | None = None) -> object:
        return Frame(1, ego, ads, scene if scene is not None else Scene(), nav)

    n_wp = LIMITS.waypoints + 1
    wps = np.column_stack([np.full(n_wp, far), np.zeros(n_wp)])
    line = np.column_stack([np.linspace(1.0, 50.0, 20), np.zeros(20)])
    vertices = np.column_stack([np.full(LIMITS.boundary_vertices + 1, far), np.zeros(LIMITS.boundary_vertices + 1)])
    return {
        "waypoints": frame(ads=Trajectory(wps, 5.0)),
        "speeds": frame(ads=Trajectory(line, np.full(LIMITS.waypoints + 1, 1e9))),
        "actors": frame(scene=Scene(tuple(Actor(j, ActorKind.VEHICLE, far, 0.0, 0.0, 1e9, 4.5, 2.0)
                                          for j in range(LIMITS.actors + 1)))),
        "stop_signals": frame(scene=Scene((), tuple(StopSignal(j, SignalKind.STOP_SIGN, far, 0.0, 0.0)
                                                    for j in range(LIMITS.stop_signals + 1)))),
        "boundaries": frame(scene=Scene((), (), tuple(np.array([[far, 0.0], [far, 1.0]])
                                                      for _ in range(LIMITS.boundaries + 1)))),
        "boundary_vertices": frame(scene=Scene((), (), (vertices,))),
    }


def _count_checks() -> list[WorkCheck]:
    from argus_kernel.config import KernelConfig
    from argus_kernel.control import Control
    from argus_kernel.kernel import ArgusKernel, _stand_in_digest, stand_in

    out = []
    for name, frame in _over_count_frames().items():
        kernel = ArgusKernel(KernelConfig())
        try:
            d = kernel.step(frame)  # type: ignore[arg-type]
        except Exception as exc:  # the check reports it; a raise is a failed check, not a crash of verify
            out.append(WorkCheck(f"one over the {name} count", False, f"step raised {type(exc).__name__}: {exc}"))
            continue
        errors = list(d.record.get("input_errors") or [])
        reasons = " ".join(d.record.get("reasons") or [])
        counts_only = len(errors) == 1 and "at most" in errors[0]
        # neither logged nor hashed in full: the record's digest is that of the frame's stand-in
        unread = d.record.get("input_digest") == _stand_in_digest(stand_in(frame, errors))
        stop = d.controller is Control.MITIGATOR and "no rerouting" in reasons
        out.append(WorkCheck(f"one over the {name} count", counts_only and unread and stop,
                             f"controller {d.controller.name}; input errors {errors[:3]}"
                             f"{' …' if len(errors) > 3 else ''}; logged as a stand-in: {unread}"))
    return out


def _limits_check() -> WorkCheck:
    from argus_kernel.benchmarks.hostile import _at_limits

    from argus_kernel.config import KernelConfig
    from argus_kernel.kernel import ArgusKernel

    kernel = ArgusKernel(KernelConfig())
    try:
        d = kernel.step(_at_limits())
    except Exception as exc:
        return WorkCheck("every count at its limit", False, f"step raised {type(exc).__name__}: {exc}")
    errors = list(d.record.get("input_errors") or [])
    over = [e for e in errors if "at most" in e]
    return WorkCheck("every count at its limit", not over and "monitor_ms" in d.record["timings"],
                     f"controller {d.controller.name}; count errors {over}; input errors {len(errors)}")


def _search_check() -> WorkCheck:
    from argus_kernel.benchmarks.mitigator import budget_layout

    from argus_kernel.config import KernelConfig
    from argus_kernel.mitigator import HazardMitigator
    from argus_kernel.monitor import HazardMonitor
    from argus_kernel.rerouting import _MAX_EXPANSIONS

    frame, cfg = budget_layout(), KernelConfig()
    plan = HazardMitigator(cfg).plan(frame, HazardMonitor(cfg).evaluate(frame))
    wall = [lead for lead in plan.leaders if lead.kind == "blockage"]
    holds = plan.reroute.blocked and plan.reroute.expansions <= _MAX_EXPANSIONS and len(wall) == 1
    return WorkCheck("A* within its expansion budget", holds,
                     f"{plan.reroute.expansions} expansions of {_MAX_EXPANSIONS}; blocked {plan.reroute.blocked}; "
                     f"blockage leaders {len(wall)}")


def work_checks() -> list[WorkCheck]:
    """Every bounded-work check of the module docstring, in order."""
    return [*_count_checks(), _limits_check(), _search_check()]
