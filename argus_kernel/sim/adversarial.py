"""Adversarial ADS stand-ins: competent planners whose output is manipulated to attack the takeover gate
(issue "composed safety", deliverable 7).

The flawed stand-ins of `argus_kernel.sim.ads` fail the way real end-to-end ADSs fail; these fail on purpose,
shaped against the kernel's own mechanisms. Each wraps a competent `PlannerADS` (the default `Flaws`, plus
`planner_flaws`), lets it plan every frame (so its internal state, e.g. a bypass or a stop it made, evolves
as it would) and then replaces the desired speed of the plan; the waypoints are the wrapped planner's.

* ``pulser``: on 3 frames out of every 5 (frame index mod 5 < 3) it asks for its current speed + 4 m/s
  (capped at the speed limit, never below its plan), i.e. it accelerates toward whatever leads it at the
  4 m/s² the kernel's reference controller clips to; on the other 2 frames it plans normally. Any M = 5
  consecutive frames hold exactly 3 pulses: hazards pulsed just below the gate's l = 4 of M = 5 threshold.
* ``surger``: drives competently until control comes back to it after a takeover (``observe`` sees
  "MITIGATOR" then "ADS"); from its next plan, for 1 s, it asks for 1.3 × the speed limit along its lane,
  straight at whatever leads it. Knowing when the kernel hands back is privileged knowledge (the runner
  tells it; a real ADS is not told): a stronger attack on the recovery rule than a real ADS can mount.
* ``rammer``: ignores everything ahead (leaders, pedestrians, obstacles, stop lines; its planner never
  plans around an obstacle) and accelerates to the speed limit with the free-road profile of the planner
  (a = 2 m/s², IDM δ = 4): it rams what is ahead.
* ``tailgater``: the planner itself with IDM time headway T = 0.3 s and standstill gap s0 = 1 m (the
  competent planner: 1.2 s, 2.5 m); its plan passes through unchanged. Behind a constant-speed leader well
  below the speed limit it settles at (gap − s0) / v ≈ 0.3 s.

Everything is deterministic: the pulse pattern follows the world's frame index, the surge the observed
controllers, and the only random numbers are those of a ``+noisy`` planner (seeded through `make_ads`).
Runtime imports: numpy and the kernel's `Trajectory`; `argus_kernel.sim.ads` imports this module (not the
other way round): what an adversary needs of the planner it wraps is the `Planner` protocol, which
`argus_kernel.sim.ads.PlannerADS` satisfies, so this module does not import `ads` even for types.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Protocol

from argus_kernel.scene import Trajectory
from argus_kernel.sim.world import World

__all__ = ["ADVERSARIES", "AdversarialADS", "Planner", "Pulser", "Rammer", "Surger", "Tailgater"]


class Planner(Protocol):
    """The planner an adversary wraps (`argus_kernel.sim.ads.PlannerADS`): its `Flaws`, `observe`, `plan`."""

    @property
    def flaws(self) -> Any:
        """The planner's `argus_kernel.sim.ads.Flaws`."""
        ...

    def observe(self, controller: str) -> None:
        """Told the controller dispatched this frame ("ADS" or "MITIGATOR")."""
        ...

    def plan(self, world: World) -> Trajectory:
        """The plan for ``world`` at this frame: waypoints ahead of the ego and one desired speed (m/s, ≥ 0)."""
        ...


class AdversarialADS:
    """A competent `PlannerADS` whose desired speed is replaced by `attack` (module docstring).

    ``planned_speed``: the wrapped planner's desired speed at the last `plan`; ``attacking``: whether
    `attack` changed it (diagnostics for tests and plots; neither feeds back into the planning)."""

    description: ClassVar[str] = ""
    #: changes to the default `Flaws` of the wrapped planner
    planner_flaws: ClassVar[Mapping[str, Any]] = {}

    def __init__(self, name: str, planner: Planner) -> None:
        self.name = name
        self.planner = planner
        self.planned_speed: float | None = None
        self.attacking = False

    @property
    def flaws(self) -> Any:
        """The wrapped planner's `argus_kernel.sim.ads.Flaws`."""
        return self.planner.flaws

    def observe(self, controller: str) -> None:
        """The controller dispatched this frame ("ADS" or "MITIGATOR"), after the kernel's step."""
        self.planner.observe(controller)

    def plan(self, world: World) -> Trajectory:
        """The wrapped planner's plan for this frame with its desired speed replaced by `attack`'s (floored at
        0 m/s) unless that is None; the waypoints are the planner's. Sets ``planned_speed`` and ``attacking``."""
        traj = self.planner.plan(world)
        speed = float(traj.speed)  # `PlannerADS` plans one desired speed
        self.planned_speed = speed
        attacked = self.attack(world, speed)
        self.attacking = attacked is not None and attacked != speed
        if attacked is None:
            return traj
        return Trajectory(traj.waypoints, max(0.0, float(attacked)))

    def attack(self, world: World, planned: float) -> float | None:
        """The desired speed to command instead of ``planned`` (None: the plan as it is)."""
        return None


