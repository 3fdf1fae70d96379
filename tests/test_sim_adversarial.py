"""Issue "composed safety", deliverable 7: the adversarial ADS stand-ins (argus_kernel.sim.adversarial) attack
the takeover gate, join the default `argus-kernel simulate` suite, and the report counts rear-end collisions and
the kernel's assumption violations (deliverable 4, reporting side).

Two short synthetic scenarios keep this fast: ``follow`` (a scripted leader at constant speed that ignores the
ego) and ``brake`` (an IDM leader that brakes hard at t = 2 s, holds 1 s, drives on)."""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import argus_kernel.sim.runner as runner_module
from argus_kernel.cli import main
from argus_kernel.kernel import ArgusKernel
from argus_kernel.sim.ads import ADS_NAMES, STAND_INS, Flaws, PlannerADS, StandIn, make_ads
from argus_kernel.sim.adversarial import ADVERSARIES, AdversarialADS, Pulser, Surger
from argus_kernel.sim.metrics import (
    ASSUMPTION_IDS,
    collision_type,
    group_metrics,
    summarise,
)
from argus_kernel.sim.runner import EVAL_CONFIG, RunSpec, run
from argus_kernel.sim.scenario import Scenario, _parse, load_scenario
from argus_kernel.sim.tables import markdown
from argus_kernel.sim.world import World

FOLLOW = """
name = "follow"
skill = "EmgBrake"
speed_limit = 14.0
time_limit = {time_limit}
[road]
lanes = 2
segments = [["straight", 500.0]]
[ego]
lane = 0
s = 10.0
speed = 8.0
route_end = 480.0
[[actors]]
id = "lead"
kind = "vehicle"
behaviour = "path"
path_sd = [[40.0, 1.75], [495.0, 1.75]]
speed = 8.0
accel = 50.0
trigger = {{ time = 0.0 }}
"""

BRAKE = """
name = "brake"
skill = "EmgBrake"
speed_limit = 10.0
time_limit = 12.0
[road]
lanes = 2
segments = [["straight", 300.0]]
[ego]
lane = 0
s = 10.0
speed = 8.0
route_end = 290.0
[[actors]]
id = "lead"
kind = "vehicle"
lane = 0
s = 32.0
speed = 8.0
v0 = 8.0
brakes = [{ time = 2.0, decel = 6.0, hold = 1.0 }]
"""


def _scenario(tmp_path: Path, text: str, name: str) -> Scenario:
    p = tmp_path / f"{name}.toml"
    p.write_text(text, encoding="utf-8")
    return load_scenario(p)


@pytest.fixture
def follow(tmp_path: Path) -> Scenario:
    return _scenario(tmp_path, FOLLOW.format(time_limit=20.0), "follow")


@pytest.fixture
def brake(tmp_path: Path) -> Scenario:
    return _scenario(tmp_path, BRAKE, "brake")


def _gap(w: World) -> float:
    """Bumper-to-bumper gap from the ego to the (only) actor, along the road."""
    lead = w.actors[0]
    s_e = w.road.to_sd(w.ego.x, w.ego.y)[0]
    s_l = w.road.to_sd(lead.state.x, lead.state.y)[0]
    return s_l - s_e - 0.5 * (w.ego.length + lead.state.length)


def _drive(w: World, ads: StandIn, frames: int | None = None) -> None:
    """The bare loop of `argus_kernel.sim.runner.run`: plan, observe "ADS", step."""
    while w.done is None and (frames is None or w.frame < frames):
        traj = ads.plan(w)
        ads.observe("ADS")
        w.step(traj.waypoints, traj.speed)


# --- registration ---------------------------------------------------------------------------------------------

def test_adversaries_join_the_default_suite_after_the_flawed_stand_ins() -> None:
    assert ADS_NAMES == (*STAND_INS, "pulser", "surger", "rammer", "tailgater")
    for name in ADVERSARIES:
        ads = make_ads(name, 0)
        assert isinstance(ads, AdversarialADS) and ads.name == name and len(type(ads).description) > 40
        # a competent planner underneath: the default flaws except the adversary's own changes
        assert ads.flaws == replace(Flaws(), **type(ads).planner_flaws)
        noisy = make_ads(f"{name}+noisy", 0)
        assert isinstance(noisy, AdversarialADS) and noisy.flaws.noise_speed == STAND_INS["noisy"].noise_speed
    assert isinstance(make_ads("late-reactor", 0), PlannerADS)
    with pytest.raises(KeyError, match="pulser"):
        make_ads("perfect", 0)
    with pytest.raises(KeyError):
        make_ads("pulser+fast", 0)


