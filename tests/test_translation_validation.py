"""Translation validation (proof-trust issue, item 2): the translator refuses what it cannot follow, the
differential check catches a translation that differs from CPython, and the shipped proofs are about the
constructor's domain and the mitigator's speed as shipped (item 1)."""

from __future__ import annotations

import pytest
import z3
from argus_kernel.proofs import gate_concrete as gc
from argus_kernel.proofs import gate_proofs as gp
from argus_kernel.proofs import translate as tr_module
from argus_kernel.proofs.mitigator_speed import VARIANTS as SPEED_VARIANTS
from argus_kernel.proofs.mitigator_speed import prove_speed
from argus_kernel.proofs.translate import NONE, TranslationError, translate

ALIAS_PROBE = """def step(self, c):
    bc = self._bc
    self._bc = [False] * 1
    bc[0] = c
    return self._bc[0]
"""


def _run_python(src: str, *args: object, state: dict[str, object]) -> object:
    ns: dict[str, object] = {}
    exec(src, ns)
    obj = type("S", (), {})()
    for k, v in state.items():
        setattr(obj, k, list(v) if isinstance(v, list) else v)
    return ns["step"](obj, *args)  # type: ignore[operator]


def test_G8_translator_refuses_the_alias_probe_that_cpython_answers_differently() -> None:
    assert _run_python(ALIAS_PROBE, True, state={"_bc": [False]}) is False  # CPython: the alias holds the old list
    with pytest.raises(TranslationError, match="alias"):
        translate(ALIAS_PROBE, {"_bc": [z3.BoolVal(False)]}, {"c": z3.Bool("c")}, {}, must_return=True)


@pytest.mark.parametrize("body", [
    "x = self._a\n    self._b = x\n    return 0",  # two attributes would share one list
    "self._b = self._a\n    return 0",
    "return c or 1",  # CPython returns an operand of `or`
    "for k in range(2):\n        pass\n    return 0",
    "while c:\n        pass\n    return 0",
])
def test_G8_translator_refuses_constructs_it_cannot_model_soundly(body: str) -> None:
    src = f"def step(self, c):\n    {body}\n"
    state = {"_a": [z3.BoolVal(False)], "_b": [z3.BoolVal(False)]}
    with pytest.raises(TranslationError):
        translate(src, state, {"c": z3.Int("c")}, {}, must_return=True)


@pytest.mark.parametrize("expr,env", [
    ("1 <= x <= 3", {"x": 2}), ("1 <= x <= 3", {"x": 5}), ("max(x, y)", {"x": 2, "y": 7}),
    ("min(x, y)", {"x": 2, "y": 7}), ("x if x > y else -y", {"x": 1, "y": 4}), ("x / 4", {"x": 3}),
    ("(y > 0 and x > 1) or not x", {"x": 0, "y": 3}),
])
def test_translator_agrees_with_cpython_on_expressions(expr: str, env: dict[str, int]) -> None:
    src = f"def f({', '.join(env)}):\n    return {expr}\n"
    ns: dict[str, object] = {}
    exec(src, ns)
    want = ns["f"](*env.values())  # type: ignore[operator]
    got = z3.simplify(translate(src, {}, {k: z3.IntVal(v) for k, v in env.items()}, {}, must_return=True).returned)
    value = z3.is_true(got) if z3.is_bool(got) else (got.as_fraction() if z3.is_rational_value(got) else got)
    assert value == want


def test_translator_short_circuits_and_tracks_none() -> None:
    src = """def f(self, xs):
    best = None
    for e in xs:
        if best is None or e < best:
            best = e
    return best
"""
    es = z3.Reals("e0 e1")
    tr = translate(src, {}, {"xs": list(es)}, {}, must_return=True)
    s = z3.Solver()
    s.add(z3.Not(z3.And(*[o.formula for o in tr.obligations])))
    assert s.check() == z3.unsat  # `e < best` is only evaluated where best is not None
    out = tr.returned
    assert isinstance(out, tr_module.Opt)
    s = z3.Solver()
    s.add(z3.Not(z3.And(z3.Not(out.none), out.some == z3.If(es[1] < es[0], es[1], es[0]))))
    assert s.check() == z3.unsat
    assert translate("def g():\n    return None\n", {}, {}, {}, must_return=True).returned is NONE
    bad = translate("def h():\n    x = None\n    return x + 1\n", {}, {}, {}, must_return=True)
    s = z3.Solver()
    s.add(z3.Not(z3.And(*[o.formula for o in bad.obligations])))
    assert s.check() == z3.sat  # None used as a number: a failed obligation (CPython raises TypeError)


def test_G1_G9_translation_validation_agrees_on_the_shipped_gate() -> None:
    d = gc.differential(sample=3000)
    assert d["ok"], d["mismatches"]
    assert all(p["disagreements"] == 0 for p in d["per_m"]) and d["evaluator_disagreements"] == 0
    assert [p["exhaustive"] for p in d["per_m"]] == [True, True, True, False, False]
    assert d["domain"]["cases"] == 5 * 10 ** 3 and d["domain"]["disagreements"] == 0


def test_G1_G9_translation_validation_catches_an_unsound_translator(monkeypatch: pytest.MonkeyPatch) -> None:
    """The translator as it was before the alias rule (a stale alias silently follows the rebind): on the
    alias mutant, its z3 term and CPython disagree, and the differential check says so."""
    original = tr_module._Executor._list

    def stale_alias_followed(self: tr_module._Executor, v: object, node: object) -> list[object]:
        if isinstance(v, tr_module._Ref):
            v = tr_module._Ref(v.attr, self.generation.get(v.attr, 0))
        return original(self, v, node)  # type: ignore[arg-type]

    monkeypatch.setattr(tr_module._Executor, "_list", stale_alias_followed)
    alias = next(m for m in gp.MUTANTS if m.name == "alias_after_rebind")
    d = gc.differential(alias.code(), max_m=3, sample=1000)
    assert not d["ok"] and sum(p["disagreements"] for p in d["per_m"]) > 0


def test_G5_the_proofs_hold_for_the_domain_the_constructor_accepts() -> None:
    N, R, l = gp._params("_t")
    for M in (1, 4, 7):
        accepted = gp.constructed(gp.shipped_code(), M, N, R, l)
        s = z3.Solver()
        s.add(accepted != z3.And(N >= 1, R >= 1, l >= 1, l <= M, R >= M - l + 1))
        assert s.check() == z3.unsat
    dropped = next(m for m in gp.MUTANTS if m.name == "domain_check_dropped").code()
    s = z3.Solver()
    s.add(gp.constructed(dropped, 3, N, R, l), R == 0)
    assert s.check() == z3.sat  # without the check, the proofs would have to cover R = 0


def test_gate_concrete_search_finds_nothing_on_the_shipped_gate_within_a_small_bound() -> None:
    assert gc.concrete_counterexample(gp.shipped_code(), max_m=2, depth=6) is None


def test_Fc_envelope_idm_is_proved_of_the_shipped_mitigator_speed() -> None:
    r = prove_speed()
    assert r["proved"] and r["witness"] == "sat", r


@pytest.mark.parametrize("variant", SPEED_VARIANTS, ids=lambda v: v.name)
def test_Fc_envelope_idm_rejects_each_wrong_mitigator_speed(variant: object) -> None:
    r = prove_speed(variant.source())  # type: ignore[attr-defined]
    assert not r["proved"] and r["counterexample"] is not None
