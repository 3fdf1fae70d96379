"""Property tests for ``KernelConfig`` validation (SPEC §1, §2; module ``argus_kernel.config``).

Strategies (importable): ``valid_config_kwargs()`` / ``valid_configs()`` draw admissible configurations
from ``FIELD_RANGES`` and the cross-field rules; ``invalid_config_changes()`` draws ``(field, kwargs)``
where ``kwargs`` breaks a rule of ``field`` and ``KernelConfig(**kwargs)`` — and ``cfg.replace(**kwargs)``
for any valid ``cfg`` — must raise ``ConfigError`` with ``.field == field``. Each change breaks exactly one
rule, except where the rules imply one another: M ≤ 0 also breaks l ≤ M, and stop_region_size ≤ 0 (or NaN)
also breaks stop_line_gap < stop_region_size; validation order makes the error name the drawn field.

Property functions are named after the requirement they check (``test_config_<requirement>``) and are
collected by ``tests/test_config_props.py``. Settings come from ``properties.profiles``.
"""

from __future__ import annotations

import json
import math
from typing import Any

from hypothesis import given
from hypothesis import strategies as st

from argus_kernel.config import (
    EGO_PREDICTION_MODES,
    FIELD_DOCS,
    FIELD_RANGES,
    IDM_GAP_KINDS,
    IDM_GAP_RANGES,
    ConfigError,
    FieldRange,
    KernelConfig,
)
from argus_kernel.gate_domain import gate_domain_violation

__all__ = [
    "invalid_config_changes",
    "test_config_digest_identifies_config",
    "test_config_every_invalid_config_raises_ConfigError_naming_field",
    "test_config_every_valid_config_constructs",
    "test_config_field_ranges_agree_with_validation",
    "test_config_json_round_trip_is_exact",
    "test_config_replace_revalidates",
    "valid_config_kwargs",
    "valid_configs",
]


Kwargs = dict[str, Any]
_GATE = ("M", "N", "R", "l")
_GAP_S0 = IDM_GAP_RANGES["s0"]
_GAP_T = IDM_GAP_RANGES["T"]


def _inside(r: FieldRange) -> st.SearchStrategy[Any]:
    if r.kind == "int":
        return st.integers(int(r.low), int(r.high))
    return st.floats(
        min_value=r.low, max_value=r.high, exclude_min=r.low_open, exclude_max=r.high_open, allow_nan=False
    )


def _outside(r: FieldRange) -> st.SearchStrategy[Any]:
    """Values of the right type that break the range ``r``."""
    if r.kind == "int":
        return st.integers(max_value=int(r.low) - 1) | st.integers(min_value=int(r.high) + 1)
    below = st.floats(max_value=r.low, exclude_max=not r.low_open)
    above = st.floats(min_value=r.high, exclude_min=not r.high_open)
    return below | above | st.just(math.nan) | st.just(math.inf) | st.just(-math.inf)


def _wrong_type(r: FieldRange) -> st.SearchStrategy[Any]:
    bad: st.SearchStrategy[Any] = st.booleans() | st.text(max_size=3) | st.just([1]) | st.complex_numbers()
    if not r.optional:
        bad = bad | st.none()
    if r.kind == "int":
        bad = bad | st.floats(allow_nan=False, allow_infinity=False)
    return bad


def _gaps() -> st.SearchStrategy[Any]:
    pair = st.tuples(_inside(_GAP_S0), _inside(_GAP_T))
    return st.dictionaries(st.sampled_from(IDM_GAP_KINDS), pair, min_size=1).map(lambda d: tuple(d.items()))


@st.composite
def valid_config_kwargs(draw: st.DrawFn) -> Kwargs:
    """Keyword arguments of an admissible ``KernelConfig`` (every field set)."""
    kw: Kwargs = {}
    for name, r in FIELD_RANGES.items():
        if name not in _GATE and name != "stop_line_gap":
            kw[name] = draw(_inside(r))
    m = draw(st.integers(1, int(FIELD_RANGES["M"].high)))
    l_ = draw(st.integers(1, m))
    kw.update(
        M=m,
        l=l_,
        R=draw(st.integers(m - l_ + 1, int(FIELD_RANGES["R"].high))),
        N=draw(_inside(FIELD_RANGES["N"])),
    )
    size = kw["stop_region_size"]
    kw["stop_line_gap"] = draw(st.floats(min_value=0.0, max_value=min(size, 20.0), exclude_max=True))
    kw["ego_prediction"] = draw(st.sampled_from(EGO_PREDICTION_MODES))
    kw["idm_kind_gaps"] = draw(st.none() | _gaps())
    for name in ("envelope_enabled", "mitigator_rerouting", "mitigator_augmentation", "mitigator_path_colliders"):
        kw[name] = draw(st.booleans())
    b_ego = kw["envelope_b_ego"]
    kw["envelope_B_lead"] = draw(st.floats(min_value=b_ego, max_value=FIELD_RANGES["envelope_B_lead"].high))
    return kw