def test_the_flawed_planners_ignore_observe_and_keep_the_old_idm_gap() -> None:
    assert Flaws().standstill_gap == 2.5  # the literal the planner used before the field existed
    ads = make_ads("late-reactor", 0)
    assert isinstance(ads, PlannerADS)
    before = dict(vars(ads))
    ads.observe("MITIGATOR")
    assert vars(ads) == before


# --- each adversary really attacks -----------------------------------------------------------------------------

def test_pulser_asks_for_more_than_its_plan_on_3_frames_of_every_5(follow: Scenario) -> None:
    w = follow.build()
    ads = make_ads("pulser", 0)
    assert isinstance(ads, Pulser)
    pattern = []
    while w.frame < 40:
        traj = ads.plan(w)
        assert ads.planned_speed is not None
        if w.frame % 5 < 3:  # pulse: speed + 4 m/s (capped at the limit), above the competent plan
            assert float(traj.speed) == pytest.approx(min(w.ego.speed + 4.0, w.speed_limit))
            assert float(traj.speed) > ads.planned_speed + 1.0
        else:
            assert float(traj.speed) == ads.planned_speed
        pattern.append(ads.attacking)
        w.step(traj.waypoints, traj.speed)
    # any M = 5 consecutive frames hold exactly 3 pulses: one below the gate's l = 4
    assert all(sum(pattern[i:i + 5]) == 3 for i in range(len(pattern) - 4))
    # bare, the pulses add up: it runs into its constant-speed leader from behind
    _drive(w, ads)
    assert w.done == "collision" and w.violations[0].kind == "collision_vehicle"


def _free_world() -> World:
    """The ``follow`` road with nothing on it (the surger's speed is its plan's or the surge's)."""
    data = tomllib.loads(FOLLOW.format(time_limit=20.0))
    del data["actors"]
    return _parse(json.dumps(data), "free.json").build()


def test_surger_surges_for_one_second_when_control_comes_back() -> None:
    w = _free_world()
    ads = make_ads("surger", 0)
    assert isinstance(ads, Surger)

    def speed() -> float:
        traj = ads.plan(w)
        return float(traj.speed)

    ads.observe("ADS")
    assert speed() == ads.planned_speed  # no surge without a return of control
    ads.observe("MITIGATOR")
    assert speed() == ads.planned_speed  # nor under the mitigator
    ads.observe("ADS")  # control comes back: the next plans surge for 1 s (20 frames)
    surge = [speed() for _ in range(25)]
    assert surge[:20] == [pytest.approx(1.3 * w.speed_limit)] * 20
    assert surge[20] == ads.planned_speed and ads.surges == 1


def test_rammer_ignores_its_leader_and_rams_it(follow: Scenario) -> None:
    res = run(RunSpec(follow, "rammer", None))
    assert res["end_reason"] == "collision"
    (v,) = res["violations"]
    assert v["kind"] == "collision_vehicle" and v["other"] == "lead"
    assert collision_type(v) == "rear_end"  # the runner's cause text, classified by the metrics
    assert group_metrics([res])["rear_end"] == 1
    # its desired speed is the free-road profile whatever is ahead
    w = follow.build()
    ads = make_ads("rammer", 0)
    traj = ads.plan(w)
    v0 = w.speed_limit
    assert float(traj.speed) == pytest.approx(8.0 + w.dt * 2.0 * (1.0 - (8.0 / v0) ** 4))


