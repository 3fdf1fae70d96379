"""Kernel parameters (SPEC §1 ``KernelConfig``, §2–§4, §7), validated on construction.

Every parameter the paper names is a field, documented at its definition (``doc`` metadata) and in
``FIELD_DOCS`` (unit, admissible range, source). ``FIELD_RANGES`` holds the admissible range of each
numeric field; ``__post_init__`` validates against it, so property tests can generate valid and invalid
values from the same table. An invalid configuration raises ``ConfigError(field, rule)``.

Validation order (it decides which field an error names when several rules fail): (1) types — ``bool``
is not a number, int fields need ``int``, float fields take ``int`` or ``float`` and store ``float``;
(2) each field's own range/choice; (3) the takeover-gate domain (``gate_domain_violation``: M, N, R ≥ 1,
1 ≤ l ≤ M, R ≥ M − l + 1); (4) the remaining cross-field rule ``stop_line_gap < stop_region_size``.

Standard library only.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, Literal, TypeVar

from argus_kernel.gate_domain import gate_domain_violation

__all__ = [
    "EGO_PREDICTION_MODES",
    "FIELD_DOCS",
    "FIELD_RANGES",
    "IDM_GAP_KINDS",
    "IDM_GAP_RANGES",
    "ConfigError",
    "FieldDoc",
    "FieldRange",
    "KernelConfig",
]

_T = TypeVar("_T")

EGO_PREDICTION_MODES: tuple[str, ...] = ("paper", "tracking")
_BOOL_FIELDS: tuple[str, ...] = ("mitigator_rerouting", "mitigator_augmentation", "mitigator_path_colliders",
                                 "collider_response",
                                 "mitigator_clear_side_colliders", "reroute_clearance_cap", "recovery_strict",
                                 "envelope_enabled", "composed_safety", "deadline",
                                 "stop_lines")
IDM_GAP_KINDS: tuple[str, ...] = ("pedestrian", "red_light", "static", "stop_sign", "vehicle")
"""Keys of ``KernelConfig.idm_kind_gaps`` (leader kinds of the mitigator, SPEC §4 / §7)."""

IdmKindGaps = tuple[tuple[str, tuple[float, float]], ...]


class ConfigError(ValueError):
    """An invalid ``KernelConfig`` (SPEC §1): ``field`` names the offending field, ``rule`` the rule."""

    def __init__(self, field: str, rule: str) -> None:
        self.field = field
        self.rule = rule
        super().__init__(f"KernelConfig.{field}: {rule}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.field, self.rule))


@dataclass(frozen=True, slots=True)
class FieldRange:
    """Admissible range of a numeric field: ``low``/``high`` bounds, open or closed; ``optional``: None is
    admissible too. ``kind`` "int" fields take ints only, "float" fields take ints or floats (finite)."""

    kind: Literal["int", "float"]
    low: float
    high: float
    low_open: bool = False
    high_open: bool = False
    optional: bool = False

    def describe(self) -> str:
        """E.g. ``"(0, 1]"``, ``"[1, 1024] (int)"``, ``"[0, 60] or None"``."""
        lo, hi = "(" if self.low_open else "[", ")" if self.high_open else "]"
        text = f"{lo}{_num(self.low)}, {_num(self.high)}{hi}"
        if self.kind == "int":
            text += " (int)"
        return text + (" or None" if self.optional else "")

    def violation(self, value: float) -> str | None:
        """The range rule ``value`` (already of the right type) breaks, or None."""
        if not math.isfinite(value):
            return f"must be finite, got {value!r}"
        if value < self.low or (self.low_open and value == self.low):
            return f"must be {'>' if self.low_open else '≥'} {_num(self.low)}, got {value!r}"
        if value > self.high or (self.high_open and value == self.high):
            return f"must be {'<' if self.high_open else '≤'} {_num(self.high)}, got {value!r}"
        return None


@dataclass(frozen=True, slots=True)
class FieldDoc:
    """Documentation of one ``KernelConfig`` field: unit, admissible range, source, meaning."""

    unit: str
    range: str
    source: str
    doc: str


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(float(x))


def _param(
    default: _T,
    *,
    unit: str,
    source: str,
    doc: str,
    rng: FieldRange | None = None,
    admissible: str | None = None,
) -> _T:
    """A dataclass field carrying its documentation and range in ``metadata``."""
    meta = {"unit": unit, "source": source, "doc": doc, "range": rng, "admissible": admissible}
    return field(default=default, metadata=meta)


_SRC_CHOICE = "argus_kernel choice"
_PAPER_TG = "paper §Takeover Gate, Table 'Parameter Sensitivity' (RQ5, adopted setting)"
_PAPER_HM = "paper §Hazard Monitor"
_PAPER_MIT = "paper §Hazard Mitigator"
_PAPER_IDM = "paper §Hazard Mitigator 'Leading Actor Augmentation' and §Intelligent Driver Model"


@dataclass(frozen=True, slots=True)
class KernelConfig:
    """All kernel parameters (SPEC §1). Frozen; constructing an invalid one raises ``ConfigError``.

    Presets (SPEC §7 revision 2). ``KernelConfig()`` is road-ready: the paper's values plus every option the
    closed loop showed is needed on real roads (0.5 m grid, inflations that leave a 3.5 m lane beside an
    obstacle or an edge open, the mitigator's swept-path colliders, left-hand overtaking, side colliders not
    leaders, the clearance cap, strict recovery, the yellow-light rule, stop lines, composed safety).
    ``KernelConfig.paper()`` is the paper exactly; ``KernelConfig.argus_release()`` the public Argus v1.0
    release's choices. docs/integration.md says which to use when. Each field's unit, range and source:
    ``FIELD_DOCS`` (a field's source names the paper's value where the default differs).
    Float fields accept ints and store floats, so equal configurations have equal ``digest()``.
    """

    # --- takeover gate (SPEC §2) --------------------------------------------------------------------------
    M: int = _param(
        5, unit="frames", rng=FieldRange("int", 1, 1024), source=f"{_PAPER_TG}; SPEC §2",
        doc="Length of the collision and stop-signal takeover buffers Bc, Bs.",
    )
    N: int = _param(
        200, unit="frames", rng=FieldRange("int", 1, 72_000),
        source="SPEC §2 (paper silent; Argus v1.0 release value, 10 s)",
        doc="Length of the stall takeover buffer Bst (a stall takeover needs N stalled frames in a row).",
    )
    R: int = _param(
        20, unit="frames", rng=FieldRange("int", 1, 72_000), source=f"{_PAPER_TG}; SPEC §2",
        doc="Length of the recovery buffer Br (R hazard-free frames end a takeover); the gate domain "
        "also needs R ≥ M − l + 1 (argus_kernel/gate_domain.py).",
    )
    l: int = _param(
        4, unit="frames", rng=FieldRange("int", 1, 1024),
        source=f"{_PAPER_TG}; SPEC §2 ('exceeds l' read as 'reaches l')",
        doc="Takeover threshold: count(Bc) ≥ l or count(Bs) ≥ l triggers a takeover; 1 ≤ l ≤ M.",
    )
    dt: float = _param(
        0.05, unit="s", rng=FieldRange("float", 0.0, 1.0, low_open=True),
        source="SPEC (units: frame period 0.05 s, 20 Hz)",
        doc="Frame period; the prediction and IDM integration step.",
    )
    # --- hazard monitor (SPEC §3) -------------------------------------------------------------------------
    horizon: int = _param(
        60, unit="frames", rng=FieldRange("int", 1, 1200),
        source=f"{_PAPER_HM} 'Motion Prediction' (H = 60, 3 s); SPEC §3",
        doc="Prediction horizon H: frames t … t+H are predicted and checked.",
    )
    epsilon: float = _param(
        0.1, unit="m/s", rng=FieldRange("float", 0.0, 2.0, low_open=True),
        source=f"{_PAPER_HM} 'Stop Signal Hazard' (ε = 0.1); SPEC §3",
        doc="Stop threshold ε: a speed < ε counts as stopped (stop-signal and stall hazards).",
    )
    enlarge_ego: float = _param(
        1.3, unit="factor", rng=FieldRange("float", 1.0, 10.0),
        source=f"{_PAPER_HM} 'Motion Prediction' (130 %); Table RQ5; SPEC §3",
        doc="Ego box size factor k reached at frame t+H (linear from 1 at frame t).",
    )
    enlarge_vehicle: float = _param(
        2.0, unit="factor", rng=FieldRange("float", 1.0, 10.0),
        source=f"{_PAPER_HM} 'Motion Prediction' (200 %); Table RQ5; SPEC §3",
        doc="Surrounding-vehicle box size factor k reached at frame t+H.",
    )
    enlarge_pedestrian: float = _param(
        1.5, unit="factor", rng=FieldRange("float", 1.0, 10.0),
        source=f"{_PAPER_HM} 'Motion Prediction' (+50 %); Table RQ5; SPEC §3",
        doc="Pedestrian box size factor k reached at frame t+H.",
    )
    enlarge_static: float = _param(
        1.0, unit="factor", rng=FieldRange("float", 1.0, 10.0),
        source=f"SPEC §3 ({_PAPER_HM}: static boxes taken directly from the BEV)",
        doc="Static-obstacle box size factor k reached at frame t+H.",
    )
    ego_prediction: str = _param(
        "paper", unit="-", admissible="'paper' | 'tracking'", source="SPEC §3",
        doc="'paper': the (a, δ) parsed at frame t held constant over the horizon; 'tracking': the "
        "reference controller re-applied at each predicted step.",
    )
    collision_time_window: float | None = _param(
        None, unit="s", rng=FieldRange("float", 0.0, 60.0, optional=True),
        source="SPEC §7 (Argus v1.0 release: 1.01 s); None = paper (only C^t ≤ C^{t−1} counts)",
        doc="If set, a collision predicted within this time of frame t also sets the collision flag.",
    )
    yellow_stop_decel: float | None = _param(
        4.0, unit="m/s²", rng=FieldRange("float", 0.0, 20.0, low_open=True, optional=True),
        source="argus_kernel choice beyond the paper (SPEC §3: a light's region is active while RED); issue 6"
        "; road-ready default (SPEC §7 revision 2); paper(): None",
        doc="If set, a YELLOW light's region is active too while the ego can still stop before its line "
        "braking at this deceleration (v² / 2b ≤ the distance from the ego's front to the line), as traffic "
        "law asks; None: only RED is active (SPEC §3). Without it a light that turns red inside the "
        "ego's stopping distance cannot be obeyed by any controller.",
    )
    stop_lines: bool = _param(
        True, unit="-", admissible="True | False",
        source="SPEC §3 revision 2 (stop lines, default preset); False in the paper and release presets",
        doc="Signal flag = the predicted ego front crosses a binding stop line within the horizon (a RED light, a "
        "YELLOW one while `yellow_stop_decel` can still stop before it, a stop sign the ego has not stopped "
        "at), whatever the ego's speed now; a stopped ego whose plan crosses is flagged, so control never "
        "goes back to it. False: the paper's rule (a region met with the predicted speed > ε at every frame "
        "it is met), under which a stopped ego creeps over the line of a long red.",
    )
    stop_region_size: float = _param(
        3.0, unit="m", rng=FieldRange("float", 0.0, 20.0, low_open=True),
        source=f"{_PAPER_HM} (3 × 3 m influence region); SPEC §3",
        doc="Side of the square stop-signal region lying just before the stop line.",
    )
    # --- reference controller of the ego prediction (SPEC §3; paper silent) -------------------------------
    pp_lookahead: float = _param(
        4.0, unit="m", rng=FieldRange("float", 0.0, 100.0, low_open=True),
        source=f"SPEC §3 names pure pursuit; value: {_SRC_CHOICE}",
        doc="Pure-pursuit lookahead distance along the ADS waypoints.",
    )
    speed_kp: float = _param(
        1.0, unit="1/s", rng=FieldRange("float", 0.0, 100.0, low_open=True),
        source=f"SPEC §3 names a speed P-controller; value: {_SRC_CHOICE}",
        doc="Speed P gain: a = speed_kp · (v_desired − v).",
    )
    max_steer: float = _param(
        0.6, unit="rad", rng=FieldRange("float", 0.0, math.pi / 2, low_open=True, high_open=True),
        source=f"paper silent; {_SRC_CHOICE}",
        doc="Steering-angle limit |δ| of the reference controller (paper Eq. KBM).",
    )
    ref_max_accel: float = _param(
        4.0, unit="m/s²", rng=FieldRange("float", 0.0, 20.0, low_open=True),
        source=f"paper silent; {_SRC_CHOICE} (issue 6 actuator limit: accel ≤ 4 m/s²)",
        doc="Upper clip of the reference controller's acceleration a = speed_kp · (v_desired − v).",
    )
    ref_max_brake: float = _param(
        8.0, unit="m/s²", rng=FieldRange("float", 0.0, 50.0, low_open=True),
        source=f"paper silent; {_SRC_CHOICE} (issue 6 actuator limit: braking ≤ 8 m/s²)",
        doc="Lower clip (as a positive deceleration) of the reference controller's acceleration.",
    )
    actor_max_steer: float = _param(
        1.2, unit="rad", rng=FieldRange("float", 0.0, math.pi / 2, low_open=True, high_open=True),
        source=f"paper silent; {_SRC_CHOICE}",
        doc="Clip of |δ| estimated for other vehicles from their yaw rate (keeps tan δ finite).",
    )
    # --- hazard mitigator (SPEC §4) -----------------------------------------------------------------------
    grid_cell: float = _param(
        0.5, unit="m", rng=FieldRange("float", 0.1, 10.0),
        source=f"{_PAPER_MIT} 'Occupancy Map Generation' (1.0 m); SPEC §4"
        "; road-ready default (SPEC §7 revision 2); paper(): 1.0",
        doc="Occupancy-grid cell size.",
    )
    perception_range: float = _param(
        40.0, unit="m", rng=FieldRange("float", 1.0, 200.0),
        source=f"{_PAPER_MIT} 'Occupancy Map Generation' (40 m); SPEC §4",
        doc="Half-side of the square occupancy grid centred on the ego.",
    )
    road_boundary_inflation: float | None = _param(
        1.2, unit="m", rng=FieldRange("float", 0.0, 10.0, optional=True),
        source="SPEC §4 (None: half the ego length, as SPEC and paper say); a value is an argus_kernel option"
        "; road-ready default (SPEC §7 revision 2); paper(): None",
        doc="Inflation of road boundaries in the occupancy grid. The SPEC's half ego length (2.45 m) closes "
        "an edge lane of 3.5 m (its centre is 1.75 m from the boundary); set e.g. half the ego width plus a "
        "margin for realistic roads.",
    )
    obstacle_inflation: float | None = _param(
        1.3, unit="m", rng=FieldRange("float", 0.0, 10.0, optional=True),
        source="SPEC §4 (None: half the ego length, as SPEC and paper say); a value is an argus_kernel option"
        "; road-ready default (SPEC §7 revision 2); paper(): None",
        doc="Inflation of static obstacles in the occupancy grid. The SPEC's half ego length (2.45 m) leaves no "
        "traversable cell beside a car parked in a 3.5 m lane of a two-lane road (issue 6 evaluation); "
        "half the ego width plus a margin passes it, the smoothed path is still re-checked on the grid.",
    )
    astar_deviation_weight: float = _param(
        0.5, unit="m/m", rng=FieldRange("float", 0.0, 100.0),
        source=f"{_PAPER_MIT} names the penalty, not its value; {_SRC_CHOICE}",
        doc="A* step cost += weight · distance (m) of the entered cell's centre from the reference path.",
    )
    astar_heading_weight: float = _param(
        1.0, unit="m/rad", rng=FieldRange("float", 0.0, 100.0),
        source=f"{_PAPER_MIT} names the penalty, not its value; {_SRC_CHOICE}",
        doc="A* step cost += weight · |heading change| (rad) between consecutive steps.",
    )
    astar_right_weight: float = _param(
        2.0, unit="m/m", rng=FieldRange("float", 0.0, 100.0),
        source=f"{_SRC_CHOICE} beyond the paper (0: the paper's symmetric A*); issue 6 evaluation"
        "; road-ready default (SPEC §7 revision 2); paper(): 0.0",
        doc="A* step cost += weight · cell for cells more than 0.5 m right of the start's reference line: "
        "detours pass obstacles on the left, as overtaking rules ask, instead of flipping sides per frame.",
    )
    stop_line_gap: float = _param(
        0.5, unit="m", rng=FieldRange("float", 0.0, 20.0, high_open=True), source="SPEC §4",
        doc="Standstill gap of a stop signal's virtual leader standing at the stop line; must be "
        "< stop_region_size so that the ego stops inside the region.",
    )
    idm_v0_factor: float = _param(
        0.72, unit="factor", rng=FieldRange("float", 0.0, 1.0, low_open=True),
        source=f"{_PAPER_IDM} (0.72 × speed limit); SPEC §4",
        doc="IDM desired speed v0 = factor · the scene's speed limit.",
    )
    idm_s0: float = _param(
        4.0, unit="m", rng=FieldRange("float", 0.0, 50.0), source=f"{_PAPER_IDM}; SPEC §4",
        doc="IDM minimum net gap s0.",
    )
    idm_T: float = _param(
        0.25, unit="s", rng=FieldRange("float", 0.0, 10.0), source=f"{_PAPER_IDM}; SPEC §4",
        doc="IDM safe time headway T.",
    )
    idm_a: float = _param(
        11.0, unit="m/s²", rng=FieldRange("float", 0.0, 100.0, low_open=True),
        source=f"{_PAPER_IDM}; SPEC §4 (release: 24)", doc="IDM maximum acceleration a.",
    )
    idm_b: float = _param(
        20.0, unit="m/s²", rng=FieldRange("float", 0.0, 100.0, low_open=True),
        source=f"{_PAPER_IDM}; SPEC §4 (release: 8.7)", doc="IDM comfortable braking deceleration b.",
    )
    idm_delta: float = _param(
        4.0, unit="-", rng=FieldRange("float", 0.0, 16.0, low_open=True),
        source="paper §Intelligent Driver Model (σ = 4); SPEC §4",
        doc="IDM acceleration exponent δ (the paper's σ).",
    )
    idm_kind_gaps: IdmKindGaps | None = _param(  # noqa: RUF009 - _param returns an immutable default
        None, unit="(m, s)", source="SPEC §7 (Argus v1.0 release); None in the paper preset",
        admissible=f"None, or ((kind, (s0, T)), ...) with distinct kinds in {IDM_GAP_KINDS}, "
        "s0 ∈ [0, 50], T ∈ [0, 10]; stored sorted by kind",
        doc="Per-leader-kind (s0, T) overriding (idm_s0, idm_T), or (stop_line_gap, idm_T) for stop "
        "signals; kinds not listed keep those defaults (see idm_gap_for).",
    )
    envelope_enabled: bool = _param(
        True, unit="-", admissible="True | False",
        source="SPEC §5 F-c (raw IDM is not safe: the dispatched speed is min(IDM, envelope)); argus_kernel",
        doc="Clamp the mitigator's speed by the verified braking envelope (argus_kernel/envelope.py).",
    )
    composed_safety: bool = _param(
        True, unit="-", admissible="True | False",
        source="docs/specification.md §2 step 3a and G0 (revision 2); False in the paper and release presets",
        doc="Simplex switching: a frame on which the ADS's speed command exceeds the braking envelope of some "
        "leader along its path, or on which an assumption monitor fires, is imminent: the mitigator drives "
        "from that frame on (whatever the l-of-M buffers say) and control returns only into the safe set.",
    )
    assumption_accel_tolerance: float = _param(
        1.0, unit="m/s²", rng=FieldRange("float", 0.0, 20.0),
        source=f"{_SRC_CHOICE} (measurement noise allowance of the assumption monitors)",
        doc="Allowance of the assumption monitors (argus_kernel/assumptions.py) on observed accelerations "
        "(ego tracking, leader braking): smaller violations are not detected.",
    )
    assumption_position_tolerance: float = _param(
        0.05, unit="m", rng=FieldRange("float", 0.0, 5.0),
        source=f"{_SRC_CHOICE} (localisation noise allowance of the frame-period monitor)",
        doc="Allowance of the frame-period monitor on the ego's displacement over one frame.",
    )
    mitigator_rerouting: bool = _param(
        True, unit="-", admissible="True | False",
        source="paper RQ4 ablation (Waypoint Rerouting step); argus_kernel choice (a switch for ablations)",
        doc="Run Algorithm 1's A* rerouting; False keeps the Bézier reference path (ablation 'w/o rerouting').",
    )
    mitigator_augmentation: bool = _param(
        True, unit="-", admissible="True | False",
        source="paper RQ4 ablation (Leading Actor Augmentation step); argus_kernel choice (a switch for ablations)",
        doc="Add the augmented leaders (predicted colliders, static obstacles, stop lines, blockage); False "
        "keeps only the nearest actor in the corridor (ablation 'w/o augmentation'; both False: IDM-only).",
    )
    mitigator_path_colliders: bool = _param(
        True, unit="-", admissible="True | False",
        source="argus_kernel choice beyond the paper (SPEC §4 lists the leaders of the ADS path only); issue 6"
        "; road-ready default (SPEC §7 revision 2); paper(): False",
        doc="Also add as leaders the actors predicted to meet the ego along the mitigator's own rerouted path "
        "(ego tracking prediction vs the monitor's actor boxes; same-lane followers excluded), so a "
        "rerouted lane change yields to traffic in the target lane. Only lowers the dispatched speed.",
    )
    collider_response: bool = _param(
        True, unit="-", admissible="True | False",
        source="argus_kernel choice beyond the paper (issue 15: the paper's mitigator answers leaders only); "
        "road-ready default (SPEC §7 revision 2); paper(): False",
        doc="Answer a predicted collider the IDM does not brake for (oncoming, crossing, from the side): the "
        "mitigator predicts its plan, a stop, holding its speed and proceeding at the limit against the "
        "monitor's boxes of these colliders and dispatches the one that meets them latest; a crossing car "
        "whose band the ego can no longer stop before is answered so, not braked for. Every candidate is "
        "inside every leader's braking envelope (docs/mitigator.md 'Collider response').",
    )
    collider_hold: int = _param(
        4, unit="frames", rng=FieldRange("int", 1, 200),
        source="argus_kernel choice beyond the paper (issue 15: perturbed perception drops a collider for one "
        "or two frames and the IDM releases the brake); road-ready default (SPEC §7 revision 2); paper(): 1",
        doc="While the mitigator drives, an actor the monitor predicted as a collider within the last "
        "collider_hold frames (this one included) and still present is answered as a collider (leader and "
        "collider response), and the collider response keeps the candidate it dispatched within that window "
        "unless another is predicted clearly better; 1: this frame's colliders only, the paper's mitigator.",
    )
    mitigator_clear_side_colliders: bool = _param(
        True, unit="-", admissible="True | False",
        source="argus_kernel choice beyond the paper (SPEC §4: every predicted collider is a leader); issue 6"
        "; road-ready default (SPEC §7 revision 2); paper(): False",
        doc="A predicted colliding vehicle that crosses or comes head-on (heading ≥ 60° off the path) and whose "
        "near edge along the path is already behind the ego's front bumper is not a leader: braking cannot "
        "keep it off the ego's side and only holds the ego in its path, so the ego drives on and clears it.",
    )
    recovery_strict: bool = _param(
        True, unit="-", admissible="True | False",
        source="argus_kernel choice beyond the paper (paper Eq. recovery ORs the takeover flags); issue 6"
        "; road-ready default (SPEC §7 revision 2); paper(): False",
        doc="While the mitigator drives, the ADS trajectory's collision flag is 'some collision is predicted' "
        "(C^t exists), not the paper's C^t ≤ C^{t−1}: that test asks whether the ADS shows a tendency to "
        "avoid the hazard, which its successive trajectories cannot show while it does not drive (a "
        "collision predicted at a constant time ahead never flags). And its stall flag is also set when the "
        "ADS trajectory comes to rest within `stall_lookahead` m behind a static obstacle: the stall it "
        "would commit on its return. Only the recovery buffer and the gate's inputs during a takeover change.",
    )
    stall_lookahead: float = _param(
        5.0, unit="m", rng=FieldRange("float", 0.0, 50.0),
        source=f"{_SRC_CHOICE}; used with recovery_strict only",
        doc="How far ahead of the ego box at its predicted standstill a static obstacle counts as the reason "
        "for it (recovery_strict).",
    )
    reroute_clearance_cap: bool = _param(
        True, unit="-", admissible="True | False",
        source="argus_kernel choice beyond the paper (SPEC §4: fixed inflations); issue 6"
        "; road-ready default (SPEC §7 revision 2); paper(): False",
        doc="The occupancy grid's boundary and obstacle inflations never exceed the ego's current clearance "
        "from them (minus one cell diagonal): an ego already closer than the inflation (a hand-back beside "
        "a parked car, an ADS hugging the road edge) is not sent on a sharp sideways escape out of its own "
        "cell, whose swinging corners meet the very edge it escapes.",
    )
    envelope_b_ego: float = _param(
        8.0, unit="m/s²", rng=FieldRange("float", 0.0, 50.0, low_open=True),
        source="SPEC §5 F-c stated bound (issue 4: ego brakes at most 8 m/s²)",
        doc="Guaranteed ego braking b_ego the envelope relies on (≤ the physical braking).",
    )
    envelope_B_lead: float = _param(
        8.0, unit="m/s²", rng=FieldRange("float", 0.0, 50.0, low_open=True),
        source="SPEC §5 F-c stated bound (issue 4: leader brakes at up to 8 m/s²)",
        doc="Maximum leader braking B_lead the envelope guards against; must be ≥ envelope_b_ego.",
    )
    envelope_a_max: float = _param(
        4.0, unit="m/s²", rng=FieldRange("float", 0.0, 50.0),
        source="SPEC §5 F-c stated bound (issue 6 actuator limit: accel ≤ 4 m/s²)",
        doc="Worst-case ego acceleration during the frame of latency.",
    )
    envelope_margin: float = _param(
        0.5, unit="m", rng=FieldRange("float", 0.0, 20.0, low_open=True),
        source="SPEC §5 F-c (docs/mitigator-verification.md#background: tight at zero margin, use a margin > 0)",
        doc="Gap kept in reserve by Φ_safe.",
    )
    max_speed: float = _param(
        50.0, unit="m/s", rng=FieldRange("float", 0.0, 150.0, low_open=True),
        source=f"{_SRC_CHOICE} (SPEC §6 'absurd' inputs; issue 5: dispatched speeds in [0, v_max])",
        doc="v_max: an ego speed or ADS desired speed above it is an input error; no dispatched speed exceeds it.",
    )
    # --- runtime ------------------------------------------------------------------------------------------
    frame_budget_ms: float = _param(
        50.0, unit="ms", rng=FieldRange("float", 0.0, 1000.0, low_open=True),
        source=f"SPEC §5 F-d (step time far below one frame); {_SRC_CHOICE} (one frame period)",
        doc="Per-frame step-time budget that audit records and benchmarks report against.",
    )
    deadline: bool = _param(
        False, unit="-", admissible="True | False",
        source="SPEC §6 revision 2 (on a budget overrun a fail-safe decision is still returned in time); "
        "argus_kernel choice: opt-in, as reading the clock in a decision costs determinism",
        doc="Act on `frame_budget_ms`: a step whose elapsed time exceeds it after the monitor skips the leader "
        "search and counts the frame imminent (fail closed), and one that exceeds it before the mitigator "
        "plans dispatches the stop. The event is part of the decision (`record['deadline']`): replay takes "
        "it from the log, not from the clock. Off: the overrun is only recorded.",
    )

    def __post_init__(self) -> None:
        specs = fields(self)
        for f in specs:  # (1) types
            rng: FieldRange | None = f.metadata["range"]
            if rng is not None:
                object.__setattr__(self, f.name, _coerce_number(f.name, getattr(self, f.name), rng))
        for f in specs:  # (2) own range / choice
            rng = f.metadata["range"]
            value = getattr(self, f.name)
            if rng is not None and value is not None:
                why = rng.violation(value)
                if why:
                    raise ConfigError(f.name, f"{f.name} {why} (admissible {rng.describe()})")
        if not isinstance(self.ego_prediction, str) or self.ego_prediction not in EGO_PREDICTION_MODES:
            raise ConfigError("ego_prediction", f"ego_prediction must be one of {EGO_PREDICTION_MODES}, "
                              f"got {self.ego_prediction!r}")
        object.__setattr__(self, "idm_kind_gaps", _coerce_gaps(self.idm_kind_gaps))
        bad = gate_domain_violation(self.M, self.N, self.R, self.l)  # (3) gate domain
        if bad is not None:
            raise ConfigError(*bad)
        for name in _BOOL_FIELDS:
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(name, f"{name} must be a bool, got {getattr(self, name)!r}")
        if self.envelope_B_lead < self.envelope_b_ego:
            raise ConfigError("envelope_B_lead", "envelope_B_lead must be ≥ envelope_b_ego, or Φ_safe is not "
                              f"invariant (docs/mitigator-verification.md#background), got {self.envelope_B_lead!r} < "
                              f"{self.envelope_b_ego!r}")
        if not self.stop_line_gap < self.stop_region_size:  # (4) cross-field
            raise ConfigError("stop_line_gap", f"stop_line_gap must be < stop_region_size = "
                              f"{self.stop_region_size!r} so the ego stops inside the region (SPEC §4), "
                              f"got {self.stop_line_gap!r}")

    # --- presets (SPEC §1, §7) ---------------------------------------------------------------------------

    @classmethod
    def paper(cls) -> KernelConfig:
        """The paper exactly (SPEC §7; the first revision's defaults): 1 m grid, inflations of half the ego
        length, the paper's leaders, recovery and signal rules, and no composed-safety switching. It stalls
        on two-lane roads with 3.5 m lanes and edges (no free cell beside the inflated edges): for
        reproducing the paper, not for driving."""
        return cls(composed_safety=False, stop_lines=False, grid_cell=1.0, road_boundary_inflation=None,
                   obstacle_inflation=None, mitigator_path_colliders=False, astar_right_weight=0.0,
                   mitigator_clear_side_colliders=False, reroute_clearance_cap=False, recovery_strict=False,
                   yellow_stop_decel=None, collider_response=False, collider_hold=1)

    @classmethod
    def argus_release(cls) -> KernelConfig:
        """The public Argus v1.0 release's choices (SPEC §7): l = 3, N = 200, H = 40, 1.01 s collision window,
        IDM a = 24, b = 8.7, per-kind (s0, T); M = 5 and R = 20 as in the paper; everything else as
        `paper` (the release has none of revision 2's road-ready options)."""
        return cls.paper().replace(
            l=3,
            N=200,
            horizon=40,
            collision_time_window=1.01,
            idm_a=24.0,
            idm_b=8.7,
            idm_kind_gaps=(
                ("pedestrian", (4.0, 0.1)),
                ("red_light", (6.0, 0.1)),
                ("static", (4.0, 0.1)),
                ("stop_sign", (2.0, 0.1)),
                ("vehicle", (4.0, 0.25)),
            ),
        )

    # --- derived values -----------------------------------------------------------------------------------

    def idm_gap_for(self, kind: str) -> tuple[float, float]:
        """(s0, T) for a leader of ``kind`` (one of ``IDM_GAP_KINDS``): the ``idm_kind_gaps`` entry if any,
        else (stop_line_gap, idm_T) for "stop_sign"/"red_light" (SPEC §4) and (idm_s0, idm_T) otherwise."""
        if kind not in IDM_GAP_KINDS:
            raise ValueError(f"unknown leader kind {kind!r}, expected one of {IDM_GAP_KINDS}")
        for k, gap in self.idm_kind_gaps or ():
            if k == kind:
                return gap
        if kind in ("stop_sign", "red_light"):
            return self.stop_line_gap, self.idm_T
        return self.idm_s0, self.idm_T

    # --- serialisation ------------------------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict in field order; ``idm_kind_gaps`` as ``{kind: [s0, T]}`` or null."""
        d: dict[str, Any] = {f.name: getattr(self, f.name) for f in fields(self)}
        if self.idm_kind_gaps is not None:
            d["idm_kind_gaps"] = {k: [s0, t] for k, (s0, t) in self.idm_kind_gaps}
        return d

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> KernelConfig:
        """Inverse of ``to_json``. Every field must be present and no other key; else ``ConfigError``."""
        if not isinstance(d, Mapping):
            raise ConfigError("<config>", f"expected a JSON object, got {type(d).__name__}")
        names = [f.name for f in fields(cls)]
        for key in d:
            if key not in names:
                raise ConfigError(str(key), f"unknown field {key!r}")
        for name in names:
            if name not in d:
                raise ConfigError(name, f"{name} is missing")
        kwargs = dict(d)
        gaps = kwargs["idm_kind_gaps"]
        if isinstance(gaps, Mapping):
            kwargs["idm_kind_gaps"] = tuple(
                (k, tuple(v) if isinstance(v, list) else v) for k, v in gaps.items()
            )
        elif gaps is not None:
            raise ConfigError("idm_kind_gaps", f"idm_kind_gaps must be a JSON object or null, got {gaps!r}")
        return cls(**kwargs)

    def replace(self, **changes: Any) -> KernelConfig:
        """A copy with ``changes`` applied, validated like a new one (an unknown name raises ConfigError)."""
        names = {f.name for f in fields(self)}
        for key in changes:
            if key not in names:
                raise ConfigError(key, f"unknown field {key!r}")
        return dataclasses.replace(self, **changes)

    def canonical_json(self) -> str:
        """``to_json()`` as canonical JSON: sorted keys, no spaces, strict (no NaN)."""
        return json.dumps(self.to_json(), sort_keys=True, separators=(",", ":"), allow_nan=False)

    def digest(self) -> str:
        """SHA-256 hex digest of ``canonical_json()``: identifies the configuration in audit records."""
        return hashlib.sha256(self.canonical_json().encode("utf-8")).hexdigest()


def _coerce_number(field: str, value: object, rng: FieldRange, label: str = "") -> int | float | None:
    """Type rule: bool is not a number; int fields take integers only; float fields take reals, stored as
    float. numpy scalars qualify through the ``numbers`` ABCs (numpy registers them). ``label`` names the
    checked value in the rule (default: the field)."""
    name = label or field
    if value is None and rng.optional:
        return None
    want = ("an int" if rng.kind == "int" else "a real number") + (" or None" if rng.optional else "")
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError(field, f"{name} must be {want}, got {type(value).__name__}")
    if rng.kind == "int":
        if not isinstance(value, numbers.Integral):
            raise ConfigError(field, f"{name} must be {want}, got {type(value).__name__}")
        return int(value)
    try:
        return float(value)
    except OverflowError:
        raise ConfigError(field, f"{name} must be representable as a float, got a larger number") from None


IDM_GAP_RANGES: Mapping[str, FieldRange] = {
    "s0": FieldRange("float", 0.0, 50.0),  # as idm_s0
    "T": FieldRange("float", 0.0, 10.0),  # as idm_T
}
"""Admissible range of the s0 and T of each ``idm_kind_gaps`` entry."""
_GAP_S0 = IDM_GAP_RANGES["s0"]
_GAP_T = IDM_GAP_RANGES["T"]


def _coerce_gaps(value: object) -> IdmKindGaps | None:
    name = "idm_kind_gaps"
    if value is None:
        return None
    if not isinstance(value, tuple | list) or not value:
        rule = f"{name} must be None or a non-empty tuple of (kind, (s0, T)) pairs, got {value!r}"
        raise ConfigError(name, rule)
    out: dict[str, tuple[float, float]] = {}
    for entry in value:
        if not isinstance(entry, tuple | list) or len(entry) != 2 or not isinstance(entry[1], tuple | list) \
                or len(entry[1]) != 2:
            raise ConfigError(name, f"{name} entries must be (kind, (s0, T)), got {entry!r}")
        kind, (s0, t) = entry[0], entry[1]
        if not isinstance(kind, str) or kind not in IDM_GAP_KINDS:
            raise ConfigError(name, f"{name} kind must be one of {IDM_GAP_KINDS}, got {kind!r}")
        if kind in out:
            raise ConfigError(name, f"{name} lists kind {kind!r} twice")
        pair = []
        for label, v, rng in (("s0", s0, _GAP_S0), ("T", t, _GAP_T)):
            num = _coerce_number(name, v, rng, label=f"{name}[{kind!r}].{label}")
            assert isinstance(num, float)
            why = rng.violation(num)
            if why:
                raise ConfigError(name, f"{name}[{kind!r}].{label} {why} (admissible {rng.describe()})")
            pair.append(num)
        out[kind] = (pair[0], pair[1])
    return tuple(sorted(out.items()))


def _docs() -> dict[str, FieldDoc]:
    docs = {}
    for f in fields(KernelConfig):
        rng: FieldRange | None = f.metadata["range"]
        admissible = f.metadata["admissible"] or (rng.describe() if rng else "")
        docs[f.name] = FieldDoc(f.metadata["unit"], admissible, f.metadata["source"], f.metadata["doc"])
    return docs


FIELD_RANGES: Mapping[str, FieldRange] = {
    f.name: f.metadata["range"] for f in fields(KernelConfig) if f.metadata["range"] is not None
}
"""Admissible range of every numeric field (``ego_prediction`` and ``idm_kind_gaps`` are not numeric)."""

FIELD_DOCS: Mapping[str, FieldDoc] = _docs()
"""Unit, admissible range, source and meaning of every ``KernelConfig`` field."""
