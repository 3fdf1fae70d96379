"""`ArgusKernel.step`: monitor → gate → dispatch (SPEC §1, §2, §6; paper §Approach Overview).

Per frame: validate the input; evaluate the ADS trajectory with the hazard monitor (always the ADS's,
also during a takeover, paper §Takeover Gate); step the takeover gate with the flags; dispatch the ADS
trajectory or the mitigator's (which uses the monitor's predicted colliders). The audit record holds what
is needed to audit and replay the frame.

Fail-safe (SPEC §6): in the default mode `step` never raises. A frame with input errors is recorded with
the reasons in `record["input_errors"]`, the gate is fed hazard flags, and the mitigator's most
conservative action is dispatched: a straight stop trajectory along the ego's heading with speed command
`dispatch.STOP_COMMAND` = 0 (no rerouting on data known to be wrong). With `strict=True` the kernel raises
`InputError` naming the fields instead.
Composed safety (docs/specification.md §2 step 3a, G0; with `KernelConfig.composed_safety`): before the
gate step, the kernel finds the leaders along the ADS's path and sets the `imminent` flag when the ADS's
speed command (`dispatch.ads_command`) exceeds the braking envelope of one of them
(`dispatch.switching_condition`), or when an assumption monitor (`argus_kernel.assumptions`) fires. The
gate then hands the frame to the mitigator at once (G9) and hands control back only on a frame whose ADS
command is inside every envelope. Which trajectory goes out is decided by `ArgusKernel._dispatch`, which
`proofs/g0_proofs.py` translates together with the gate step to prove G0.
Timings are measured for the record only; no decision reads the clock.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import operator
import threading
import time
from collections.abc import Callable
from types import TracebackType
from typing import Any

import numpy as np

from argus_kernel.assumptions import Observation, check
from argus_kernel.audit import AuditLog
from argus_kernel.columns import INPUT_COLUMNS
from argus_kernel.config import KernelConfig
from argus_kernel.control import Control, HazardFlags
from argus_kernel.decision import Decision
from argus_kernel.dispatch import (
    FROM_ADS,
    FROM_PLAN,
    FROM_STOP,
    SOURCE_NAMES,
    STOP_COMMAND,
    ads_command,
    switching_condition,
)
from argus_kernel.envelope import envelope_speed, phi_safe
from argus_kernel.gate import TakeoverGate
from argus_kernel.leaders import corridor_gap_bound, find_leaders
from argus_kernel.mitigator import HazardMitigator
from argus_kernel.monitor import HazardMonitor, recovery_flags
from argus_kernel.ranges import LIMITS, count_errors, range_errors
from argus_kernel.scene import (
    POSE_FLOATS,
    SPEED_LIMIT_RULE,
    Actor,
    ActorKind,
    EgoState,
    Frame,
    InputError,
    NavPoint,
    Scene,
    SignalKind,
    SignalState,
    Trajectory,
)
from argus_kernel.values import satisfies

__all__ = ["ArgusKernel", "frame_input_errors"]

_ABSURD = LIMITS.coordinate  # |coordinate| beyond 1000 km is an input error (argus_kernel/ranges.py)


_KIND_STR = {id(kind): str(kind) for kind in ActorKind}  # the members live as long as the module


def _kind_str(kind: object) -> str:
    """``str(kind)`` without the enum's Python-level ``__str__`` and ``__hash__`` (look-up by identity)."""
    text = _KIND_STR.get(id(kind))
    return text if text is not None else str(kind)


def actor_table(frame: Frame) -> np.ndarray | None:
    """The actors' (x, y, heading, speed, length, width) as one float64 (A, 6) array, built once per frame
    for the input screen and the digest; None when some actor's fields cannot be read as floats (the full
    check then reports why)."""
    try:
        return np.array([(a.x, a.y, a.heading, a.speed, a.length, a.width) for a in frame.scene.actors],
                        dtype=np.float64).reshape(-1, INPUT_COLUMNS)
    except Exception:  # fail-safe: hostile or malformed actors; `problems()` names them
        return None


# the actor table's columns are `Actor._FLOATS` in order (tests/test_kernel_fuzz.py checks it); the screen
# applies their declared rules by column
_EGO_FIELDS = operator.attrgetter(*(name for name, _ in EgoState._FLOATS))
_POSE_FIELDS = operator.attrgetter(*(name for name, _ in POSE_FLOATS))
_SCALAR_RULES = (*(rule for _, rule in EgoState._FLOATS + POSE_FLOATS), SPEED_LIMIT_RULE)
_NONNEGATIVE = [j for j, (_, rule) in enumerate(Actor._FLOATS) if rule == ">=0"]
_POSITIVE = [j for j, (_, rule) in enumerate(Actor._FLOATS) if rule == ">0"]


def _columns(index: list[int]) -> slice | list[int]:
    """A run of consecutive columns as a slice (a view, no copy), else the list itself."""
    if index and index == list(range(index[0], index[-1] + 1)):
        return slice(index[0], index[-1] + 1)
    return index


