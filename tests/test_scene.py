"""Unit tests of argus_kernel.scene (SPEC §1 types, §6 fail-safe input handling)."""

from __future__ import annotations

import dataclasses
import json
import math
import pickle
from typing import Any

import numpy as np
import pytest

from argus_kernel.control import Control, HazardFlags
from argus_kernel.decision import Decision
from argus_kernel.scene import (
    Actor,
    ActorKind,
    EgoState,
    Frame,
    InputError,
    NavPoint,
    Scene,
    SignalKind,
    SignalState,
    StopSignal,
    Trajectory,
)

NAN = math.nan
INF = math.inf


def car(i: int | str = 1, **kw: Any) -> Actor:
    args: dict[str, Any] = dict(id=i, kind=ActorKind.VEHICLE, x=10.0, y=0.0, heading=0.0, speed=5.0,
                                length=4.5, width=1.9)
    args.update(kw)
    return Actor(**args)


def make_frame(**kw: Any) -> Frame:
    args: dict[str, Any] = dict(
        t=7,
        ego=EgoState(0.0, 0.0, 0.0, 5.0),
        ads=Trajectory([[1.0, 0.0], [2.0, 0.0], [3.0, 0.1]], 5.0),
        scene=Scene(
            actors=[car(1), car(2, kind=ActorKind.PEDESTRIAN, x=20.0, length=0.5, width=0.5),
                    car("cone", kind=ActorKind.STATIC, speed=0.0, x=30.0)],
            stop_signals=[StopSignal("s1", SignalKind.STOP_SIGN, 40.0, 0.0, 0.0),
                          StopSignal(9, SignalKind.TRAFFIC_LIGHT, 60.0, 0.0, 0.0, SignalState.GREEN)],
            road_boundaries=[[[0.0, -3.5], [100.0, -3.5]], np.array([[0.0, 3.5], [50.0, 3.5], [100.0, 4.0]])],
            speed_limit=13.9,
        ),
        nav_point=NavPoint(50.0, 0.0, 0.0),
    )
    args.update(kw)
    return Frame(**args)


# --- construction -------------------------------------------------------------------------------------


def test_valid_frame_has_no_problems() -> None:
    f = make_frame()
    assert f.problems() == []
    f.require_valid()  # does not raise


def test_defaults_match_spec_signatures() -> None:
    ego = EgoState(1, 2, 0.5, 3)
    assert (ego.length, ego.width) == (4.9, 2.1)
    assert StopSignal(1, SignalKind.STOP_SIGN, 0, 0, 0).state is SignalState.RED
    s = Scene()
    assert (s.actors, s.stop_signals, s.road_boundaries, s.speed_limit) == ((), (), (), 8.33)


def test_numbers_are_coerced_to_float() -> None:
    ego = EgoState(np.int64(1), 2, np.float32(0.5), 3)
    assert all(type(getattr(ego, n)) is float for n in ("x", "y", "heading", "speed", "length", "width"))
    assert ego.x == 1.0 and ego.heading == 0.5
    a = car(np.int32(4))
    assert a.id == 4 and type(a.id) is int


def test_enum_names_are_coerced() -> None:
    assert car(kind="vehicle").kind is ActorKind.VEHICLE
    assert car(kind="PEDESTRIAN").kind is ActorKind.PEDESTRIAN
    s = StopSignal(1, "traffic_light", 0, 0, 0, "green")
    assert s.kind is SignalKind.TRAFFIC_LIGHT and s.state is SignalState.GREEN


def test_arrays_are_readonly_float64_copies() -> None:
    src = np.array([[0, 0], [1, 2]], dtype=np.int32)
    tr = Trajectory(src, [1, 2])
    src[0, 0] = 99
    assert tr.waypoints.dtype == np.float64 and tr.waypoints.shape == (2, 2)
    assert tr.waypoints[0, 0] == 0.0
    assert isinstance(tr.speed, np.ndarray) and tr.speed.dtype == np.float64
    with pytest.raises(ValueError):
        tr.waypoints[0, 0] = 1.0
    sc = Scene(road_boundaries=[[(0, 0), (1, 1)]])
    assert sc.road_boundaries[0].dtype == np.float64 and not sc.road_boundaries[0].flags.writeable


