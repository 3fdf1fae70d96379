"""F-d's bounded-work checks (proofs/fd_work.py): they hold on the shipped code and fail on wrong variants of
it (the count check dropped, A*'s budget not passed on)."""

from __future__ import annotations

from typing import Any

import pytest
from argus_kernel.proofs.fd_work import work_checks


def _failing(checks: list[Any]) -> set[str]:
    return {c.name for c in checks if not c.holds}


def test_Fd_bounded_work_checks_hold_on_the_shipped_code() -> None:
    checks = work_checks()
    assert len(checks) == 8 and not _failing(checks), [c for c in checks if not c.holds]
    names = {c.name for c in checks}
    assert {"one over the actors count", "every count at its limit", "A* within its expansion budget"} <= names


def test_Fd_bounded_work_fails_when_the_count_check_is_dropped(monkeypatch: pytest.MonkeyPatch) -> None:
    """Wrong variant: the kernel no longer rejects a frame on its counts; it reads the contents (range
    errors), so every one-over check fails."""
    import argus_kernel.kernel as kernel

    monkeypatch.setattr(kernel, "count_errors", lambda frame, *a: [])
    failing = _failing(work_checks())
    assert {f"one over the {n} count" for n in ("waypoints", "speeds", "actors", "stop_signals", "boundaries",
                                                 "boundary_vertices")} <= failing
    assert "A* within its expansion budget" not in failing


def test_Fd_bounded_work_fails_when_astar_ignores_its_budget(monkeypatch: pytest.MonkeyPatch) -> None:
    """Wrong variant: the reroute passes no budget to the search, which then expands past it."""
    import argus_kernel.rerouting as rerouting

    real = rerouting.local_path

    def unbounded(*args: Any, **kw: Any) -> Any:
        args = (*args[:12], 1 << 62, *args[13:])
        return real(*args, **kw)

    monkeypatch.setattr(rerouting, "local_path", unbounded)
    assert "A* within its expansion budget" in _failing(work_checks())