_NONNEGATIVE_COLUMNS = _columns(_NONNEGATIVE)
_POSITIVE_COLUMNS = _columns(_POSITIVE)


def _fast_valid(frame: Frame, table: np.ndarray | None = None) -> bool:
    """A vectorised screen: True only if `frame.problems()` would find nothing (tested against it in
    tests/test_kernel_fuzz.py); False means "run the full check". ``table``: `actor_table` (built here
    if not given)."""
    ego, ads, scene, nav = frame.ego, frame.ads, frame.scene, frame.nav_point
    if not (isinstance(ego, EgoState) and isinstance(ads, Trajectory) and isinstance(scene, Scene)
            and isinstance(nav, NavPoint) and isinstance(frame.t, int) and not isinstance(frame.t, bool)
            and 0 <= frame.t < 2**63):
        return False
    if frame._issues or ego._issues or ads._issues or scene._issues or nav._issues:
        return False
    values = _EGO_FIELDS(ego) + _POSE_FIELDS(nav) + (scene.speed_limit,)
    if not all(map(satisfies, values, _SCALAR_RULES)):  # the counts match: the getters follow the rules
        return False
    acts = scene.actors
    if acts:
        if any(a._issues or not isinstance(a.kind, ActorKind) for a in acts):
            return False
        arr = actor_table(frame) if table is None else table
        if arr is None or arr.shape[0] != len(acts):
            return False
        if not (np.isfinite(arr).all() and (arr[:, _NONNEGATIVE_COLUMNS] >= 0).all()
                and (arr[:, _POSITIVE_COLUMNS] > 0).all()):
            return False
        if len({a.id for a in acts}) != len(acts):
            return False
    sigs = scene.stop_signals
    if sigs and (any(g._issues or not isinstance(g.kind, SignalKind) or not isinstance(g.state, SignalState)
                     or not (math.isfinite(g.x) and math.isfinite(g.y) and math.isfinite(g.heading))
                     for g in sigs) or len({g.id for g in sigs}) != len(sigs)):
        return False
    for b in scene.road_boundaries:
        if b.ndim != 2 or b.shape[0] < 2 or b.shape[1] != 2 or not np.isfinite(b).all():
            return False
    wps, speeds = ads.waypoints, ads.speeds()
    return bool(wps.shape[0] > 0 and np.isfinite(wps).all() and speeds.shape == (wps.shape[0],)
                and np.isfinite(speeds).all() and (speeds >= 0).all())


