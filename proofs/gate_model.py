"""The translated takeover gate: its sources, the symbolic state and the translation of its constructor
and step (`proofs.translate` on the shipped source text), shared by the proofs (`proofs.gate_proofs`) and
the translation validation (`proofs.gate_concrete`). Nothing here models the gate: every term is the
translation of its code."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import z3
from argus_kernel.proofs.translate import TranslationError, merge_state, method_source, translate

from argus_kernel.gate import TakeoverGate
from argus_kernel.gate_domain import gate_domain_violation

__all__ = ["GateCode", "constructed", "shipped_code"]

_CONSTS: dict[str, Any] = {"_ADS": z3.BoolVal(False), "_MITIGATOR": z3.BoolVal(True)}


@dataclass(frozen=True)
class GateCode:
    """The source of the translated code: the shipped one or a mutant's."""

    name: str
    step_src: str
    reset_src: str
    init_src: str = ""  # TakeoverGate.__init__ ("" = the shipped one)
    domain_src: str = ""  # gate_domain.gate_domain_violation ("" = the shipped one)

    def init(self) -> str:
        """The source of `TakeoverGate.__init__` under proof."""
        return self.init_src or method_source(TakeoverGate.__init__)

    def domain(self) -> str:
        """The source of `gate_domain_violation` under proof."""
        return self.domain_src or method_source(gate_domain_violation)


def shipped_code() -> GateCode:
    """The shipped sources of `TakeoverGate.step`, `_reset`, `__init__` and `gate_domain_violation`, which
    G1–G9 are proved about."""
    return GateCode("shipped", method_source(TakeoverGate.step), method_source(TakeoverGate._reset),
                    method_source(TakeoverGate.__init__), method_source(gate_domain_violation))


def _construct(code: GateCode, M: int, N: Any, R: Any, l: Any) -> tuple[dict[str, Any], Any]:
    """`TakeoverGate(M, N, R, l)` translated from the source of `__init__`: its call of
    `gate_domain_violation` is the translation of that function's source and its call of `_reset` that of
    `_reset`'s. Returns the state it builds and the condition under which it returns a gate (it does not
    raise, every obligation of the three holds, and the parameters it stores are the ones it was given)."""
    def domain(args: list[Any], alive: Any, ex: Any) -> Any:
        tr = translate(code.domain(), {}, dict(zip(("M", "N", "R", "l"), args, strict=True)), {},
                       must_return=True)
        ex.obligations.extend(tr.obligations)
        return tr.returned

    def reset(args: list[Any], alive: Any, ex: Any) -> Any:
        tr = translate(code.reset_src, ex.state, {}, _CONSTS, must_return=False)
        ex.obligations.extend(tr.obligations)
        ex.state = merge_state(alive, tr.state, ex.state)
        return None

    placeholder = _sym_state(M, N, R, l, "uninit")
    tr = translate(code.init(), placeholder, {"M": M, "N": N, "R": R, "l": l}, _CONSTS,
                   must_return=False, calls={"gate_domain_violation": domain, "self._reset": reset})
    if tr.state["_M"] is not M:
        raise TranslationError("the constructor does not store the window size it was given")
    ok = z3.And(tr.completes, *[o.formula for o in tr.obligations],
                tr.state["_N"] == N, tr.state["_R"] == R, tr.state["_l"] == l)
    return dict(tr.state), ok  # not simplified: z3 orders a simplified term by its context's ids


def constructed(code: GateCode, M: int, N: Any, R: Any, l: Any) -> Any:
    """The parameters for which `TakeoverGate(M, N, R, l)` returns a gate (`_construct`). Every gate claim
    is proved for the gates the constructor accepts, so a domain check dropped or weakened in the code is
    a counterexample (docs/proofs.md "the domain")."""
    return _construct(code, M, N, R, l)[1]



def _params(tag: str = "") -> tuple[Any, Any, Any]:
    return z3.Int(f"N{tag}"), z3.Int(f"R{tag}"), z3.Int(f"l{tag}")


def _sym_state(M: int, N: Any, R: Any, l: Any, tag: str) -> dict[str, Any]:
    return {
        "_M": M, "_N": N, "_R": R, "_l": l,
        "_mit": z3.Bool(f"mit_{tag}"),
        "_bc": [z3.Bool(f"bc{j}_{tag}") for j in range(M)],
        "_bs": [z3.Bool(f"bs{j}_{tag}") for j in range(M)],
        "_i": z3.Int(f"i_{tag}"), "_nc": z3.Int(f"nc_{tag}"), "_ns": z3.Int(f"ns_{tag}"),
        "_run": z3.Int(f"run_{tag}"), "_clean": z3.Int(f"clean_{tag}"),
    }



@dataclass
class _Step:
    post: dict[str, Any]
    out: Any  # z3 Bool: True = MITIGATOR
    obligations: list[Any]
    reads: set[str]
    writes: set[str]


def _transition(code: GateCode, pre: dict[str, Any], c: Any, s: Any, st: Any, im: Any) -> _Step:
    tr = translate(code.step_src, pre, {"flags": {"collision": c, "signal": s, "stall": st, "imminent": im}},
                   _CONSTS, must_return=True)
    return _Step(tr.state, tr.returned, [o.formula for o in tr.obligations], tr.reads, tr.writes)