def valid_configs() -> st.SearchStrategy[KernelConfig]:
    """Admissible configurations."""
    return valid_config_kwargs().map(lambda kw: KernelConfig(**kw))


@st.composite
def _gate_domain_cases(draw: st.DrawFn) -> tuple[str, Kwargs]:
    """Gate-domain violations (SPEC §2, gate_domain.py): l > M, or R < M − l + 1."""
    if draw(st.booleans()):
        m = draw(st.integers(1, int(FIELD_RANGES["l"].high) - 1))
        return "l", {"M": m, "l": draw(st.integers(m + 1, int(FIELD_RANGES["l"].high)))}
    m = draw(st.integers(2, int(FIELD_RANGES["M"].high)))
    l_ = draw(st.integers(1, m - 1))
    return "R", {"M": m, "l": l_, "R": draw(st.integers(1, m - l_))}


@st.composite
def _stop_gap_cases(draw: st.DrawFn) -> tuple[str, Kwargs]:
    """stop_line_gap ≥ stop_region_size (SPEC §4: the ego must stop inside the region)."""
    size = draw(st.floats(min_value=0.01, max_value=19.0))
    gap = draw(st.floats(min_value=size, max_value=20.0, exclude_max=True))
    return "stop_line_gap", {"stop_region_size": size, "stop_line_gap": gap}


def _bad_gaps() -> st.SearchStrategy[Any]:
    good_pair = st.tuples(_inside(_GAP_S0), _inside(_GAP_T))
    kind = st.sampled_from(IDM_GAP_KINDS)
    return st.one_of(
        st.just(()),
        st.tuples(st.tuples(st.text(max_size=8).filter(lambda k: k not in IDM_GAP_KINDS), good_pair)),
        kind.flatmap(lambda k: st.tuples(st.tuples(st.just(k), good_pair), st.tuples(st.just(k), good_pair))),
        st.tuples(st.tuples(kind, st.tuples(_outside(_GAP_S0), _inside(_GAP_T)))),
        st.tuples(st.tuples(kind, st.tuples(_inside(_GAP_S0), _outside(_GAP_T)))),
        st.tuples(st.tuples(kind, st.tuples(st.booleans(), _inside(_GAP_T)))),
        st.tuples(st.tuples(kind)),
        st.just("vehicle"),
        st.integers(),
    )


def _one_field(name: str, values: st.SearchStrategy[Any]) -> st.SearchStrategy[tuple[str, Kwargs]]:
    return values.map(lambda v: (name, {name: v}))


def invalid_config_changes() -> st.SearchStrategy[tuple[str, Kwargs]]:
    """``(field, kwargs)``: ``kwargs`` breaks a rule of ``field`` (see the module docstring)."""
    per_field = [_one_field(name, _outside(r) | _wrong_type(r)) for name, r in FIELD_RANGES.items()]
    unknown = st.text(max_size=10).filter(lambda s: s not in EGO_PREDICTION_MODES)
    bad_mode: st.SearchStrategy[Any] = st.one_of(unknown, st.integers(), st.none())
    ego = _one_field("ego_prediction", bad_mode)
    gaps = _one_field("idm_kind_gaps", _bad_gaps())
    envelope = _envelope_cases()
    flags = [_one_field(name, st.integers() | st.none() | st.text(max_size=3))
             for name in ("envelope_enabled", "mitigator_rerouting", "mitigator_augmentation",
                          "mitigator_path_colliders")]
    return st.one_of(*per_field, _gate_domain_cases(), _stop_gap_cases(), ego, gaps, envelope, *flags)


@st.composite
def _envelope_cases(draw: st.DrawFn) -> tuple[str, Kwargs]:
    """envelope_B_lead < envelope_b_ego (SPEC §5 F-c: Φ_safe is not invariant then)."""
    b_ego = draw(st.floats(min_value=0.02, max_value=50.0))
    b_lead = draw(st.floats(min_value=0.01, max_value=b_ego, exclude_max=True))
    return "envelope_B_lead", {"envelope_b_ego": b_ego, "envelope_B_lead": b_lead}


def _expect_config_error(field: str, kwargs: Kwargs, base: KernelConfig | None = None) -> ConfigError:
    try:
        if base is None:
            KernelConfig(**kwargs)
        else:
            base.replace(**kwargs)
    except ConfigError as err:
        assert err.field == field, (err.field, field, str(err))
        assert isinstance(err, ValueError)
        assert err.rule and field in str(err) and err.rule in str(err)
        return err
    raise AssertionError(f"no ConfigError for {kwargs!r} (expected one naming {field!r})")