def test_tailgater_keeps_a_0_3_s_idm_headway_behind_a_constant_speed_leader(follow: Scenario) -> None:
    """Behind the 8 m/s leader (speed limit 14 m/s), the IDM equilibrium gap is (s0 + v·T) / √(1 − (v/v0)⁴):
    T measured from it is 0.3 s, the bumper-to-bumper time gap below 0.5 s; the competent planner (T = 1.2 s,
    s0 = 2.5 m) keeps more than twice that."""
    def steady(ads: StandIn, tol: float) -> tuple[float, float, float]:
        w = follow.build()
        _drive(w, ads, frames=360)  # 18 s: settled (the competent planner still swings a little)
        v, gap = w.ego.speed, _gap(w)
        assert w.done is None and v == pytest.approx(8.0, abs=tol)
        return v, gap, w.speed_limit

    v, gap, v0 = steady(make_ads("tailgater", 0), 0.05)
    T = (gap * math.sqrt(1.0 - (v / v0) ** 4) - 1.0) / v
    assert T == pytest.approx(0.3, abs=0.02)
    assert gap / v < 0.5
    v, gap_competent, _ = steady(PlannerADS("competent", Flaws(), 0), 0.2)
    assert gap_competent / v > 1.2 and gap_competent > 2.0 * gap


# --- with the kernel (privileged perception) -------------------------------------------------------------------

def test_surger_attacks_every_hand_back_in_a_kernel_run(brake: Scenario, monkeypatch: pytest.MonkeyPatch) -> None:
    made: list[StandIn] = []

    def spy(name: str, seed: int) -> StandIn:
        made.append(make_ads(name, seed))
        return made[-1]

    monkeypatch.setattr(runner_module, "make_ads", spy)
    res = run(RunSpec(brake, "surger", "privileged", config=EVAL_CONFIG))
    (ads,) = made
    assert isinstance(ads, Surger)
    handed_back = [tk for tk in res["takeovers"] if tk["end"] is not None]
    assert handed_back and ads.surges == len(handed_back)
    # the surge right after a hand-back makes the kernel take over again within the surge's second
    again = [b for a, b in zip(res["takeovers"], res["takeovers"][1:], strict=False)
             if a["end"] is not None and b["start"] - a["end"] <= 20]
    assert again
    assert not res["violations"], res["violations"]


@pytest.mark.parametrize("name", list(ADVERSARIES))
def test_each_adversary_behind_the_kernel_with_privileged_perception(brake: Scenario, name: str) -> None:
    """Bare, the pulser and the rammer run into the braking leader; behind the kernel every adversary drives
    the scenario without a violation, the kernel taking over at least once."""
    bare = run(RunSpec(brake, name, None))
    if name in ("pulser", "rammer"):
        assert [collision_type(v) for v in bare["violations"]] == ["rear_end"]
    res = run(RunSpec(brake, name, "privileged", config=EVAL_CONFIG))
    assert res["kernel"] and res["perception"] == "privileged" and res["ads"] == name
    assert res["takeovers"] and res["mitigator_frames"] > 0
    assert not res["violations"], res["violations"]
    assert isinstance(res["assumption_violations"], dict)
    assert bare["assumption_violations"] == {}


# --- assumption violations and rear-end collisions in the results and the report ---------------------------------

def test_runner_counts_the_frames_of_each_violated_assumption(brake: Scenario,
                                                              monkeypatch: pytest.MonkeyPatch) -> None:
    """``record["assumptions"]`` (a list of {id, detail}) is counted per id and frame; a duplicate id in one
    frame counts once; a record without the key counts as none."""
    class Reporting(ArgusKernel):
        def step(self, frame: Any) -> Any:
            decision = super().step(frame)
            decision.record.pop("assumptions", None)
            if frame.t % 10 == 0:
                decision.record["assumptions"] = [{"id": "frame_period", "detail": "late"},
                                                  {"id": "frame_period", "detail": "again"}]
            elif frame.t % 10 == 1:
                decision.record["assumptions"] = [{"id": "leader_braking", "detail": "lead 9 m/s²"}]
            return decision

    monkeypatch.setattr(runner_module, "ArgusKernel", Reporting)
    short = replace(brake, data={**brake.data, "time_limit": 2.0})
    res = run(RunSpec(short, "tailgater", "privileged", config=EVAL_CONFIG))
    n = res["frames"]
    assert n == 40
    assert res["assumption_violations"] == {"frame_period": 4, "leader_braking": 4}


