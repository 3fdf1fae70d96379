"""Evaluation report (issue 6): ``results.json``, ``runs.jsonl``, ``results.md`` and PNG plots of the paper's
metrics (Argus §Evaluation: RQ1 resilience and reductions, RQ1 multi-skill SR, RQ3 takeover accuracy, RQ4
ablation, parameter sweeps) plus a bird's-eye rollout per scenario. ``results.md`` also has the table of
rear-end collisions and kernel assumption violations per stand-in and perception mode
(`argus_kernel.sim.tables.markdown`).

The JSON and Markdown content is deterministic (sorted keys, no timestamps; the runs' own ``timing`` field is
passed through as the simulator wrote it). Matplotlib is imported inside the plotting functions with the
"Agg" backend. Not on the kernel's runtime path.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from argus_kernel.sim.metrics import RATES, SCORES, summarise
from argus_kernel.sim.tables import markdown

__all__ = ["write_report"]

_HEAVY = ("trace", "actors", "map")
_ROLLOUT_MODES = ("all", "none", "kernel")
_DPI = 90
_ADS_COLOUR = "tab:blue"
_MITIGATOR_COLOUR = "tab:orange"


def _safe_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name) or "scenario"


def _num(value: Any) -> float:
    return float("nan") if value is None else float(value)


def write_report(runs: Sequence[Mapping[str, Any]], out_dir: str | Path, *, command: str, plots: bool = True,
                 rollout_plots: str = "all") -> dict[str, Path]:
    """Write the report into ``out_dir`` and return {relative file name: path}.

    * ``results.json``: {"command", "summary": `summarise(runs)`, "runs": the runs without trace/actors/map}.
    * ``runs.jsonl``: the full runs, one ``json.dumps(sort_keys=True)`` per line.
    * ``results.md``: heading, the reproducing command, `markdown(summary)` and links to the PNGs.
    * ``plots/*.png`` (when ``plots``): metrics_rq1, metrics_overall, accuracy, ablation and sweeps (when
      present) and ``rollout_<scenario>.png``; ``rollout_plots`` is "all" (a bare and a kernel run),
      "kernel" (the kernel run only) or "none".
    """
    if rollout_plots not in _ROLLOUT_MODES:
        raise ValueError(f"rollout_plots must be one of {_ROLLOUT_MODES}, got {rollout_plots!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = summarise(runs)
    files: dict[str, Path] = {}

    light = [{k: v for k, v in run.items() if k not in _HEAVY} for run in runs]
    path = out / "results.json"
    path.write_text(json.dumps({"command": command, "summary": summary, "runs": light}, sort_keys=True,
                               indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    files["results.json"] = path

    path = out / "runs.jsonl"
    path.write_text("".join(json.dumps(dict(run), sort_keys=True) + "\n" for run in runs), encoding="utf-8")
    files["runs.jsonl"] = path

    pngs: dict[str, Path] = {}
    if plots:
        pngs = _write_plots(runs, summary, out / "plots", rollout_plots)
    files.update(pngs)

    lines = ["# Argus closed-loop evaluation", "", "Reproduce with:", "", "```", command, "```", "",
             markdown(summary).rstrip("\n")]
    if pngs:
        lines += ["", "## Plots", ""]
        for name in pngs:
            lines += [f"![{Path(name).stem}]({name})", ""]
    path = out / "results.md"
    path.write_text("\n".join(lines).rstrip("\n") + "\n", encoding="utf-8")
    files["results.md"] = path
    return files


# ------------------------------------------------------------------------------------------------ plots

def _write_plots(runs: Sequence[Mapping[str, Any]], summary: Mapping[str, Any], plot_dir: Path,
                 rollout_plots: str) -> dict[str, Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plot_dir.mkdir(parents=True, exist_ok=True)
    written: dict[str, Path] = {}

    def save(fig: Any, stem: str) -> None:
        path = plot_dir / f"{stem}.png"
        fig.savefig(path, dpi=_DPI, metadata={"Software": None})
        plt.close(fig)
        written[f"plots/{stem}.png"] = path

    rq1 = list(summary.get("rq1") or [])
    if rq1:
        save(_plot_rq1(plt, rq1, RATES, "violations per km"), "metrics_rq1")
        save(_plot_rq1(plt, rq1, SCORES, "%"), "metrics_overall")
    acc = list(summary.get("accuracy") or [])
    if acc:
        save(_plot_accuracy(plt, acc), "accuracy")
    abl = list(summary.get("ablation") or [])
    if abl:
        save(_plot_ablation(plt, abl), "ablation")
    sweeps = list(summary.get("sweeps") or [])
    if sweeps:
        save(_plot_sweeps(plt, sweeps), "sweeps")
    if rollout_plots != "none":
        for scenario, chosen in _rollout_choices(runs, rollout_plots):
            save(_plot_rollout(plt, scenario, chosen), f"rollout_{_safe_name(scenario)}")
    return written


def _grouped_bars(ax: Any, categories: Sequence[str], series: Mapping[str, Sequence[float]]) -> None:
    n = max(1, len(series))
    width = 0.8 / n
    for i, (label, values) in enumerate(series.items()):
        xs = [c + (i - (n - 1) / 2) * width for c in range(len(categories))]
        ax.bar(xs, [0.0 if math.isnan(v) else v for v in values], width, label=label)
        for x, v in zip(xs, values, strict=True):
            if math.isnan(v):
                ax.text(x, 0.0, "n/a", ha="center", va="bottom", fontsize=6, rotation=90)
    ax.set_xticks(range(len(categories)))
    ax.set_xticklabels(categories, fontsize=7, rotation=20 if len(categories) > 4 else 0)


def _setup_of(row: Mapping[str, Any]) -> str:
    if not row["kernel"]:
        return "bare"
    return {"perturbed": "+Argus", "privileged": "+Argus*"}.get(str(row["perception"]), f"+Argus ({row['perception']})")


def _plot_rq1(plt: Any, rq1: Sequence[Mapping[str, Any]], keys: Sequence[str], unit: str) -> Any:
    ads_names = sorted({str(r["ads"]) for r in rq1})
    setups = list(dict.fromkeys(_setup_of(r) for r in rq1))
    fig, axes = plt.subplots(1, len(keys), figsize=(10, 3.6), squeeze=False)
    for ax, key in zip(axes[0], keys, strict=True):
        series = {}
        for setup in setups:
            vals = []
            for ads in ads_names:
                row = next((r for r in rq1 if r["ads"] == ads and _setup_of(r) == setup), None)
                vals.append(float("nan") if row is None else _num(row[key]))
            series[setup] = vals
        _grouped_bars(ax, ads_names, series)
        ax.set_title(key)
        ax.set_ylabel(unit)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def _plot_accuracy(plt: Any, acc: Sequence[Mapping[str, Any]]) -> Any:
    perceptions = list(dict.fromkeys(str(a["perception"]) for a in acc))
    fig, axes = plt.subplots(1, len(perceptions), figsize=(10, 3.6), squeeze=False)
    for ax, p in zip(axes[0], perceptions, strict=True):
        rows = [a for a in acc if str(a["perception"]) == p]
        _grouped_bars(ax, [str(a["ads"]) for a in rows],
                      {"Precision": [_num(a["precision"]) for a in rows], "Recall": [_num(a["recall"]) for a in rows],
                       "F3": [_num(a["F3"]) for a in rows]})
        ax.set_ylim(0.0, 1.05)
        ax.set_title(f"takeover accuracy ({p})")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def _plot_ablation(plt: Any, abl: Sequence[Mapping[str, Any]]) -> Any:
    ads_names = list(dict.fromkeys(str(a["ads"]) for a in abl))
    variants = list(dict.fromkeys(str(a["variant"]) for a in abl))
    fig, axes = plt.subplots(2, 3, figsize=(10, 6), squeeze=False)
    for ax, key in zip([*axes[0], *axes[1]], [*SCORES, *RATES], strict=True):
        series = {}
        for variant in variants:
            vals = []
            for ads in ads_names:
                row = next((a for a in abl if a["ads"] == ads and a["variant"] == variant), None)
                vals.append(float("nan") if row is None else _num(row[key]))
            series[variant] = vals
        _grouped_bars(ax, ads_names, series)
        ax.set_title(key + (" (%)" if key in SCORES else " (per km)"))
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def _plot_sweeps(plt: Any, sweeps: Sequence[Mapping[str, Any]]) -> Any:
    labels = [f"{s['ads']}/{s['perception']}\n{s['variant']}" for s in sweeps]
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), squeeze=False)
    _grouped_bars(axes[0][0], labels, {"Precision": [_num(s["precision"]) for s in sweeps],
                                      "Recall": [_num(s["recall"]) for s in sweeps],
                                      "F3": [_num(s["F3"]) for s in sweeps]})
    axes[0][0].set_ylim(0.0, 1.05)
    axes[0][0].set_title("takeover accuracy")
    axes[0][0].legend(fontsize=7)
    _grouped_bars(axes[1][0], labels, {k: [_num(s[k]) for s in sweeps] for k in SCORES})
    axes[1][0].set_title("driving scores (%)")
    axes[1][0].legend(fontsize=7)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------------------------- rollouts

def _run_sort_key(run: Mapping[str, Any]) -> tuple[int, int, str, int]:
    p_rank = {"perturbed": 0, "privileged": 1}.get(str(run.get("perception")), 2)
    variant = str(run.get("variant", "full"))
    return (0 if variant == "full" else 1, p_rank, variant, int(run.get("seed") or 0))


def _has_trace(run: Mapping[str, Any]) -> bool:
    trace = run.get("trace") or {}
    return bool(trace.get("t"))


def _frame_on_ego(ax: Any, xs: Sequence[float], ys: Sequence[float], pad: float = 12.0) -> None:
    """Limits around the ego's path (other actors' long approach paths would shrink it to a line): equal
    scale unless the path is a long thin strip, then the lateral axis is stretched and says so."""
    if not xs:
        ax.autoscale_view()
        return
    x0, x1 = min(xs) - pad, max(xs) + pad
    y0, y1 = min(ys) - pad, max(ys) + pad
    if (x1 - x0) > 4.0 * (y1 - y0) or (y1 - y0) > 4.0 * (x1 - x0):
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.text(0.01, 0.02, "lateral scale stretched", transform=ax.transAxes, fontsize=6, color="0.4")
    else:
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal", adjustable="box")


def _rollout_choices(runs: Sequence[Mapping[str, Any]],
                     mode: str) -> list[tuple[str, list[tuple[str, Mapping[str, Any]]]]]:
    """Per scenario (sorted): the first ADS (sorted) whose kernel-on perturbed/privileged run had a takeover,
    else the first ADS; then its bare run (mode "all") and its kernel run (prefer full variant, perturbed,
    with a takeover, lowest seed)."""
    out: list[tuple[str, list[tuple[str, Mapping[str, Any]]]]] = []
    for scenario in sorted({str(r["scenario"]) for r in runs}):
        sc_runs = [r for r in runs if str(r["scenario"]) == scenario and _has_trace(r)]
        if not sc_runs:
            continue
        ads_names = sorted({str(r["ads"]) for r in sc_runs})

        def kernel_runs(ads: str, sc_runs: list[Mapping[str, Any]] = sc_runs) -> list[Mapping[str, Any]]:
            return sorted((r for r in sc_runs if r["ads"] == ads and r["kernel"]
                           and r.get("perception") in ("perturbed", "privileged")), key=_run_sort_key)

        ads = next((a for a in ads_names if any(r.get("takeovers") for r in kernel_runs(a))), ads_names[0])
        chosen: list[tuple[str, Mapping[str, Any]]] = []
        bare = sorted((r for r in sc_runs if r["ads"] == ads and not r["kernel"]), key=_run_sort_key)
        if mode == "all" and bare:
            chosen.append((f"{ads} (bare)", bare[0]))
        k_runs = kernel_runs(ads) or sorted((r for r in sc_runs if r["ads"] == ads and r["kernel"]),
                                            key=_run_sort_key)
        with_tk = [r for r in k_runs if r.get("takeovers")]
        if with_tk or k_runs:
            kern = (with_tk or k_runs)[0]
            label = {"perturbed": "+Argus", "privileged": "+Argus*"}.get(str(kern.get("perception")), "+Argus")
            chosen.append((f"{ads}{label} [{kern.get('variant', 'full')}]", kern))
        if chosen:
            out.append((scenario, chosen))
    return out


def _box(x: float, y: float, heading: float, length: float, width: float) -> list[tuple[float, float]]:
    c, s = math.cos(heading), math.sin(heading)
    corners = ((length / 2, width / 2), (-length / 2, width / 2), (-length / 2, -width / 2), (length / 2, -width / 2))
    return [(x + c * dx - s * dy, y + s * dx + c * dy) for dx, dy in corners]


def _nearest(ts: Sequence[float], t: float) -> int:
    return min(range(len(ts)), key=lambda i: abs(float(ts[i]) - t))


def _plot_rollout(plt: Any, scenario: str, chosen: Sequence[tuple[str, Mapping[str, Any]]]) -> Any:
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Polygon

    fig, axes = plt.subplots(2, len(chosen), figsize=(10, 6), squeeze=False, gridspec_kw={"height_ratios": [3, 1]})
    for col, (title, run) in enumerate(chosen):
        ax, ax_v = axes[0][col], axes[1][col]
        dt = float(run["dt"])
        trace = run["trace"]
        ts = [float(t) for t in trace["t"]]
        xs = [float(v) for v in trace["x"]]
        ys = [float(v) for v in trace["y"]]
        ctrl = [int(c) for c in trace.get("controller") or [0] * len(ts)]
        rmap = run.get("map") or {}
        for line in rmap.get("boundaries") or []:
            if line:
                ax.plot([p[0] for p in line], [p[1] for p in line], color="black", lw=1.0, zorder=1)
        for line in rmap.get("lanes") or []:
            if line:
                ax.plot([p[0] for p in line], [p[1] for p in line], color="0.75", lw=0.7, ls="--", zorder=1)
        route = rmap.get("route") or []
        if route:
            ax.plot([p[0] for p in route], [p[1] for p in route], color="tab:blue", lw=0.5, alpha=0.6, zorder=2)
        for sig in rmap.get("signals") or []:
            marker = "s" if sig.get("kind") == "STOP_SIGN" else "^"
            ax.plot(float(sig["x"]), float(sig["y"]), marker=marker, color="red", ms=6, ls="none", zorder=5)
        for _aid, actor in sorted((run.get("actors") or {}).items()):
            ax_x, ax_y = list(actor.get("x") or []), list(actor.get("y") or [])
            if not ax_x:
                continue
            headings = list(actor.get("heading") or [0.0])
            box = _box(float(ax_x[-1]), float(ax_y[-1]), float(headings[-1]), float(actor.get("length", 1.0)),
                       float(actor.get("width", 1.0)))
            if actor.get("kind") == "STATIC":
                ax.add_patch(Polygon(box, closed=True, facecolor="0.6", edgecolor="0.3", lw=0.5, zorder=3))
                continue
            colour = "tab:green" if actor.get("kind") == "PEDESTRIAN" else "tab:purple"
            if len(ax_x) > 1:
                ax.plot(ax_x, ax_y, color=colour, lw=0.6, alpha=0.7, zorder=3)
            ax.add_patch(Polygon(box, closed=True, facecolor="none", edgecolor=colour, lw=0.8, zorder=3))
        if len(xs) > 1:
            segs = [[(xs[i], ys[i]), (xs[i + 1], ys[i + 1])] for i in range(len(xs) - 1)]
            colours = [_MITIGATOR_COLOUR if ctrl[i] == 1 else _ADS_COLOUR for i in range(len(xs) - 1)]
            ax.add_collection(LineCollection(segs, colors=colours, linewidths=2.0, zorder=4))
        elif xs:
            ax.plot(xs, ys, "o", color=_ADS_COLOUR, zorder=4)
        takeovers = list(run.get("takeovers") or [])
        for tk in takeovers:
            i = _nearest(ts, int(tk["start"]) * dt)
            ax.plot(xs[i], ys[i], marker="o", mfc="none", mec=_MITIGATOR_COLOUR, ms=9, mew=1.5, zorder=6)
        for v in run.get("violations") or []:
            i = _nearest(ts, float(v["t"]))
            ax.plot(xs[i], ys[i], marker="x", color="red", ms=9, mew=2.0, zorder=7)
        _frame_on_ego(ax, xs, ys)
        ax.set_title(f"{title}: {run.get('end_reason', '')}", fontsize=9)
        ax.tick_params(labelsize=7)

        ax_v.plot(ts, [float(v) for v in trace["speed"]], color="black", lw=1.0)
        t_end = max(ts[-1] if ts else 0.0, int(run.get("frames") or 0) * dt)
        for tk in takeovers:
            end = tk.get("end")
            ax_v.axvspan(int(tk["start"]) * dt, t_end if end is None else int(end) * dt, color=_MITIGATOR_COLOUR,
                         alpha=0.25, lw=0)
        for v in run.get("violations") or []:
            ax_v.axvline(float(v["t"]), color="red", lw=0.8, ls=":")
        ax_v.set_xlabel("t (s)", fontsize=8)
        ax_v.set_ylabel("speed (m/s)", fontsize=8)
        ax_v.tick_params(labelsize=7)
    handles = [Line2D([], [], color=_ADS_COLOUR, lw=2, label="ego (ADS)"),
               Line2D([], [], color=_MITIGATOR_COLOUR, lw=2, label="ego (mitigator)"),
               Line2D([], [], marker="o", mfc="none", mec=_MITIGATOR_COLOUR, ls="none", label="takeover"),
               Line2D([], [], marker="x", color="red", ls="none", label="violation")]
    fig.legend(handles=handles, loc="upper right", fontsize=7, ncol=4)
    fig.suptitle(scenario, fontsize=10, x=0.02, ha="left")
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.95))
    return fig