def test_sequences_become_tuples() -> None:
    sc = Scene(actors=[car(1)], stop_signals=iter([StopSignal(1, SignalKind.STOP_SIGN, 0, 0, 0)]))
    assert isinstance(sc.actors, tuple) and isinstance(sc.stop_signals, tuple)
    assert isinstance(sc.road_boundaries, tuple)


def test_scalar_speed_stays_float_and_speeds_broadcasts() -> None:
    tr = Trajectory([[0, 0], [1, 0], [2, 0]], 4)
    assert tr.speed == 4.0 and type(tr.speed) is float
    assert tr.speeds().tolist() == [4.0, 4.0, 4.0]
    tr2 = Trajectory([[0, 0], [1, 0]], np.array(3.0))  # 0-d array: a scalar
    assert type(tr2.speed) is float
    assert Trajectory([[0, 0], [1, 0]], [1.0, 2.0]).speeds().tolist() == [1.0, 2.0]
    assert np.isnan(Trajectory([[0, 0], [1, 0]], [1.0, 2.0, 3.0]).speeds()).all()


def test_types_are_frozen_and_slotted() -> None:
    f = make_frame()
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.t = 8  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.ads.speed = 1.0  # type: ignore[misc]
    for obj in (f, f.ego, f.ads, f.scene, f.nav_point, f.scene.actors[0], f.scene.stop_signals[0]):
        assert not hasattr(obj, "__dict__")


# --- problems(): one test per bad-input class (SPEC §6) -----------------------------------------------


@pytest.mark.parametrize("bad", [NAN, INF, -INF])
def test_non_finite_numbers_are_reported(bad: float) -> None:
    f = make_frame(ego=EgoState(bad, 0.0, 0.0, 1.0), nav_point=NavPoint(0.0, bad, 0.0))
    assert f.problems() == [
        f"frame.ego.x: must be finite, got {bad!r}",
        f"frame.nav_point.y: must be finite, got {bad!r}",
    ]


def test_negative_and_zero_sizes_are_reported() -> None:
    sc = Scene(actors=[car(1), car(2), car(3, length=-1.0), car(4, width=0.0)])
    f = make_frame(scene=sc, ego=EgoState(0, 0, 0, 1, length=0.0, width=-2))
    assert f.problems() == [
        "frame.ego.length: must be > 0, got 0.0",
        "frame.ego.width: must be > 0, got -2.0",
        "frame.scene.actors[2].length: must be > 0, got -1.0",
        "frame.scene.actors[3].width: must be > 0, got 0.0",
    ]


def test_negative_speeds_are_reported() -> None:
    assert EgoState(0, 0, 0, -0.5).problems() == ["ego.speed: must be ≥ 0, got -0.5"]
    assert car(speed=-1).problems("a") == ["a.speed: must be ≥ 0, got -1.0"]
    assert EgoState(0, 0, 0, -0.0).problems() == []


def test_unknown_enum_values_are_reported_not_raised() -> None:
    a = car(kind="bicycle")
    assert a.kind == "bicycle"
    assert a.problems() == [
        "actor.kind: unknown ActorKind 'bicycle' (expected one of VEHICLE, PEDESTRIAN, STATIC)"
    ]
    s = StopSignal(1, "YIELD", 0, 0, 0, "BLUE")
    assert s.problems() == [
        "signal.kind: unknown SignalKind 'YIELD' (expected one of STOP_SIGN, TRAFFIC_LIGHT)",
        "signal.state: unknown SignalState 'BLUE' (expected one of RED, YELLOW, GREEN)",
    ]
    wrong_enum = car(kind=SignalKind.STOP_SIGN)  # type: ignore[arg-type]
    assert isinstance(wrong_enum.kind, str)
    assert wrong_enum.problems() == [
        "actor.kind: must be an ActorKind, got SignalKind <SignalKind.STOP_SIGN: 'STOP_SIGN'>"
    ]
    assert car(kind=3).problems() == ["actor.kind: must be an ActorKind, got int 3"]  # type: ignore[arg-type]


