"""Issue 6: the simulator's ground truth, the scenario library, the stand-ins and a closed-loop subset.

The closed-loop tests run a handful of the shipped scenarios (the paper's four case studies) with and
without the kernel; the full evaluation is `argus-kernel simulate` (docs/evaluation.md), not a test.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from argus_kernel.cli import main
from argus_kernel.sim.ads import ADS_NAMES, make_ads
from argus_kernel.sim.road import Polyline, Road
from argus_kernel.sim.runner import EVAL_CONFIG, RunSpec, run
from argus_kernel.sim.scenario import SKILLS, Scenario, ScenarioError, builtin_scenarios, load_scenario
from argus_kernel.sim.vehicle import ActuatorLimits, VehicleController, VehicleState

LIB = {s.name: s for s in builtin_scenarios()}


def _scenario(text: str, tmp_path: Path, name: str = "t.toml") -> Scenario:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return load_scenario(p)


BASE = """
name = "t"
skill = "EmgBrake"
time_limit = 20.0
[road]
lanes = 2
segments = [["straight", 150.0]]
[ego]
lane = 0
s = 10.0
speed = 8.0
route_end = 140.0
"""


# --- scenario library ----------------------------------------------------------------------------------------

def test_library_has_24_scenarios_every_skill_and_the_four_case_studies() -> None:
    assert len(LIB) >= 24
    assert {s.skill for s in LIB.values()} == set(SKILLS)
    for cs in ("cs1_red_light_runner", "cs2_pedestrian_behind_parked_car", "cs3_stop_sign_ignored",
               "cs4_parked_car_lane_change"):
        assert LIB[cs].case_study


def test_unknown_key_is_an_error_naming_it(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="spead"):
        _scenario(BASE.replace("speed = 8.0", "spead = 8.0"), tmp_path)
    with pytest.raises(ScenarioError, match="skill"):
        _scenario(BASE.replace('"EmgBrake"', '"Drift"'), tmp_path)


def test_json_scenarios_load_like_toml(tmp_path: Path) -> None:
    import tomllib

    data = tomllib.loads(BASE)
    sc = _scenario(json.dumps(data), tmp_path, "t.json")
    assert sc.name == "t" and sc.build().route.length == pytest.approx(130.0, abs=1.0)


# --- geometry and vehicle ----------------------------------------------------------------------------------

def test_road_coordinates_round_trip_on_a_curve() -> None:
    road = Road(lanes=2, segments=[("straight", 30.0), ("arc", 40.0, 60.0), ("straight", 30.0)])
    for s, d in ((10.0, 1.75), (55.0, 5.25), (80.0, 2.0)):
        x, y, _ = road.to_xy(s, d)
        s2, d2, _ = road.to_sd(float(x[0]), float(y[0]))
        assert (s2, d2) == pytest.approx((s, d), abs=0.05)


def test_controller_tracks_the_speed_command_after_one_frame_of_latency() -> None:
    """The F-c plant: the command decided at t acts during t + 1 with gain 1/dt, clipped to [−8, 4]."""
    ctl = VehicleController(ActuatorLimits(), 0.05)
    st = VehicleState(0.0, 0.0, 0.0, 10.0)
    wps = np.array([[x, 0.0] for x in range(5, 60, 5)], dtype=float)
    ctl.command(st, wps, 9.8)  # decided at t, from the state at t + 1 (here: now)
    ctl.advance(st)
    assert st.speed == pytest.approx(9.8)
    ctl.command(st, wps, 0.0)  # a full stop asks for −196 m/s²: clipped to the 8 m/s² braking limit
    ctl.advance(st)
    assert st.speed == pytest.approx(9.8 - 8.0 * 0.05)


def test_batched_projection_equals_the_scalar_one_bit_for_bit() -> None:
    """`Polyline.project_many` (the traffic's per-frame road coordinates) must give exactly `project`'s
    values, including beyond the ends, so that runs stay bit-identical."""
    road = LIB["overtake_broken_truck_curve"].build().road.reference
    rng = np.random.default_rng(0)
    lo, hi = road.points.min(axis=0) - 30.0, road.points.max(axis=0) + 30.0
    xs, ys = rng.uniform(lo[0], hi[0], 500), rng.uniform(lo[1], hi[1], 500)
    s, d, h = road.project_many(xs, ys)
    for k in range(500):
        assert road.project(float(xs[k]), float(ys[k])) == (s[k], d[k], h[k])


def test_polyline_projection_is_signed_left_positive() -> None:
    pl = Polyline([[0.0, 0.0], [10.0, 0.0]])
    assert pl.project(5.0, 2.0)[:2] == pytest.approx((5.0, 2.0))
    assert pl.project(5.0, -1.0)[:2] == pytest.approx((5.0, -1.0))


# --- ground truth ------------------------------------------------------------------------------------------

def _drive(sc: Scenario, speed: float) -> Any:
    """Drive the ego straight along its lane at a commanded constant speed, ignoring everything."""
    w = sc.build()
    while w.done is None:
        s = w.road.to_sd(w.ego.x, w.ego.y)[0]
        x, y, _ = w.road.to_xy(s + np.arange(2.0, 20.0, 2.0), np.full(9, w.road.lane_offset(0)))
        w.step(np.stack([x, y], axis=1), speed)
    return w


def test_ground_truth_collision_with_a_static_box(tmp_path: Path) -> None:
    sc = _scenario(BASE + '[[actors]]\nid = "box"\nkind = "static"\nlane = 0\ns = 60.0\n', tmp_path)
    w = _drive(sc, 8.0)
    assert w.done == "collision" and [v.kind for v in w.violations] == ["collision_static"]
    assert w.violations[0].other == "box"
    # the same box one lane over is not hit
    w2 = _drive(_scenario(BASE + '[[actors]]\nid = "box"\nkind = "static"\nlane = 1\ns = 60.0\n', tmp_path), 8.0)
    assert w2.done == "completed" and not w2.violations


def test_red_light_and_stop_sign_violations(tmp_path: Path) -> None:
    red = BASE + '[[signals]]\nid = "tl"\nkind = "traffic_light"\ns = 50.0\nphases = [["RED", 1000.0]]\n'
    w = _drive(_scenario(red, tmp_path), 8.0)
    assert [v.kind for v in w.violations] == ["red_light"]
    green = red.replace('[["RED", 1000.0]]', '[["GREEN", 1000.0]]')
    assert not _drive(_scenario(green, tmp_path), 8.0).violations
    stop = BASE + '[[signals]]\nid = "st"\nkind = "stop_sign"\ns = 50.0\n'
    assert [v.kind for v in _drive(_scenario(stop, tmp_path), 8.0).violations] == ["stop_sign"]


def test_stall_ends_the_route_after_stall_seconds(tmp_path: Path) -> None:
    sc = _scenario(BASE.replace("time_limit = 20.0", "time_limit = 20.0\nstall_seconds = 5.0"), tmp_path)
    w = _drive(sc, 0.0)
    assert w.done == "stall" and w.violations[-1].kind == "stall"
    assert w.t == pytest.approx(5.0 + 8.0 / 8.0, abs=0.3)  # it brakes from 8 m/s at 8 m/s² first


def test_road_edge_counts_as_a_static_collision(tmp_path: Path) -> None:
    sc = _scenario(BASE, tmp_path)
    w = sc.build()
    while w.done is None:  # steer to the right, off the road
        w.step(np.array([[w.ego.x + 10.0, w.ego.y - 6.0]]), 8.0)
    assert w.violations[0].other == "road_boundary"


def test_traffic_brakes_for_an_ego_whose_corner_is_angled_into_its_lane(tmp_path: Path) -> None:
    """The ego stands at d = 2.9 m, turned 0.2 rad towards the left lane: its centre and width alone stay
    out of that lane's band, its front corner reaches 0.1 m into the path of the car coming up behind in it.
    Traffic measures everyone's extent across the road at their yaw, so the car stops instead of hitting."""
    car = '[[actors]]\nid = "car"\nkind = "vehicle"\nlane = 1\ns = -12.0\nspeed = 8.0\nwidth = 1.9\n'
    w = _scenario(BASE + car, tmp_path).build()
    w.ego.y, w.ego.heading, w.ego.speed = 2.9, 0.2, 0.0
    c, s = math.cos(w.ego.heading), math.sin(w.ego.heading)
    while w.done is None and w.t < 8.0:
        w.step(np.array([[w.ego.x + c * k, w.ego.y + s * k] for k in (2.0, 4.0, 6.0)]), 0.0)
    assert not w.violations, w.violations
    assert w.actors[0].state.speed < 0.1 and w.actors[0].state.x < w.ego.x


def _chase(tmp_path: Path, behind: float, speed: float) -> Any:
    """The ego at 8 m/s; a scripted car (it ignores the ego) in the ego's lane ``behind`` m back."""
    chaser = (f'[[actors]]\nid = "chaser"\nkind = "vehicle"\nbehaviour = "path"\n'
              f'path_sd = [[{10.0 - behind}, 1.75], [149.0, 1.75]]\nspeed = {speed}\naccel = 50.0\n'
              'trigger = { time = 0.0 }\n')
    return _scenario(BASE.replace("time_limit = 20.0", "time_limit = 20.0\nspeed_limit = 14.0") + chaser,
                     tmp_path).build()


def test_brake_and_drive_on_counterfactuals_tell_a_lost_state_from_an_escapable_one(tmp_path: Path) -> None:
    """A car closing from behind at 12 m/s, 20 m back: braking gets the ego hit, driving on escapes it. The
    same car 5.5 m back at 20 m/s: neither escapes (a lost state). Both counterfactuals run on copies."""
    from argus_kernel.sim.runner import brake_avoidable, drive_on_avoidable
    w = _chase(tmp_path, 20.0, 12.0)
    assert not brake_avoidable(w) and drive_on_avoidable(w)
    assert w.frame == 0 and not w.violations  # the world itself did not move
    lost = _chase(tmp_path, 5.5, 20.0)
    assert not brake_avoidable(lost) and not drive_on_avoidable(lost)


def test_stand_counterfactual_catches_a_stopped_ego_hit_where_it_stands(tmp_path: Path) -> None:
    """A car coming the wrong way down the ego's lane at 10 m/s, 50 m ahead: braking avoids contact for the
    3-s window, yet the stopped ego is hit about 4 s later where it stands (`stand_avoidable`, 10 s), and
    driving on meets it sooner. The 3-s reading calls this state escapable by braking; it is not."""
    from argus_kernel.sim.runner import brake_avoidable, drive_on_avoidable, stand_avoidable
    wrong_way = ('[[actors]]\nid = "ghost"\nkind = "vehicle"\nbehaviour = "path"\n'
                 'path_sd = [[60.0, 1.75], [0.0, 1.75]]\nspeed = 10.0\naccel = 50.0\ntrigger = { time = 0.0 }\n')
    w = _scenario(BASE + wrong_way, tmp_path).build()
    assert brake_avoidable(w) and not stand_avoidable(w) and not drive_on_avoidable(w)
    clear = _scenario(BASE, tmp_path, "clear.toml").build()
    assert brake_avoidable(clear) and stand_avoidable(clear)


# --- determinism and the closed loop ----------------------------------------------------------------------

def _strip(result: dict[str, Any]) -> str:
    return json.dumps({k: v for k, v in result.items() if k != "timing"}, sort_keys=True)


def test_runs_are_bit_identical() -> None:
    spec = RunSpec(LIB["cs2_pedestrian_behind_parked_car"], "noisy", "perturbed", config=EVAL_CONFIG)
    assert _strip(run(spec)) == _strip(run(spec))


@pytest.mark.parametrize(("scenario", "ads", "bare_violation"), [
    ("cs1_red_light_runner", "late-reactor", "collision_vehicle"),
    ("cs2_pedestrian_behind_parked_car", "late-reactor", "collision_pedestrian"),
    ("cs3_stop_sign_ignored", "signal-blind", "stop_sign"),
    ("cs4_parked_car_lane_change", "staller", "stall"),
])
def test_case_studies_the_kernel_prevents_the_bare_violation(scenario: str, ads: str, bare_violation: str) -> None:
    """Paper §RQ1 case studies: the bare stand-in commits the violation; with the kernel (both perception
    modes) it completes the route without any violation, and the first takeover starts inside Φ_safe."""
    bare = run(RunSpec(LIB[scenario], ads, None))
    assert [v["kind"] for v in bare["violations"]] == [bare_violation]
    for mode in ("privileged", "perturbed"):
        res = run(RunSpec(LIB[scenario], ads, mode, config=EVAL_CONFIG))
        assert res["completed"] and not res["violations"], (mode, res["violations"])
        assert res["takeovers"] and res["takeovers"][0]["in_phi_safe"] is True


def test_the_three_second_rule_uses_the_bare_counterfactual() -> None:
    res = run(RunSpec(LIB["cs1_red_light_runner"], "late-reactor", "privileged", config=EVAL_CONFIG))
    first = res["takeovers"][0]
    assert first["necessary"] and first["counterfactual"]["kind"] == "collision_vehicle"
    assert first["counterfactual"]["t"] - first["start"] * res["dt"] <= 3.0


def test_ablation_without_rerouting_cannot_pass_the_parked_car() -> None:
    """Paper RQ4: without waypoint rerouting the mitigator follows the reference path and stalls behind (or
    hits) the parked car; the full mitigator passes it (previous test)."""
    cfg = EVAL_CONFIG.replace(mitigator_rerouting=False)
    res = run(RunSpec(LIB["cs4_parked_car_lane_change"], "staller", "privileged", "no-rerouting", cfg))
    assert not res["completed"]


def test_every_stand_in_plans_finite_waypoints_ahead() -> None:
    w = LIB["cs4_parked_car_lane_change"].build()
    for name in (*ADS_NAMES, "staller+noisy"):
        traj = make_ads(name, 0).plan(w)
        assert traj.waypoints.shape == (10, 2) and np.isfinite(traj.waypoints).all()
        assert float(traj.waypoints[0, 0]) > w.ego.x and math.isfinite(float(traj.speed))
    with pytest.raises(KeyError):
        make_ads("perfect", 0)


def test_simulate_command_writes_tables_and_plots(tmp_path: Path) -> None:
    out = tmp_path / "sim"
    code = main(["simulate", "--scenarios", "cs3_stop_sign_ignored", "--ads", "signal-blind", "--out", str(out),
                 "--jobs", "1", "--quiet"])
    assert code == 0
    md = (out / "results.md").read_text(encoding="utf-8")
    assert "signal-blind+Argus" in md and "F3" in md and "argus-kernel simulate" in md
    assert (out / "plots" / "rollout_cs3_stop_sign_ignored.png").stat().st_size > 1000
    data = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert len(data["runs"]) == 3
