"""The Markdown tables of `simulate`'s ``results.md`` (issue 6; issue 19: rendering out of `metrics`): one
function, `markdown`, from the summary `argus_kernel.sim.metrics.summarise` computes. The metrics themselves
and their definitions are `argus_kernel.sim.metrics`. Deterministic text; not on the kernel's runtime path."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from argus_kernel.sim.metrics import ASSUMPTION_IDS, RATES, SCORES, SKILLS

__all__ = ["markdown"]


def _fc_cell(fc: Any) -> str:
    if not isinstance(fc, Mapping):
        return "n/a"
    if not fc.get("leader_at_takeover"):
        return "not a leader"
    return "premise held" if fc.get("in_phi_safe") else "outside Φ_safe"


def _fmt(value: Any, digits: int) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    if isinstance(value, int):
        return str(value)
    text = f"{float(value):.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def _cell(value: Any) -> str:
    return str(value).replace("|", "\\|").replace("\n", " ")


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return lines


def _reduction_cell(value: float | None, met: bool | None) -> str:
    if value is None:
        return "n/a"
    return f"{_fmt(value, 2)} {'✓' if met else '✗'}"


def _composed_section(rq1: Sequence[Mapping[str, Any]]) -> list[str]:
    """Rear-end collisions and kernel assumption violations per stand-in and perception mode (the RQ1
    rows: bare, +Argus, +Argus*)."""
    seen = {a for r in rq1 for a in r.get("assumption_violations") or {}}
    ids = [a for a in ASSUMPTION_IDS if a in seen] + sorted(seen - set(ASSUMPTION_IDS))
    rows = []
    for r in rq1:
        frames = r.get("assumption_violations") or {}
        runs_with = r.get("assumption_violation_runs") or {}
        cells = [f"{frames.get(a, 0)} ({runs_with.get(a, 0)})" if r["kernel"] else "n/a" for a in ids]
        rows.append([r["label"], _fmt(r["runs"], 0), _fmt(r.get("collisions"), 0), _fmt(r.get("rear_end"), 0),
                     _fmt(r.get("rear_end_static"), 0), *cells])
    return ["## Rear-end collisions and kernel assumption violations", "",
            "Collisions: all collision violations; rear-end: the ego ran into a leader ahead in its lane "
            "(moving, within ±30° of its heading, or static; \"static\": the static ones among them), classified "
            "from the cause the runner records. Per assumption id: frames at which the kernel reported the "
            "assumption violated (in parentheses: runs with at least one such frame); n/a for the bare ADS.",
            "", *_table(["ADS", "Runs", "Collisions", "Rear-end", "static", *ids], rows), ""]


def markdown(summary: Mapping[str, Any]) -> str:
    """The paper's tables as Markdown from a `summarise` result (sections without data are omitted, except
    the mitigator-collision acceptance line). Percentages and per-km rates with 2 decimals, P/R/F3 with 3."""
    out: list[str] = []
    rq1 = list(summary.get("rq1") or [])
    if rq1:
        out += ["## RQ1: resilience (SR, RC, DS in %; violations per km)", "",
                "`<ADS>` = bare ADS, `+Argus` = with the kernel on perturbed perception, "
                "`+Argus*` = with the kernel on privileged perception.", ""]
        out += _table(["ADS", "Runs", "km", "SR", "RC", "DS", "Coll", "Stop", "Stall"],
                      [[r["label"], _fmt(r["runs"], 0), _fmt(r["km"], 2),
                        *(_fmt(r[k], 2) for k in (*SCORES, *RATES))] for r in rq1])
        out.append("")

    red = summary.get("reductions") or {}
    if red.get("rows"):
        floor = red["floor"]
        out += ["## RQ1: violation reductions (%) vs the bare ADS", "",
                f"Paper floor: Coll ≥ {floor['Coll']:.2f} %, Stop ≥ {floor['Stop']:.2f} %, "
                f"Stall ≥ {floor['Stall']:.2f} % (✓ met, ✗ not met).", ""]
        rows = [[r["ads"], r["perception"], *(_reduction_cell(r["reduction"][k], r["floor_met"][k]) for k in RATES)]
                for r in red["rows"]]
        rows += [[f"**mean over ADS** ({a['n_ads']})", a["perception"],
                  *(_reduction_cell(a["reduction"][k], a["floor_met"][k]) for k in RATES)] for a in red["average"]]
        ov = red["overall"]
        rows.append(["**overall mean**", "all", *(_reduction_cell(ov["reduction"][k], ov["floor_met"][k])
                                                  for k in RATES)])
        out += _table(["ADS", "Perception", "Coll", "Stop", "Stall"], rows)
        out.append("")

    if rq1:
        seen = {s for r in rq1 for s in r["skills"]}
        skills = [s for s in SKILLS if s in seen] + sorted(seen - set(SKILLS))
        out += ["## RQ1: multi-skill success rate (%)", ""]
        out += _table(["ADS", *skills], [[r["label"], *(_fmt(r["skills"].get(s), 2) for s in skills)] for r in rq1])
        out.append("")

    acc = list(summary.get("accuracy") or [])
    if acc:
        out += ["## RQ3: takeover accuracy (3-second rule, F3)", ""]
        out += _table(["ADS", "Perception", "TP", "FP", "FN", "Precision", "Recall", "F3"],
                      [[a["ads"], _fmt(a["perception"], 0), _fmt(a["TP"], 0), _fmt(a["FP"], 0), _fmt(a["FN"], 0),
                        _fmt(a["precision"], 3), _fmt(a["recall"], 3), _fmt(a["F3"], 3)] for a in acc])
        out.append("")

    if rq1:
        out += _composed_section(rq1)

    abl = list(summary.get("ablation") or [])
    if abl:
        out += ["## RQ4: ablation of the mitigator", ""]
        out += _table(["ADS", "Variant", "Perception", "Runs", "SR", "RC", "DS", "Coll", "Stop", "Stall"],
                      [[a["ads"], a["variant"], _fmt(a["perception"], 0), _fmt(a["runs"], 0),
                        *(_fmt(a[k], 2) for k in (*SCORES, *RATES))] for a in abl])
        out.append("")

    sweeps = list(summary.get("sweeps") or [])
    if sweeps:
        out += ["## Parameter sweeps", ""]
        out += _table(["ADS", "Perception", "Variant", "Runs", "Precision", "Recall", "F3", "SR", "RC", "DS"],
                      [[s["ads"], _fmt(s["perception"], 0), s["variant"], _fmt(s["runs"], 0),
                        _fmt(s["precision"], 3), _fmt(s["recall"], 3), _fmt(s["F3"], 3),
                        *(_fmt(s[k], 2) for k in SCORES)] for s in sweeps])
        out.append("")

    mc = summary.get("mitigator_collisions")
    if mc is not None:
        out += ["## Mitigator collisions", "",
                "Mitigator collisions after a takeover inside Φ_safe from a state that was not already lost: "
                f"**{mc.get('count_in_phi_safe_not_doomed', 0)}** (acceptance: 0"
                + (f"; the RQ4 ablation variants, which remove parts of the mitigator on purpose, add "
                   f"{mc.get('count_in_phi_safe_not_doomed_ablated', 0)}" if summary.get("ablation") else "")
                + "). All mitigator collisions: "
                f"{mc['count']} (after a takeover inside Φ_safe: {mc['count_in_phi_safe']}, of which from a lost "
                f"state: {mc.get('count_in_phi_safe_doomed', 0)}; outside Φ_safe: {mc['count_outside_phi_safe']}; "
                f"unknown: {mc['count_unknown']}). With the 3-s braking window instead of braking and standing "
                f"for 10 s (the earlier reading): {mc.get('count_in_phi_safe_not_doomed_3s', 0)}.",
                "",
                "\"In Φ_safe\" is F-c's set, checked at the takeover frame against the mitigator's leaders "
                "(`argus_kernel.envelope.phi_safe`). It bounds longitudinal gaps to leaders only, so every takeover "
                "also records exact counterfactuals on a copy of the world: \"Brake\" (full braking straight "
                "ahead avoids every contact for 3 s), \"Stand\" (braking to a stop and standing there avoids every "
                "contact for 10 s: a 3-s window calls braking safe for an ego that stops and is hit where it "
                "stands) and \"Drive\" (driving on along the route at full acceleration avoids every contact "
                "for 3 s). When Stand and Drive both say no, the state was already lost at the takeover "
                "(\"lost\": an inevitable collision as far as these manoeuvres tell; steering and reversing "
                "escapes are not searched), and no controller that only brakes or accelerates could have avoided "
                "the contact. F-c's premise "
                "(\"F-c\" column) asks more: the actor hit was a leader at the takeover (ahead in the ego's lane, "
                "same direction or static) and the ego was in Φ_safe with respect to it. Collisions with F-c's "
                f"premise holding: **{mc.get('count_fc_premise', 0)}**, of which "
                f"{mc.get('count_fc_premise_without_augmentation', 0)} in the ablation variants without leading-actor "
                "augmentation (they drop leaders F-c's envelope is applied to, so these are expected and show "
                "what augmentation is for); any other would falsify F-c in closed loop.", ""]
        if mc["list"]:
            out += _table(["Scenario", "ADS", "Perception", "Variant", "Seed", "t (s)", "Kind", "Other",
                           "In Φ_safe", "Brake", "Stand", "Drive", "F-c", "Detail"],
                          [[d["scenario"], d["ads"], _fmt(d["perception"], 0), d["variant"], _fmt(d["seed"], 0),
                            _fmt(d["t"], 2), d["kind"], _fmt(d["other"], 0), _fmt(d["in_phi_safe"], 0),
                            _fmt(d.get("brake_avoidable"), 0), _fmt(d.get("stand_avoidable"), 0),
                            _fmt(d.get("drive_avoidable"), 0),
                            _fc_cell(d.get("fc")), d["detail"]]
                           for d in mc["list"]])
            out.append("")
    dnh = summary.get("do_no_harm")
    if dnh is not None:
        out += ["## Do no harm: violations the kernel introduced", "",
                "Every violation of a kernel run (full kernel) that the bare run of the same scenario, stand-in "
                "and seed does not have, per kind: **" + str(dnh["count"]) + "** ("
                + (", ".join(f"{a}: {n}" for a, n in dnh["per_ads"].items()) or "none") + "). The cause is the "
                "controller at the violation and the takeover in force (its start and what triggered it).", ""]
        if dnh["introduced"]:
            out += _table(["Scenario", "ADS", "Perception", "t (s)", "Kind", "Controller", "Takeover at",
                           "Trigger", "Detail"],
                          [[d["scenario"], d["ads"], _fmt(d["perception"], 0), _fmt(d["t"], 2), d["kind"],
                            _fmt(d["controller"], 0), _fmt(d["takeover_start"], 2), _fmt(d["trigger"], 0),
                            d["detail"]] for d in dnh["introduced"]])
            out.append("")
        out += [f"Takeovers that start within one frame before a violation the bare run has too (too late to "
                f"help, charged to the kernel): {len(dnh['late_takeovers'])}.", ""]
        if dnh["late_takeovers"]:
            out += _table(["Scenario", "ADS", "Perception", "Kind", "t (s)", "Takeover at"],
                          [[d["scenario"], d["ads"], _fmt(d["perception"], 0), d["kind"], _fmt(d["t"], 2),
                            _fmt(d["takeover_start"], 2)] for d in dnh["late_takeovers"]])
            out.append("")
    return "\n".join(out).rstrip("\n") + "\n"
