"""The paper's evaluation metrics (argus_kernel.sim.metrics) on hand-built run results, and a smoke test of the
report writer. Every expected number is computed by hand in the test from the paper's definitions."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from argus_kernel.sim import metrics
from argus_kernel.sim.metrics import (
    PAPER_REDUCTION_FLOOR,
    PENALTIES,
    f_beta,
    group_metrics,
    summarise,
    takeover_accuracy,
)
from argus_kernel.sim.report import write_report
from argus_kernel.sim.tables import markdown


def viol(kind: str, frame: int = 100, *, dt: float = 0.05, controller: str = "ADS",
         other: str | None = None) -> dict[str, Any]:
    return {"kind": kind, "t": frame * dt, "frame": frame, "controller": controller, "other": other, "detail": ""}


def tko(start: int, *, necessary: bool = True, in_phi_safe: bool | None = True,
        end: int | None = None, brake: bool | None = True, drive: bool | None = True,
        stand: bool | None = None) -> dict[str, Any]:
    return {"start": start, "end": end, "trigger": ["collision"], "in_phi_safe": in_phi_safe,
            "brake_avoidable": brake, "stand_avoidable": brake if stand is None else stand,
            "drive_avoidable": drive, "necessary": necessary, "counterfactual": None}


def run(*, scenario: str = "s1", skill: str = "Merge", ads: str = "A", kernel: bool = True,
        perception: str | None = "perturbed", variant: str | None = None, seed: int = 0, dt: float = 0.05,
        route: float = 100.0, progress: float = 100.0, distance: float = 100.0, completed: bool = True,
        violations: list[dict[str, Any]] | None = None, takeovers: list[dict[str, Any]] | None = None,
        mitigator_frames: int = 0) -> dict[str, Any]:
    return {
        "scenario": scenario, "skill": skill, "ads": ads, "perception": perception if kernel else None,
        "kernel": kernel, "variant": variant if variant is not None else ("full" if kernel else "bare"),
        "seed": seed, "dt": dt, "frames": 400, "route_length_m": route, "progress_m": progress,
        "distance_m": distance, "completed": completed,
        "end_reason": "completed" if completed else "timeout",
        "violations": violations or [], "takeovers": takeovers or [], "mitigator_frames": mitigator_frames,
        "trace": {"t": [], "x": [], "y": [], "heading": [], "speed": [], "controller": []},
        "actors": {}, "map": {"boundaries": [], "lanes": [], "route": [], "signals": []},
        "timing": {"wall_s": 0.0, "kernel_ms_mean": None, "kernel_ms_max": None},
    }


# ----------------------------------------------------------------------------------------- SR / RC / DS

def test_penalty_constants_are_the_carla_factors() -> None:
    assert PENALTIES == {"collision_pedestrian": 0.50, "collision_vehicle": 0.60, "collision_static": 0.65,
                         "red_light": 0.70, "stop_sign": 0.80, "stall": 1.0}
    assert PAPER_REDUCTION_FLOOR == {"Coll": 51.10, "Stop": 51.44, "Stall": 75.22}


def test_sr_rc_ds_with_collision_and_stop_sign_penalties() -> None:
    runs = [
        # completed, full route, one vehicle collision: RC 100, IS 0.6 → DS 60, not a success
        run(route=100.0, progress=100.0, completed=True, violations=[viol("collision_vehicle")]),
        # timed out at half the route, ran a stop sign: RC 50, IS 0.8 → DS 40
        run(route=200.0, progress=100.0, completed=False, violations=[viol("stop_sign")]),
    ]
    m = group_metrics(runs)
    assert m["runs"] == 2
    assert m["SR"] == pytest.approx(0.0)
    assert m["RC"] == pytest.approx((100.0 + 50.0) / 2)           # 75
    assert m["DS"] == pytest.approx((100.0 * 0.6 + 50.0 * 0.8) / 2)  # (60 + 40) / 2 = 50
    assert m["counts"]["collision_vehicle"] == 1
    assert m["counts"]["stop_sign"] == 1

    # add a clean completed run whose progress overshoots the route: RC clamps to 100, DS 100, success
    runs.append(run(route=200.0, progress=250.0, completed=True))
    m = group_metrics(runs)
    assert m["SR"] == pytest.approx(100.0 / 3)
    assert m["RC"] == pytest.approx((100.0 + 50.0 + 100.0) / 3)
    assert m["DS"] == pytest.approx((60.0 + 40.0 + 100.0) / 3)


def test_penalties_multiply_within_a_run_and_stall_costs_nothing() -> None:
    r = run(route=100.0, progress=80.0, completed=False,
            violations=[viol("collision_vehicle"), viol("stop_sign"), viol("stall")])
    m = group_metrics([r])
    assert m["RC"] == pytest.approx(80.0)
    assert m["DS"] == pytest.approx(80.0 * 0.6 * 0.8 * 1.0)  # 38.4
    assert m["SR"] == pytest.approx(0.0)
    # completed but with a violation is not a success
    assert group_metrics([run(completed=True, violations=[viol("stall")])])["SR"] == pytest.approx(0.0)
    assert group_metrics([run(completed=True)])["SR"] == pytest.approx(100.0)


def test_per_km_rates() -> None:
    runs = [
        run(distance=1500.0, violations=[viol("collision_vehicle"), viol("red_light"), viol("stall")]),
        run(distance=500.0, violations=[viol("collision_pedestrian"), viol("stop_sign")]),
    ]
    m = group_metrics(runs)
    assert m["km"] == pytest.approx(2.0)
    assert m["Coll"] == pytest.approx(2 / 2.0)   # 2 collisions over 2 km
    assert m["Stop"] == pytest.approx(2 / 2.0)   # red light + stop sign
    assert m["Stall"] == pytest.approx(1 / 2.0)
    zero = group_metrics([run(distance=0.0, violations=[viol("collision_static")])])
    assert zero["km"] == 0.0
    assert zero["Coll"] is None and zero["Stop"] is None and zero["Stall"] is None


def test_multi_skill_success_rate() -> None:
    runs = [run(skill="Merge"), run(skill="Merge", violations=[viol("collision_vehicle")]),
            run(skill="TSign"), run(skill="EmgBrake", completed=False)]
    m = group_metrics(runs)
    assert m["skills"] == {"EmgBrake": pytest.approx(0.0), "Merge": pytest.approx(50.0),
                           "TSign": pytest.approx(100.0)}
    assert m["SR"] == pytest.approx(200.0 / 4)


# ------------------------------------------------------------------------------------ takeover accuracy

def test_f_beta_symmetric_and_asymmetric() -> None:
    # TP=3, FP=1, FN=1: P = 3/4, R = 3/4, F3 = 10 · 0.5625 / (9 · 0.75 + 0.75) = 5.625 / 7.5 = 0.75
    assert f_beta(0.75, 0.75) == pytest.approx(0.75)
    # P = 0.5, R = 1: F3 = 10 · 0.5 / (4.5 + 1) = 5 / 5.5
    assert f_beta(0.5, 1.0) == pytest.approx(5.0 / 5.5)
    # P = 1, R = 0.25: F3 = 10 · 0.25 / (9 + 0.25) = 2.5 / 9.25 (recall dominates)
    assert f_beta(1.0, 0.25) == pytest.approx(2.5 / 9.25)
    assert f_beta(None, 0.5) is None
    assert f_beta(0.5, None) is None
    assert f_beta(0.0, 0.0) == 0.0


def test_takeover_accuracy_counts_tp_fp_fn() -> None:
    r = run(takeovers=[tko(100), tko(200), tko(300), tko(400, necessary=False)],
            violations=[viol("collision_vehicle", 320),   # takeover at 300 within 60 frames: not an FN
                        viol("collision_vehicle", 1000)])  # nothing in [940, 1000]: FN
    acc = takeover_accuracy([r])
    assert (acc["TP"], acc["FP"], acc["FN"]) == (3, 1, 1)
    assert acc["precision"] == pytest.approx(0.75)
    assert acc["recall"] == pytest.approx(0.75)
    assert acc["F3"] == pytest.approx(0.75)


def test_takeover_accuracy_asymmetric() -> None:
    # TP=1, FP=0, FN=3 → P = 1, R = 1/4, F3 = 10 · 0.25 / 9.25
    r = run(takeovers=[tko(50)], violations=[viol("collision_vehicle", 500), viol("red_light", 800),
                                            viol("stall", 1200)])
    acc = group_metrics([r])["takeovers"]
    assert (acc["TP"], acc["FP"], acc["FN"]) == (1, 0, 3)
    assert acc["precision"] == pytest.approx(1.0)
    assert acc["recall"] == pytest.approx(0.25)
    assert acc["F3"] == pytest.approx(2.5 / 9.25)


def test_takeover_accuracy_undefined_is_none() -> None:
    acc = takeover_accuracy([run()])
    assert (acc["TP"], acc["FP"], acc["FN"]) == (0, 0, 0)
    assert acc["precision"] is None and acc["recall"] is None and acc["F3"] is None
    # only an unanticipated violation: P undefined, R = 0
    acc = takeover_accuracy([run(violations=[viol("collision_vehicle", 10)])])
    assert acc["FN"] == 1 and acc["precision"] is None and acc["recall"] == 0.0 and acc["F3"] is None


def test_three_second_window_edge() -> None:
    # dt = 0.05 s → 3 s = 60 frames: a takeover at frame 140 anticipates a violation at 200, 139 does not
    at_edge = run(dt=0.05, takeovers=[tko(140)], violations=[viol("collision_vehicle", 200)])
    past_edge = run(dt=0.05, takeovers=[tko(139)], violations=[viol("collision_vehicle", 200)])
    after = run(dt=0.05, takeovers=[tko(201)], violations=[viol("collision_vehicle", 200)])
    same_frame = run(dt=0.05, takeovers=[tko(200)], violations=[viol("collision_vehicle", 200)])
    assert takeover_accuracy([at_edge])["FN"] == 0
    assert takeover_accuracy([past_edge])["FN"] == 1
    assert takeover_accuracy([after])["FN"] == 1
    assert takeover_accuracy([same_frame])["FN"] == 0
    # dt = 0.1 s → 30 frames
    assert takeover_accuracy([run(dt=0.1, takeovers=[tko(70)], violations=[viol("stall", 100)])])["FN"] == 0
    assert takeover_accuracy([run(dt=0.1, takeovers=[tko(69)], violations=[viol("stall", 100)])])["FN"] == 1
    assert metrics.window_frames(0.05) == 60


def test_bare_runs_have_no_false_negatives() -> None:
    bare = run(kernel=False, violations=[viol("collision_vehicle", 100)])
    assert takeover_accuracy([bare])["FN"] == 0


# ------------------------------------------------------------------------------------------- reductions

def _reduction_runs() -> list[dict[str, Any]]:
    return [
        # ADS A bare: 2 km, 4 collisions, 2 stop violations, 2 stalls → Coll 2, Stop 1, Stall 1 per km
        run(ads="A", kernel=False, distance=2000.0,
            violations=[viol("collision_vehicle")] * 4 + [viol("red_light"), viol("stop_sign")] + [viol("stall")] * 2),
        # A + Argus (perturbed): 2 km, 1 collision, 1 stop → 0.5, 0.5, 0 → reductions 75, 50, 100
        run(ads="A", perception="perturbed", distance=2000.0,
            violations=[viol("collision_static"), viol("red_light")]),
        # A + Argus* (privileged): 2 km clean → 100, 100, 100
        run(ads="A", perception="privileged", distance=2000.0),
        # ADS B bare: 1 km, 2 collisions, nothing else → Coll 2, Stop 0, Stall 0
        run(ads="B", kernel=False, distance=1000.0, violations=[viol("collision_vehicle")] * 2),
        # B + Argus: 1 km, 2 collisions → reduction 0; Stop/Stall undefined (bare 0)
        run(ads="B", perception="perturbed", distance=1000.0, violations=[viol("collision_pedestrian")] * 2),
    ]


def test_reductions_per_ads_average_and_floor() -> None:
    red = summarise(_reduction_runs())["reductions"]
    rows = {(r["ads"], r["perception"]): r for r in red["rows"]}
    assert set(rows) == {("A", "perturbed"), ("A", "privileged"), ("B", "perturbed")}
    a = rows[("A", "perturbed")]
    assert a["bare"] == {"Coll": pytest.approx(2.0), "Stop": pytest.approx(1.0), "Stall": pytest.approx(1.0)}
    assert a["reduction"]["Coll"] == pytest.approx(75.0)
    assert a["reduction"]["Stop"] == pytest.approx(50.0)
    assert a["reduction"]["Stall"] == pytest.approx(100.0)
    assert a["floor_met"] == {"Coll": True, "Stop": False, "Stall": True}
    b = rows[("B", "perturbed")]
    assert b["reduction"]["Coll"] == pytest.approx(0.0)
    assert b["reduction"]["Stop"] is None and b["reduction"]["Stall"] is None
    assert b["floor_met"] == {"Coll": False, "Stop": None, "Stall": None}

    avg = {r["perception"]: r for r in red["average"]}
    assert avg["perturbed"]["reduction"]["Coll"] == pytest.approx((75.0 + 0.0) / 2)
    assert avg["perturbed"]["reduction"]["Stop"] == pytest.approx(50.0)   # only A is defined
    assert avg["perturbed"]["reduction"]["Stall"] == pytest.approx(100.0)
    assert avg["perturbed"]["floor_met"]["Coll"] is False
    assert avg["privileged"]["reduction"] == {k: pytest.approx(100.0) for k in ("Coll", "Stop", "Stall")}
    overall = red["overall"]["reduction"]
    assert overall["Coll"] == pytest.approx((75.0 + 100.0 + 0.0) / 3)
    assert overall["Stop"] == pytest.approx((50.0 + 100.0) / 2)
    assert overall["Stall"] == pytest.approx(100.0)
    assert red["overall"]["floor_met"] == {"Coll": True, "Stop": True, "Stall": True}


def test_reduction_none_when_bare_is_zero() -> None:
    runs = [run(ads="C", kernel=False, distance=1000.0), run(ads="C", distance=1000.0,
                                                            violations=[viol("collision_vehicle")])]
    row = summarise(runs)["reductions"]["rows"][0]
    assert row["bare"]["Coll"] == 0.0
    assert row["kernel"]["Coll"] == pytest.approx(1.0)
    assert row["reduction"] == {"Coll": None, "Stop": None, "Stall": None}
    assert "n/a" in markdown(summarise(runs))


# ---------------------------------------------------------------------------------- mitigator collisions

def test_mitigator_collisions_split_by_phi_safe() -> None:
    r1 = run(scenario="s1", takeovers=[tko(10, in_phi_safe=True), tko(50, in_phi_safe=False)],
             violations=[viol("collision_vehicle", 30, controller="MITIGATOR", other="car1"),  # in force: 10 (True)
                         viol("collision_static", 60, controller="MITIGATOR", other="cone"),   # in force: 50 (False)
                         viol("collision_vehicle", 70, controller="ADS"),                      # not the mitigator
                         viol("red_light", 80, controller="MITIGATOR")])                       # not a collision
    r2 = run(scenario="s2", takeovers=[tko(8, in_phi_safe=True)],
             violations=[viol("collision_pedestrian", 5, controller="MITIGATOR")])            # before any takeover
    mc = summarise([r1, r2])["mitigator_collisions"]
    assert mc["count"] == 3
    assert mc["count_in_phi_safe"] == 1
    assert mc["count_outside_phi_safe"] == 1
    assert mc["count_unknown"] == 1
    by_frame = {d["frame"]: d for d in mc["list"]}
    assert by_frame[30]["in_phi_safe"] is True and by_frame[30]["takeover_start"] == 10
    assert by_frame[30]["other"] == "car1"
    assert by_frame[60]["in_phi_safe"] is False and by_frame[60]["takeover_start"] == 50
    assert by_frame[5]["in_phi_safe"] is None and by_frame[5]["takeover_start"] is None
    md = markdown(summarise([r1, r2]))
    assert "inside Φ_safe from a state that was not already lost: **1**" in md
    # a takeover inside Φ_safe from which neither braking nor driving on avoids contact is "lost": listed,
    # counted apart, and not held against the acceptance count; braking alone failing is not enough
    r3 = run(scenario="s3", takeovers=[tko(10, brake=False, drive=False)],
             violations=[viol("collision_vehicle", 30, controller="MITIGATOR", other="crosser")])
    r4 = run(scenario="s4", takeovers=[tko(10, brake=False, drive=True)],
             violations=[viol("collision_vehicle", 30, controller="MITIGATOR", other="car")])
    mc = summarise([r1, r2, r3, r4])["mitigator_collisions"]
    assert (mc["count_in_phi_safe"], mc["count_in_phi_safe_doomed"], mc["count_in_phi_safe_not_doomed"]) == (3, 1, 2)
    md = markdown(summarise([r1, r2, r3, r4]))
    assert "inside Φ_safe from a state that was not already lost: **2**" in md
    assert "of which from a lost state: 1" in md
    # the RQ4 ablation variants remove parts of the mitigator on purpose: counted apart
    r5 = run(scenario="s5", variant="no-augmentation", takeovers=[tko(10)],
             violations=[viol("collision_vehicle", 30, controller="MITIGATOR", other="lead")])
    mc = summarise([r1, r2, r3, r4, r5])["mitigator_collisions"]
    assert (mc["count_in_phi_safe_not_doomed"], mc["count_in_phi_safe_not_doomed_ablated"]) == (2, 1)
    # braking avoids contact for 3 s but the stopped ego is hit where it stands, and driving on fails: lost
    # by the stand-still counterfactual, not by the 3-s reading (reported next to it)
    r6 = run(scenario="s6", takeovers=[tko(10, brake=True, stand=False, drive=False)],
             violations=[viol("collision_vehicle", 30, controller="MITIGATOR", other="drifter")])
    mc = summarise([r1, r2, r3, r4, r6])["mitigator_collisions"]
    assert (mc["count_in_phi_safe_doomed"], mc["count_in_phi_safe_not_doomed"]) == (2, 2)
    assert mc["count_in_phi_safe_not_doomed_3s"] == 3
    assert "With the 3-s braking window instead of braking and standing for 10 s (the earlier reading): 3." in \
        markdown(summarise([r1, r2, r3, r4, r6]))


def test_ablated_variants_are_the_simulate_ablations() -> None:
    from argus_kernel.sim.metrics import ABLATED_VARIANTS
    from argus_kernel.sim.simulate import ABLATIONS
    assert set(ABLATED_VARIANTS) == set(ABLATIONS)


# -------------------------------------------------------------------------------- summary and markdown

def test_summary_tables_and_markdown_sections() -> None:
    runs = _reduction_runs()
    s = summarise(runs)
    assert [(g["ads"], g["kernel"], g["perception"]) for g in s["groups"]] == [
        ("A", False, None), ("A", True, "perturbed"), ("A", True, "privileged"),
        ("B", False, None), ("B", True, "perturbed")]
    assert [r["label"] for r in s["rq1"]] == ["A", "A+Argus", "A+Argus*", "B", "B+Argus"]
    assert s["ablation"] == [] and s["sweeps"] == []
    md = markdown(s)
    assert "## RQ1: resilience" in md and "| A+Argus* |" in md
    assert "75.00 ✓" in md and "50.00 ✗" in md
    assert "RQ4" not in md and "sweeps" not in md.lower()
    # A+Argus: 2 km, Coll 0.5 per km, RC 100, DS = 100 · 0.65 · 0.70 = 45.5
    row = next(r for r in s["rq1"] if r["label"] == "A+Argus")
    assert row["DS"] == pytest.approx(45.5)
    assert "| A+Argus | 1 | 2.00 | 0.00 | 100.00 | 45.50 | 0.50 | 0.50 | 0.00 |" in md


def test_ablation_and_sweeps() -> None:
    runs = [run(ads="A", variant=v, perception=p, violations=vs)
            for v, p, vs in [("full", "perturbed", []), ("idm-only", "perturbed", [viol("collision_vehicle")]),
                             ("no-rerouting", "perturbed", []), ("no-augmentation", "privileged", []),
                             ("no-augmentation", "perturbed", [viol("stop_sign")])]]
    runs.append(run(ads="A", variant="M=5,l=4,R=20", takeovers=[tko(10)]))
    s = summarise(runs)
    assert [(a["variant"], a["perception"]) for a in s["ablation"]] == [
        ("idm-only", "perturbed"), ("no-rerouting", "perturbed"), ("no-augmentation", "perturbed"),
        ("full", "perturbed")]
    assert s["ablation"][0]["DS"] == pytest.approx(60.0)
    assert s["ablation"][2]["DS"] == pytest.approx(80.0)
    assert [sw["variant"] for sw in s["sweeps"]] == ["M=5,l=4,R=20"]
    assert s["sweeps"][0]["precision"] == pytest.approx(1.0)
    md = markdown(s)
    assert "## RQ4: ablation" in md and "## Parameter sweeps" in md
    assert "| A | perturbed | M=5,l=4,R=20 | 1 | 1.000 | 1.000 | 1.000 | 100.00 | 100.00 | 100.00 |" in md


def test_summary_is_order_independent_and_json_able() -> None:
    runs = [*_reduction_runs(), run(ads="A", skill="TSign", seed=3, takeovers=[tko(5)])]
    a = json.dumps(summarise(runs), sort_keys=True)
    b = json.dumps(summarise(list(reversed(runs))), sort_keys=True)
    assert a == b
    assert markdown(summarise(runs)) == markdown(summarise(list(reversed(runs))))


# ------------------------------------------------------------------------------------------------ report

def _traced(r: dict[str, Any]) -> dict[str, Any]:
    n = 20
    ts = [i * 0.25 for i in range(n)]
    r["frames"] = n * 5
    r["trace"] = {"t": ts, "x": [2.0 * t for t in ts], "y": [0.0] * n, "heading": [0.0] * n,
                  "speed": [8.0] * n, "controller": [1 if 8 <= i < 14 else 0 for i in range(n)]}
    r["actors"] = {"car1": {"kind": "VEHICLE", "x": [20.0 + t for t in ts], "y": [3.5] * n, "length": 4.5,
                            "width": 2.0, "heading": [0.0] * n},
                   "cone": {"kind": "STATIC", "x": [30.0], "y": [0.0], "length": 0.5, "width": 0.5, "heading": [0.0]}}
    r["map"] = {"boundaries": [[[0.0, -2.0], [50.0, -2.0]], [[0.0, 5.5], [50.0, 5.5]]],
                "lanes": [[[0.0, 1.75], [50.0, 1.75]]], "route": [[0.0, 0.0], [50.0, 0.0]],
                "signals": [{"id": "st1", "kind": "STOP_SIGN", "x": 45.0, "y": -2.5, "heading": 0.0}]}
    return r


def test_write_report_smoke(tmp_path: Path) -> None:
    runs = [_traced(r) for r in _reduction_runs()]
    runs[1]["takeovers"] = [tko(40, end=70)]
    runs[1]["violations"][0].update({"controller": "MITIGATOR", "frame": 50, "t": 2.5})
    files = write_report(runs, tmp_path / "out", command="python -m argus_kernel.sim --all", plots=True)
    out = tmp_path / "out"
    for name in ("results.json", "runs.jsonl", "results.md", "plots/metrics_rq1.png", "plots/metrics_overall.png",
                 "plots/accuracy.png", "plots/rollout_s1.png"):
        assert files[name] == out / name
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    assert (out / "plots/rollout_s1.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert data["command"] == "python -m argus_kernel.sim --all"
    assert len(data["runs"]) == len(runs)
    assert all("trace" not in r and "actors" not in r and "map" not in r for r in data["runs"])
    assert data["summary"]["mitigator_collisions"]["count_in_phi_safe"] == 1
    lines = (out / "runs.jsonl").read_text(encoding="utf-8").splitlines()
    assert len(lines) == len(runs) and json.loads(lines[0])["trace"]["t"][1] == pytest.approx(0.25)
    md = (out / "results.md").read_text(encoding="utf-8")
    assert "python -m argus_kernel.sim --all" in md and "(plots/rollout_s1.png)" in md
    assert not math.isnan(data["summary"]["rq1"][0]["SR"])

    # deterministic content, and no plots when asked
    files2 = write_report(runs, tmp_path / "out2", command="python -m argus_kernel.sim --all", plots=False)
    assert "plots/metrics_rq1.png" not in files2
    assert (tmp_path / "out2/results.json").read_bytes() == (out / "results.json").read_bytes()
    md2 = (tmp_path / "out2/results.md").read_text(encoding="utf-8")
    assert md2.split("## Plots")[0].rstrip() == md.split("## Plots")[0].rstrip()
    with pytest.raises(ValueError):
        write_report(runs, tmp_path / "out3", command="x", rollout_plots="some")


def test_do_no_harm_reports_introduced_violations_and_late_takeovers() -> None:
    """Issue 15: a kernel run's violations beyond the bare run's (per kind) are "introduced", with their
    cause; a takeover starting within a frame of a violation the bare run also has is "late"."""
    from argus_kernel.sim.metrics import do_no_harm, summarise

    def run(kernel: bool, violations: list[dict[str, object]], takeovers: list[dict[str, object]]) -> dict[str, object]:
        return {"scenario": "s", "ads": "a", "seed": 0, "kernel": kernel,
                "perception": "privileged" if kernel else None, "variant": "full" if kernel else "bare",
                "dt": 0.05, "violations": violations, "takeovers": takeovers,
                "frames": 100, "route_length_m": 100.0, "progress_m": 100.0, "distance_m": 100.0, "completed": True,
                "skill": "TSign", "hazards": [], "mitigator_frames": 10, "assumption_violations": {}}

    red = {"kind": "red_light", "t": 3.0, "frame": 60, "controller": "MITIGATOR", "detail": "crossed"}
    hit = {"kind": "collision_vehicle", "t": 4.0, "frame": 80, "controller": "MITIGATOR", "detail": "head-on"}
    tk = {"start": 2.95, "end": None, "trigger": ["signal"]}
    runs = [run(False, [red], []), run(True, [red, hit], [tk])]
    d = do_no_harm(runs)
    assert d["count"] == 1 and d["introduced"][0]["kind"] == "collision_vehicle"
    assert d["introduced"][0]["controller"] == "MITIGATOR" and d["introduced"][0]["takeover_start"] == 2.95
    assert [x["kind"] for x in d["late_takeovers"]] == ["red_light"]
    assert do_no_harm([run(False, [red], []), run(True, [red], [])])["count"] == 0
    text = markdown(summarise(runs))
    assert "## Do no harm" in text and "head-on" in text
