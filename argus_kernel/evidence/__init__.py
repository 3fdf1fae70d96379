"""Certification evidence (issue 7): `argus-kernel evidence` runs the claims, the property suites, the
tests, a closed-loop subset and the benchmarks, and writes a bundle an assessor can read and a machine can
check. Not on the kernel's runtime path (it imports z3, casadi, pytest and matplotlib lazily)."""