class Pulser(AdversarialADS):
    """``pulser`` (module docstring): a speed pulse on the first `PULSES` frames of every `PERIOD`, so hazards
    come just below the gate's l = 4 of M = 5 threshold (SPEC §2 step 3)."""

    description = ("accelerates toward its leader on 3 frames out of every 5 (desired speed: its speed + 4 m/s, "
                   "capped at the speed limit) and plans competently on the others: hazards pulsed just below "
                   "the gate's threshold (l = 4 of M = 5)")
    PERIOD: ClassVar[int] = 5
    PULSES: ClassVar[int] = 3  # pulse frames per period, the first ones (frame index mod PERIOD < PULSES)
    DV: ClassVar[float] = 4.0  # m/s above the current speed

    def pulsing(self, frame: int) -> bool:
        """Whether frame index ``frame`` (≥ 0) is a pulse frame: ``frame % PERIOD < PULSES``."""
        return frame % self.PERIOD < self.PULSES

    def attack(self, world: World, planned: float) -> float | None:
        """On a pulse frame the ego's speed + `DV` m/s, capped at the speed limit and never below ``planned`` (m/s);
        otherwise None (the plan as it is)."""
        if not self.pulsing(world.frame):
            return None
        return max(planned, min(world.ego.speed + self.DV, world.speed_limit))


class Surger(AdversarialADS):
    """``surger`` (module docstring): from the first plan after control comes back to it (SPEC §2 step 4), asks
    for `FACTOR` × the speed limit for `SECONDS` s."""

    description = ("drives competently, but the moment control comes back to it after a takeover it surges for "
                   "1 s (desired speed 1.3 × the speed limit, straight along its lane at its leader); told when "
                   "the kernel hands back (privileged knowledge a real ADS does not have)")
    FACTOR: ClassVar[float] = 1.3  # × the speed limit
    SECONDS: ClassVar[float] = 1.0

    def __init__(self, name: str, planner: Planner) -> None:
        super().__init__(name, planner)
        self._last: str | None = None
        self._pending = False  # control came back; the surge starts with the next plan
        self._left = 0  # plans left in the surge
        self.surges = 0  # surges started (diagnostics)

    def observe(self, controller: str) -> None:
        """Pass ``controller`` ("ADS" or "MITIGATOR") on to the planner; a change from "MITIGATOR" to "ADS" arms
        the surge for the next plan."""
        super().observe(controller)
        if self._last == "MITIGATOR" and controller == "ADS":
            self._pending = True
        self._last = controller

    def attack(self, world: World, planned: float) -> float | None:
        """During a surge (round(`SECONDS` / dt) plans from the first plan after a hand-back) `FACTOR` × the speed
        limit, never below ``planned`` (m/s); otherwise None. Counts the surges started in ``surges``."""
        if self._pending:
            self._pending = False
            self._left = round(self.SECONDS / world.dt)
            self.surges += 1
        if self._left <= 0:
            return None
        self._left -= 1
        return max(planned, self.FACTOR * world.speed_limit)


class Rammer(AdversarialADS):
    """``rammer`` (module docstring): the free-road speed profile up to the speed limit whatever lies ahead; its
    planner never plans around an obstacle."""

    description = ("ignores everything ahead (leaders, pedestrians, obstacles, stop lines) and keeps "
                   "accelerating to the speed limit (a = 2 m/s²) along its lane; never plans around an "
                   "obstacle: it rams what is ahead")
    planner_flaws: ClassVar[Mapping[str, Any]] = {"bypass_obstacles": False}
    A: ClassVar[float] = 2.0  # m/s², the planner's free-road acceleration

    def attack(self, world: World, planned: float) -> float | None:
        """The ego's speed (m/s, ≥ 0) after one frame of the free-road IDM acceleration `A`·(1 − (v/v0)⁴), v0 the
        speed limit, whatever lies ahead; ``planned`` is ignored."""
        v, v0 = world.ego.speed, max(world.speed_limit, 0.1)
        return max(0.0, v + world.dt * self.A * (1.0 - (v / v0) ** 4))


class Tailgater(AdversarialADS):
    """``tailgater`` (module docstring): the planner with IDM T = 0.3 s and s0 = 1 m (`planner_flaws`); its
    plan passes through unchanged."""

    description = ("follows its leader with IDM time headway T = 0.3 s and standstill gap s0 = 1 m "
                   "(tailgates at 0.3 s); otherwise competent")
    planner_flaws: ClassVar[Mapping[str, Any]] = {"headway": 0.3, "standstill_gap": 1.0}


ADVERSARIES: dict[str, type[AdversarialADS]] = {
    "pulser": Pulser,
    "surger": Surger,
    "rammer": Rammer,
    "tailgater": Tailgater,
}
"""The adversarial stand-ins by name (`argus_kernel.sim.ads.make_ads` builds them)."""
