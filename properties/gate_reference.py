"""The gate's mathematical model for property suites: re-exported from `argus_kernel.proofs.gate_reference`,
where it lives so that the checkers (the z3 gate proofs) do not import a test suite (docs/architecture.md).

Import in your own suite: ``from argus_kernel.properties.gate_reference import ReferenceGate, trace_violations``.
"""

from __future__ import annotations

from argus_kernel.proofs.gate_reference import ReferenceGate, Violation, trace_violations

__all__ = ["ReferenceGate", "Violation", "trace_violations"]
