"""The summary of train.py runs (a sweep's, or any): into a summary folder, summary.json (per run; per group
of runs, per task and, for the success rates, across tasks: n, mean, IQM and its 95 % stratified bootstrap
interval over the seeds; the learning curves' bands), summary.md (the same as tables) and
learning_curves.png (the evaluation success rate and return against env steps, one band per group).
agents/runs.py reads the run folders, agents/stats.py holds the statistics."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from heliman_env.io import atomic_file, write_json

from .runs import METRICS, SweepError, read_curve, read_run
from .stats import BOOTSTRAP_SEED, CONFIDENCE, N_RESAMPLES, aggregate, mean_band

SUMMARY_FILES = ("summary.json", "summary.md", "learning_curves.png")
POOLED = ("final_success_rate", "last_eval_success_rate")  # metrics on a common scale over tasks


def group_label(group: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v}" for k, v in group.items()) or "all runs"


def summarise_runs(runs: Sequence[Path], group_by: Sequence[str] = ()) -> dict[str, Any]:
    """The sweep summary (the content of summary.json) of run folders."""
    rows = [read_run(r, group_by) for r in runs]
    groups: dict[str, list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault(json.dumps(row["group"], sort_keys=True, default=str), []).append(row)
    out_groups = []
    for members in groups.values():
        tasks = sorted({r["task"] for r in members})
        per_task: dict[str, dict[str, Any]] = {}
        pooled: dict[str, Any] = {}
        curves: dict[str, dict[str, Any]] = {}
        for task in tasks:
            mine = [r for r in members if r["task"] == task]
            per_task[task] = {"seeds": sorted(r["seed"] for r in mine)}
            for key, _, _ in METRICS:
                vals = [r[key] for r in mine if r[key] is not None]
                if vals:
                    per_task[task][key] = aggregate(vals)
            raw = [c for c in (read_curve(Path(r["run"])) for r in mine) if c is not None]
            if raw:
                curves[task] = {k: mean_band(raw, k) for k in ("success_rate", "mean_return")}
        for key in POOLED:
            strata = {t: [r[key] for r in members if r["task"] == t and r[key] is not None] for t in tasks}
            strata = {t: v for t, v in strata.items() if v}
            if strata:
                pooled[key] = {**aggregate(strata), "tasks": sorted(strata)}
        out_groups.append({"group": members[0]["group"], "label": group_label(members[0]["group"]),
                           "runs": [r["name"] for r in members], "tasks": per_task, "across_tasks": pooled,
                           "curves": curves})
    return {"runs": rows, "groups": out_groups, "group_by": list(group_by),
            "statistics": {"iqm": "mean of the values left after dropping int(0.25 n) from each end",
                           "interval": f"{CONFIDENCE:.0%} percentile bootstrap over seeds, stratified by task, "
                                       f"{N_RESAMPLES} resamples, seed {BOOTSTRAP_SEED}",
                           "curve_band": f"{CONFIDENCE:.0%} bootstrap interval of the mean across seeds"}}


def _fmt(value: Any, pattern: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return pattern.format(value)


def summary_markdown(summary: dict[str, Any]) -> str:
    """summary.md: per-run results, then per group the IQM and interval per task and across tasks."""
    grouped = bool(summary["group_by"])
    lines = ["# Sweep summary", "",
             f"{len(summary['runs'])} runs; IQM = {summary['statistics']['iqm']}; interval = "
             f"{summary['statistics']['interval']}.", "", "## Runs", "",
             "| run | task | seed | " + ("group | " if grouped else "") + "status | steps | "
             + " | ".join(lbl for _, lbl, _ in METRICS) + " |",
             "|" + "---|" * (5 + grouped + len(METRICS))]
    for r in summary["runs"]:
        lines.append(f"| {r['name']} | {r['task']} | {r['seed']} | "
                     + (f"{group_label(r['group'])} | " if grouped else "")
                     + f"{r['status']} | {_fmt(r.get('trained_timesteps'), '{}')} | "
                     + " | ".join(_fmt(r[k], p) for k, _, p in METRICS) + " |")
    for g in summary["groups"]:
        lines += ["", f"## {g['label']}", "", "| task | seeds | metric | n | mean | IQM | 95 % interval |",
                  "|---|---|---|---|---|---|---|"]
        for task, stats in g["tasks"].items():
            for key, label, p in METRICS:
                if key in stats:
                    a = stats[key]
                    lines.append(f"| {task} | {', '.join(map(str, stats['seeds']))} | {label} | {a['n']} | "
                                 f"{_fmt(a['mean'], p)} | {_fmt(a['iqm'], p)} | "
                                 f"[{_fmt(a['ci_low'], p)}, {_fmt(a['ci_high'], p)}] |")
        for key, a in g["across_tasks"].items():
            label, p = next((lbl, p) for k, lbl, p in METRICS if k == key)
            lines.append(f"| all ({', '.join(a['tasks'])}), stratified | - | {label} | {a['n']} | "
                         f"{_fmt(a['mean'], p)} | {_fmt(a['iqm'], p)} | "
                         f"[{_fmt(a['ci_low'], p)}, {_fmt(a['ci_high'], p)}] |")
    return "\n".join(lines) + "\n"


def plot_curves(summary: dict[str, Any], path: Path) -> None:
    """learning_curves.png: per task (rows) the evaluation success rate and mean return against env steps,
    one colour per group: the mean across seeds and its 95 % interval as a band."""
    import matplotlib  # lazy: only a summary imports pyplot (a second), not every user of the sweep modules

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = sorted({t for g in summary["groups"] for t in g["curves"]})
    fig, axes = plt.subplots(max(len(tasks), 1), 2, figsize=(11, 3.6 * max(len(tasks), 1)), squeeze=False,
                             constrained_layout=True)
    for row, task in enumerate(tasks):
        for col, (key, label) in enumerate((("success_rate", "evaluation success rate"),
                                            ("mean_return", "evaluation mean return"))):
            ax = axes[row, col]
            for k, g in enumerate(summary["groups"]):
                band = g["curves"].get(task, {}).get(key)
                if not band or not band["timesteps"]:
                    continue
                n = max(band["n"])
                ax.plot(band["timesteps"], band["mean"], color=f"C{k}", label=f"{g['label']} (n={n})")
                ax.fill_between(band["timesteps"], band["low"], band["high"], color=f"C{k}", alpha=0.25, lw=0)
            ax.set(xlabel="env steps", ylabel=label, title=f"{task}: {label}")
            if key == "success_rate":
                ax.set_ylim(-0.05, 1.05)
            ax.grid(True, alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=8)
    if not tasks:
        axes[0, 0].text(0.5, 0.5, "no evaluations recorded (eval/evaluations.npz)", ha="center", va="center")
    fig.suptitle("mean across seeds, band: 95 % bootstrap interval of the mean")
    with atomic_file(path) as tmp:
        fig.savefig(tmp, format="png", dpi=80)
    plt.close(fig)


def write_summary(runs: Sequence[Path], out: str | Path, group_by: Sequence[str] = (), force: bool = False,
                  extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """Summarise `runs` into out/summary.json, summary.md and learning_curves.png (each written atomically);
    existing summary files are kept unless force."""
    out = Path(out)
    existing = [name for name in SUMMARY_FILES if (out / name).exists()]
    if existing and not force:
        raise SweepError(f"{out / existing[0]} exists: use --force to overwrite the summary")
    summary = summarise_runs(runs, group_by)
    if extra:
        summary.update(extra)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "summary.json", summary)
    with atomic_file(out / "summary.md") as tmp:
        tmp.write_text(summary_markdown(summary))
    plot_curves(summary, out / "learning_curves.png")
    return summary