def test_duplicate_ids_are_reported() -> None:
    sc = Scene(
        actors=[car(1), car(2), car(1), car("1"), car(2)],
        stop_signals=[StopSignal(1, SignalKind.STOP_SIGN, 0, 0, 0), StopSignal(1, "STOP_SIGN", 5, 0, 0)],
    )
    assert sc.problems() == [
        "scene.actors[2].id: duplicate actor id 1 (first at actors[0])",
        "scene.actors[4].id: duplicate actor id 2 (first at actors[1])",
        "scene.stop_signals[1].id: duplicate signal id 1 (first at stop_signals[0])",
    ]
    # ids are per collection: an actor and a signal may share one
    sign = StopSignal(1, SignalKind.STOP_SIGN, 0, 0, 0)
    assert Scene(actors=[car(1)], stop_signals=[sign]).problems() == []


def test_bad_id_types_are_reported() -> None:
    a = car(None)  # type: ignore[arg-type]
    assert isinstance(a.id, str)
    assert a.problems() == ["actor.id: must be an int or str, got NoneType"]
    assert car(True).problems() == ["actor.id: must be an int or str, got bool True"]
    # two bad ids are not reported as duplicates of each other
    assert Scene([car(None), car(None)]).problems() == [  # type: ignore[arg-type]
        "scene.actors[0].id: must be an int or str, got NoneType",
        "scene.actors[1].id: must be an int or str, got NoneType",
    ]


def test_empty_trajectory_is_reported() -> None:
    for empty in ([], np.zeros((0, 2)), ()):
        tr = Trajectory(empty, 1.0)
        assert tr.waypoints.shape == (0, 2)
        assert tr.problems() == ["trajectory.waypoints: must contain at least one waypoint, got 0"]


def test_non_finite_trajectory_is_reported() -> None:
    tr = Trajectory([[0, 0], [1, NAN], [INF, 2], [3, 3]], [1, 2, NAN, 1])
    assert tr.problems("ads") == [
        "ads.waypoints[1]: must be finite, got (1.0, nan) (1 more)",
        "ads.speed[2]: must be finite, got nan",
    ]
    assert Trajectory([[0, 0]], INF).problems() == ["trajectory.speed: must be finite, got inf"]


def test_negative_trajectory_speed_is_reported() -> None:
    assert Trajectory([[0, 0]], -1).problems() == ["trajectory.speed: must be ≥ 0, got -1.0"]
    assert Trajectory([[0, 0], [1, 0]], [1, -2]).problems() == ["trajectory.speed[1]: must be ≥ 0, got -2.0"]


def test_speed_count_mismatch_is_reported() -> None:
    assert Trajectory([[0, 0], [1, 0]], [1, 2, 3]).problems() == [
        "trajectory.speed: must have one value per waypoint (2), got 3"
    ]


@pytest.mark.parametrize(
    ("waypoints", "reason"),
    [
        ([[0, 0, 0], [1, 1, 1]], "must have shape (K, 2), got shape (2, 3)"),
        ([1.0, 2.0], "must have shape (K, 2), got shape (2,)"),
        (5.0, "must have shape (K, 2), got shape ()"),
        ([["a", "b"]], "must be a numeric array of shape (K, 2), got dtype <U1"),
        ([[1 + 2j, 0]], "must be a numeric array of shape (K, 2), got dtype complex128"),
        ([[True, False]], "must be a numeric array of shape (K, 2), got dtype bool"),
        (None, "must be a numeric array of shape (K, 2), got dtype object"),
    ],
)
def test_bad_waypoint_shapes_are_stored_empty_and_reported(waypoints: Any, reason: str) -> None:
    tr = Trajectory(waypoints, 1.0)
    assert tr.waypoints.shape == (0, 2) and tr.waypoints.dtype == np.float64
    assert tr.problems() == [f"trajectory.waypoints: {reason}"]


def test_ragged_waypoints_are_reported() -> None:
    tr = Trajectory([[0, 0], [1]], 1.0)
    assert tr.waypoints.shape == (0, 2)
    (only,) = tr.problems()
    assert only.startswith("trajectory.waypoints: must be a numeric array of shape (K, 2), got list")


