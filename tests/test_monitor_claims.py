"""F-b (SPEC §5): the property suite, the refutation of the SPEC wording, the z3 lemma and its mutant."""

from __future__ import annotations

from argus_kernel.proofs.monitor_claims import (
    ALWAYS_RULE_MUTANT,
    STRICT_RULE_MUTANT,
    _replay_counterexample,
    prove_eventual_flag,
)
from argus_kernel.properties.monitor_props import test_Fb_prediction_and_eventual_flag_on_exact_scenes  # noqa: F401


def test_Fb_counterexample_is_real_on_the_shipped_monitor() -> None:
    cex = _replay_counterexample()
    assert cex["first_frame_failures"], "the stored F-b counterexample no longer reproduces"
    f = cex["first_frame_failures"][0]
    tp = f["first_predictable_frame"]
    flags, cs = cex["collision_flags"], cex["collision_frames"]
    assert not flags[tp] and cs[tp] > cs[tp - 1]  # suppressed by C^t > C^{t−1}
    assert any(flags[tp: f["true_contact_frame"] + 1])  # … and flagged later (F-b.eventual)


def test_Fb_eventual_proved_for_the_shipped_rule() -> None:
    proved, cex = prove_eventual_flag(horizon=60)
    assert proved and cex is None


def test_Fb_eventual_rejects_the_strict_rule_mutant() -> None:
    proved, cex = prove_eventual_flag(STRICT_RULE_MUTANT, horizon=8)
    assert not proved and cex is not None and "C" in cex


def test_Fb_prediction_property_catches_a_monitor_that_ignores_vehicle_history(monkeypatch: object) -> None:
    """The F-b.prediction check is not vacuous: a wrong monitor that never estimates (a, δ) fails it."""
    import pytest
    from argus_kernel.proofs.monitor_claims import _sample_prediction

    mp: pytest.MonkeyPatch = monkeypatch  # type: ignore[assignment]
    mp.setattr("argus_kernel.monitor.estimate_vehicle_controls", lambda *args: (0.0, 0.0))
    sample = _sample_prediction(150)
    assert sample["stats"]["prediction_failures"] > 0, sample["stats"]


def test_Fb_eventual_premise_is_satisfiable_for_every_span_and_a_vacuous_rule_is_rejected() -> None:
    """Issue 17: the F-b.eventual implication must not hold vacuously. Every span's premise (F-b.prediction
    and no flag on the span) is satisfiable for the shipped rule; for a rule that flags every predicted
    collision it is not, and the proof must say so instead of reporting PROVED."""
    from argus_kernel.proofs.claims import SmtQuery

    queries: list[SmtQuery] = []
    proved, _ = prove_eventual_flag(horizon=12, queries=queries)
    premises = [q for q in queries if q.name.endswith("premise satisfiable")]
    assert proved and len(premises) == 13 and all(q.result == "sat" for q in premises)
    proved, why = prove_eventual_flag(ALWAYS_RULE_MUTANT, horizon=12)
    assert not proved and why is not None and why.get("vacuous") is True
