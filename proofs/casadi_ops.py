"""The casadi backend of `argus_kernel.dynamics` (verification only; the runtime never imports casadi).

`CASADI` maps the operations of `argus_kernel.dynamics.Ops` to casadi's, so `kbm_step` and
`pure_pursuit` build casadi expression graphs from the very code the runtime executes.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from argus_kernel.dynamics import Ops

__all__ = ["CASADI", "kbm_step_function", "pure_pursuit_function"]

CASADI = Ops("casadi", ca.sin, ca.cos, ca.tan, ca.atan2, ca.sqrt, ca.fabs, ca.fmin, ca.fmax, ca.if_else)


def kbm_step_function() -> Any:
    """casadi.Function kbm_step(x, y, θ, v, a, δ, L, dt) → (x′, y′, θ′, v′), built from the runtime code."""
    from argus_kernel.dynamics import kbm_step

    s = [ca.SX.sym(n) for n in ("x", "y", "theta", "v", "a", "delta", "L", "dt")]
    x, y, theta, v, a, delta, L, dt = s
    out = kbm_step(x, y, theta, v, a, delta, L, dt, CASADI)
    return ca.Function("kbm_step", s, list(out), ["x", "y", "theta", "v", "a", "delta", "L", "dt"],
                       ["x1", "y1", "theta1", "v1"])


def pure_pursuit_function(wx: list[float], wy: list[float], wv: list[float], *, lookahead: float, kp: float,
                          max_steer: float, a_min: float, a_max: float) -> Any:
    """casadi.Function (x, y, θ, v, L) → (a, δ) of the reference controller for fixed numeric waypoints."""
    from argus_kernel.dynamics import pure_pursuit

    s = [ca.SX.sym(n) for n in ("x", "y", "theta", "v", "L")]
    a, d = pure_pursuit(s[0], s[1], s[2], s[3], wx, wy, wv, s[4], lookahead, kp, max_steer, a_min, a_max, CASADI)
    return ca.Function("pure_pursuit", s, [a, d], ["x", "y", "theta", "v", "L"], ["a", "delta"])