def test_bad_speed_shapes_are_reported() -> None:
    assert Trajectory([[0, 0]], [[1.0]]).problems() == [
        "trajectory.speed: must be a real number or a 1-D numeric array, got shape (1, 1)"
    ]
    assert Trajectory([[0, 0]], "fast").problems() == [
        "trajectory.speed: must be a real number or a 1-D numeric array, got dtype <U4"
    ]
    assert Trajectory([[0, 0]], True).problems() == ["trajectory.speed: must be a real number, got bool True"]


def test_bad_road_boundaries_are_reported_at_their_index() -> None:
    sc = Scene(road_boundaries=[[[0, 0], [1, 1]], [[0, 0]], [[0, 0], [NAN, 1]], [[1, 2, 3]], "x"])
    assert len(sc.road_boundaries) == 5
    assert sc.problems() == [
        "scene.road_boundaries[1]: a polyline needs at least 2 points, got 1",
        "scene.road_boundaries[2][1]: must be finite, got (nan, 1.0)",
        "scene.road_boundaries[3]: must have shape (K, 2), got shape (1, 3)",
        "scene.road_boundaries[4]: must be a numeric array of shape (K, 2), got dtype <U1",
    ]


def test_non_positive_speed_limit_is_reported() -> None:
    assert Scene(speed_limit=0).problems() == ["scene.speed_limit: must be > 0, got 0.0"]
    assert Scene(speed_limit=NAN).problems() == ["scene.speed_limit: must be finite, got nan"]


def test_wrong_element_types_keep_their_index() -> None:
    sc = Scene(actors=[car(1), {"id": 2}, car(3, length=-1)], stop_signals=[None])  # type: ignore[list-item]
    assert len(sc.actors) == 3 and all(isinstance(a, Actor) for a in sc.actors)
    assert sc.problems() == [
        "scene.actors[1]: must be an Actor, got dict",
        "scene.actors[2].length: must be > 0, got -1.0",
        "scene.stop_signals[0]: must be a StopSignal, got NoneType",
    ]
    assert Scene(actors=5).problems() == [  # type: ignore[arg-type]
        "scene.actors: must be a sequence, got int ('int' object is not iterable)"
    ]
    assert Scene(actors={"a": car()}).problems() == ["scene.actors: must be a sequence, got dict"]  # type: ignore[arg-type]


def test_frame_index_and_child_types_are_reported() -> None:
    f = Frame(1.5, {"x": 0}, None, "scene", NavPoint(0, 0, 0))  # type: ignore[arg-type]
    assert isinstance(f.ego, EgoState) and isinstance(f.ads, Trajectory) and isinstance(f.scene, Scene)
    assert f.t == -1
    assert f.problems() == [
        "frame.t: must be an int, got float 1.5",
        "frame.ego: must be an EgoState, got dict",
        "frame.ads: must be a Trajectory, got NoneType",
        "frame.scene: must be a Scene, got str",
    ]
    assert make_frame(t=True).problems() == ["frame.t: must be an int, got bool True"]
    assert make_frame(t=-3).problems() == ["frame.t: must be ≥ 0, got -3"]
    assert make_frame(t=np.int64(3)).t == 3
    assert make_frame(t=2**64).problems() == ["frame.t: must fit in a signed 64-bit integer"]
    assert car(2**63).problems() == ["actor.id: must fit in a signed 64-bit integer (JSON interchange)"]


def test_non_numeric_values_are_replaced_by_nan_and_reported() -> None:
    ego = EgoState("0", None, [1], 2**2000)  # type: ignore[arg-type]
    assert all(math.isnan(v) for v in (ego.x, ego.y, ego.heading, ego.speed))
    assert ego.problems() == [
        "ego.x: must be a real number, got str",
        "ego.y: must be a real number, got NoneType",
        "ego.heading: must be a real number, got list",
        f"ego.speed: must be representable as a float, got {str(2**2000)[:57]}...",
    ]
    assert EgoState(0, 0, 0, 10**5000).problems() == [
        "ego.speed: must be representable as a float, got <int>"
    ]


