"""The human-readable part of the evidence bundle: ``report.md`` and a self-contained ``report.html`` with
the same content (plots embedded as data URIs), from ``evidence.json``'s content (issue 7).

Plots: the verified safe set Φ_safe in (gap, speed) space for three leader speeds, with the F-c.raw-idm
counterexample trajectories drawn into it (each starts inside Φ_safe and ends in a collision under the raw
IDM); the takeover timelines of the closed-loop runs; the closed-loop metric charts and case-study
rollouts of `argus_kernel.sim.report`.
"""

from __future__ import annotations

import base64
import html as _html
import json
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from argus_kernel.evidence import safety_case

__all__ = ["write_reports"]

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,sans-serif;max-width:1150px;margin:2em auto;padding:0 1em;
color:#111;line-height:1.4}
table{border-collapse:collapse;margin:.6em 0;font-size:.86em}th,td{border:1px solid #ccc;padding:.25em .5em;
text-align:left;vertical-align:top}th{background:#f3f4f6}code,pre{background:#f6f8fa;font-size:.85em}
pre{padding:.6em;overflow-x:auto;max-height:28em}img{max-width:100%}
.gsn{border:1px solid #999;border-radius:6px;padding:.35em .6em;margin:.3em 0;font-size:.9em}
.kids{margin-left:1.4em}.ev{font-weight:600;margin-left:.4em}
.ok{color:#15803d;font-weight:700}.bad{color:#b91c1c;font-weight:700}
details{margin:.3em 0}summary{cursor:pointer}
"""
_STATUS_MARK = {"PROVED": "**PROVED**", "EVIDENCED": "**EVIDENCED**", "REFUTED": "**REFUTED**",
                "UNKNOWN": "**UNKNOWN**"}  # plain text: emoji need fonts an assessor's machine may not have


def _plot_safe_set(evidence: Mapping[str, Any], path: Path) -> bool:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from argus_kernel.config import KernelConfig
    from argus_kernel.envelope import phi_safe_min_gap

    cfg = KernelConfig()

    def min_gap(v: float, vl: float) -> float:
        return phi_safe_min_gap(v, vl, dt=cfg.dt, b_ego=cfg.envelope_b_ego, B_lead=cfg.envelope_B_lead,
                                a_max=cfg.envelope_a_max, margin=cfg.envelope_margin, hi=200.0, iterations=50)

    fig, ax = plt.subplots(figsize=(9, 5.5), dpi=90)
    vs = np.linspace(0.0, 30.0, 61)
    for vl, colour in ((0.0, "tab:blue"), (10.8, "tab:green"), (20.0, "tab:purple")):
        gaps = [min_gap(float(v), vl) for v in vs]
        ax.plot(gaps, vs, color=colour, lw=1.6, label=f"Φ_safe boundary, leader at {vl:g} m/s")
        ax.fill_betweenx(vs, gaps, 120.0, color=colour, alpha=0.06)
    marked = False
    for c in evidence.get("claims") or []:
        if not c["id"].startswith("F-c"):
            continue
        for k, cex in enumerate(c.get("counterexamples") or []):
            gaps, speeds = cex.get("gaps"), cex.get("ego_speeds")
            if not gaps or not speeds:
                continue
            n = min(len(gaps), len(speeds))
            ax.plot(gaps[:n], speeds[:n], color="tab:red", lw=1.0, alpha=0.8,
                    label=f"{c['id']} counterexamples (raw IDM, start inside Φ_safe)" if not marked else None)
            ax.plot(gaps[0], speeds[0], "o", color="tab:red", ms=5)
            ax.plot(gaps[n - 1], speeds[n - 1], "x", color="tab:red", ms=9, mew=2)
            ax.annotate(f"{k + 1}", (gaps[0], speeds[0]), fontsize=7, xytext=(3, 3), textcoords="offset points")
            marked = True
    ax.axvline(0.0, color="black", lw=0.8)
    ax.set_xlim(-10.0, 120.0)
    ax.set_ylim(0.0, 30.0)
    ax.set_xlabel("gap to the leader (m)")
    ax.set_ylabel("ego speed (m/s)")
    ax.set_title("Verified safe set Φ_safe (F-c.envelope: forward-invariant under min(IDM, envelope)); "
                 "× = collision", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return True


def _plot_timelines(runs: Sequence[Mapping[str, Any]], path: Path) -> bool:
    kernel_runs = [r for r in runs if r.get("kernel")]
    if not kernel_runs:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kernel_runs = sorted(kernel_runs, key=lambda r: (r["scenario"], r["ads"], str(r["perception"])))[:48]
    fig, ax = plt.subplots(figsize=(10, 0.28 * len(kernel_runs) + 1.4), dpi=90)
    labels = []
    for i, r in enumerate(kernel_runs):
        dt = float(r["dt"])
        end = int(r["frames"]) * dt
        ax.broken_barh([(0.0, end)], (i - 0.35, 0.7), facecolors="#dbeafe")
        spans = [(int(t["start"]) * dt, ((int(t["end"]) if t.get("end") is not None else int(r["frames"])) -
                                         int(t["start"])) * dt) for t in r.get("takeovers") or []]
        ax.broken_barh(spans, (i - 0.35, 0.7), facecolors="tab:orange")
        for t in r.get("takeovers") or []:
            ax.plot(int(t["start"]) * dt, i, marker="|", color="black" if t.get("necessary") else "0.5", ms=9)
        for v in r.get("violations") or []:
            ax.plot(float(v["t"]), i, "x", color="red", ms=7, mew=2)
        labels.append(f"{r['scenario'][:30]} / {r['ads']} / {r['perception']}")
    ax.set_yticks(range(len(kernel_runs)))
    ax.set_yticklabels(labels, fontsize=6)
    ax.invert_yaxis()
    ax.set_xlabel("t (s)")
    ax.set_title("Takeover timelines (orange: mitigator in control; black tick: necessary takeover by the 3-s "
                 "rule, grey: not; red ×: violation)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return True


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _markdown(evidence: Mapping[str, Any], closed_md: str | None, images: Sequence[tuple[str, str]],
              gsn_md: str) -> str:
    out: list[str] = ["# argus_kernel — certification evidence", ""]
    outcome = evidence["outcome"]
    git = evidence["git"]
    out += [f"**Outcome: {'OK' if outcome['ok'] else 'FAILED'}** — commit `{git.get('commit')}`"
            f"{' (uncommitted changes)' if git.get('dirty') else ''}, z3 {evidence['versions'].get('z3')}, "
            f"Python {evidence['versions'].get('python')}; generated {evidence['generated_at']}.", ""]
    if outcome["problems"]:
        out += ["Problems:", ""] + [f"- {p}" for p in outcome["problems"]] + [""]
    claims = evidence.get("claims") or []
    if claims:
        out += ["## Claims", "", "| claim | status | expected | holds | bound / scope |", "|---|---|---|---|---|"]
        for c in claims:
            out.append(f"| {c['id']} | {_STATUS_MARK.get(c['status'], c['status'])} | {c['expected']} | "
                       f"{'yes' if c['holds'] else '**NO**'} | {_cell(c['bound'])} |")
        out.append("")
        for c in claims:
            out += [f"### {c['id']}: {c['status']}", "", c["statement"], "",
                    f"*Method*: {c['method']}. *Scope*: {c['bound']}.", "", "*Assumptions*:", ""]
            out += [f"- {a}" for a in c["assumptions"]] + [""]
            if c["details"]:
                out += ["*Details*:", ""] + [f"- {d}" for d in c["details"][:30]] + [""]
            if c["counterexamples"]:
                text = json.dumps(c["counterexamples"][:3], indent=1, ensure_ascii=False)
                if len(text) > 6000:
                    text = text[:6000] + "\n… (truncated; the full counterexamples are in evidence.json)"
                out += [f"*Counterexamples* ({len(c['counterexamples'])}):", "", "```json", text, "```", ""]
            files = [q for q in c["queries"] if q.get("file")]
            if files:
                out += [f"*SMT-LIB 2*: {len(files)} queries in `smt2/{files[0]['file'].split('/')[1]}/` "
                        f"({sum(q['result'] == 'unsat' for q in files)} unsat, "
                        f"{sum(q['result'] == 'sat' for q in files)} sat).", ""]
            if c["artifacts"]:
                out += ["*About*: " + ", ".join(f"`{a}`" for a in c["artifacts"]), ""]
    gsn_body = gsn_md.split("\n", 2)[2] if gsn_md.startswith("# ") else gsn_md
    out += ["## Safety case", "", re.sub(r"^## ", "### ", gsn_body, flags=re.M), ""]
    out += ["## Traceability matrix", "",
            "| requirement | title | proofs | property suites | tests passed | tests failed | status |",
            "|---|---|---|---|---|---|---|"]
    for row in evidence["requirements"]:
        proofs = ", ".join(f"{p['id']} ({p['status']})" for p in row["proofs"]) or "—"
        out.append(f"| {row['id']} | {_cell(row['title'])} | {_cell(proofs)} | "
                   f"{_cell(', '.join(row['property_suites']) or '—')} | {len(row['tests']['passed'])} | "
                   f"{len(row['tests']['failed'])} | {row['status']} |")
    out.append("")
    tests = evidence.get("tests")
    if tests:
        s = tests["summary"]
        suites = {k: sum(1 for c in tests["cases"] if c["suite"] == k) for k in ("unit", "property")}
        out += ["## Tests", "", f"{s['passed']} passed, {s['failed']} failed, {s['errors']} errors, "
                f"{s['skipped']} skipped ({suites['unit']} unit tests, {suites['property']} in the hypothesis "
                f"property suites, profile `{tests.get('profile')}`); JUnit XML in `junit.xml`.", ""]
        bad = [c for c in tests["cases"] if c["outcome"] in ("failed", "errors")]
        if bad:
            out += ["Failing:", ""] + [f"- `{c['classname']}::{c['name']}`: {_cell(c['message'])}" for c in bad]
            out.append("")
    if closed_md:
        cl = evidence["closed_loop"]
        out += ["## Closed loop", "", f"{cl['runs']} runs ({cl['scope']}: {', '.join(cl['scenarios'][:6])}"
                f"{' …' if len(cl['scenarios']) > 6 else ''}). Mitigator collisions with F-c's premise holding "
                f"(outside the ablations): **{cl['fc_premise_collisions']}**.", ""]
        body = re.sub(r"^## ", "### ", closed_md, flags=re.M)
        body = body.split("\n## Plots")[0]
        out += [body, ""]
    bench = evidence.get("benchmarks")
    if bench:
        out += ["## Benchmarks", "", "Measured on this machine (all numbers are `timings`): "
                + ", ".join(bench["components"]) + ". The full output is in `evidence.json`.", ""]
        kern = bench["timings"].get("kernel") or {}
        rows = [r for r in kern.get("rows", []) if "step_ms" in r]
        if rows:
            out += ["| actors | control | median step (ms) | max step (ms) |", "|---|---|---|---|"]
            out += [f"| {r['actors']} | {r['control']} | {r['step_ms']['median']:.3f} | {r['step_ms']['max']:.3f} |"
                    for r in rows]
            out.append("")
    if images:
        out += ["## Plots", ""] + [f"![{title}]({rel})\n" for title, rel in images]
    out += ["## Files", "", "`evidence.json` (schema `evidence.schema.json`), `junit.xml`, `smt2/`, "
            "`closed_loop/`, `plots/`, `manifest.json` (SHA-256 of every file; check with "
            "`argus-kernel evidence --check DIR`).", ""]
    return "\n".join(out)


def _to_html(md_text: str, out: Path, evidence: Mapping[str, Any], gsn_html: str) -> str:
    import markdown

    body = markdown.markdown(md_text, extensions=["tables", "fenced_code"])

    def embed(m: re.Match[str]) -> str:
        src = m.group(1)
        p = out / src
        if not p.is_file():
            return m.group(0)
        data = base64.b64encode(p.read_bytes()).decode("ascii")
        return f'src="data:image/png;base64,{data}"'

    body = re.sub(r'src="([^"]+\.png)"', embed, body)
    # the GSN section as nested boxes instead of the nested list
    body = re.sub(r"(<h2>Safety case</h2>).*?(?=<h2>)", lambda m: m.group(1) + gsn_html, body, count=1, flags=re.S)
    ok = evidence["outcome"]["ok"]
    title = f"argus_kernel evidence — {'OK' if ok else 'FAILED'}"
    return (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{_html.escape(title)}</title>"
            f"<style>{_CSS}</style></head><body>{body}</body></html>\n")


def write_reports(evidence: Mapping[str, Any], closed_md: str | None, runs: Sequence[Mapping[str, Any]],
                  out: Path) -> None:
    """Write plots, ``report.md`` and ``report.html`` into ``out``."""
    plots = out / "plots"
    plots.mkdir(parents=True, exist_ok=True)
    images: list[tuple[str, str]] = []
    if _plot_safe_set(evidence, plots / "safe_set.png"):
        images.append(("Verified safe set with the F-c.raw-idm counterexamples", "plots/safe_set.png"))
    if _plot_timelines(runs, plots / "takeover_timelines.png"):
        images.append(("Takeover timelines of the closed-loop runs", "plots/takeover_timelines.png"))
    for name in ("metrics_rq1", "metrics_overall", "accuracy"):
        if (out / "closed_loop" / "plots" / f"{name}.png").is_file():
            images.append((f"Closed loop: {name}", f"closed_loop/plots/{name}.png"))
    for p in sorted((out / "closed_loop" / "plots").glob("rollout_cs*.png")) if (out / "closed_loop").is_dir() else []:
        images.append((f"Case study {p.stem[8:]}", f"closed_loop/plots/{p.name}"))
    status = evidence["safety_case"]["status"]
    expected = {c["id"]: c["expected"] for c in evidence.get("claims") or []}
    md_text = _markdown(evidence, closed_md, images, safety_case.markdown(status))
    (out / "report.md").write_text(md_text, encoding="utf-8")
    (out / "report.html").write_text(_to_html(md_text, out, evidence, safety_case.html(status, expected)),
                                     encoding="utf-8")
