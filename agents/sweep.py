"""Training sweeps and their summaries.

A sweep is several train.py runs that differ in the seed and, optionally, in config values (a grid); each
run is a normal train.py run folder. `summarize` reads finished (or partly finished) run folders as data
(JSON, CSV and npz files; nothing is unpickled or imported) and writes into a summary folder:

- summary.json: per run (task, seed, group, final evaluation and last fixed-suite evaluation) and, per
  group of runs, per task and for the final success rate also across tasks: the mean, the interquartile
  mean (IQM) and its 95 % stratified bootstrap interval over the seeds (agents/stats.py), and the learning
  curves (mean and 95 % bootstrap interval of the mean across seeds at each evaluation step);
- summary.md: the same as tables;
- learning_curves.png: the evaluation success rate and return against env steps, one band per group.

    python -m agents.sweep summarize RUN_DIR [RUN_DIR ...] --out SUMMARY_DIR [--group-by KEY,...] [--force]
    python -m agents.sweep summarize SWEEP_DIR          # a train.py --seeds sweep: its runs/, written in place

Runs are grouped by the values of config keys (`--group-by ppo.learning_rate,source`: dotted keys of the
run's config.json; default: one group), and within a group stratified by task. Only the final success rate
is pooled across tasks (a rate means the same on every task; returns and forces have task-specific scales).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from heliman_env.io import atomic_file, write_json

from .stats import bootstrap_ci, iqm

SUMMARY_FILES = ("summary.json", "summary.md", "learning_curves.png")
RUNS_DIR = "runs"  # a sweep folder's run folders (one per trial)
N_RESAMPLES = 2000
CONFIDENCE = 0.95
BOOTSTRAP_SEED = 0  # the summaries are reproducible: the same runs give the same intervals
# Per-run metrics aggregated over seeds: (key, label, format); `final_*` from RUN/evaluation/summary.json
# (the bench suite scored after training), `last_eval_*` from the last fixed-suite evaluation during
# training (RUN/eval/evaluations.npz).
METRICS = (
    ("final_success_rate", "final success rate", "{:.2f}"),
    ("final_mean_return", "final mean return", "{:.1f}"),
    ("final_peak_probe_force_kN", "final peak probe force (kN)", "{:.1f}"),
    ("last_eval_success_rate", "last evaluation success rate", "{:.2f}"),
    ("last_eval_mean_return", "last evaluation mean return", "{:.1f}"),
)
POOLED = ("final_success_rate", "last_eval_success_rate")  # metrics on a common scale over tasks


class SweepError(ValueError):
    """Bad sweep input (a folder that is not a run, an unknown key, an output that exists)."""


# ---- reading run folders ---------------------------------------------------------------------------------


def _read_json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise SweepError(f"{path}: not valid JSON ({exc})") from None


def expand_runs(paths: Sequence[str | Path]) -> list[Path]:
    """The run folders named by `paths`: a run folder (it has config.json) as it is, a sweep folder as the
    run folders in its runs/ (sorted). Anything else is an error naming the path."""
    runs: list[Path] = []
    for p in map(Path, paths):
        if (p / "config.json").is_file():
            runs.append(p)
        elif (p / RUNS_DIR).is_dir():
            found = sorted(d for d in (p / RUNS_DIR).iterdir() if (d / "config.json").is_file())
            if not found:
                raise SweepError(f"sweep folder {str(p)!r}: no run folders (with config.json) in {p / RUNS_DIR}")
            runs.extend(found)
        elif p.exists():
            raise SweepError(f"{str(p)!r} is neither a train.py run folder (no config.json) nor a sweep folder "
                             f"(no {RUNS_DIR}/)")
        else:
            raise SweepError(f"run folder {str(p)!r} does not exist")
    if not runs:
        raise SweepError("no run folders given")
    seen: set[Path] = set()
    for r in runs:
        if r.resolve() in seen:
            raise SweepError(f"run folder {str(r)!r} is given twice")
        seen.add(r.resolve())
    return runs


def config_value(config: dict[str, Any], key: str) -> Any:
    """The value of a dotted key ('ppo.learning_rate', 'task', 'source') of a run's config.json."""
    value: Any = config
    for part in key.split("."):
        if not isinstance(value, dict) or part not in value:
            raise KeyError(key)
        value = value[part]
    return value


def read_curve(run: Path) -> dict[str, np.ndarray] | None:
    """The fixed-suite evaluations during training (eval/evaluations.npz, written by SB3's EvalCallback):
    timesteps and, per evaluation, the mean return and the success rate (NaN if not recorded)."""
    path = run / "eval" / "evaluations.npz"
    if not path.is_file():
        return None
    with np.load(path, allow_pickle=False) as data:
        t = np.asarray(data["timesteps"], dtype=float)
        results = np.asarray(data["results"], dtype=float)
        ret = results.mean(axis=1) if results.ndim == 2 else results
        succ = np.full(t.shape, np.nan)
        if "successes" in data and data["successes"].size:
            s = np.asarray(data["successes"], dtype=float)
            succ = s.mean(axis=1) if s.ndim == 2 else s
    if t.size == 0:
        return None
    order = np.argsort(t, kind="stable")
    return {"timesteps": t[order], "mean_return": ret[order], "success_rate": succ[order]}