def test_problems_recurse_with_the_given_path() -> None:
    sc = Scene(actors=[car(1), car(2), car(3, length=-1.0)])
    f = make_frame(scene=sc, ads=Trajectory([], 1.0))
    assert f.problems() == [
        "frame.ads.waypoints: must contain at least one waypoint, got 0",
        "frame.scene.actors[2].length: must be > 0, got -1.0",
    ]
    assert f.problems("f0") == [p.replace("frame.", "f0.", 1) for p in f.problems()]


class Hostile:
    """An object whose repr, iteration and numeric conversion all fail."""

    def __repr__(self) -> str:
        raise RuntimeError("no repr")

    def __iter__(self) -> Any:
        raise RuntimeError("no iter")

    def __float__(self) -> float:
        raise RuntimeError("no float")


GARBAGE: list[Any] = [
    None, "x", object(), [], {}, 1 + 2j, [[1, 2], [3]], NAN, -1, True, b"ab", {1, 2}, 10**5000, Hostile(),
]


@pytest.mark.parametrize("g", GARBAGE, ids=lambda g: type(g).__name__)
def test_constructors_never_raise(g: Any) -> None:
    values = [
        EgoState(g, g, g, g, g, g),
        Actor(g, g, g, g, g, g, g, g),
        StopSignal(g, g, g, g, g, g),
        NavPoint(g, g, g),
        Trajectory(g, g),
        Scene(g, g, g, g),
        Scene([g], [g], [g], g),
        Frame(g, g, g, g, g),
    ]
    for v in values:
        assert isinstance(v.problems(), list)
        json.dumps(v.to_json(), allow_nan=False)  # still strict-JSON serialisable
        hash(v)
        assert v == v


def test_require_valid_raises_input_error_with_all_problems() -> None:
    f = make_frame(ego=EgoState(NAN, 0, 0, -1))
    with pytest.raises(InputError) as info:
        f.require_valid()
    assert info.value.problems == (
        "frame.ego.x: must be finite, got nan",
        "frame.ego.speed: must be ≥ 0, got -1.0",
    )
    assert isinstance(info.value, ValueError)
    assert "frame.ego.x" in str(info.value)


def test_input_error_pickles() -> None:
    err = pickle.loads(pickle.dumps(InputError(["a: bad", "b: worse"])))
    assert err.problems == ("a: bad", "b: worse") and str(err) == "a: bad; b: worse"
    assert InputError("single").problems == ("single",)


# --- JSON ---------------------------------------------------------------------------------------------

TRICKY = [0.1 + 0.2, 1 / 3, 5e-324, 2.2250738585072014e-308, -0.0, 1e308, 123456789.123456789, math.pi]


def test_frame_json_round_trip_is_bit_exact() -> None:
    ego = EgoState(*TRICKY[:4], length=TRICKY[6], width=TRICKY[7])
    tr = Trajectory(np.array(TRICKY).reshape(4, 2), np.array(TRICKY[:4]))
    f = make_frame(ego=ego, ads=tr, nav_point=NavPoint(TRICKY[4], TRICKY[5], TRICKY[0]))
    back = Frame.from_json(json.loads(json.dumps(f.to_json(), allow_nan=False)))
    assert back == f and hash(back) == hash(f)
    assert back.to_json() == f.to_json()
    assert [v.hex() for v in back.ads.waypoints.ravel().tolist()] == [v.hex() for v in TRICKY]
    assert math.copysign(1.0, back.nav_point.x) == -1.0  # -0.0 survives
    assert back.ego.x.hex() == TRICKY[0].hex()
    assert isinstance(back.scene.actors[2].id, str) and isinstance(back.scene.stop_signals[1].id, int)


def test_json_key_order_is_deterministic() -> None:
    d = make_frame().to_json()
    assert list(d) == ["t", "ego", "ads", "scene", "nav_point"]
    assert list(d["ego"]) == ["x", "y", "heading", "speed", "length", "width"]
    assert list(d["scene"]) == ["actors", "stop_signals", "road_boundaries", "speed_limit"]
    assert list(d["scene"]["actors"][0]) == ["id", "kind", "x", "y", "heading", "speed", "length", "width"]
    assert list(d["scene"]["stop_signals"][0]) == ["id", "kind", "x", "y", "heading", "state"]
    assert d["scene"]["actors"][0]["kind"] == "VEHICLE"
    assert json.dumps(d) == json.dumps(make_frame().to_json())


