"""The paper's evaluation metrics (Argus, §Evaluation, RQ1–RQ4) over closed-loop run results (issue 6).

A run result is one JSON-able dict per simulated run, as the simulator writes it; the fields used here are
``scenario, skill, ads, perception, kernel, variant, seed, dt, route_length_m, progress_m, distance_m,
completed, violations[{kind, t, frame, controller, other, detail}], takeovers[{start, end, trigger,
in_phi_safe, necessary, counterfactual}], mitigator_frames`` and, when present, ``assumption_violations``
({assumption id: frames}; a run written before it existed counts as none). All functions are pure; sums use
`math.fsum` and products multiply sorted factors, so the numbers do not depend on the order of the runs.

Definitions (paper §Evaluation "Metrics", CARLA leaderboard driving scores):

* **SR** (success rate, %): share of runs with ``completed`` true and no violations.
* **RC** (route completion, %): mean over runs of RC_i = min(1, progress_m / route_length_m) × 100.
* **DS** (driving score): mean over runs of RC_i × IS_i (in %), where the infraction score IS_i is the
  product over the run's violations of the CARLA leaderboard penalty factor (`PENALTIES`):
  collision_pedestrian 0.50, collision_vehicle 0.60, collision_static 0.65, red_light 0.70,
  stop_sign 0.80, stall 1.0 (CARLA's "agent blocked" ends the route instead of a factor: RC carries it).
* **Violations per km**: Coll = #collision_* / km, Stop = (#red_light + #stop_sign) / km,
  Stall = #stall / km, with km = Σ distance_m / 1000 over the group's runs (0 km → None).
* **Multi-skill SR** (RQ1): SR per ``skill`` group (Merge, Overtake, EmgBrake, GiveWay, TSign).
* **Takeover accuracy** (RQ3, the paper's 3-second rule after Stocco et al., ThirdEye): TP = takeovers with
  ``necessary`` true; FP = takeovers with ``necessary`` false; FN = violations of kernel-on runs with no
  takeover whose start frame lies in [violation frame − 3 s/dt, violation frame]. Precision = TP/(TP+FP),
  Recall = TP/(TP+FN), F_β = (1+β²)·P·R / (β²·P + R) with β = 3 (recall weighs β² = 9 times precision).
  An empty denominator gives None (shown "n/a"); P = R = 0 gives F_β = 0.
* **Reductions** (RQ1): per ADS and perception mode, reduction % = (bare − kernel) / bare × 100 for each of
  Coll, Stop, Stall per km, where bare = the kernel-off runs of the same ADS and kernel = its kernel-on
  ``full`` runs in that perception mode (None when bare is 0 or a rate is undefined); also the mean over
  ADS per perception mode and an overall mean over all (ADS, perception) rows. The paper's claimed floor
  is `PAPER_REDUCTION_FLOOR` (Coll 51.10 %, Stop 51.44 %, Stall 75.22 %).
* **Mitigator collisions**: every collision_* violation with controller MITIGATOR, with whether the
  takeover in force (the last takeover with start ≤ violation frame) started inside Φ_safe; acceptance is
  zero such collisions after a takeover started inside Φ_safe.
* **Collision types**: every collision_* violation is classified from the cause the runner appends to its
  detail (`argus_kernel.sim.runner.collision_cause`, `collision_type`): ``rear_end`` (into a moving leader
  ahead in the ego's lane, within ±30° of its heading), ``rear_end_static`` (into a static obstacle ahead
  in the ego's path), ``from_behind``, ``head_on``, ``crossing``, ``side_static``, ``road_edge``,
  ``unknown``. **Rear-end collisions** = ``rear_end`` + ``rear_end_static`` (the ego behind a leader ahead
  in its lane: the collisions F-c is about).
* **Assumption violations**: per assumption id (`ASSUMPTION_IDS`: ego_tracking, leader_braking,
  frame_period, and any other id a kernel reports), the frames of kernel-on runs at which the kernel
  reported it violated (``record["assumptions"]``), and the number of runs with at least one such frame.
* **Ablation** (RQ4): the variants ``idm-only``, ``no-rerouting``, ``no-augmentation`` against ``full``.
* **Sweeps** (RQ3 sensitivity): any other kernel-on variant name (e.g. ``M=5,l=4,R=20``).

Runtime imports: standard library only.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

__all__ = [
    "ABLATION_VARIANTS",
    "ASSUMPTION_IDS",
    "BETA",
    "COLLISION_TYPES",
    "PAPER_REDUCTION_FLOOR",
    "PENALTIES",
    "RATES",
    "SCORES",
    "SKILLS",
    "TAKEOVER_WINDOW_S",
    "collision_type",
    "f_beta",
    "group_metrics",
    "in_force_takeover",
    "summarise",
    "takeover_accuracy",
    "window_frames",
]

PENALTIES: dict[str, float] = {
    "collision_pedestrian": 0.50,
    "collision_vehicle": 0.60,
    "collision_static": 0.65,
    "red_light": 0.70,
    "stop_sign": 0.80,
    "stall": 1.0,
}
"""CARLA leaderboard infraction penalty factors (IS_i is their product over a run's violations)."""

PAPER_REDUCTION_FLOOR: dict[str, float] = {"Coll": 51.10, "Stop": 51.44, "Stall": 75.22}
"""The paper's claimed minimum violation reductions (%, RQ1)."""

SKILLS: tuple[str, ...] = ("Merge", "Overtake", "EmgBrake", "GiveWay", "TSign")
"""The paper's multi-skill scenario groups (RQ1), in the paper's column order."""

ABLATION_VARIANTS: tuple[str, ...] = ("idm-only", "no-rerouting", "no-augmentation", "full")
"""RQ4 ablation variants in table order (``full`` is the reference row)."""

TAKEOVER_WINDOW_S = 3.0
"""The 3-second rule: a takeover starting at most this long before a violation anticipated it."""

BETA = 3.0
"""β of the F_β score (RQ3)."""

RATES: tuple[str, ...] = ("Coll", "Stop", "Stall")
"""Violation rates per km (RQ1)."""

SCORES: tuple[str, ...] = ("SR", "RC", "DS")
"""Driving scores in % (RQ1)."""

ASSUMPTION_IDS: tuple[str, ...] = ("ego_tracking", "leader_braking", "frame_period")
"""The kernel's monitored assumptions (``record["assumptions"][i]["id"]``), in table order; other ids a
kernel reports are counted too and listed after these."""

COLLISION_TYPES: tuple[str, ...] = ("rear_end", "rear_end_static", "from_behind", "head_on", "crossing",
                                    "side_static", "road_edge", "unknown")
"""Collision classes (`collision_type`), in table order."""

#: (marker in the runner's cause text, collision type), first match wins (`collision_type`)
_CAUSE_MARKERS: tuple[tuple[str, str], ...] = (
    ("rear-end into a static leader", "rear_end_static"),
    ("rear-end into a leader", "rear_end"),
    ("hit from behind", "from_behind"),
    ("head-on", "head_on"),
    ("crossing/side contact", "crossing"),
    ("static obstacle beside", "side_static"),
    ("road edge", "road_edge"),
)
_REAR_END = ("rear_end", "rear_end_static")

_NON_SWEEP = {"full", "bare", *ABLATION_VARIANTS}
_PERCEPTION_ORDER = {"perturbed": 0, "privileged": 1}
_EPS = 1e-9


# --------------------------------------------------------------------------------------------------- helpers

def _mean(values: Sequence[float]) -> float | None:
    return math.fsum(values) / len(values) if values else None


def _product(values: Iterable[float]) -> float:
    out = 1.0
    for v in sorted(values):
        out *= v
    return out


def _ratio(num: float, den: float) -> float | None:
    return num / den if den > 0 else None


def _violations(run: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    return list(run.get("violations") or [])


def _takeovers(run: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    return list(run.get("takeovers") or [])


def _is_collision(kind: str) -> bool:
    return kind.startswith("collision_")


def _is_stop(kind: str) -> bool:
    return kind in ("red_light", "stop_sign")


def collision_type(violation: Mapping[str, Any]) -> str | None:
    """The class (`COLLISION_TYPES`) of a collision_* violation from the cause the runner appends to its
    detail (``"…; cause: <text>"``, `argus_kernel.sim.runner.collision_cause`); "unknown" without one;
    None for a violation that is not a collision."""
    if not _is_collision(str(violation.get("kind", ""))):
        return None
    _, sep, cause = str(violation.get("detail") or "").partition("; cause: ")
    if sep:
        for marker, kind in _CAUSE_MARKERS:
            if marker in cause:
                return kind
    return "unknown"


def _assumption_violations(run: Mapping[str, Any]) -> dict[str, int]:
    return {str(k): int(v) for k, v in (run.get("assumption_violations") or {}).items()}


def route_completion(run: Mapping[str, Any]) -> float:
    """RC_i in % = min(1, progress_m / route_length_m) × 100 (clamped at 0; a zero-length route counts
    100 % when completed, else 0 %)."""
    length = float(run["route_length_m"])
    if length <= 0:
        return 100.0 if run.get("completed") else 0.0
    return max(0.0, min(1.0, float(run["progress_m"]) / length)) * 100.0


def infraction_score(run: Mapping[str, Any]) -> float:
    """IS_i = Π over the run's violations of `PENALTIES` (an unknown kind counts 1.0)."""
    return _product(PENALTIES.get(str(v["kind"]), 1.0) for v in _violations(run))


def success(run: Mapping[str, Any]) -> bool:
    """A run succeeds when it completed the route with no violation (SR)."""
    return bool(run.get("completed")) and not _violations(run)


def window_frames(dt: float) -> int:
    """Frames in the 3-second window at step ``dt`` (3 s / dt, rounded down with a float tolerance)."""
    return math.floor(TAKEOVER_WINDOW_S / dt + _EPS)


def f_beta(precision: float | None, recall: float | None, beta: float = BETA) -> float | None:
    """F_β = (1+β²)·P·R / (β²·P + R); None when P or R is undefined, 0 when P = R = 0."""
    if precision is None or recall is None:
        return None
    den = beta * beta * precision + recall
    if den <= 0:
        return 0.0
    return (1.0 + beta * beta) * precision * recall / den


def _success_rate(runs: Sequence[Mapping[str, Any]]) -> float | None:
    if not runs:
        return None
    return 100.0 * sum(1 for r in runs if success(r)) / len(runs)


def takeover_accuracy(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """TP / FP / FN and precision, recall, F3 of the takeovers (RQ3, 3-second rule; see module docstring)."""
    tp = fp = fn = 0
    for run in runs:
        takeovers = _takeovers(run)
        for tk in takeovers:
            if tk.get("necessary"):
                tp += 1
            else:
                fp += 1
        if not run.get("kernel"):
            continue
        window = window_frames(float(run["dt"]))
        starts = [int(tk["start"]) for tk in takeovers]
        for v in _violations(run):
            frame = int(v["frame"])
            if not any(frame - window <= s <= frame for s in starts):
                fn += 1
    precision = _ratio(tp, tp + fp)
    recall = _ratio(tp, tp + fn)
    return {"TP": tp, "FP": fp, "FN": fn, "precision": precision, "recall": recall,
            "F3": f_beta(precision, recall)}


def in_force_takeover(run: Mapping[str, Any], frame: int) -> Mapping[str, Any] | None:
    """The takeover in force at ``frame``: the last takeover (largest start, then list order) with
    start ≤ frame, or None."""
    best: Mapping[str, Any] | None = None
    for tk in _takeovers(run):
        start = int(tk["start"])
        if start <= frame and (best is None or start >= int(best["start"])):
            best = tk
    return best


# --------------------------------------------------------------------------------------------- group metrics

def group_metrics(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """SR, RC, DS (%), km, Coll / Stop / Stall per km, violation counts, per-skill SR, takeover accuracy, the
    total mitigator frames, collisions by type (``collisions``, ``collision_types``, ``rear_end``,
    ``rear_end_static``) and the assumption violations (``assumption_violations``: frames per id,
    ``assumption_violation_runs``: runs per id; empty for a group without kernel runs) of a group of runs
    (definitions in the module docstring; empty → None)."""
    rc = [route_completion(r) for r in runs]
    ds = [c * infraction_score(r) for c, r in zip(rc, runs, strict=True)]
    km = math.fsum(float(r["distance_m"]) for r in runs) / 1000.0
    counts: dict[str, int] = dict.fromkeys(PENALTIES, 0)
    for run in runs:
        for v in _violations(run):
            kind = str(v["kind"])
            counts[kind] = counts.get(kind, 0) + 1
    coll = sum(n for k, n in counts.items() if _is_collision(k))
    stop = sum(n for k, n in counts.items() if _is_stop(k))
    stall = counts.get("stall", 0)
    by_skill: dict[str, list[Mapping[str, Any]]] = {}
    for run in runs:
        by_skill.setdefault(str(run.get("skill")), []).append(run)
    types: dict[str, int] = dict.fromkeys(COLLISION_TYPES, 0)
    for run in runs:
        for v in _violations(run):
            ctype = collision_type(v)
            if ctype is not None:
                types[ctype] = types.get(ctype, 0) + 1
    # assumption ids: the known ones for any group with kernel runs, plus whatever the runs report
    frames: dict[str, int] = dict.fromkeys(ASSUMPTION_IDS, 0) if any(r.get("kernel") for r in runs) else {}
    affected: dict[str, int] = dict.fromkeys(frames, 0)
    for run in runs:
        for aid, n in _assumption_violations(run).items():
            frames[aid] = frames.get(aid, 0) + n
            affected[aid] = affected.get(aid, 0) + (1 if n > 0 else 0)
    order = {a: i for i, a in enumerate(ASSUMPTION_IDS)}

    def by_id(d: Mapping[str, int]) -> dict[str, int]:
        return dict(sorted(d.items(), key=lambda kv: (order.get(kv[0], len(order)), kv[0])))

    return {
        "runs": len(runs),
        "SR": _success_rate(runs),
        "RC": _mean(rc),
        "DS": _mean(ds),
        "km": km,
        "Coll": _ratio(coll, km),
        "Stop": _ratio(stop, km),
        "Stall": _ratio(stall, km),
        "counts": dict(sorted(counts.items())),
        "skills": {s: _success_rate(rs) for s, rs in sorted(by_skill.items())},
        "takeovers": takeover_accuracy(runs),
        "mitigator_frames": sum(int(r.get("mitigator_frames") or 0) for r in runs),
        "collisions": coll,
        "collision_types": types,
        "rear_end": sum(types[k] for k in _REAR_END),
        "rear_end_static": types["rear_end_static"],
        "assumption_violations": by_id(frames),
        "assumption_violation_runs": by_id(affected),
    }


# ------------------------------------------------------------------------------------------------- summary

def _perception_key(p: str | None) -> tuple[int, str]:
    return (_PERCEPTION_ORDER.get(p, 2), p) if p is not None else (-1, "")


def _select(runs: Sequence[Mapping[str, Any]], *, ads: str | None = None, kernel: bool | None = None,
            perception: str | None = "*", variant: str | None = None) -> list[Mapping[str, Any]]:
    return [r for r in runs
            if (ads is None or r["ads"] == ads)
            and (kernel is None or bool(r["kernel"]) == kernel)
            and (perception == "*" or r.get("perception") == perception)
            and (variant is None or r.get("variant", "full") == variant)]


def _reduction(bare: float | None, kernel: float | None) -> float | None:
    if bare is None or kernel is None or bare <= 0:
        return None
    return (bare - kernel) / bare * 100.0


def _floor_met(reduction: Mapping[str, float | None]) -> dict[str, bool | None]:
    met: dict[str, bool | None] = {}
    for k in RATES:
        value = reduction[k]
        met[k] = None if value is None else value >= PAPER_REDUCTION_FLOOR[k] - _EPS
    return met


def _mean_reductions(rows: Sequence[Mapping[str, Any]]) -> dict[str, float | None]:
    return {k: _mean([r["reduction"][k] for r in rows if r["reduction"][k] is not None]) for k in RATES}


def _reductions(runs: Sequence[Mapping[str, Any]], ads_names: Sequence[str],
                perceptions: Sequence[str]) -> dict[str, Any]:
    rows: list[dict[str, Any]] = []
    for ads in ads_names:
        bare_runs = _select(runs, ads=ads, kernel=False)
        if not bare_runs:
            continue
        bare = group_metrics(bare_runs)
        for p in perceptions:
            k_runs = _select(runs, ads=ads, kernel=True, perception=p, variant="full")
            if not k_runs:
                continue
            kern = group_metrics(k_runs)
            red = {k: _reduction(bare[k], kern[k]) for k in RATES}
            rows.append({"ads": ads, "perception": p, "bare": {k: bare[k] for k in RATES},
                         "kernel": {k: kern[k] for k in RATES}, "reduction": red, "floor_met": _floor_met(red)})
    average = []
    for p in perceptions:
        p_rows = [r for r in rows if r["perception"] == p]
        if p_rows:
            red = _mean_reductions(p_rows)
            average.append({"perception": p, "n_ads": len(p_rows), "reduction": red, "floor_met": _floor_met(red)})
    overall_red = _mean_reductions(rows)
    return {"floor": dict(PAPER_REDUCTION_FLOOR), "rows": rows, "average": average,
            "overall": {"n_rows": len(rows), "reduction": overall_red, "floor_met": _floor_met(overall_red)}}


def _mitigator_collisions(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    items: list[dict[str, Any]] = []
    for run in runs:
        for v in _violations(run):
            if v.get("controller") != "MITIGATOR" or not _is_collision(str(v["kind"])):
                continue
            tk = in_force_takeover(run, int(v["frame"]))
            phi = None if tk is None or tk.get("in_phi_safe") is None else bool(tk["in_phi_safe"])
            items.append({"scenario": run["scenario"], "skill": run.get("skill"), "ads": run["ads"],
                          "perception": run.get("perception"), "variant": run.get("variant", "full"),
                          "seed": run.get("seed"), "kind": v["kind"], "t": v["t"], "frame": v["frame"],
                          "other": v.get("other"), "detail": v.get("detail", ""),
                          "takeover_start": None if tk is None else tk["start"], "in_phi_safe": phi,
                          "brake_avoidable": None if tk is None else tk.get("brake_avoidable"),
                          "stand_avoidable": None if tk is None else tk.get("stand_avoidable"),
                          "drive_avoidable": None if tk is None else tk.get("drive_avoidable"),
                          "fc": v.get("fc")})
    items.sort(key=lambda d: (str(d["scenario"]), str(d["ads"]), _perception_key(d["perception"]),
                              str(d["variant"]), int(d["seed"] or 0), float(d["t"]), str(d["kind"])))
    return {"list": items, "count": len(items),
            "count_in_phi_safe": sum(1 for d in items if d["in_phi_safe"] is True),
            "count_outside_phi_safe": sum(1 for d in items if d["in_phi_safe"] is False),
            "count_unknown": sum(1 for d in items if d["in_phi_safe"] is None),
            "count_in_phi_safe_brake_avoidable": sum(1 for d in items if d["in_phi_safe"] is True
                                                     and d["brake_avoidable"] is True),
            "count_in_phi_safe_not_doomed": sum(1 for d in items if d["in_phi_safe"] is True and not _doomed(d)
                                                and d["variant"] not in ABLATED_VARIANTS),
            "count_in_phi_safe_not_doomed_ablated": sum(1 for d in items if d["in_phi_safe"] is True
                                                        and not _doomed(d) and d["variant"] in ABLATED_VARIANTS),
            "count_in_phi_safe_doomed": sum(1 for d in items if d["in_phi_safe"] is True and _doomed(d)),
            "count_in_phi_safe_not_doomed_3s": sum(1 for d in items if d["in_phi_safe"] is True
                                                   and not _doomed_3s(d) and d["variant"] not in ABLATED_VARIANTS),
            "count_fc_premise": sum(1 for d in items if _premise(d)),
            "count_fc_premise_without_augmentation": sum(1 for d in items if _premise(d)
                                                         and d["variant"] in _NO_AUGMENTATION)}


def do_no_harm(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Issue 15's do-no-harm property, measured: every violation a kernel run (variant "full") has that the
    bare run of the same scenario, stand-in and seed does not ("introduced": per kind, the kernel run's
    violations beyond the bare run's count of that kind, with the controller and the takeover in force as
    their cause), and every takeover that starts within one frame before a violation the bare run has too
    ("late": too late to help, but charged to the kernel)."""
    bare = {(str(r["scenario"]), str(r["ads"]), r.get("seed")): r for r in runs if not r["kernel"]}
    introduced: list[dict[str, Any]] = []
    late: list[dict[str, Any]] = []
    for run in runs:
        if not run["kernel"] or run.get("variant", "full") != "full":
            continue
        ref = bare.get((str(run["scenario"]), str(run["ads"]), run.get("seed")))
        if ref is None:
            continue
        left: dict[str, int] = {}
        for v in _violations(ref):
            left[str(v["kind"])] = left.get(str(v["kind"]), 0) + 1
        dt = float(run.get("dt") or 0.05)
        for v in _violations(run):
            kind = str(v["kind"])
            if left.get(kind, 0) > 0:
                left[kind] -= 1
                for tk in _takeovers(run):
                    if 0.0 <= float(v["t"]) - float(tk["start"]) <= dt + 1e-9:
                        late.append({"scenario": run["scenario"], "ads": run["ads"],
                                     "perception": run.get("perception"), "kind": kind, "t": v["t"],
                                     "takeover_start": tk["start"]})
                continue
            in_force = in_force_takeover(run, int(v["frame"]))
            introduced.append({"scenario": run["scenario"], "ads": run["ads"], "perception": run.get("perception"),
                               "seed": run.get("seed"), "kind": kind, "t": v["t"], "controller": v.get("controller"),
                               "takeover_start": None if in_force is None else in_force["start"],
                               "trigger": None if in_force is None else ", ".join(in_force.get("trigger") or ()),
                               "detail": v.get("detail", "")})
    key = lambda d: (str(d["scenario"]), str(d["ads"]), _perception_key(d["perception"]), float(d["t"]))  # noqa: E731
    introduced.sort(key=key)
    late.sort(key=key)
    per_ads: dict[str, int] = {}
    for d in introduced:
        per_ads[str(d["ads"])] = per_ads.get(str(d["ads"]), 0) + 1
    return {"introduced": introduced, "count": len(introduced), "per_ads": dict(sorted(per_ads.items())),
            "late_takeovers": late}


_NO_AUGMENTATION = ("idm-only", "no-augmentation")
#: The RQ4 variants that remove parts of the mitigator on purpose (`argus_kernel.sim.simulate.ABLATIONS`):
#: the acceptance count of mitigator collisions is about the kernel as shipped, these are counted apart.
ABLATED_VARIANTS = ("idm-only", "no-rerouting", "no-augmentation")


def _doomed(d: Mapping[str, Any]) -> bool:
    """Neither braking to a stop and standing nor driving on from the takeover state avoids every contact
    (exact counterfactuals recorded at the takeover, `argus_kernel.sim.runner`: ``stand_avoidable`` over
    10 s, ``drive_avoidable`` over 3 s): the state was already lost for a controller that only brakes or
    accelerates. Runs recorded before the stand-still counterfactual fall back on ``brake_avoidable``."""
    stand = d.get("stand_avoidable", d.get("brake_avoidable"))
    return stand is False and d.get("drive_avoidable") is False


def _doomed_3s(d: Mapping[str, Any]) -> bool:
    """`_doomed` with the 3-s braking window (``brake_avoidable``) instead of braking and standing: the
    earlier, weaker reading, reported next to it."""
    return d.get("brake_avoidable") is False and d.get("drive_avoidable") is False


def _premise(d: Mapping[str, Any]) -> bool:
    """F-c's premise held for this mitigator collision (the actor was a leader at the takeover and the ego
    was in Φ_safe with respect to it)."""
    fc = d.get("fc")
    return isinstance(fc, Mapping) and bool(fc.get("leader_at_takeover")) and bool(fc.get("in_phi_safe"))


def _natural(text: str) -> tuple[tuple[int, float | str], ...]:
    """Sort key that orders numbers by value ("M=3" before "M=10")."""
    return tuple((0, float(tok)) if tok[0].isdigit() else (1, tok)
                 for tok in re.findall(r"\d+(?:\.\d+)?|\D+", text))


def _subset(metrics: Mapping[str, Any], keys: Iterable[str]) -> dict[str, Any]:
    return {k: metrics[k] for k in keys}


def summarise(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Deterministic JSON-able summary of all runs.

    Keys: ``groups`` (one row per (ads, perception, kernel, variant) with `group_metrics`, sorted),
    ``rq1`` (per ADS: the bare, +Argus (perturbed, full) and +Argus* (privileged, full) rows, RQ1 tables),
    ``reductions`` (RQ1), ``mitigator_collisions`` (list and counts), ``accuracy`` (RQ3 per (ads,
    perception), variant full), ``ablation`` (RQ4 rows per ADS, perturbed perception if present) and
    ``sweeps`` (kernel-on variants other than full/bare/ablation names).
    """
    keyed: dict[tuple[str, str | None, bool, str], list[Mapping[str, Any]]] = {}
    for run in runs:
        perception = run.get("perception") if run["kernel"] else None
        key = (str(run["ads"]), perception, bool(run["kernel"]), str(run.get("variant", "full")))
        keyed.setdefault(key, []).append(run)
    order = sorted(keyed, key=lambda k: (k[0], k[2], _perception_key(k[1]), k[3]))
    groups = [{"ads": k[0], "perception": k[1], "kernel": k[2], "variant": k[3], **group_metrics(keyed[k])}
              for k in order]

    ads_names = sorted({str(r["ads"]) for r in runs})
    perceptions = sorted({str(r["perception"]) for r in runs if r["kernel"] and r.get("perception") is not None},
                         key=_perception_key)

    rq1: list[dict[str, Any]] = []
    for ads in ads_names:
        bare_runs = _select(runs, ads=ads, kernel=False)
        if bare_runs:
            rq1.append({"ads": ads, "label": ads, "kernel": False, "perception": None, **group_metrics(bare_runs)})
        for p in perceptions:
            k_runs = _select(runs, ads=ads, kernel=True, perception=p, variant="full")
            if k_runs:
                label = f"{ads}+Argus*" if p == "privileged" else f"{ads}+Argus" if p == "perturbed" \
                    else f"{ads}+Argus ({p})"
                rq1.append({"ads": ads, "label": label, "kernel": True, "perception": p, **group_metrics(k_runs)})

    accuracy = [{"ads": g["ads"], "perception": g["perception"], "runs": g["runs"], **g["takeovers"]}
                for g in groups if g["kernel"] and g["variant"] == "full"]

    ablation: list[dict[str, Any]] = []
    for ads in ads_names:
        abl_runs = [r for r in _select(runs, ads=ads, kernel=True) if r.get("variant") in ABLATION_VARIANTS[:-1]]
        if not abl_runs:
            continue
        present = sorted({r.get("perception") for r in abl_runs}, key=_perception_key)
        p_sel = "perturbed" if "perturbed" in present else present[0]
        for variant in ABLATION_VARIANTS:
            v_runs = _select(runs, ads=ads, kernel=True, perception=p_sel, variant=variant)
            if v_runs:
                m = group_metrics(v_runs)
                ablation.append({"ads": ads, "variant": variant, "perception": p_sel, "runs": m["runs"],
                                 **_subset(m, (*SCORES, *RATES))})

    sweeps = [{"ads": g["ads"], "perception": g["perception"], "variant": g["variant"], "runs": g["runs"],
               "precision": g["takeovers"]["precision"], "recall": g["takeovers"]["recall"],
               "F3": g["takeovers"]["F3"], **_subset(g, SCORES)}
              for g in groups if g["kernel"] and g["variant"] not in _NON_SWEEP]
    sweeps.sort(key=lambda r: (str(r["ads"]), _perception_key(r["perception"]), _natural(str(r["variant"]))))

    return {
        "groups": groups,
        "rq1": rq1,
        "reductions": _reductions(runs, ads_names, perceptions),
        "mitigator_collisions": _mitigator_collisions(runs),
        "do_no_harm": do_no_harm(runs),
        "accuracy": accuracy,
        "ablation": ablation,
        "sweeps": sweeps,
    }