def read_run(run: Path, group_by: Sequence[str] = ()) -> dict[str, Any]:
    """One run folder as a row of numbers: task, seed, group, status and METRICS (None where the run has
    no such result yet, e.g. killed before its final evaluation)."""
    config = _read_json(run / "config.json")
    for key in ("task", "seed"):
        if key not in config:
            raise SweepError(f"{run / 'config.json'}: no {key!r}: not a train.py run folder")
    group = {}
    for key in group_by:
        try:
            group[key] = config_value(config, key)
        except KeyError:
            raise SweepError(f"--group-by {key!r}: not a key of {run / 'config.json'} (dotted keys such as "
                             f"ppo.learning_rate; top-level keys: {sorted(config)})") from None
    row: dict[str, Any] = {"run": str(run), "name": run.name, "task": str(config["task"]), "seed": int(config["seed"]),
                           "group": group, "total_timesteps": config.get("total_timesteps")}
    row.update({k: None for k, _, _ in METRICS})
    final = run / "evaluation" / "summary.json"
    timing = run / "timing.json"
    if final.is_file():
        s = _read_json(final)
        row["final_success_rate"] = s.get("success_rate")
        row["final_mean_return"] = s.get("mean_return")
        row["final_peak_probe_force_kN"] = s.get("peak_probe_force_kN")
        row["final_eval_suite"] = s.get("suite")
        row["final_eval_episodes"] = s.get("episodes")
    curve = read_curve(run)
    if curve is not None:
        row["last_eval_timesteps"] = float(curve["timesteps"][-1])
        row["last_eval_mean_return"] = float(curve["mean_return"][-1])
        sr = float(curve["success_rate"][-1])
        row["last_eval_success_rate"] = sr if math.isfinite(sr) else None
    row["trained_timesteps"] = _read_json(timing).get("total_timesteps") if timing.is_file() else None
    row["status"] = "complete" if timing.is_file() else "incomplete"
    return row


# ---- statistics -------------------------------------------------------------------------------------------


def aggregate(values: Sequence[float] | dict[str, Sequence[float]]) -> dict[str, Any]:
    """n, mean, IQM and its 95 % (stratified, if a dict task -> values) bootstrap interval."""
    strata = values if isinstance(values, dict) else {"all": list(values)}
    pooled = [float(v) for vs in strata.values() for v in vs]
    est, low, high = bootstrap_ci({k: list(v) for k, v in strata.items()}, statistic=iqm, n_resamples=N_RESAMPLES,
                                  confidence=CONFIDENCE, seed=BOOTSTRAP_SEED)
    return {"n": len(pooled), "mean": float(np.mean(pooled)), "iqm": est, "ci_low": low, "ci_high": high,
            "values": pooled}


def mean_band(curves: list[dict[str, np.ndarray]], key: str) -> dict[str, list[float]]:
    """Mean and 95 % bootstrap interval of the mean across runs, at every evaluation step of any run
    (each run linearly interpolated, and used only inside the steps it covers)."""
    grid = np.unique(np.concatenate([c["timesteps"] for c in curves]))
    out: dict[str, list[float]] = {"timesteps": [], "mean": [], "low": [], "high": [], "n": []}
    for t in grid:
        vals = [float(np.interp(t, c["timesteps"], c[key])) for c in curves
                if c["timesteps"][0] <= t <= c["timesteps"][-1] and np.isfinite(c[key]).all()]
        if not vals:
            continue
        est, low, high = bootstrap_ci(vals, statistic=np.mean, n_resamples=N_RESAMPLES // 2, confidence=CONFIDENCE,
                                      seed=BOOTSTRAP_SEED)
        for k, v in (("timesteps", float(t)), ("mean", est), ("low", low), ("high", high), ("n", len(vals))):
            out[k].append(v)
    return out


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


# ---- outputs ----------------------------------------------------------------------------------------------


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
    import matplotlib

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


# ---- command line ---------------------------------------------------------------------------------------


def _split_keys(text: str | None) -> list[str]:
    return [k.strip() for k in (text or "").split(",") if k.strip()]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.sweep", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("summarize", help="summary.json, summary.md and learning_curves.png of train.py runs")
    s.add_argument("runs", nargs="+", help="train.py run folders, or a sweep folder (its runs/)")
    s.add_argument("--out", default=None, help="summary folder (default: the sweep folder, if one is given)")
    s.add_argument("--group-by", default=None, metavar="KEY,...",
                   help="config.json keys whose values group the runs (dotted, e.g. ppo.learning_rate,source)")
    s.add_argument("--force", action="store_true", help="overwrite existing summary files")
    args = p.parse_args(argv)
    try:
        out = args.out
        if out is None:
            if len(args.runs) == 1 and (Path(args.runs[0]) / RUNS_DIR).is_dir():
                out = args.runs[0]
            else:
                raise SweepError("--out: give the summary folder (only a single sweep folder is summarised in place)")
        runs = expand_runs(args.runs)
        summary = write_summary(runs, out, _split_keys(args.group_by), force=args.force)
    except SweepError as exc:
        print(f"agents.sweep {args.command}: error: {exc}", file=sys.stderr)
        return 2
    print(summary_markdown(summary))
    print(f"wrote {Path(out) / 'summary.json'}, summary.md, learning_curves.png ({len(runs)} runs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