@given(valid_config_kwargs())
def test_config_every_valid_config_constructs(kwargs: Kwargs) -> None:
    """CFG-VALID (SPEC §1): every admissible parameter set constructs; values are kept (float fields as
    float) and the gate parameters lie in the gate domain."""
    cfg = KernelConfig(**kwargs)
    for name, value in kwargs.items():
        stored = getattr(cfg, name)
        if name == "idm_kind_gaps" and value is not None:
            assert stored == tuple(sorted(value))
        else:
            assert stored == value
        r = FIELD_RANGES.get(name)
        if r is not None and stored is not None:
            assert type(stored) is (int if r.kind == "int" else float)
    assert gate_domain_violation(cfg.M, cfg.N, cfg.R, cfg.l) is None
    assert hash(cfg) == hash(KernelConfig(**kwargs))


@given(invalid_config_changes())
def test_config_every_invalid_config_raises_ConfigError_naming_field(case: tuple[str, Kwargs]) -> None:
    """CFG-INVALID (SPEC §1, §2): an inadmissible value raises ConfigError whose ``field`` is the broken
    field and whose message names the field and the rule."""
    field, kwargs = case
    _expect_config_error(field, kwargs)


@given(valid_configs(), invalid_config_changes())
def test_config_replace_revalidates(cfg: KernelConfig, case: tuple[str, Kwargs]) -> None:
    """CFG-REPLACE: ``replace`` validates like the constructor, from any valid base configuration."""
    field, kwargs = case
    _expect_config_error(field, kwargs, base=cfg)


@given(valid_configs())
def test_config_json_round_trip_is_exact(cfg: KernelConfig) -> None:
    """CFG-JSON: ``from_json(json.loads(json.dumps(to_json())))`` equals the config, bit for bit, and has the
    same digest; the canonical JSON is strict (no NaN)."""
    text = json.dumps(cfg.to_json(), allow_nan=False)
    back = KernelConfig.from_json(json.loads(text))
    assert back == cfg
    assert back.canonical_json() == cfg.canonical_json()
    assert back.digest() == cfg.digest()
    for name in FIELD_RANGES:
        a, b = getattr(cfg, name), getattr(back, name)
        assert (a is None and b is None) or (type(a) is type(b) and (float(a).hex() == float(b).hex()))


@given(valid_configs(), valid_configs())
def test_config_digest_identifies_config(a: KernelConfig, b: KernelConfig) -> None:
    """CFG-DIGEST: equal configurations have equal digests and different ones different digests."""
    assert (a == b) == (a.digest() == b.digest())
    assert a.digest() == a.replace().digest()
    assert len(a.digest()) == 64 and int(a.digest(), 16) >= 0


def _context(name: str, value: Any) -> Kwargs:
    """Other fields set so that only ``name``'s own range decides admissibility."""
    if name == "M":
        return {"M": value, "l": 1, "R": max(1, min(int(FIELD_RANGES["R"].high), value))}
    if name == "l":
        return {"M": int(FIELD_RANGES["M"].high), "l": value, "R": int(FIELD_RANGES["R"].high)}
    if name == "R":
        return {"M": 1, "l": 1, "R": value}
    if name == "stop_region_size":
        return {"stop_region_size": value, "stop_line_gap": 0.0}
    if name == "stop_line_gap":
        return {"stop_line_gap": value, "stop_region_size": FIELD_RANGES["stop_region_size"].high}
    if name == "envelope_b_ego":
        return {"envelope_b_ego": value, "envelope_B_lead": FIELD_RANGES["envelope_B_lead"].high}
    if name == "envelope_B_lead":
        return {"envelope_B_lead": value, "envelope_b_ego": math.ulp(0.0)}  # the least admissible b_ego
    return {name: value}


@st.composite
def _field_and_value(draw: st.DrawFn) -> tuple[str, Any]:
    name = draw(st.sampled_from(sorted(FIELD_RANGES)))
    r = FIELD_RANGES[name]
    if r.kind == "int":
        return name, draw(st.integers(int(r.low) - 3, int(r.high) + 3))
    edges = [r.low, r.high]
    edges += [math.nextafter(e, d) for e in (r.low, r.high) for d in (-math.inf, math.inf)]
    return name, draw(st.sampled_from(edges) | st.floats() | _inside(r))


@given(_field_and_value())
def test_config_field_ranges_agree_with_validation(case: tuple[str, Any]) -> None:
    """CFG-RANGES: a numeric value is accepted iff ``FIELD_RANGES`` admits it (boundaries included), so
    the published ranges are exactly the validation rules; FIELD_DOCS documents every field."""
    name, value = case
    r = FIELD_RANGES[name]
    admitted = r.violation(value) is None
    try:
        cfg = KernelConfig(**_context(name, value))
    except ConfigError as err:
        assert not admitted, (name, value, str(err))
        assert err.field == name
    else:
        assert admitted, (name, value)
        assert getattr(cfg, name) == value
    assert set(FIELD_DOCS) == {f for f in KernelConfig.__dataclass_fields__}
    assert FIELD_DOCS[name].range == r.describe()
