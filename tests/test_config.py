"""Unit tests of argus_kernel.config (SPEC §1 KernelConfig, §2 gate domain, §3/§4 parameters, §7 presets)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import pickle
from typing import Any

import numpy as np
import pytest

from argus_kernel.config import FIELD_DOCS, FIELD_RANGES, IDM_GAP_KINDS, ConfigError, KernelConfig

PAPER_VALUES: dict[str, Any] = {
    "M": 5, "N": 200, "R": 20, "l": 4, "dt": 0.05,
    "horizon": 60, "epsilon": 0.1,
    "enlarge_ego": 1.3, "enlarge_vehicle": 2.0, "enlarge_pedestrian": 1.5, "enlarge_static": 1.0,
    "ego_prediction": "paper", "collision_time_window": None, "stop_region_size": 3.0,
    "grid_cell": 1.0, "perception_range": 40.0, "stop_line_gap": 0.5,
    "idm_v0_factor": 0.72, "idm_s0": 4.0, "idm_T": 0.25, "idm_a": 11.0, "idm_b": 20.0, "idm_delta": 4.0,
    "idm_kind_gaps": None, "frame_budget_ms": 50.0,
}

RELEASE_GAPS = (
    ("pedestrian", (4.0, 0.1)),
    ("red_light", (6.0, 0.1)),
    ("static", (4.0, 0.1)),
    ("stop_sign", (2.0, 0.1)),
    ("vehicle", (4.0, 0.25)),
)


def raises(field: str, **kwargs: Any) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        KernelConfig(**kwargs)
    err = info.value
    assert err.field == field, str(err)
    assert err.rule and field in str(err) and err.rule in str(err)
    return err


# --- presets ------------------------------------------------------------------------------------------


#: What the road-ready default changes from the paper (SPEC §7 revision 2): (default, paper).
ROAD_READY = {"composed_safety": (True, False), "stop_lines": (True, False), "yellow_stop_decel": (4.0, None),
              "grid_cell": (0.5, 1.0), "road_boundary_inflation": (1.2, None), "obstacle_inflation": (1.3, None),
              "mitigator_path_colliders": (True, False), "mitigator_clear_side_colliders": (True, False),
              "astar_right_weight": (2.0, 0.0), "reroute_clearance_cap": (True, False),
              "recovery_strict": (True, False), "collider_response": (True, False),
              "collider_hold": (4, 1)}


def test_paper_preset_is_the_paper_and_the_default_is_road_ready() -> None:
    cfg, default = KernelConfig.paper(), KernelConfig()
    for name, value in PAPER_VALUES.items():
        assert getattr(cfg, name) == value, name
    for name, (road, paper) in ROAD_READY.items():
        assert getattr(default, name) == road and getattr(cfg, name) == paper, name
    # nothing else differs: every other field of the default is the paper's
    assert default.replace(**{k: p for k, (_, p) in ROAD_READY.items()}) == cfg
    assert cfg.digest() != default.digest()


def test_release_preset_has_no_road_ready_option() -> None:
    rel = KernelConfig.argus_release()
    for name, (_, paper) in ROAD_READY.items():
        assert getattr(rel, name) == paper, name


def test_release_preset_matches_spec_7() -> None:
    rel = KernelConfig.argus_release()
    assert (rel.M, rel.N, rel.R, rel.l) == (5, 200, 20, 3)
    assert rel.horizon == 40
    assert rel.collision_time_window == 1.01
    assert (rel.idm_a, rel.idm_b) == (24.0, 8.7)
    assert rel.idm_kind_gaps == RELEASE_GAPS
    changed = {"l", "horizon", "collision_time_window", "idm_a", "idm_b", "idm_kind_gaps"}
    paper = KernelConfig.paper()
    for f in dataclasses.fields(KernelConfig):
        if f.name not in changed:
            assert getattr(rel, f.name) == getattr(paper, f.name), f.name
    assert rel != paper and rel.digest() != paper.digest()


def test_release_per_kind_gaps_and_defaults() -> None:
    rel, paper = KernelConfig.argus_release(), KernelConfig.paper()
    assert rel.idm_gap_for("vehicle") == (4.0, 0.25)
    assert rel.idm_gap_for("pedestrian") == (4.0, 0.1)
    assert rel.idm_gap_for("static") == (4.0, 0.1)
    assert rel.idm_gap_for("red_light") == (6.0, 0.1)
    assert rel.idm_gap_for("stop_sign") == (2.0, 0.1)
    assert paper.idm_gap_for("vehicle") == (4.0, 0.25)
    assert paper.idm_gap_for("stop_sign") == (0.5, 0.25)  # SPEC §4: virtual leader, standstill gap 0.5 m
    partial = KernelConfig(idm_kind_gaps=(("vehicle", (3.0, 1.0)),))
    assert partial.idm_gap_for("vehicle") == (3.0, 1.0) and partial.idm_gap_for("pedestrian") == (4.0, 0.25)
    with pytest.raises(ValueError):
        paper.idm_gap_for("bicycle")


# --- ConfigError --------------------------------------------------------------------------------------


def test_config_error_carries_field_and_rule() -> None:
    err = ConfigError("M", "M must be ≥ 1")
    assert (err.field, err.rule) == ("M", "M must be ≥ 1")
    assert str(err) == "KernelConfig.M: M must be ≥ 1"
    assert isinstance(err, ValueError)
    back = pickle.loads(pickle.dumps(err))
    assert (back.field, back.rule, str(back)) == (err.field, err.rule, str(err))


# --- the gate domain (SPEC §2, gate_domain.py) --------------------------------------------------------


def test_gate_domain_violations_are_rejected() -> None:
    assert "1 ≤ l ≤ M" in raises("l", M=5, l=6).rule
    raises("l", l=0)
    raises("M", M=0)
    raises("N", N=0)
    raises("R", R=0)
    assert "G5" in raises("R", M=5, l=4, R=1).rule  # R = M − l: G6 holds, G5 fails
    assert "G6" in raises("R", M=10, l=3, R=5).rule  # R < M − l: chatter
    KernelConfig(M=5, l=4, R=2)  # R = M − l + 1: the smallest admissible R
    KernelConfig(M=1, l=1, R=1, N=1)


@pytest.mark.parametrize("name", ["M", "N", "R", "l", "horizon"])
def test_int_fields_reject_bool_float_and_str(name: str) -> None:
    for bad in (True, False, 5.0, "5", None, np.bool_(True)):
        raises(name, **{name: bad})


def test_numpy_integers_are_accepted_as_int() -> None:
    cfg = KernelConfig(M=np.int64(5), N=np.int32(200), horizon=np.uint16(60))
    assert type(cfg.M) is int and type(cfg.N) is int and type(cfg.horizon) is int
    assert cfg == KernelConfig()


# --- float fields -------------------------------------------------------------------------------------


def test_float_fields_accept_ints_and_store_floats() -> None:
    cfg = KernelConfig(idm_a=24, idm_b=np.float32(8.5), dt=np.float64(0.05))
    assert type(cfg.idm_a) is float and cfg.idm_a == 24.0
    assert type(cfg.idm_b) is float and type(cfg.dt) is float
    assert KernelConfig(idm_a=11).digest() == KernelConfig().digest()


@pytest.mark.parametrize("name", sorted(n for n, r in FIELD_RANGES.items() if r.kind == "float"))
def test_float_fields_reject_non_finite_wrong_type_and_out_of_range(name: str) -> None:
    r = FIELD_RANGES[name]
    for bad in (math.nan, math.inf, -math.inf, True, "1.0", 1j, [1.0]):
        raises(name, **{name: bad})
    raises(name, **{name: r.low - 1.0})
    raises(name, **{name: r.high + 1.0})
    if r.low_open:
        raises(name, **{name: r.low})
    if r.high_open:
        raises(name, **{name: r.high})
    if not r.optional:
        raises(name, **{name: None})


def test_specific_ranges() -> None:
    raises("dt", dt=0.0)
    raises("epsilon", epsilon=0.0)
    raises("enlarge_ego", enlarge_ego=0.9)  # shrinking boxes is not admissible
    raises("idm_v0_factor", idm_v0_factor=0.0)
    raises("idm_v0_factor", idm_v0_factor=1.01)
    raises("max_steer", max_steer=math.pi / 2)
    raises("collision_time_window", collision_time_window=-0.1)
    raises("horizon", horizon=0)
    KernelConfig(collision_time_window=0.0, idm_s0=0.0, idm_T=0.0, astar_deviation_weight=0.0)


def test_ego_prediction_modes() -> None:
    assert KernelConfig(ego_prediction="tracking").ego_prediction == "tracking"
    for bad in ("Paper", "", None, 1):
        raises("ego_prediction", ego_prediction=bad)


def test_stop_line_gap_must_lie_inside_the_region() -> None:
    assert "stop_region_size" in raises("stop_line_gap", stop_line_gap=3.0).rule
    raises("stop_line_gap", stop_region_size=0.4)
    KernelConfig(stop_line_gap=2.99)


def test_idm_kind_gaps_validation_and_normalisation() -> None:
    shuffled = tuple(reversed(RELEASE_GAPS))
    assert KernelConfig(idm_kind_gaps=shuffled).idm_kind_gaps == RELEASE_GAPS
    as_lists = KernelConfig(idm_kind_gaps=[["vehicle", [4, 1]]])  # type: ignore[arg-type]
    assert as_lists.idm_kind_gaps == (("vehicle", (4.0, 1.0)),)
    bad_values: list[Any] = [
        (),
        (("bicycle", (4.0, 0.1)),),
        (("vehicle", (4.0, 0.1)), ("vehicle", (3.0, 0.1))),
        (("vehicle", (-1.0, 0.1)),),
        (("vehicle", (4.0, 11.0)),),
        (("vehicle", (math.nan, 0.1)),),
        (("vehicle", (True, 0.1)),),
        (("vehicle", 4.0),),
        (("vehicle",),),
        "vehicle",
        {"vehicle": (4.0, 0.1)},
    ]
    for bad in bad_values:
        raises("idm_kind_gaps", idm_kind_gaps=bad)
    assert set(IDM_GAP_KINDS) == {k for k, _ in RELEASE_GAPS}


# --- replace / JSON / digest --------------------------------------------------------------------------


def test_replace_is_validated() -> None:
    cfg = KernelConfig()
    assert cfg.replace(l=3).l == 3 and cfg.l == 4
    with pytest.raises(ConfigError) as info:
        cfg.replace(l=6)
    assert info.value.field == "l"
    with pytest.raises(ConfigError) as info:
        cfg.replace(H=40)
    assert info.value.field == "H" and "unknown" in info.value.rule


def test_config_is_frozen_and_hashable() -> None:
    cfg = KernelConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.M = 6  # type: ignore[misc]
    assert hash(cfg) == hash(KernelConfig()) and len({cfg, KernelConfig(), KernelConfig.argus_release()}) == 2


def test_to_json_is_deterministic_and_round_trips() -> None:
    for cfg in (KernelConfig.paper(), KernelConfig.argus_release()):
        d = cfg.to_json()
        assert list(d) == [f.name for f in dataclasses.fields(KernelConfig)]
        back = KernelConfig.from_json(json.loads(json.dumps(d, allow_nan=False)))
        assert back == cfg and back.digest() == cfg.digest()
    assert KernelConfig.argus_release().to_json()["idm_kind_gaps"] == {
        "pedestrian": [4.0, 0.1], "red_light": [6.0, 0.1], "static": [4.0, 0.1],
        "stop_sign": [2.0, 0.1], "vehicle": [4.0, 0.25],
    }


def test_digest_is_sha256_of_canonical_json() -> None:
    cfg = KernelConfig.argus_release()
    text = cfg.canonical_json()
    assert " " not in text.replace("argus kernel", "")
    assert text == json.dumps(cfg.to_json(), sort_keys=True, separators=(",", ":"))
    assert cfg.digest() == hashlib.sha256(text.encode()).hexdigest()
    assert KernelConfig().digest() != KernelConfig(idm_b=20.000000000000004).digest()


def test_from_json_rejects_unknown_and_missing_keys() -> None:
    d = KernelConfig().to_json()
    with pytest.raises(ConfigError) as info:
        KernelConfig.from_json({**d, "H": 60})
    assert info.value.field == "H"
    del d["R"]
    with pytest.raises(ConfigError) as info:
        KernelConfig.from_json(d)
    assert info.value.field == "R"
    with pytest.raises(ConfigError) as info:
        KernelConfig.from_json({**KernelConfig().to_json(), "idm_kind_gaps": [["vehicle", [4, 1]]]})
    assert info.value.field == "idm_kind_gaps"
    with pytest.raises(ConfigError) as info:
        KernelConfig.from_json({**KernelConfig().to_json(), "M": 0})
    assert info.value.field == "M"


# --- documentation tables -----------------------------------------------------------------------------


def test_every_field_is_documented() -> None:
    names = [f.name for f in dataclasses.fields(KernelConfig)]
    assert list(FIELD_DOCS) == names
    for name, doc in FIELD_DOCS.items():
        assert doc.unit and doc.range and doc.source and doc.doc, name
        assert any(s in doc.source for s in ("paper", "SPEC", "release", "argus_kernel choice")), name
    assert "argus_kernel choice" in FIELD_DOCS["pp_lookahead"].source
    assert "release" in FIELD_DOCS["collision_time_window"].source


def test_field_ranges_cover_numeric_fields_and_contain_defaults() -> None:
    flags = {"envelope_enabled", "mitigator_rerouting", "mitigator_augmentation", "mitigator_path_colliders",
             "mitigator_clear_side_colliders", "reroute_clearance_cap", "recovery_strict", "composed_safety",
             "deadline", "stop_lines", "collider_response"}
    numeric = {f.name for f in dataclasses.fields(KernelConfig)} - {"ego_prediction", "idm_kind_gaps", *flags}
    assert set(FIELD_RANGES) == numeric
    for cfg in (KernelConfig.paper(), KernelConfig.argus_release()):
        for name, r in FIELD_RANGES.items():
            value = getattr(cfg, name)
            assert (value is None and r.optional) or r.violation(value) is None, name
    assert FIELD_RANGES["M"].describe() == "[1, 1024] (int)"
    assert FIELD_RANGES["idm_v0_factor"].describe() == "(0, 1]"
    assert FIELD_RANGES["collision_time_window"].describe() == "[0, 60] or None"