def frame_digest(frame: Frame, table: np.ndarray | None = None) -> str:
    """SHA-256 of the frame's exact content (floats bit for bit), for `record["input_digest"]`. ``table``:
    `actor_table` of this frame (built here if not given)."""
    h = hashlib.sha256()
    e, n = frame.ego, frame.nav_point
    h.update(repr((frame.t, e.x, e.y, e.heading, e.speed, e.length, e.width, n.x, n.y, n.heading,
                   frame.scene.speed_limit)).encode())
    h.update(repr([(a.id, _kind_str(a.kind)) for a in frame.scene.actors]).encode())
    if table is None:
        table = actor_table(frame)
    if table is None:
        raise ValueError("actor fields that are not floats")  # the caller hashes the frame's repr instead
    h.update(table.tobytes())
    h.update(repr([(g.id, str(g.kind), g.x, g.y, g.heading, str(g.state)) for g in frame.scene.stop_signals])
             .encode())
    for b in frame.scene.road_boundaries:
        h.update(np.ascontiguousarray(b, dtype=np.float64).tobytes() + b"|")
    h.update(np.ascontiguousarray(frame.ads.waypoints, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(frame.ads.speeds(), dtype=np.float64).tobytes())
    return h.hexdigest()


def frame_input_errors(frame: object, max_speed: float = math.inf, table: np.ndarray | None = None) -> list[str]:
    """Every reason this frame is not usable (SPEC §6), each naming the field. ``table``: `actor_table`.
    Sequencing (SPEC §6 revision 2) is the kernel's (`ArgusKernel.step`), not a property of one frame."""
    if not isinstance(frame, Frame):
        return [f"frame: must be a Frame, got {type(frame).__name__}"]
    errors = [] if _fast_valid(frame, table) else list(frame.problems("frame"))
    scene = frame.scene
    bounds = scene.road_boundaries if isinstance(scene, Scene) else ()
    errors += range_errors(frame.ego, frame.ads.waypoints, frame.ads.speeds(), table,
                           len(scene.actors), len(scene.stop_signals), tuple(bounds), frame.nav_point,
                           scene.speed_limit, max_speed)
    return errors


def _observed_bounds(assumptions: list[dict[str, Any]]) -> tuple[float, float] | None:
    """(leader braking, ego acceleration) observed by the violated assumptions of this frame, for the
    mitigator's envelope (docs/kernel.md "composed safety": the observed worst case where it can), or None."""
    braking = [float(a["value"]) for a in assumptions if a["id"] == "leader_braking"]
    accel = [float(a["value"]) for a in assumptions if a["id"] == "ego_tracking"]
    if not braking and not accel:
        return None
    return max(braking, default=0.0), max(accel, default=0.0)


def _finite_prediction(result: Any) -> bool:
    """Whether the monitor's predicted ego and actor boxes are finite (SPEC §6 fail closed)."""
    e, a = result.ego, result.actors
    return bool(np.isfinite(e.x).all() and np.isfinite(e.y).all() and np.isfinite(a.x).all()
                and np.isfinite(a.y).all())


def _owned(traj: Trajectory) -> Trajectory:
    """A copy of ``traj`` whose arrays belong to the decision (read-only; SPEC §6: the caller changing its
    arrays after `step` must not change the decision)."""
    wp = np.array(traj.waypoints, dtype=np.float64, copy=True)
    wp.flags.writeable = False
    speed: float | np.ndarray = traj.speed
    if isinstance(speed, np.ndarray):
        speed = np.array(speed, dtype=np.float64, copy=True)
        speed.flags.writeable = False
    out = object.__new__(Trajectory)
    object.__setattr__(out, "waypoints", wp)
    object.__setattr__(out, "speed", speed)
    object.__setattr__(out, "_issues", traj._issues)
    return out


def _serialisable(frame: Frame) -> bool:
    """Whether ``frame.to_json()`` succeeds (asked only of frames with input errors)."""
    try:
        frame.to_json()
    except Exception:  # hostile content: the log keeps a `stand_in`
        return False
    return True


def _speed_list(traj: Trajectory) -> list[float] | float:
    """A trajectory's speeds for `dispatch.ads_command`: its scalar speed as it is, else the list."""
    return traj.speed if isinstance(traj.speed, float) else traj.speeds().tolist()


def _pose_of(frame: object) -> list[float | None]:
    """The ego's (x, y, heading) of a frame as JSON floats, None where a field is missing or not finite."""
    out: list[float | None] = []
    for name in ("x", "y", "heading"):
        try:
            q = float(getattr(getattr(frame, "ego", None), name))
        except Exception:  # hostile or missing ego
            q = math.nan
        out.append(q if math.isfinite(q) else None)
    return out


def stand_in(frame: object, errors: list[str], *, internal: bool = False) -> dict[str, Any]:
    """What the audit log keeps of a rejected frame it cannot or must not log in full (outside the declared
    counts, or not serialisable): everything its decision depends on (docs/kernel.md "audit log"): its
    t, whether it is a `Frame`, the ego pose the stop starts from, and the reasons it was rejected;
    ``internal``: rejected by the never-raise backstop. `ArgusKernel.replay_stand_in` re-executes it."""
    t = getattr(frame, "t", None) if isinstance(frame, Frame) else None
    return {"t": t if isinstance(t, int) and not isinstance(t, bool) else None,
            "frame": isinstance(frame, Frame), "ego": _pose_of(frame), "omitted": list(errors),
            "internal": internal}


def _stand_in_frame(raw: dict[str, Any]) -> Frame | None:
    """The frame a `stand_in` describes (None when it was not a `Frame`)."""
    if not raw["frame"]:
        return None
    x, y, h = (math.nan if q is None else float(q) for q in raw["ego"])
    return Frame(raw["t"], EgoState(x, y, h, math.nan), None, None, None)  # type: ignore[arg-type]


def _stand_in_digest(raw: dict[str, Any]) -> str:
    """`record["input_digest"]` of a frame logged as a `stand_in` (its counts are in its reasons)."""
    return hashlib.sha256(("argus-stand-in|" + json.dumps(raw, sort_keys=True)).encode()).hexdigest()


class ArgusKernel:
    """The runtime safety kernel (SPEC §1): `step(frame) -> Decision`, `reset()`, `close()`."""

    def __init__(self, config: KernelConfig | None = None, *, strict: bool = False,
                 audit_path: str | None = None, audit_key: bytes | None = None) -> None:
        self.config = config if config is not None else KernelConfig()
        self.strict = strict
        self.gate = TakeoverGate.from_config(self.config)
        self.monitor = HazardMonitor(self.config)
        self.mitigator = HazardMitigator(self.config)
        self._last_t: int | None = None
        self._first = True
        self._obs: Observation | None = None  # the assumption monitors' memory (previous frame)
        self._cmd_before: float | None = None  # the command dispatched two frames ago
        self._pose: tuple[float, float, float, float] | None = None  # last known good (x, y, heading, speed)
        self._seen: dict[int | str, int] = {}  # collider id → last frame the monitor predicted it (collider_hold)
        self._response: tuple[int, str] | None = None  # (frame, candidate) of the last collider response
        self._replay_deadline: dict[str, Any] | None = None  # replay: the logged deadline events, not the clock
        self._lock = threading.Lock()  # one kernel serves one vehicle: concurrent steps are serialised
        self.audit_ok = True  # False once an audit write failed (the log is then closed; decisions go on)
        # audit_key: HMAC-SHA256 key of the log (default: ARGUS_AUDIT_KEY / ARGUS_AUDIT_KEY_FILE, else none)
        self._log = AuditLog(audit_path, self.config, key=audit_key) if audit_path is not None else None

    # -- lifecycle ----------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the initial state (gate, monitor memory, frame counter); the log continues."""
        self.gate.reset()
        self.monitor.reset()
        self._last_t = None
        self._first = True
        self._obs = None
        self._cmd_before = None
        self._pose = None
        self._seen = {}
        self._response = None
        if self._log is not None:
            try:
                self._log.mark_reset()
            except Exception as err:  # never raise for I/O (SPEC §6)
                self._audit_failed(err)

    def close(self) -> None:
        """Close the audit log, if one is open (an I/O error is recorded, never raised: SPEC §6)."""
        if self._log is not None:
            try:
                self._log.close()
            except Exception as err:  # never raise for I/O (SPEC §6)
                self._audit_failed(err)

    def _audit_failed(self, err: BaseException) -> str:
        """An audit write failed: note it on the kernel, close the log so that what was written still
        replays, and return the reason for the record."""
        self.audit_ok = False
        log, self._log = self._log, None
        if log is not None:
            with contextlib.suppress(Exception):  # already failing: no seal, what was written replays as unsealed
                log.abandon()
        return f"audit log: {type(err).__name__}: {err}; the log is closed, decisions continue"

    def __enter__(self) -> ArgusKernel:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    # -- one frame ----------------------------------------------------------------------------------------
    def _stop_trajectory(self, frame: Frame | None) -> Trajectory:
        """The fail-safe stop: straight along the ego's heading, speed command `STOP_COMMAND` (0, inside
        every envelope). Each pose field comes from this frame if it is finite, else from the last frame
        with a good ego state, else 0 (SPEC §6: stop from what is known; the record says which)."""
        known = self._pose or (0.0, 0.0, 0.0, 0.0)
        vals = []
        for i, name in enumerate(("x", "y", "heading")):
            try:
                q = float(getattr(frame.ego, name)) if frame is not None else math.nan
            except Exception:  # hostile or missing ego
                q = math.nan
            vals.append(q if math.isfinite(q) and abs(q) <= _ABSURD else known[i])
        x, y, h = vals
        return Trajectory([(x + k * math.cos(h), y + k * math.sin(h)) for k in (1.0, 2.0, 3.0)], STOP_COMMAND)

    def _dispatch(self, flags: HazardFlags, input_errors: bool, plan: Callable[[], bool]) -> int:
        """Translated (proofs/g0_proofs.py, G0): step the gate with this frame's flags, then choose what goes
        out: the stop on input errors (nothing measured can be trusted; its command 0 is inside every
        envelope), the ADS's trajectory when the gate's output for this frame is ADS, else the mitigator's
        plan (``plan()`` runs the mitigator; False: no usable plan), else the stop."""
        control = self.gate.step(flags)
        if input_errors:
            return FROM_STOP
        if control is Control.ADS:
            return FROM_ADS
        if plan():
            return FROM_PLAN
        return FROM_STOP

    def _composed(self, frame: Frame, result: Any, table: np.ndarray | None) -> tuple[bool, dict[str, Any]]:
        """The switching condition of SPEC §2 step 3a for this frame: (does the ADS's command exceed the
        envelope of some longitudinal leader along its path, the record of the check). Longitudinal: every
        leader of `find_leaders` except a predicted collider that crosses or comes head-on and is not in the
        corridor now (`Leader.along`); those are G0's exclusions, handled by the monitor's flags and the
        l-of-M gate as in the paper (braking at once for a flickering crossing prediction stops the ego in
        the crossing actor's way).

        A screen first, exact and cheaper than `find_leaders`: with no predicted collider and no active
        stop signal, every leader is a corridor vehicle or a static obstacle, whose net gap is at least
        `leaders.corridor_gap_bound`; the envelope only grows with the gap and the leader's speed, so when
        the envelope at the least bound (leader at rest) exceeds the command by more than rounding, no
        leader can switch (tested against the full search in tests/test_g0.py)."""
        cfg = self.config
        ego = frame.ego
        command = ads_command(_speed_list(frame.ads))
        if not frame.scene.actors and not result.active_signals:
            return False, {"ads_command": command, "envelope": None, "binding": None, "screened": True,
                           "switch": False}
        if not result.colliders and not result.active_signals and math.isfinite(command) and table is not None \
                and table.shape[0] == len(frame.scene.actors):
            least = corridor_gap_bound(ego, [[ego.x, ego.y], *frame.ads.waypoints.tolist()], table.tolist())
            env = envelope_speed(ego.speed, least, 0.0, dt=cfg.dt, b_ego=cfg.envelope_b_ego,
                                 B_lead=cfg.envelope_B_lead, a_max=cfg.envelope_a_max, margin=cfg.envelope_margin)
            if env > command + 1e-6 * (1.0 + command):
                return False, {"ads_command": command, "envelope": None, "binding": None, "screened": True,
                               "switch": False}
        # G0's leaders: crossing colliders go via the gate
        leaders = [lead for lead in self._ads_leaders(frame, result, cfg.mitigator_clear_side_colliders)
                   if lead.along]
        env_min: float | None = None
        binding: int | str | None = None
        switch = False
        for lead in leaders:
            env = envelope_speed(ego.speed, lead.gap, lead.speed, dt=cfg.dt, b_ego=cfg.envelope_b_ego,
                                 B_lead=cfg.envelope_B_lead, a_max=cfg.envelope_a_max, margin=cfg.envelope_margin)
            if switching_condition(command, env):
                switch = True
            if env_min is None or env < env_min:
                env_min, binding = env, lead.id
        return switch, {"ads_command": command, "envelope": env_min, "binding": binding, "screened": False,
                        "leaders": len(leaders), "switch": switch}

    def step(self, frame: Frame) -> Decision:
        """Evaluate, gate and dispatch one frame (see the module docstring). Concurrent calls on one kernel
        are serialised. In the default mode nothing escapes: an exception from anywhere (a hostile input
        object, arithmetic, memory) gives the fail-safe stop with the reason recorded; strict mode raises
        `InputError` for it instead (SPEC §6)."""
        with self._lock:
            try:
                return self._step(frame)
            except InputError:
                raise
            except Exception as err:
                if self.strict:
                    raise InputError([f"frame: unusable ({type(err).__name__}: {err})"]) from err
                return self._fail_safe(frame, f"internal: {type(err).__name__}: {err}", step_gate=False,
                                       internal=True)

    def replay_stand_in(self, raw: dict[str, Any]) -> Decision:
        """Re-execute a frame the audit log kept as a `stand_in` (audit replay): the same path its decision
        took, from what the stand-in keeps."""
        with self._lock:
            frame = _stand_in_frame(raw)
            if raw["internal"]:
                return self._fail_safe(frame, raw["omitted"][0], step_gate=False, internal=True)
            return self._step(frame, omitted=list(raw["omitted"]))  # type: ignore[arg-type]

    def _fail_safe(self, frame: object, reason: str, *, step_gate: bool, internal: bool = False) -> Decision:
        """A stop decision for a frame the kernel cannot use (nothing of its state changes unless
        ``step_gate``: the gate is then fed hazard flags, as for any frame with input errors)."""
        t = getattr(frame, "t", None) if isinstance(frame, Frame) else None
        t = t if isinstance(t, int) and not isinstance(t, bool) else None
        flags = HazardFlags(collision=True, signal=True, stall=False, imminent=self.config.composed_safety)
        if step_gate:
            self.gate.step(flags)
        trajectory = self._stop_trajectory(frame if isinstance(frame, Frame) else None)
        record: dict[str, Any] = {
            "t": t, "input_errors": [reason], "flags": {"collision": True, "signal": True, "stall": False,
                                                        "imminent": flags.imminent},
            "collision_frame": None, "controller": Control.MITIGATOR.name, "gate": self.gate.snapshot().to_json(),
            "reasons": [reason, "fail-safe: conservative stop trajectory"], "monitor": None, "mitigator": None,
            "trajectory": trajectory.to_json(), "source": SOURCE_NAMES[FROM_STOP], "rejected": not step_gate,
        }
        if self._log is not None:  # replay needs the input
            record["frame"] = self._log_json(frame, [reason], internal=internal)
        self._append(record)
        return Decision(Control.MITIGATOR, trajectory, flags, None, record)

    @staticmethod
    def _log_json(frame: object, errors: list[str], *, internal: bool = False) -> dict[str, Any]:
        """The frame as the audit log keeps it: in full, or as a `stand_in` when it is outside the declared
        counts (bounded work) or cannot be serialised."""
        if isinstance(frame, Frame) and not count_errors(frame):
            try:
                return frame.to_json()
            except Exception:  # a frame too broken to serialise
                pass
        return stand_in(frame, errors, internal=internal)

    def _append(self, record: dict[str, Any]) -> None:
        """Write the record to the audit log; a failure is recorded, never raised (SPEC §6)."""
        if self._log is None:
            return
        try:
            self._log.append(record)
        except Exception as err:
            record.setdefault("reasons", []).append(self._audit_failed(err))
            record["audit_ok"] = False

    def _step(self, frame: Frame, omitted: list[str] | None = None) -> Decision:
        """One step (`step`, under the lock); ``omitted``: the input errors of a frame replayed from its
        `stand_in` (they are not recomputed)."""
        t_start = time.perf_counter_ns()
        cfg = self.config
        usable = isinstance(frame, Frame)
        t_ok = usable and isinstance(frame.t, int) and not isinstance(frame.t, bool) and 0 <= frame.t < 2**63
        if t_ok and self._last_t is not None and frame.t <= self._last_t:
            # SPEC §6 sequencing: a frame not after the last accepted one changes nothing
            why = f"frame.t: must be > {self._last_t} (the last accepted frame), got {frame.t}: rejected"
            if self.strict:
                raise InputError([why])
            return self._fail_safe(frame, why, step_gate=False)
        gap = frame.t - self._last_t - 1 if t_ok and self._last_t is not None else 0
        if gap > 0:  # accepted; what needs consecutive frames starts over
            self.monitor.forget_history()
            self._obs, self._cmd_before = None, None
        table: np.ndarray | None = None
        standin: dict[str, Any] | None = None
        if omitted is not None:  # replayed from a stand-in
            errors = list(omitted)
            standin = stand_in(frame, errors)
        else:
            # bounded work (SPEC §6): a frame beyond a declared count is rejected on its counts alone
            oversize = count_errors(frame) if usable else []
            errors = oversize
            if not errors:
                table = actor_table(frame) if usable else None
                errors = frame_input_errors(frame, cfg.max_speed, table)
            if errors and self.strict:
                raise InputError(errors)
            if errors and (not usable or oversize or not _serialisable(frame)):
                standin = stand_in(frame, errors)
        if not usable:  # nothing of it is usable
            t_next = self._last_t + 1 if self._last_t is not None else 0
            frame = Frame(t_next, None, None, None, None)  # type: ignore[arg-type]  # the fail-safe empty frame
        timings: dict[str, float] = {}
        reasons: list[str] = []
        result = None
        t0 = time.perf_counter_ns()
        if not errors:  # a bad frame must not enter the monitor's memory (previous actor states, C^{t−1})
            try:
                result = self.monitor.evaluate(frame)
            except Exception as err:  # fail-safe: the kernel must not raise in the default mode
                errors.append(f"monitor: {type(err).__name__}: {err}")
        timings["monitor_ms"] = (time.perf_counter_ns() - t0) / 1e6
        held = self._hold_colliders(frame.t, result.colliders) if result is not None and not errors else ()
        hazardous = HazardFlags(collision=True, signal=True, stall=False, imminent=cfg.composed_safety)
        flags = hazardous if errors or result is None else result.flags
        if result is not None and not errors and cfg.recovery_strict and self.gate.control is Control.MITIGATOR:
            flags = recovery_flags(frame, result, cfg)
            if flags != result.flags:
                reasons.append("recovery_strict: the ADS trajectory is not yet safe to return to")
        if result is not None and not errors and not _finite_prediction(result):
            # SPEC §6: a non-finite value produced inside the computation from finite inputs is a hazard,
            # never "no collision"
            flags = hazardous
            reasons.append("monitor: non-finite prediction from finite inputs: counted as a hazard (fail closed)")
        composed: dict[str, Any] | None = None
        assumptions: list[dict[str, Any]] = []
        vehicles: tuple[tuple[int | str, float], ...] = ()
        deadline: list[str] = []

        def late(stage: str) -> bool:
            """`KernelConfig.deadline`: is the budget exceeded at this stage (replay: did the log say so)?"""
            if self._replay_deadline is not None:
                hit = stage in self._replay_deadline.get("stages", ())
            else:
                hit = cfg.deadline and (time.perf_counter_ns() - t_start) / 1e6 > cfg.frame_budget_ms
            if hit:
                deadline.append(stage)
            return hit

        if cfg.composed_safety and not errors and result is not None:
            t0 = time.perf_counter_ns()
            try:
                if late("composed"):  # no time for the leader search: fail closed, as for a failed check
                    switch, composed = True, {"skipped": "deadline: frame budget exceeded after the monitor"}
                elif self.gate.control is Control.MITIGATOR and (flags.collision or flags.signal or flags.stall):
                    # the gate keeps the mitigator in control and restarts Br whatever imminent says
                    # (SPEC §2 step 2; the G0 premise says exactly this): the leader search can wait
                    switch, composed = False, {"skipped": "another hazard flag holds the mitigator in control"}
                else:
                    switch, composed = self._composed(frame, result, table)
                vehicles = tuple((a.id, a.speed) for a in frame.scene.actors if a.kind is ActorKind.VEHICLE)
                assumptions = self._assumptions(frame, vehicles)
            except Exception as err:  # fail closed: a check that cannot be made counts as imminent
                switch, composed = True, {"error": f"{type(err).__name__}: {err}"}
            if switch or assumptions:
                flags = HazardFlags(flags.collision, flags.signal, flags.stall, True)
                why = ("the frame budget was exceeded before the leader search (deadline, fail closed)"
                       if "composed" in deadline else "the ADS's command exceeds a leader's braking envelope")
                reasons.append("imminent: " + (why if switch else "an assumption of G0 is violated"))
            timings["composed_ms"] = (time.perf_counter_ns() - t0) / 1e6
        control_before = self.gate.control
        planned: Trajectory | None = None
        plan_json: dict[str, Any] | None = None
        plan_leaders: tuple[Any, ...] = ()

        def plan() -> bool:
            nonlocal planned, plan_json, plan_leaders
            t1 = time.perf_counter_ns()
            if result is not None and late("plan"):
                reasons.append("deadline: frame budget exceeded before the mitigator planned: stop trajectory")
            elif result is not None:
                try:
                    # F-c.R3: the response's candidate of the last collider_hold − 1 frames is kept unless
                    # another is clearly better, and a stop holds through a perception dropout
                    last = self._response
                    committed = last[1] if last is not None and 0 < frame.t - last[0] < cfg.collider_hold else None
                    made = self.mitigator.plan(frame, result, _observed_bounds(assumptions), held, committed)
                    parts = made.binding.split(":")
                    if parts[0] == "response" and parts[1] != "stop-held":
                        self._response = (frame.t, parts[1])
                    if not made.trajectory.problems():
                        planned, plan_json, plan_leaders = made.trajectory, made.to_json(), made.leaders
                    else:
                        reasons.append("mitigator trajectory unusable: stop trajectory")
                except Exception as err:
                    errors.append(f"mitigator: {type(err).__name__}: {err}")
                    reasons.append("mitigator failed: stop trajectory")
            timings["mitigator_ms"] = (time.perf_counter_ns() - t1) / 1e6
            return planned is not None

        input_errors = bool(errors)
        if input_errors:
            reasons.append("input errors: the mitigator drives (SPEC §6)")
            reasons.append("input errors: conservative stop trajectory, no rerouting on bad data")
        t0 = time.perf_counter_ns()
        source = self._dispatch(flags, input_errors, plan)
        timings["gate_ms"] = (time.perf_counter_ns() - t0) / 1e6 - timings.get("mitigator_ms", 0.0)
        gate_control = self.gate.control
        controller = Control.ADS if source == FROM_ADS else Control.MITIGATOR
        if gate_control is Control.MITIGATOR:
            reasons.append("takeover gate: mitigator in control")
        if source == FROM_ADS:
            trajectory = _owned(frame.ads)
        elif source == FROM_PLAN and planned is not None:
            trajectory = planned
        else:
            trajectory = self._stop_trajectory(frame)
        if t_ok:
            self._last_t = frame.t
        if not errors:
            ego = frame.ego
            self._pose = (ego.x, ego.y, ego.heading, ego.speed)
        self._remember(frame, errors, trajectory, vehicles)
        collision_frame = result.collision_frame if result is not None else None
        record = self._record(frame, errors, flags, collision_frame, controller, trajectory, reasons, result,
                              plan_json, table, standin)
        record["source"] = SOURCE_NAMES[source]
        if cfg.composed_safety:
            record["composed_safety"] = composed
            record["assumptions"] = assumptions
            if controller is not control_before and not errors and result is not None:
                record["phi_safe"] = self._phi_record(frame, result, controller, plan_leaders)
        timings["step_ms"] = (time.perf_counter_ns() - t_start) / 1e6
        record["timings"] = timings
        record["overrun"] = timings["step_ms"] > cfg.frame_budget_ms
        if deadline:
            record["deadline"] = {"stages": deadline, "budget_ms": cfg.frame_budget_ms}
        if gap > 0:
            record["gap"] = gap
            reasons.append(f"frame gap: {gap} frame(s) missing; actor histories and C^(t-1) start over")
        self._append(record)
        self._first = False
        return Decision(controller, trajectory, flags, collision_frame, record)

    # -- assumption monitors and the safe set in the record ----------------------------------------------
    def _assumptions(self, frame: Frame, vehicles: tuple[tuple[int | str, float], ...]) -> list[dict[str, Any]]:
        """The assumption monitors (`argus_kernel.assumptions.check`) for the transition into this frame;
        ``vehicles``: this frame's (id, speed) of every vehicle (any of them can become a leader)."""
        cfg = self.config
        ego = frame.ego
        now = Observation(frame.t, ego.x, ego.y, ego.speed, None, vehicles)
        return check(self._obs, self._cmd_before, now, dict(vehicles), dt=cfg.dt, a_max=cfg.envelope_a_max,
                     b_ego=cfg.envelope_b_ego, B_lead=cfg.envelope_B_lead, tol=cfg.assumption_accel_tolerance,
                     pos_tol=cfg.assumption_position_tolerance)

    def _remember(self, frame: Frame, errors: list[str], trajectory: Trajectory,
                  vehicles: tuple[tuple[int | str, float], ...]) -> None:
        """Keep what the next frame's assumption monitors compare with; nothing after a bad frame."""
        if errors or not self.config.composed_safety:
            self._obs, self._cmd_before = None, None
            return
        command = ads_command(_speed_list(trajectory))
        ego = frame.ego
        self._cmd_before = self._obs.command if self._obs is not None else None
        self._obs = Observation(frame.t, ego.x, ego.y, ego.speed, command, vehicles)

    def _phi_record(self, frame: Frame, result: Any, controller: Control,
                    plan_leaders: tuple[Any, ...]) -> dict[str, Any]:
        """Φ_safe at a takeover (for the mitigator's leaders) or a hand-back (for the ADS's leaders): G0's
        premise, for an integrator to check in the field (SPEC §2 G0)."""
        if controller is Control.MITIGATOR:
            leaders = list(plan_leaders)
            event = "takeover"
        else:
            leaders = self._ads_leaders(frame, result, self.config.mitigator_clear_side_colliders)
            event = "hand-back"
        outside = self._outside_phi_safe(frame.ego, leaders)
        return {"event": event, "leaders": len(leaders), "holds": not outside, "outside": outside}

    def _hold_colliders(self, t: int, colliders: tuple[int | str, ...]) -> tuple[int | str, ...]:
        """`KernelConfig.collider_hold` (docs/mitigator.md "Collider response"): the ids the monitor predicted
        as colliders within the last collider_hold − 1 frames but not in frame ``t``; records this frame's.
        Bounded: only ids seen within the window are kept."""
        hold = self.config.collider_hold
        if hold <= 1:
            return ()
        for c in colliders:
            self._seen[c] = t
        self._seen = {c: last for c, last in self._seen.items() if 0 <= t - last < hold}
        now = set(colliders)
        return tuple(c for c in self._seen if c not in now)

    def _ads_leaders(self, frame: Frame, result: Any, clear_side_colliders: bool) -> list[Any]:
        """The leaders along the ADS's path (`find_leaders`; the path starts at the ego)."""
        ego = frame.ego
        path = np.vstack([[ego.x, ego.y], frame.ads.waypoints])
        return find_leaders(ego, path, frame.scene.actors, result.colliders, frame.scene.stop_signals,
                            result.active_signals, None, stop_region_size=self.config.stop_region_size,
                            clear_side_colliders=clear_side_colliders)

    def _outside_phi_safe(self, ego: EgoState, leaders: list[Any]) -> list[str]:
        """The ids of the leaders for which the ego is outside Φ_safe (`envelope.phi_safe`)."""
        cfg = self.config
        return [str(lead.id) for lead in leaders
                if not phi_safe(ego.speed, lead.gap, lead.speed, dt=cfg.dt, b_ego=cfg.envelope_b_ego,
                                B_lead=cfg.envelope_B_lead, a_max=cfg.envelope_a_max, margin=cfg.envelope_margin)]

    def _record(self, frame: Frame, errors: list[str], flags: HazardFlags, collision_frame: int | None,
                controller: Control, trajectory: Trajectory, reasons: list[str], result: Any,
                plan_json: dict[str, Any] | None, table: np.ndarray | None = None,
                standin: dict[str, Any] | None = None) -> dict[str, Any]:
        if standin is not None:  # logged and hashed as what its decision depends on (`stand_in`)
            frame_json: dict[str, Any] | None = standin if self._log is not None else None
            digest = _stand_in_digest(standin)
        else:
            frame_json = frame.to_json() if self._log is not None else None  # the log needs it for replay
            try:
                digest = frame_digest(frame, table)
            except Exception:  # a frame too broken to hash is hashed through its repr
                digest = hashlib.sha256(repr(frame).encode()).hexdigest()
        rec: dict[str, Any] = {
            "t": frame.t,
            "input_digest": digest,
            "input_errors": errors,
            "flags": {"collision": flags.collision, "signal": flags.signal, "stall": flags.stall,
                      "imminent": flags.imminent},
            "collision_frame": collision_frame,
            "controller": controller.name,
            "gate": self.gate.snapshot().to_json(),
            "reasons": reasons,
            "monitor": result.to_json() if result is not None else None,
            "mitigator": plan_json,
            "trajectory": trajectory.to_json(),
        }
        if frame_json is not None:
            rec["frame"] = frame_json
        if self._first:
            rec["initial_state"] = self._initial_state_check(frame, result, errors)
        return rec

    def _initial_state_check(self, frame: Frame, result: Any, errors: list[str]) -> dict[str, Any]:
        """F-a (SPEC §5): s_0 ∈ Φ_safe is an assumption; at its first frame the kernel checks it against
        every leader along the ADS path (corridor, colliders, static obstacles, active stop lines) and
        reports the outcome. It does not act on it: the gate decides."""
        if errors or result is None:
            return {"claim": "F-a", "checked": False, "holds": None, "reason": "input errors"}
        leaders = self._ads_leaders(frame, result, False)  # F-a: every collider, as the paper
        unsafe = self._outside_phi_safe(frame.ego, leaders)
        return {"claim": "F-a", "checked": True, "holds": not unsafe, "leaders": len(leaders),
                "outside_phi_safe": unsafe}
