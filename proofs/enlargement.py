"""Enlargement sufficiency (issue 3 item 5; SPEC §3 "Enlargement", SPEC §5 F-b): numerical evidence, not a proof.

SPEC §5 F-b assumes *exact* prediction. The monitor's prediction of another vehicle is not exact: it holds the
(a, δ) estimated at frame t constant over the horizon (SPEC §3), and the box enlargement 1 + (k − 1)·i/H is what
is meant to absorb the difference. This module asks how much it absorbs:

* Prediction: the vehicle starts at (0, 0, θ = 0, v0) with the estimated controls (a0, δ0) held; its state at
  frame i is `kbm_step` with the duration i·dt (exact for constant controls, `argus_kernel.dynamics`).
* Truth: the same `kbm_step` iterated per frame with controls a_k ∈ [a0 − Δa, a0 + Δa] ∩ [−8, 4] and
  δ_k ∈ [δ0 − Δδ, δ0 + Δδ], optionally |δ_{k+1} − δ_k| ≤ rate·dt (with δ_{−1} = δ0, the estimate).
  The whole rollout is one casadi expression built by the runtime's `kbm_step` on the `CASADI` backend: the
  dynamics are not re-implemented here.
* Coverage at frame i: the true box (L × W, unenlarged) lies inside the predicted box enlarged by
  f_i = `enlargement(k, H)[i]` iff
  |e_lon| + (L/2)|cos Δθ| + (W/2)|sin Δθ| ≤ f_i·L/2 and |e_lat| + (L/2)|sin Δθ| + (W/2)|cos Δθ| ≤ f_i·W/2,
  with (e_lon, e_lat) the true centre in the predicted box's frame and Δθ the heading difference (a rectangle
  lies in a rectangle iff its corners do; these are the corners' extents along the predicted box's axes).
  Containment is sufficient, not necessary, for the monitor to meet every ego box the true box meets: the
  criterion is conservative in that sense. The margin is the smaller of the two slacks; negative = not
  covered, by that many metres.
* Search: IPOPT (`casadi.nlpsol`) minimises the margin over the per-frame controls, separately for each
  checked frame. |·| and min are removed exactly by enumerating sign patterns: every signed objective is an
  upper bound of the margin and their minimum equals it (mirror-symmetric patterns are skipped when δ0 = 0).
  Several deterministic starts (`np.random.default_rng`) per pattern; a local optimiser, hence *evidence*.
* Validation: the worst control sequence is replayed with the numpy/float `kbm_step` (MATH backend) and the
  margin recomputed with the true |·| and min; it must agree with IPOPT's objective to 1e-6. Every "not
  covered" result is therefore an exact, replayable counterexample; every "covered" result is only a local
  search failing to find one.
* Coverage limits: the largest Δa (Δδ = 0) and Δδ (Δa = 0) at v0 = 10 m/s (and Δv, Δψ for the pedestrian) for
  which the schedule still covers every searched frame (`LIMIT_FRAMES`), by bracketed false position (Illinois)
  on the worst margin, cross-checked against the closed form where one exists (Δδ = 0: e_lon = Δa·t²/2, so
  Δa* = (k − 1)·L / (H·dt)², binding at i = H; Δψ = 0: Δv* = (k − 1)·L / (2·H·dt), at every frame).

`run_enlargement_claim` packages this as ONE `ClaimResult` "F-b.enlargement" with status EVIDENCED.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

import casadi as ca
import numpy as np
from argus_kernel.proofs.casadi_ops import CASADI
from argus_kernel.proofs.claims import ClaimResult, Status

from argus_kernel.config import KernelConfig
from argus_kernel.dynamics import MATH, Ops, kbm_step
from argus_kernel.prediction import enlargement

__all__ = [
    "A_MAX",
    "A_MIN",
    "CHECK_FRAMES",
    "CLAIM_ID",
    "DEFAULT_LIMITS",
    "DEFAULT_SCENARIOS",
    "LIMIT_FRAMES",
    "FrameResult",
    "LimitQuery",
    "LimitResult",
    "Scenario",
    "ScenarioResult",
    "analyse_scenario",
    "closed_form_da",
    "closed_form_dv",
    "coverage_limit",
    "margin_numpy",
    "run_enlargement_claim",
    "vehicle",
    "worst_at_frame",
]

CLAIM_ID = "F-b.enlargement"
#: Physical acceleration range of the true vehicle (issue 6 actuator limits: braking ≤ 8, accel ≤ 4 m/s²).
A_MIN, A_MAX = -8.0, 4.0
#: Frames at which coverage is searched (of H = 60).
CHECK_FRAMES: tuple[int, ...] = (10, 20, 30, 40, 50, 60)
#: Frames at which the coverage limits are searched (early frames too: a pedestrian turns within one frame).
LIMIT_FRAMES: tuple[int, ...] = (1, 2, 5, 10, 20, 30, 40, 50, 60)
SEED = 20240503
#: IPOPT/numpy agreement required of every reported worst case.
AGREE_TOL = 1e-6

Kind = Literal["vehicle", "pedestrian"]
_NP = 10  # parameters: v0, a0, δ0, L, W, f, s_e, s_s, w_lon, w_lat; then H one-hot frame weights
#: bound_relax_factor = 0: the returned point, and the objective IPOPT reports for it, honour the bounds exactly.
_IPOPT: dict[str, Any] = {"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes", "ipopt.max_iter": 300,
                          "ipopt.bound_relax_factor": 0.0, "ipopt.mu_strategy": "adaptive"}


@dataclass(frozen=True)
class Scenario:
    """One assumption set. Vehicle: controls (a, δ); pedestrian: (speed v, heading ψ) per frame.

    `du` is Δa [m/s²] (vehicle) or Δv [m/s] (pedestrian); `dw` is Δδ [rad] or Δψ [rad]. `rate` (vehicle only)
    bounds |δ_{k+1} − δ_k| ≤ rate·dt [rad/s], with δ_{−1} = δ0.
    """

    name: str
    kind: Kind
    v0: float
    length: float
    width: float
    k: float
    du: float
    dw: float
    a0: float = 0.0
    delta0: float = 0.0
    rate: float | None = None

    def describe(self) -> str:
        """The assumption set in one line, with units (the claim's bound and counterexamples)."""
        if self.kind == "pedestrian":
            return (f"pedestrian {self.length}×{self.width} m, k={self.k}, v0={self.v0} m/s constant-velocity "
                    f"prediction, Δv={self.du} m/s, Δψ={self.dw} rad")
        rate = f", |δ̇| ≤ {self.rate} rad/s" if self.rate is not None else ""
        return (f"vehicle {self.length}×{self.width} m, k={self.k}, v0={self.v0} m/s, (a0, δ0)=({self.a0}, "
                f"{self.delta0}), Δa={self.du} m/s², Δδ={self.dw} rad{rate}")

    def control_bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """((lo, hi) of the first control, (lo, hi) of the second control) per frame."""
        if self.kind == "pedestrian":
            return (max(0.0, self.v0 - self.du), self.v0 + self.du), (-self.dw, self.dw)
        lo_a = max(self.a0 - self.du, A_MIN)
        hi_a = min(self.a0 + self.du, A_MAX)
        return (min(lo_a, hi_a), hi_a), (self.delta0 - self.dw, self.delta0 + self.dw)

    def centre(self) -> tuple[float, float]:
        """The controls the monitor's prediction assumes (the zero-deviation truth)."""
        return (self.v0, 0.0) if self.kind == "pedestrian" else (self.a0, self.delta0)

    def params(self) -> tuple[float, float, float]:
        """(v0, a0, δ0) of the prediction (a pedestrian is predicted at constant speed and heading)."""
        return (self.v0, 0.0, 0.0) if self.kind == "pedestrian" else (self.v0, self.a0, self.delta0)


def vehicle(name: str, v0: float, da: float, dd: float, rate: float | None = None) -> Scenario:
    """The issue's vehicle: L = 4.9 m, W = 2.1 m, k = 2.0 (`KernelConfig.enlarge_vehicle`), (a0, δ0) = (0, 0)."""
    return Scenario(name, "vehicle", v0, 4.9, 2.1, 2.0, da, dd, rate=rate)


DEFAULT_SCENARIOS: tuple[Scenario, ...] = (
    *(vehicle(f"vehicle v0={v:g} Δa=1 Δδ=0.02", v, 1.0, 0.02) for v in (5.0, 10.0, 15.0)),
    *(vehicle(f"vehicle v0={v:g} Δa=3 Δδ=0.05", v, 3.0, 0.05) for v in (5.0, 10.0, 15.0)),
    vehicle("vehicle v0=10 Δa=3 Δδ=0.05 |δ̇|≤0.05", 10.0, 3.0, 0.05, rate=0.05),
    Scenario("pedestrian v0=1.4 Δv=0.2 Δψ=0.1", kind="pedestrian", v0=1.4, length=0.6, width=0.6, k=1.5,
             du=0.2, dw=0.1),
)


@dataclass(frozen=True)
class LimitQuery:
    """Bisect `field` ("du" or "dw") of `base` for the largest value still covering every checked frame."""

    name: str
    base: Scenario
    field: Literal["du", "dw"]
    hi: float
    closed_form: float | None = None


def closed_form_da(k: float, length: float, horizon: int, dt: float) -> float:
    """Δa* with Δδ = 0 and no stop/clip: (k − 1)(i/H)L/2 ≥ Δa (i dt)²/2 for all i ≤ H ⇔ Δa ≤ (k − 1)L/(H dt)²."""
    return (k - 1.0) * length / (horizon * dt) ** 2


def closed_form_dv(k: float, length: float, horizon: int, dt: float) -> float:
    """Δv* with Δψ = 0: (k − 1)(i/H)L/2 ≥ Δv·i·dt ⇔ Δv ≤ (k − 1)L/(2 H dt), the same at every frame."""
    return (k - 1.0) * length / (2.0 * horizon * dt)


def default_limits(horizon: int, dt: float) -> tuple[LimitQuery, ...]:
    """The four coverage-limit queries: Δa (Δδ = 0) and Δδ (Δa = 0) of the issue's vehicle at v0 = 10 m/s, Δv
    (Δψ = 0) and Δψ (Δv = 0) of a 0.6 × 0.6 m pedestrian at 1.4 m/s, with the closed form where one exists.
    `horizon` H in frames (≥ 1), `dt` in s (> 0)."""
    v10 = vehicle("vehicle v0=10", 10.0, 0.0, 0.0)
    ped = Scenario("pedestrian v0=1.4", kind="pedestrian", v0=1.4, length=0.6, width=0.6, k=1.5, du=0.0, dw=0.0)
    return (
        LimitQuery("Δa (Δδ=0), vehicle v0=10", v10, "du", 1.0, closed_form_da(2.0, 4.9, horizon, dt)),
        LimitQuery("Δδ (Δa=0), vehicle v0=10", v10, "dw", 0.02),
        LimitQuery("Δv (Δψ=0), pedestrian v0=1.4", ped, "du", 0.2, closed_form_dv(1.5, 0.6, horizon, dt)),
        LimitQuery("Δψ (Δv=0), pedestrian v0=1.4", ped, "dw", 0.1),
    )


_cfg = KernelConfig()
DEFAULT_LIMITS: tuple[LimitQuery, ...] = default_limits(_cfg.horizon, _cfg.dt)


# --------------------------------------------------------------------------------------------------------------
# The models: the runtime's kbm_step on any backend
# --------------------------------------------------------------------------------------------------------------

def _truth_step(kind: Kind, state: tuple[Any, Any, Any, Any], u: Any, w: Any, L: Any, dt: float,
                ops: Ops) -> tuple[Any, Any, Any, Any]:
    """One frame of the true motion: vehicle `kbm_step` with (a, δ) = (u, w); pedestrian: speed u, heading w."""
    x, y, theta, v = state
    if kind == "vehicle":
        return kbm_step(x, y, theta, v, u, w, L, dt, ops)
    return kbm_step(x, y, w, u, 0.0, 0.0, L, dt, ops)


def _predicted(v0: Any, a0: Any, d0: Any, L: Any, duration: float, ops: Ops) -> tuple[Any, Any, Any, Any]:
    """The monitor's constant-control prediction at time `duration` (exact closed form, SPEC §3)."""
    return kbm_step(0.0, 0.0, 0.0, v0, a0, d0, L, duration, ops)


def _offsets(truth: tuple[Any, Any, Any, Any], pred: tuple[Any, Any, Any, Any],
             ops: Ops) -> tuple[Any, Any, Any]:
    """(e_lon, e_lat, Δθ): the true centre in the predicted box's frame and the heading difference."""
    dx, dy = truth[0] - pred[0], truth[1] - pred[1]
    c, s = ops.cos(pred[2]), ops.sin(pred[2])
    return c * dx + s * dy, -s * dx + c * dy, truth[2] - pred[2]


def margin_numpy(sc: Scenario, frame: int, controls: np.ndarray, *, horizon: int, dt: float) -> tuple[float, ...]:
    """(margin, lon slack, lat slack) at `frame` of the true motion under `controls` (shape (2, ≥ frame)).

    Replays the float `kbm_step` (MATH backend) frame by frame and applies the coverage criterion with the true
    |·| and min: the independent check of IPOPT's objective.
    """
    v0, a0, d0 = sc.params()
    L, W = sc.length, sc.width
    f = float(enlargement(sc.k, horizon)[frame])
    state: tuple[Any, Any, Any, Any] = (0.0, 0.0, 0.0, v0)
    for j in range(frame):
        state = _truth_step(sc.kind, state, float(controls[0, j]), float(controls[1, j]), L, dt, MATH)
    e_lon, e_lat, dth = _offsets(state, _predicted(v0, a0, d0, L, frame * dt, MATH), MATH)
    c, s = abs(math.cos(dth)), abs(math.sin(dth))
    lon = f * L / 2 - abs(e_lon) - L / 2 * c - W / 2 * s
    lat = f * W / 2 - abs(e_lat) - L / 2 * s - W / 2 * c
    return min(lon, lat), lon, lat


_SOLVERS: dict[tuple[Kind, int, float], Any] = {}


def _solver(kind: Kind, horizon: int, dt: float) -> Any:
    """IPOPT over the 2H per-frame controls; frame, sign pattern and scenario are parameters (built once)."""
    key = (kind, horizon, dt)
    if key in _SOLVERS:
        return _SOLVERS[key]
    u, w = ca.SX.sym("u", horizon), ca.SX.sym("w", horizon)
    p = ca.SX.sym("p", _NP + horizon)
    v0, a0, d0, L, W, f, se, ss, w_lon, w_lat = (p[j] for j in range(_NP))
    state: tuple[Any, Any, Any, Any] = (0.0, 0.0, 0.0, v0)
    obj: Any = 0
    for j in range(horizon):
        state = _truth_step(kind, state, u[j], w[j], L, dt, CASADI)
        e_lon, e_lat, dth = _offsets(state, _predicted(v0, a0, d0, L, (j + 1) * dt, CASADI), CASADI)
        c, s = ca.fabs(ca.cos(dth)), ss * ca.sin(dth)
        lon = f * L / 2 - se * e_lon - L / 2 * c - W / 2 * s
        lat = f * W / 2 - se * e_lat - L / 2 * s - W / 2 * c
        obj = obj + p[_NP + j] * (w_lon * lon + w_lat * lat)
    nlp = {"x": ca.vertcat(u, w), "p": p, "f": obj, "g": ca.vertcat(w[0] - d0, w[1:] - w[:-1])}
    solver = ca.nlpsol(f"enlargement_{kind}", "ipopt", nlp, dict(_IPOPT))
    _SOLVERS[key] = solver
    return solver


# --------------------------------------------------------------------------------------------------------------
# Worst case at one frame, per scenario, coverage limits
# --------------------------------------------------------------------------------------------------------------

@dataclass
class FrameResult:
    """The worst case found at one frame: numpy margin, IPOPT objective, the slack that binds, the controls."""

    frame: int
    time: float
    margin: float
    objective: float
    component: str
    controls: np.ndarray
    solves: int
    failures: int

    @property
    def discrepancy(self) -> float:
        """|numpy margin − IPOPT objective| (m), to be within `AGREE_TOL`."""
        return abs(self.margin - self.objective)


def _patterns(sc: Scenario) -> list[tuple[float, float, float, float]]:
    """(s_e, s_s, w_lon, w_lat): the sign patterns replacing |e| and |sin Δθ| (mirror images dropped if δ0 = 0)."""
    symmetric = sc.kind == "pedestrian" or sc.delta0 == 0.0
    if symmetric:  # y → −y maps (e_lat, Δθ) → (−e_lat, −Δθ) and leaves e_lon alone
        return [(1, 1, 1, 0), (-1, 1, 1, 0), (1, 1, 0, 1), (1, -1, 0, 1)]
    return [(se, ss, wl, 1 - wl) for wl in (1, 0) for se in (1, -1) for ss in (1, -1)]


def _start(sc: Scenario, frame: int, rng: np.random.Generator, dt: float) -> np.ndarray:
    (lo_u, hi_u), (lo_w, hi_w) = sc.control_bounds()
    u = rng.uniform(lo_u, hi_u, frame)
    if sc.rate is None:
        w = rng.uniform(lo_w, hi_w, frame)
    else:  # a random walk that respects the rate bound
        step = sc.rate * dt
        w = np.empty(frame)
        prev = sc.delta0
        for j in range(frame):
            prev = float(np.clip(prev + rng.uniform(-step, step), lo_w, hi_w))
            w[j] = prev
    return np.vstack([u, w])


def worst_at_frame(sc: Scenario, frame: int, *, starts: int, rng: np.random.Generator, horizon: int, dt: float,
                   warm: Sequence[np.ndarray] = ()) -> FrameResult:
    """Minimise the coverage margin at `frame` over the controls of frames 0 … frame−1 (all sign patterns ×
    (`starts` random starts + the `warm` sequences)); the result is re-evaluated in numpy."""
    solver = _solver(sc.kind, horizon, dt)
    (lo_u, hi_u), (lo_w, hi_w) = sc.control_bounds()
    cu, cw = sc.centre()
    lbx = np.concatenate([np.full(horizon, cu), np.full(horizon, cw)])
    ubx = lbx.copy()
    lbx[:frame], ubx[:frame] = lo_u, hi_u
    lbx[horizon:horizon + frame], ubx[horizon:horizon + frame] = lo_w, hi_w
    lbg, ubg = np.full(horizon, -np.inf), np.full(horizon, np.inf)
    if sc.rate is not None and sc.kind == "vehicle":
        lbg[:frame], ubg[:frame] = -sc.rate * dt, sc.rate * dt
    onehot = np.zeros(horizon)
    onehot[frame - 1] = 1.0
    v0, a0, d0 = sc.params()
    f = float(enlargement(sc.k, horizon)[frame])
    x0s = [_start(sc, frame, rng, dt) for _ in range(starts)]
    for wseq in warm:
        x0s.append(np.vstack([np.clip(wseq[0, :frame], lo_u, hi_u), np.clip(wseq[1, :frame], lo_w, hi_w)]))
    best: tuple[float, np.ndarray] | None = None
    solves = failures = 0
    for pattern in _patterns(sc):
        p = np.concatenate([[v0, a0, d0, sc.length, sc.width, f, *pattern], onehot])
        for x0 in x0s:
            full = lbx.copy()
            full[:frame], full[horizon:horizon + frame] = x0[0], x0[1]
            res = solver(x0=full, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
            solves += 1
            if not solver.stats()["success"]:
                failures += 1
            obj = float(res["f"])
            if best is None or obj < best[0]:
                x = np.clip(np.asarray(res["x"]).ravel(), lbx, ubx)
                best = (obj, np.vstack([x[:frame], x[horizon:horizon + frame]]))
    assert best is not None
    obj, controls = best
    margin, lon, lat = margin_numpy(sc, frame, controls, horizon=horizon, dt=dt)
    component = "longitudinal" if lon <= lat else "lateral"
    return FrameResult(frame, frame * dt, margin, obj, component, controls, solves, failures)


@dataclass
class ScenarioResult:
    """All frames searched for one scenario, and where coverage ends."""

    scenario: Scenario
    frames: list[FrameResult]
    last_covered: int | None  # the largest covered frame below the first not-covered one (0 = none)
    first_uncovered: int | None
    dt: float
    seconds: float = 0.0

    @property
    def worst(self) -> FrameResult:
        """The searched frame with the smallest margin."""
        return min(self.frames, key=lambda r: r.margin)

    @property
    def checked(self) -> list[FrameResult]:
        """Every searched frame's result, in frame order."""
        return sorted(self.frames, key=lambda r: r.frame)


def analyse_scenario(sc: Scenario, *, frames: Sequence[int] = CHECK_FRAMES, starts: int = 2, seed: int = SEED,
                     horizon: int = 60, dt: float = 0.05, crossing: bool = True) -> ScenarioResult:
    """Worst margin at each checked frame; then bisect the frame index between the last covered and the first
    not-covered checked frame (1 random start + the neighbour's worst sequence as a warm start)."""
    t0 = time.perf_counter()
    results: dict[int, FrameResult] = {}
    for i in sorted(frames):
        rng = np.random.default_rng([seed, int(sc.v0 * 1000), int(sc.du * 1000), int(sc.dw * 1e5), i])
        results[i] = worst_at_frame(sc, i, starts=starts, rng=rng, horizon=horizon, dt=dt)
    first_bad = next((i for i in sorted(results) if results[i].margin < 0.0), None)
    last_good: int | None = None
    if first_bad is not None:
        last_good = max((i for i in results if i < first_bad), default=0)
        if crossing:
            lo, hi = last_good, first_bad
            while hi - lo > 1:
                mid = (lo + hi) // 2
                rng = np.random.default_rng([seed, int(sc.v0 * 1000), int(sc.du * 1000), int(sc.dw * 1e5), mid])
                r = worst_at_frame(sc, mid, starts=0, rng=rng, horizon=horizon, dt=dt,
                                   warm=[results[hi].controls])
                results[mid] = r
                if r.margin < 0.0:
                    hi = mid
                else:
                    lo = mid
            last_good, first_bad = lo, hi
    return ScenarioResult(sc, list(results.values()), last_good, first_bad, dt, time.perf_counter() - t0)


@dataclass
class LimitResult:
    """The bracket [covered, not_covered] of the bisected bound, with the evidence at both ends."""

    query: LimitQuery
    covered: float
    not_covered: float
    binding_frame: int | None
    worst_not_covered: FrameResult | None
    frames: tuple[int, ...]
    evaluations: int
    solves: int
    failures: int
    max_discrepancy: float
    seconds: float = 0.0


class _LimitSearch:
    """Worst margins of `q.base` with `q.field` set to a value, warm-started from earlier values."""

    def __init__(self, q: LimitQuery, seed: int, horizon: int, dt: float) -> None:
        self.q, self.seed, self.horizon, self.dt = q, seed, horizon, dt
        self.warm: dict[int, tuple[float, np.ndarray]] = {}  # frame → (value, worst controls there)
        self.evaluations = self.solves = self.failures = 0
        self.max_discrepancy = 0.0

    def at(self, value: float, frame: int, starts: int) -> FrameResult:
        sc = replace(self.q.base, du=value) if self.q.field == "du" else replace(self.q.base, dw=value)
        rng = np.random.default_rng([self.seed, round(value * 1e9), frame])
        warm = []
        if frame in self.warm:  # the earlier worst deviation, rescaled to the new bound
            v_old, ctrl = self.warm[frame]
            c = np.array(sc.centre())[:, None]
            warm.append(c + (ctrl - c) * (value / v_old if v_old > 0 else 1.0))
        r = worst_at_frame(sc, frame, starts=starts if warm else max(starts, 1), rng=rng, horizon=self.horizon,
                           dt=self.dt, warm=warm)
        self.evaluations += 1
        self.solves += r.solves
        self.failures += r.failures
        self.max_discrepancy = max(self.max_discrepancy, r.discrepancy)
        self.warm[frame] = (value, r.controls)
        return r

    def zero_margin(self, frame: int) -> float:
        """The exact margin at bound 0 (the only feasible truth is the prediction): (f_i − 1)·min(L, W)/2."""
        b = self.q.base
        return (float(enlargement(b.k, self.horizon)[frame]) - 1.0) * min(b.length, b.width) / 2.0


def coverage_limit(q: LimitQuery, *, frames: Sequence[int] = LIMIT_FRAMES, seed: int = SEED, horizon: int = 60,
                   dt: float = 0.05, rtol: float = 1e-4, max_evals: int = 12, max_rounds: int = 3) -> LimitResult:
    """Largest value of `q.field` for which every frame of `frames` is covered.

    The worst margin m_i(Δ) of each frame is non-increasing in Δ (the control sets are nested) and smooth, and
    m_i(0) = (f_i − 1)·min(L, W)/2 ≥ 0 is exact. All frames are searched at the upper end; the frame whose root
    (estimated linearly) is smallest is bisected by bracketed false position (Illinois, warm-started) to `rtol`;
    then all frames are searched at the bracket's lower end (at least rtol·b below its upper end b). If one is
    not covered there, the next round starts from that lower end as the new upper end; otherwise the bracket
    is the answer.
    """
    t0 = time.perf_counter()
    s = _LimitSearch(q, seed, horizon, dt)
    covered, m_cov = 0.0, {i: s.zero_margin(i) for i in frames}
    hi = q.hi
    m_hi = {i: s.at(hi, i, starts=1).margin for i in frames}
    for _ in range(4):  # make sure the upper end is not covered
        if min(m_hi.values()) < 0.0:
            break
        covered, m_cov, hi = hi, m_hi, 2.0 * hi
        m_hi = {i: s.at(hi, i, starts=1).margin for i in frames}
    if min(m_hi.values()) >= 0.0:
        return LimitResult(q, hi, math.inf, None, None, tuple(frames), s.evaluations, s.solves, s.failures,
                           s.max_discrepancy, time.perf_counter() - t0)

    def estimate(i: int) -> float:  # linear root estimate of m_i between `covered` and `hi`
        return covered + (hi - covered) * m_cov[i] / (m_cov[i] - m_hi[i]) if m_hi[i] < 0.0 else math.inf

    worst: FrameResult | None = None
    for _ in range(max_rounds):
        frame = min(frames, key=estimate)
        a, fa, b, fb = covered, m_cov[frame], hi, m_hi[frame]
        side = n = 0
        while b - a > rtol * b and n < max_evals:
            x = b - fb * (b - a) / (fb - fa)
            x = min(max(x, a + 1e-3 * (b - a)), b - 1e-3 * (b - a))
            r = s.at(x, frame, starts=0)
            n += 1
            if r.margin < 0.0:
                b, fb, worst = x, r.margin, r
                fa = fa / 2.0 if side == -1 else fa
                side = -1
            else:
                a, fa = x, r.margin
                fb = fb / 2.0 if side == 1 else fb
                side = 1
        if worst is None or worst.frame != frame:  # the upper end's evidence at this frame
            worst = s.at(b, frame, starts=0)
        # Check a point a clear rtol·b below the bracket's upper end: next to the root the margin is at the
        # level of IPOPT's tolerance and its sign is noise.
        a = min(a, b * (1.0 - rtol))
        at_a = {i: s.at(a, i, starts=1) for i in frames}
        bad = [r for r in at_a.values() if r.margin < 0.0]
        if not bad:
            return LimitResult(q, a, b, frame, worst, tuple(frames), s.evaluations, s.solves, s.failures,
                               s.max_discrepancy, time.perf_counter() - t0)
        hi, m_hi = a, {i: r.margin for i, r in at_a.items()}
        worst = min(bad, key=lambda r: r.margin)
    assert worst is not None
    return LimitResult(q, covered, hi, worst.frame, worst, tuple(frames), s.evaluations, s.solves, s.failures,
                       s.max_discrepancy, time.perf_counter() - t0)


# --------------------------------------------------------------------------------------------------------------
# Reporting
# --------------------------------------------------------------------------------------------------------------

def summarise_controls(sc: Scenario, controls: np.ndarray) -> str:
    """Run-length summary of a control sequence: which bound each channel sits on, frame by frame."""
    names = ("v", "ψ") if sc.kind == "pedestrian" else ("a", "δ")
    parts = []
    for (lo, hi), name, seq in zip(sc.control_bounds(), names, controls, strict=True):
        tol = 1e-6 * max(1.0, abs(lo), abs(hi))
        labels = ["lo" if abs(x - lo) <= tol else "hi" if abs(x - hi) <= tol else "mid" for x in seq]
        runs: list[str] = []
        start = 0
        for j in range(1, len(seq) + 1):
            if j == len(seq) or labels[j] != labels[start]:
                val = {"lo": f"{lo:+.4g}", "hi": f"{hi:+.4g}"}.get(labels[start],
                                                                  f"interior {np.mean(seq[start:j]):+.4g}")
                runs.append(f"{val} on frames {start}–{j - 1}")
                start = j
        if len(runs) > 5:
            runs = [*runs[:4], f"… ({len(runs) - 4} more runs)"]
        parts.append(f"{name}: " + ", ".join(runs))
    return "; ".join(parts)


def _scenario_line(res: ScenarioResult) -> str:
    sc, w = res.scenario, res.worst
    margins = ", ".join(f"{r.frame}: {r.margin:+.3f}" for r in res.checked)
    if res.first_uncovered is None:
        cover = f"covered at every checked frame (worst margin {w.margin:+.3f} m at frame {w.frame})"
    else:
        beyond = [r.frame for r in res.checked if r.frame > res.first_uncovered and r.margin >= 0.0]
        tail = ("and at every searched frame beyond" if not beyond else
                f"(but covered again at frames {beyond})")
        upto = (f"covered up to frame {res.last_covered} ({res.last_covered * res.dt:.2f} s), "
                if res.last_covered else "covered at no frame after t, ")
        cover = (f"{upto}not covered at frame {res.first_uncovered} ({res.first_uncovered * res.dt:.2f} s) "
                 f"{tail}; worst shortfall {-w.margin:.3f} m at frame {w.frame} ({w.time:.2f} s, {w.component})")
    return f"{sc.name}: {cover}. Margins [m] by frame: {margins}."


def _limit_line(lim: LimitResult) -> str:
    q = lim.query
    unit = {"du": "m/s²" if q.base.kind == "vehicle" else "m/s", "dw": "rad"}[q.field]
    s = (f"coverage limit {q.name}: every searched frame {list(lim.frames)} covered at {lim.covered:.5g} {unit}, "
         f"not covered at {lim.not_covered:.5g} {unit}")
    if lim.worst_not_covered is not None:
        w = lim.worst_not_covered
        s += f" (margin {w.margin:+.2e} m at frame {w.frame}, {w.component})"
    s += f" [{lim.evaluations} frame searches, {lim.solves} IPOPT solves]"
    if q.closed_form is not None:
        s += f"; closed form {q.closed_form:.5g} {unit}"
    return s + "."


def _run_task(task: tuple[str, Any, dict[str, Any]]) -> tuple[str, Any]:
    kind, obj, kw = task
    if kind == "scenario":
        return kind, analyse_scenario(obj, **kw)
    return kind, coverage_limit(obj, **kw)


def run_enlargement_claim(*, keep_smt2: bool = False, progress: Callable[[str], None] | None = None,
                          scenarios: Sequence[Scenario] = DEFAULT_SCENARIOS,
                          limits: Sequence[LimitQuery] | None = None, frames: Sequence[int] = CHECK_FRAMES,
                          limit_frames: Sequence[int] = LIMIT_FRAMES,
                          starts: int = 2, seed: int = SEED, jobs: int | None = None) -> list[ClaimResult]:
    """Issue 3 item 5 "Enlargement sufficiency": ONE `ClaimResult` "F-b.enlargement" (status EVIDENCED).

    `keep_smt2` is accepted for the registry's interface; there are no SMT queries here. `limits=None` runs
    `DEFAULT_LIMITS` (pass `()` to skip the bisection). `jobs` worker processes (default: min(2, CPUs)).
    """
    del keep_smt2
    t0 = time.perf_counter()
    cfg = KernelConfig()
    H, dt = cfg.horizon, cfg.dt
    lims = default_limits(H, dt) if limits is None else tuple(limits)
    common = {"seed": seed, "horizon": H, "dt": dt}
    tasks: list[tuple[str, Any, dict[str, Any]]] = [
        ("limit", q, {**common, "frames": tuple(limit_frames)}) for q in lims]
    tasks += [("scenario", sc, {**common, "frames": tuple(frames), "starts": starts}) for sc in scenarios]
    workers = max(1, min(jobs if jobs is not None else min(2, os.cpu_count() or 1), len(tasks)))
    out: list[tuple[str, Any]] = []
    if progress:
        progress(f"enlargement: {len(scenarios)} scenarios and {len(lims)} coverage limits on {workers} "
                 f"process(es)")

    def note(item: tuple[str, Any]) -> None:
        out.append(item)
        if progress:
            name = item[1].scenario.name if item[0] == "scenario" else f"limit {item[1].query.name}"
            progress(f"enlargement: {name} done ({len(out)}/{len(tasks)})")

    if workers > 1:
        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            for item in pool.imap(_run_task, tasks):
                note(item)
    else:
        for task in tasks:
            note(_run_task(task))
    scen = [r for k, r in out if k == "scenario"]
    limres = [r for k, r in out if k == "limit"]

    frame_results = [fr for r in scen for fr in r.frames]
    solves = sum(fr.solves for fr in frame_results) + sum(lr.solves for lr in limres)
    failures = sum(fr.failures for fr in frame_results) + sum(lr.failures for lr in limres)
    max_disc = max([fr.discrepancy for fr in frame_results] + [lr.max_discrepancy for lr in limres] + [0.0])
    details = [_scenario_line(r) for r in scen] + [_limit_line(lr) for lr in limres]
    details.append(f"validation: every reported worst case replayed with the float kbm_step (MATH backend); "
                   f"max |IPOPT objective − numpy margin| = {max_disc:.2e} m (tolerance {AGREE_TOL:g}); "
                   f"{solves} IPOPT solves, {failures} not reporting success (their points still count, "
                   f"re-evaluated).")
    counterexamples: list[dict[str, Any]] = []
    for r in scen:
        w = r.worst
        if w.margin >= 0.0:
            continue
        counterexamples.append({
            "scenario": r.scenario.describe(),
            "frame": w.frame,
            "time_s": round(w.time, 4),
            "margin_m": w.margin,
            "ipopt_objective_m": w.objective,
            "binding": w.component,
            "first_uncovered_frame": r.first_uncovered,
            "controls_summary": summarise_controls(r.scenario, w.controls),
            "controls": {("v" if r.scenario.kind == "pedestrian" else "a"): np.round(w.controls[0], 6).tolist(),
                         ("psi" if r.scenario.kind == "pedestrian" else "delta"):
                             np.round(w.controls[1], 6).tolist()},
        })
    status: Status = "EVIDENCED" if max_disc <= AGREE_TOL else "UNKNOWN"
    if status != "EVIDENCED":
        details.append("IPOPT and the numpy replay disagree beyond the tolerance: the search is not trusted.")
    bound = ("; ".join(sc.describe() for sc in scenarios) +
             f". Frames {list(frames)} of H = {H}, dt = {dt} s (crossing frames bisected); coverage limits: " +
             ", ".join(q.name for q in lims) + ".")
    assumptions = [
        f"Prediction (SPEC §3): start (0, 0, θ=0, v0), estimated controls (a0, δ0) held over H = {H} frames of "
        f"dt = {dt} s, exact constant-control kbm_step; pedestrians: constant speed along the heading.",
        f"Truth: the same kbm_step per frame with a_k ∈ [a0 − Δa, a0 + Δa] ∩ [{A_MIN:g}, {A_MAX:g}] m/s², "
        "δ_k ∈ [δ0 − Δδ, δ0 + Δδ]; with a rate bound |δ_{k+1} − δ_k| ≤ rate·dt and δ_{−1} = δ0. Pedestrian truth: "
        "speed v_k ∈ [v0 − Δv, v0 + Δv] ∩ [0, ∞), heading ψ_k ∈ [−Δψ, Δψ], straight steps (kbm_step, δ = 0).",
        "Same length L and width W for prediction and truth; vehicle L = 4.9 m, W = 2.1 m, k = 2.0 (the KBM "
        "wheelbase is L, as in the runtime); pedestrian 0.6 × 0.6 m, k = 1.5 (assumed size).",
        "Coverage criterion at frame i (f_i = 1 + (k − 1)·i/H, `enlargement`): |e_lon| + (L/2)|cos Δθ| + "
        "(W/2)|sin Δθ| ≤ f_i·L/2 and |e_lat| + (L/2)|sin Δθ| + (W/2)|cos Δθ| ≤ f_i·W/2, i.e. the true box lies "
        "inside the enlarged predicted box (exact for containment; containment is sufficient, not necessary, "
        "for flagging every ego intersection, so conservative); margin = the smaller slack, negative = not "
        "covered by that many metres.",
        f"Search: IPOPT via casadi.nlpsol, a local optimiser; per frame all sign patterns of |·| (mirror images "
        f"dropped when δ0 = 0) × {starts} deterministic random starts (numpy default_rng, seed {seed}); the "
        "bisected crossing frames start from the next not-covered frame's worst sequence; the coverage limits "
        "use 1 random start + the previous worst sequence (rescaled) per frame, warm starts only while "
        "bisecting one frame.",
        "Evidence, not proof: a 'not covered' result is an exact counterexample (replayed in numpy); 'covered' "
        "means only that the multistart local search found no violation. Scenarios are searched at frames "
        f"{list(frames)} plus the bisected crossing; coverage limits at frames {list(limit_frames)}, not at "
        "every frame.",
    ]
    statement = ("Enlargement sufficiency (issue 3 item 5; SPEC §3, §5 F-b): the worst deviation of a vehicle's "
                 "true motion from the monitor's constant-control prediction, when its controls change within "
                 "stated bounds, compared with the box enlargement 1 + (k − 1)·i/H. Evidence from numerical "
                 "optimisation (IPOPT multistart), not a proof.")
    return [ClaimResult(
        id=CLAIM_ID, statement=statement, status=status, expected="EVIDENCED",
        seconds=time.perf_counter() - t0, bound=bound, assumptions=assumptions,
        method=("casadi.nlpsol/IPOPT on the runtime's kbm_step (CASADI backend) rolled out as one expression; "
                "worst margin per frame over the per-frame controls; numpy (MATH backend) replay of each worst "
                "case; Illinois false position for the coverage limits."),
        counterexamples=counterexamples, details=details,
    )]
