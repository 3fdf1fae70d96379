"""The shipped benchmarks report what issue 21 asks (p99 beside median and maximum; a profile on request)
and bound the work of rerouting; no test here depends on how fast the machine is."""

from __future__ import annotations

import pytest
from argus_kernel.benchmarks import kernel as kernel_bench
from argus_kernel.benchmarks import mitigator as mitigator_bench

from argus_kernel.cli import main
from argus_kernel.config import KernelConfig
from argus_kernel.mitigator import HazardMitigator
from argus_kernel.monitor import HazardMonitor
from argus_kernel.rerouting import _MAX_EXPANSIONS


def test_kernel_bench_reports_median_p99_and_max_per_mode() -> None:
    result = kernel_bench.run(frames=40, sizes=(4,), repeat=2)
    assert [(r["actors"], r["control"]) for r in result["rows"]] == [(4, "ADS"), (4, "MITIGATOR"), (4, "RESPONSE")]
    for row in result["rows"]:
        step = row["step_ms"]
        assert row["frames"] > 0 and 0.0 < step["median"] <= step["p99"] <= step["max"]
    assert result["worst_step_ms"] == max(r["step_ms"]["max"] for r in result["rows"])
    text = kernel_bench.report(result)
    assert "step p99" in text and "least of 2 repetitions" in text


def test_Fd_kernel_bench_response_mode_runs_the_collider_response_with_all_four_candidates(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """F-d's worst step is measured over the bench's modes, so the RESPONSE mode must exercise the collider
    response's most expensive case — four candidates (the plan, a stop, a hold and proceeding), each
    predicted — on many of its mitigator frames."""
    from argus_kernel import mitigator as mitigator_mod
    from argus_kernel.control import Control
    from argus_kernel.kernel import ArgusKernel

    counts: list[int] = []
    inside = [False]
    response, predicted = mitigator_mod.HazardMitigator.collider_response, mitigator_mod.HazardMitigator._predicted

    def spy_response(self: HazardMitigator, *args: object, **kwargs: object) -> object:
        inside[0] = True
        counts.append(0)
        try:
            return response(self, *args, **kwargs)  # type: ignore[arg-type]
        finally:
            inside[0] = False

    def spy_predicted(self: HazardMitigator, *args: object, **kwargs: object) -> object:
        if inside[0]:
            counts[-1] += 1
        return predicted(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(mitigator_mod.HazardMitigator, "collider_response", spy_response)
    monkeypatch.setattr(mitigator_mod.HazardMitigator, "_predicted", spy_predicted)
    kernel = ArgusKernel(KernelConfig())
    mitigated = sum(kernel.step(frame).controller is Control.MITIGATOR
                    for frame in kernel_bench._frames(64, True, 80, crossing=True))
    four = sum(1 for c in counts if c >= 4)
    assert mitigated >= 40 and four >= 20, (mitigated, four, counts)


def test_bench_profile_prints_where_the_time_goes(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "gate", "--profile", "--profile-top", "3"]) == 0
    out = capsys.readouterr().out
    assert "cProfile" in out and "cumulative" in out and "TakeoverGate.step" in out


def test_astar_stops_at_its_budget_and_the_mitigator_stops_before_the_wall() -> None:
    """Bounded work: a wall without a gap, open road on both sides (no small region for the enclosure
    check): A* spends exactly its budget, the reroute is blocked and the wall becomes a leader."""
    frame = mitigator_bench.budget_layout()
    cfg = KernelConfig()
    plan = HazardMitigator(cfg).plan(frame, HazardMonitor(cfg).evaluate(frame))
    assert plan.reroute.blocked and plan.reroute.expansions == _MAX_EXPANSIONS
    wall = [lead for lead in plan.leaders if lead.kind == "blockage"]
    assert len(wall) == 1 and wall[0].gap < 30.0 - 0.5 * frame.ego.length  # the IDM stops before the wall


def test_enclosed_goal_is_found_without_a_whole_grid_search() -> None:
    """The worst layout's goal is walled in: the enclosure check ends the whole-grid search at once; the
    result is blocked, as a full A* search would also find."""
    frame = mitigator_bench.worst_layout()
    cfg = KernelConfig.paper()  # the layout is drawn for 1 m cells
    plan = HazardMitigator(cfg).plan(frame, HazardMonitor(cfg).evaluate(frame))
    assert plan.reroute.blocked and plan.reroute.expansions < 1000
    # the road-ready 0.5 m grid: four times the cells, the same answer within the expansion budget
    cfg = KernelConfig()
    plan = HazardMitigator(cfg).plan(frame, HazardMonitor(cfg).evaluate(frame))
    assert plan.reroute.blocked and plan.reroute.expansions <= _MAX_EXPANSIONS



def test_G0_switch_bench_reports_on_off_difference_per_mode() -> None:
    from argus_kernel.benchmarks import switch as switch_bench

    result = switch_bench.run(frames=12, actors=4, repeat=1, rounds=1)
    assert [r["control"] for r in result["rows"]] == ["ADS", "MITIGATOR"]
    for r in result["rows"]:
        assert r["on_ms"] > 0 and r["off_ms"] > 0 and r["difference_ms"] == r["on_ms"] - r["off_ms"]
    assert "on - off" in switch_bench.report(result)


def test_hostile_bench_reports_every_case_and_memory_stays_bounded() -> None:
    from argus_kernel.benchmarks import hostile

    result = hostile.run(repeat=1, frames=2_000)
    assert {r["case"] for r in result["rows"]} == set(hostile.cases())
    assert all(r["controller"] == "MITIGATOR" and r["reason"] for r in result["rows"] if r["case"] != "every count "
               "at its limit")
    assert result["obeyed_remembered"] <= 1024 and "worst hostile step" in hostile.report(result)


@pytest.mark.parametrize(("worst", "code"), [(4.2, 0), (5.0, 0), (6.1, 1)])
def test_bench_kernel_bound_ms_judges_the_worst_step(monkeypatch: pytest.MonkeyPatch,
                                                     capsys: pytest.CaptureFixture[str], worst: float,
                                                     code: int) -> None:
    """`bench kernel --bound-ms 5`: the deployment machine's judgement of F-d's measured part (exit 1 over the
    bound, at the bound within it); the bench itself is stubbed, so the test does not depend on this machine."""
    monkeypatch.setattr(kernel_bench, "run", lambda: {"worst_step_ms": worst})
    monkeypatch.setattr(kernel_bench, "report", lambda result: f"stub {result['worst_step_ms']}")
    assert main(["bench", "kernel", "--bound-ms", "5"]) == code
    out = capsys.readouterr().out
    assert ("OVER the bound" in out) == (code == 1) and f"stub {worst}" in out
    assert main(["bench", "kernel"]) == 0  # without a bound the bench only reports