def test_invalid_frames_round_trip_with_their_problems() -> None:
    f = Frame(
        3,
        EgoState(NAN, INF, -INF, -1, 0, "w"),  # type: ignore[arg-type]
        Trajectory("abc", [1, NAN]),
        Scene([car(1, kind="bicycle"), car(1), "junk"], road_boundaries=[[[0, 0]]]),  # type: ignore[list-item]
        {"x": 1},  # type: ignore[arg-type]
    )
    text = json.dumps(f.to_json(), allow_nan=False)
    assert "NaN" in text and "Infinity" in text
    back = Frame.from_json(json.loads(text))
    assert back == f
    assert back.problems() == f.problems() and len(f.problems()) >= 8


@pytest.mark.parametrize(
    "mutate",
    [
        lambda d: d.pop("ego"),
        lambda d: d.__setitem__("t", "7"),
        lambda d: d.__setitem__("t", 7.0),
        lambda d: d["ego"].__setitem__("x", None),
        lambda d: d["ego"].__setitem__("x", "nan"),
        lambda d: d["ads"].__setitem__("waypoints", [[1, 2, 3]]),
        lambda d: d["scene"].__setitem__("actors", {}),
        lambda d: d["scene"]["actors"][0].pop("kind"),
        lambda d: d.__setitem__("_coercion", "x"),
    ],
)
def test_from_json_rejects_malformed_dicts(mutate: Any) -> None:
    d = make_frame().to_json()
    mutate(d)
    with pytest.raises(InputError):
        Frame.from_json(d)
    with pytest.raises(InputError):
        Frame.from_json([])  # type: ignore[arg-type]


def test_each_type_round_trips() -> None:
    f = make_frame()
    for obj in (f.ego, f.ads, f.scene, f.nav_point, f.scene.actors[0], f.scene.stop_signals[1]):
        assert type(obj).from_json(json.loads(json.dumps(obj.to_json()))) == obj


# --- equality and hashing -----------------------------------------------------------------------------


def test_equality_is_structural_and_hash_consistent() -> None:
    a, b = make_frame(), make_frame()
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    c = make_frame(ads=Trajectory([[1.0, 0.0], [2.0, 0.0], [3.0, 0.2]], 5.0))
    assert a != c
    assert Trajectory([[0, 0]], 1.0) != Trajectory([[0, 0]], [1.0])  # scalar vs per-waypoint speed
    assert Trajectory([[0.0, 0.0]], 1) == Trajectory([[-0.0, 0.0]], 1)
    assert hash(Trajectory([[0.0, 0.0]], 1)) == hash(Trajectory([[-0.0, 0.0]], 1))
    n1, n2 = Trajectory([[NAN, 0]], NAN), Trajectory([[float("nan"), 0]], float("nan"))
    assert n1 == n2 and hash(n1) == hash(n2)
    assert EgoState(0, 0, 0, 1) != NavPoint(0, 0, 0)
    assert car(1, kind="VEHICLE") == car(1)


def test_decision_round_trips_and_is_unhashable() -> None:
    tr = Trajectory([[0, 0], [1, 0]], [2.0, 1.5])
    d = Decision(Control.MITIGATOR, tr, HazardFlags(True, False, True), 42, {"t": 7, "input_errors": []})
    assert d.problems() == []
    back = Decision.from_json(json.loads(json.dumps(d.to_json(), allow_nan=False)))
    assert back == d
    with pytest.raises(TypeError):
        hash(d)
    assert Decision(Control.ADS, Trajectory([], 1), HazardFlags(), None, {}).problems() == [
        "decision.trajectory.waypoints: must contain at least one waypoint, got 0"
    ]
    with pytest.raises(InputError):
        Decision.from_json({**d.to_json(), "controller": "NOBODY"})
