"""The simulator's vehicles: KBM plant with actuator limits and the one vehicle controller.

Every vehicle (the ego and the traffic) is a kinematic bicycle (`argus_kernel.dynamics.kbm_step`, the same
function the kernel predicts with, exact zero-order hold) with the wheelbase of a real car, not the kernel's
length-as-wheelbase, so the kernel's prediction is not the plant. The controller is the one the issue asks
for, the same for ADS and mitigator trajectories: pure pursuit on the waypoints
(`argus_kernel.dynamics.pure_pursuit`, speed-dependent look-ahead) and speed tracking with gain 1/dt, i.e.
``a = clip((v_cmd − v)/dt, −b_phys, a_max)`` — the plant `argus_kernel.envelope.actuator_acceleration`
that the F-c envelope proof assumes (SPEC §5 F-c; docs/mitigator-verification.md), with
b_ego ≤ b_phys = 8 m/s² ≤ B_lead. Commands act with one frame of latency: the controls computed at the
end of frame t (from the trajectory dispatched at t and the state measured at t + 1) act during frame t + 1.
The steering is clipped to ±max_steer and rate-limited.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from argus_kernel.dynamics import MATH, kbm_step, pure_pursuit

__all__ = ["ActuatorLimits", "VehicleController", "VehicleState", "commanded_speed"]


@dataclass(frozen=True)
class ActuatorLimits:
    """Actuator limits of a simulated car (issue 6: accel ≤ 4, braking ≤ 8, steering ≤ 0.6 rad, a rate
    limit). ``b_phys`` must lie in [envelope_b_ego, envelope_B_lead] for F-c to cover the closed loop."""

    max_accel: float = 4.0
    max_brake: float = 8.0
    max_steer: float = 0.6
    max_steer_rate: float = 0.8
    wheelbase: float = 2.9


@dataclass
class VehicleState:
    """The state and size of a simulated vehicle: box centre (x, y) in m (world frame), heading in rad, speed in
    m/s (≥ 0), length and width in m (> 0); updated in place as the vehicle moves."""

    x: float
    y: float
    heading: float
    speed: float
    length: float = 4.9
    width: float = 2.1

    def box(self) -> tuple[float, float, float, float, float]:
        """The oriented box (x, y, heading, length, width), as `argus_kernel.geometry` takes it (SPEC §1)."""
        return (self.x, self.y, self.heading, self.length, self.width)


def commanded_speed(speed: float | npt.NDArray[np.float64]) -> float:
    """The speed command of a trajectory: its desired speed, or the first waypoint's value."""
    if isinstance(speed, np.ndarray):
        return float(speed[0]) if speed.size else 0.0
    return float(speed)


class VehicleController:
    """Pure pursuit + speed tracking with one frame of latency (module docstring)."""

    def __init__(self, limits: ActuatorLimits, dt: float) -> None:
        self.limits = limits
        self.dt = dt
        self.accel = 0.0
        self.steer = 0.0

    def command(self, state: VehicleState, waypoints: npt.NDArray[np.float64], speed_cmd: float) -> None:
        """Compute the controls that act during the next frame."""
        lim = self.limits
        v = state.speed
        target = max(0.0, speed_cmd) if math.isfinite(speed_cmd) else 0.0
        if waypoints.shape[0] == 0:
            a, delta = (target - v) / self.dt, self.steer
        else:
            wx = waypoints[:, 0].tolist()
            wy = waypoints[:, 1].tolist()
            a, delta = pure_pursuit(state.x, state.y, state.heading, v, wx, wy, [target] * len(wx),
                                    lim.wheelbase, max(3.0, 2.0 + 0.6 * v), 1.0 / self.dt, lim.max_steer,
                                    -lim.max_brake, lim.max_accel, MATH)
        self.accel = min(max(float(a), -lim.max_brake), lim.max_accel)
        rate = lim.max_steer_rate * self.dt
        self.steer = min(max(float(delta), self.steer - rate, -lim.max_steer), self.steer + rate, lim.max_steer)

    def advance(self, state: VehicleState) -> float:
        """Move ``state`` one frame under the pending controls; returns the distance travelled."""
        x, y, h, v = kbm_step(state.x, state.y, state.heading, state.speed, self.accel, self.steer,
                              self.limits.wheelbase, self.dt, MATH)
        dist = math.hypot(x - state.x, y - state.y)
        state.x, state.y, state.heading, state.speed = float(x), float(y), float(h), float(v)
        return dist