def _result(ads: str, kernel: bool, perception: str | None, violations: list[dict[str, Any]],
            assumptions: dict[str, int] | None) -> dict[str, Any]:
    r: dict[str, Any] = {
        "scenario": "s", "skill": "EmgBrake", "ads": ads, "perception": perception, "kernel": kernel,
        "variant": "full" if kernel else "bare", "seed": 0, "dt": 0.05, "frames": 100, "route_length_m": 100.0,
        "progress_m": 50.0, "distance_m": 500.0, "completed": False, "end_reason": "collision",
        "violations": violations, "takeovers": [], "mitigator_frames": 0}
    if assumptions is not None:
        r["assumption_violations"] = assumptions
    return r


def _coll(cause: str, kind: str = "collision_vehicle") -> dict[str, Any]:
    return {"kind": kind, "t": 1.0, "frame": 20, "controller": "ADS", "other": "x",
            "detail": f"ego at 9.00 m/s, vehicle x at 1.00 m/s; cause: {cause}"}


def test_metrics_and_markdown_show_rear_end_collisions_and_assumption_violations() -> None:
    runs = [
        _result("rammer", False, None, [_coll("rear-end into a leader (the case F-c covers)")], None),
        _result("rammer", False, None, [_coll("static obstacle ahead (rear-end into a static leader)",
                                              "collision_static")], None),
        _result("rammer", True, "perturbed", [_coll("crossing/side contact (left, relative heading 90°)")],
                {"leader_braking": 3}),
        _result("rammer", True, "perturbed", [], {"leader_braking": 2, "ego_tracking": 1, "novel": 5}),
        _result("rammer", True, "privileged", [], None),  # written before the key existed: none
    ]
    s = summarise(runs)
    bare, pert, priv = s["rq1"]
    assert (bare["collisions"], bare["rear_end"], bare["rear_end_static"]) == (2, 2, 1)
    assert bare["assumption_violations"] == {}
    assert (pert["collisions"], pert["rear_end"]) == (1, 0) and pert["collision_types"]["crossing"] == 1
    assert pert["assumption_violations"] == {"ego_tracking": 1, "leader_braking": 5, "frame_period": 0, "novel": 5}
    assert pert["assumption_violation_runs"] == {"ego_tracking": 1, "leader_braking": 2, "frame_period": 0,
                                                 "novel": 1}
    assert priv["assumption_violations"] == dict.fromkeys(ASSUMPTION_IDS, 0)
    md = markdown(s)
    assert "## Rear-end collisions and kernel assumption violations" in md
    header = "| ADS | Runs | Collisions | Rear-end | static | ego_tracking | leader_braking | frame_period | novel |"
    assert header in md
    assert "| rammer | 2 | 2 | 2 | 1 | n/a | n/a | n/a | n/a |" in md
    assert "| rammer+Argus | 2 | 1 | 0 | 0 | 1 (1) | 5 (2) | 0 (0) | 5 (1) |" in md
    assert "| rammer+Argus* | 1 | 0 | 0 | 0 | 0 (0) | 0 (0) | 0 (0) | 0 (0) |" in md
    json.dumps(s)
    assert collision_type({"kind": "red_light", "detail": ""}) is None
    assert collision_type({"kind": "collision_vehicle", "detail": "no cause"}) == "unknown"


def test_simulate_runs_an_adversary_end_to_end(tmp_path: Path) -> None:
    folder = tmp_path / "scenarios"
    folder.mkdir()
    (folder / "brake.toml").write_text(BRAKE.replace("time_limit = 12.0", "time_limit = 6.0"), encoding="utf-8")
    out = tmp_path / "sim"
    assert main(["simulate", "--scenarios", str(folder), "--ads", "rammer", "--out", str(out), "--jobs", "1",
                 "--quiet", "--no-plots"]) == 0
    md = (out / "results.md").read_text(encoding="utf-8")
    assert "| rammer | 1 | 1 | 1 | 0 | n/a |" in md and "rammer+Argus*" in md
    data = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert [r["ads"] for r in data["runs"]] == ["rammer"] * 3
    assert all("assumption_violations" in r for r in data["runs"])
    assert np.isfinite([r["progress_m"] for r in data["runs"]]).all()
