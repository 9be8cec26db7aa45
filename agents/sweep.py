"""Training sweeps and their summaries (docs/distributed.md, docs/training.md).

A sweep is several train.py runs that differ in the seed and, optionally, in config values (a grid); each
run is a normal train.py run folder, made by a train.py child process of its own (`run_trial`), one after
the other or as Ray Tune trials (`run_sweep`, reached through `train.py --seeds ... [--grid ...] [--ray
[ADDRESS]]`). `summarize` reads finished (or partly finished) run folders as data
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

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from heliman_env.io import atomic_file, write_json
from heliman_env.model.params.schema import ParameterError, read_toml_file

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


# ---- sweeps: the trials ------------------------------------------------------------------------------------

SWEEP_FILE = "sweep.json"
TUNE_DIR = "tune"  # Ray Tune's experiment state (for --resume on Ray)
CONFIGS_DIR = "configs"  # one config file per grid point
LOGS_DIR = "logs"  # each trial's train.py output
# train.py options that the sweep sets per trial (or that belong to the sweep), with how many values they take
SWEEP_OPTIONS = {"--seeds": 1, "--grid": 1, "--ray": "?", "--ray-cpus": 1, "--cpus-per-trial": 1, "--out": 1,
                 "--seed": 1, "--resume": 0, "--force": 0, "--config": 1}
POLL_S = 2.0  # how often a running trial's evaluations are read (progress for Tune)


def parse_seeds(text: str) -> list[int]:
    """'0,1,2' or '0-4' (or both: '0-2,7') -> [0, 1, 2, ...]; each seed once."""
    seeds: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        try:
            if "-" in part:
                lo, hi = part.split("-", 1)
                seeds.extend(range(int(lo), int(hi) + 1))
            else:
                seeds.append(int(part))
        except ValueError:
            raise SweepError(f"--seeds {text!r}: expected integers such as 0,1,2 or a range 0-4") from None
    if not seeds or len(set(seeds)) != len(seeds):
        raise SweepError(f"--seeds {text!r}: give each seed once")
    return seeds


def option_value(argv: Sequence[str], name: str) -> str | None:
    """The value of `--name VALUE` or `--name=VALUE` in a command line (the last one), or None."""
    value = None
    for k, a in enumerate(argv):
        if a == name and k + 1 < len(argv):
            value = argv[k + 1]
        elif a.startswith(name + "="):
            value = a.split("=", 1)[1]
    return value


def _toml_values(raw: str) -> Any:

    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return raw


def parse_grid(items: Sequence[str]) -> dict[str, list[Any]]:
    """The config grid: each item a TOML file whose [grid] table maps dotted config keys to lists of values
    (and `config` to a list of base config files), or KEY=V1,V2 (values read as TOML; list values, such as
    net_arch, need the file form). Key -> values."""
    grid: dict[str, list[Any]] = {}
    for item in items:
        if item.endswith(".toml") and "=" not in item:
            path = Path(item)
            if not path.is_file():
                raise SweepError(f"--grid {item!r}: no such file")
            try:  # the parameter files' reader: size, UTF-8 and nesting depth checked, the file named
                data = read_toml_file(path, "grid file")
            except ParameterError as exc:
                raise SweepError(f"--grid {item}: {exc}") from None
            if set(data) != {"grid"} or not isinstance(data["grid"], dict):
                raise SweepError(f"--grid {item}: expected one table [grid] of key = [values]")
            entries = list(data["grid"].items())
        elif "=" in item:
            key, _, raw = item.partition("=")
            entries = [(key.strip(), [_toml_values(v.strip()) for v in raw.split(",")])]
        else:
            raise SweepError(f"--grid {item!r}: expected KEY=V1,V2 or a .toml file with a [grid] table")
        for key, values in entries:
            if not isinstance(values, list) or not values:
                raise SweepError(f"--grid {key} = {values!r}: expected a non-empty list of values")
            if key != "config" and (key.count(".") != 1 or not all(p.isidentifier() for p in key.split("."))):
                raise SweepError(f"--grid {key!r}: expected a config key SECTION.KEY (e.g. ppo.learning_rate) or "
                                 "config")
            if key in grid:
                raise SweepError(f"--grid {key!r} is given twice")
            grid[key] = values
    return grid


def grid_points(grid: dict[str, list[Any]]) -> list[dict[str, Any]]:
    """Every combination of the grid's values (one empty point without a grid)."""
    import itertools

    keys = list(grid)
    return [dict(zip(keys, combo)) for combo in itertools.product(*(grid[k] for k in keys))]


def point_name(point: dict[str, Any]) -> str:
    """A folder name for a grid point: 'learning_rate=0.0001_config=traverse_residual'."""
    parts = []
    for key, value in point.items():
        text = Path(str(value)).stem if key == "config" else (repr(value) if isinstance(value, float) else str(value))
        parts.append(f"{key.split('.')[-1]}={text}")
    name = "_".join(parts)
    return "".join(c if c.isalnum() or c in "=._-+" else "-" for c in name)


def toml_text(data: dict[str, Any]) -> str:
    """A config (sections of scalar or list values) as TOML; read back by tomllib to the same data."""
    def value(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v) if not isinstance(v, float) or math.isfinite(v) else ("nan" if v != v else
                                                                               ("inf" if v > 0 else "-inf"))
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        raise SweepError(f"config value {v!r}: only numbers, booleans, strings and lists can be written")

    lines = []
    for section, values in data.items():
        if not isinstance(values, dict):
            raise SweepError(f"config: {section!r} is not a section")
        lines.append(f"[{section}]")
        lines += [f"{k} = {value(v)}" for k, v in values.items()]
        lines.append("")
    return "\n".join(lines)


def plan_trials(*, task: str, seeds: Sequence[int], grid: dict[str, list[Any]], base_config: str | None,
                sweep: Path, passthrough: Sequence[str], threads: int) -> tuple[list[dict[str, Any]], dict[str, str]]:
    """The trials (seed x grid point): each one's name, seed, grid point, run folder and train.py arguments;
    and the config files to write (path -> TOML text), one per grid point that changes the config."""
    from .config import ConfigError, default_config_path, resolve_config

    trials, configs = [], {}
    for point in grid_points(grid):
        config_arg = base_config
        overrides = {k: v for k, v in point.items() if k != "config"}
        base = point.get("config", base_config)
        if overrides or "config" in point:
            path = Path(base) if base is not None else default_config_path(task)
            if path.is_file():
                try:
                    data = read_toml_file(path, "training config")
                except ParameterError as exc:
                    raise SweepError(f"--grid config: {exc}") from None
            elif base is None:
                data = {}  # a task without a default config file: the defaults of agents/config.py
            else:
                raise SweepError(f"--grid config {str(base)!r}: no such file")
            for key, v in overrides.items():
                section, name = key.split(".")
                data.setdefault(section, {})[name] = v
            target = sweep / CONFIGS_DIR / f"{point_name(point)}.toml"
            text = toml_text(data)
            if tomllib.loads(text) != data:
                raise SweepError(f"{target}: the config does not read back as written")
            configs[str(target)] = text
            config_arg = str(target)
            try:  # every key and value checked now, not when the trial starts
                resolve_config(data, f"--grid {point}")
            except ConfigError as exc:
                raise SweepError(str(exc)) from None
        for seed in seeds:
            name = f"{task}-{point_name(point) + '-' if point else ''}seed{seed}"
            out = sweep / RUNS_DIR / name
            argv = [*passthrough, "--seed", str(seed), "--out", str(out)]
            if config_arg is not None:
                argv += ["--config", str(Path(config_arg).resolve())]
            if option_value(passthrough, "--torch-threads") is None:
                argv += ["--torch-threads", str(threads)]
            if option_value(passthrough, "--plant-threads") is None:
                argv += ["--plant-threads", str(threads)]
            trials.append({"name": name, "seed": int(seed), "point": point, "out": str(out), "argv": argv})
    return trials, configs


def strip_sweep_options(argv: Sequence[str]) -> list[str]:
    """train.py's command line without the options that the sweep sets per trial or that are its own."""
    out: list[str] = []
    k = 0
    argv = list(argv)
    while k < len(argv):
        a = argv[k]
        name = a.split("=", 1)[0]
        if name in SWEEP_OPTIONS:
            takes = SWEEP_OPTIONS[name]
            if "=" not in a:
                if takes == 1 or (takes == "?" and k + 1 < len(argv) and not argv[k + 1].startswith("-")):
                    k += 1
            k += 1
            continue
        out.append(a)
        k += 1
    return out


# ---- sweeps: running a trial -------------------------------------------------------------------------------


def trial_done(out: Path, argv: Sequence[str]) -> bool:
    """A trial's run folder is finished: trained to its total (timing.json) and, unless --no-final-eval,
    evaluated (evaluation/summary.json)."""
    timing = out / "timing.json"
    if not timing.is_file():
        return False
    total = int(option_value(argv, "--total-timesteps") or 0)
    if int(_read_json(timing).get("total_timesteps", -1)) < total:
        return False
    return "--no-final-eval" in argv or (out / "evaluation" / "summary.json").is_file()


def _has_checkpoint(out: Path) -> bool:
    return any((d / "manifest.json").is_file() for d in (out / "checkpoints").glob("step_*"))


def _die_with_parent() -> None:  # pragma: no cover - runs in the child between fork and exec
    """A trial's train.py ends when the process that started it dies (Linux: PR_SET_PDEATHSIG), so a killed
    sweep leaves no training writing into a run folder that a resumed sweep will continue."""
    import ctypes
    import signal

    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)
    except OSError:
        pass


def run_trial(trial: dict[str, Any], trainer: Sequence[str], threads: int, cwd: str,
              report: Any = None) -> dict[str, Any]:
    """Run one trial's train.py in a child process (threads: its CPU share, for torch, OpenMP and numba),
    continuing its run folder from the newest checkpoint if one is there (--resume) and skipping it if it
    is finished. report(metrics) gets the newest evaluation while it runs. Returns the run's summary row."""
    import os
    import subprocess

    out = Path(trial["out"])
    argv = list(trial["argv"])
    if not trial_done(out, argv):
        attempts = [["--resume"], ["--force"]] if _has_checkpoint(out) else [["--force"]]
        env = {**os.environ, "OMP_NUM_THREADS": str(threads), "MKL_NUM_THREADS": str(threads),
               "NUMBA_NUM_THREADS": str(threads), "PYTHONUNBUFFERED": "1"}
        log = out.parent.parent / LOGS_DIR / f"{trial['name']}.log"
        log.parent.mkdir(parents=True, exist_ok=True)
        for extra in attempts:
            with open(log, "a") as fh:
                fh.write(f"\n$ {' '.join([*trainer, *argv, *extra])}\n")
                fh.flush()
                proc = subprocess.Popen([sys.executable, *trainer, *argv, *extra], stdout=fh, stderr=subprocess.STDOUT,
                                        cwd=cwd, env=env,
                                        preexec_fn=_die_with_parent if sys.platform.startswith("linux") else None)
                seen = 0
                while True:
                    try:
                        proc.wait(timeout=POLL_S)
                        break
                    except subprocess.TimeoutExpired:
                        seen = _report_progress(out, seen, report)
            if proc.returncode == 0:
                break
        else:
            raise RuntimeError(f"trial {trial['name']}: train.py exited with {proc.returncode}; see {log}")
    row = read_run(out)
    if report is not None:
        report({"done": 1, **{k: v for k, v in row.items() if isinstance(v, (int, float)) and v is not None}})
    return row


def _report_progress(out: Path, seen: int, report: Any) -> int:
    if report is None:
        return seen
    try:
        curve = read_curve(out)
    except (OSError, ValueError, KeyError, EOFError):  # the file is being written
        return seen
    if curve is None or curve["timesteps"].size <= seen:
        return seen
    k = curve["timesteps"].size - 1
    sr = float(curve["success_rate"][k])
    report({"done": 0, "timesteps": float(curve["timesteps"][k]), "eval_mean_return": float(curve["mean_return"][k]),
            **({"eval_success_rate": sr} if math.isfinite(sr) else {})})
    return curve["timesteps"].size


def _trial_name(trial: Any) -> str:
    """Tune's name (and folder name) of a trial: the run folder's name."""
    return str(trial.config["trial"]["name"])


def _tune_trial(config: dict[str, Any]) -> None:
    """The Ray Tune trainable: one trial (config: the trial, the trainer, its CPU share, the working dir)."""
    from ray import tune

    run_trial(config["trial"], config["trainer"], config["threads"], config["cwd"], report=tune.report)


# ---- sweeps: the whole -------------------------------------------------------------------------------------


def run_sweep(*, task: str, seeds: Sequence[int], out: str | Path, trainer: Sequence[str],
              passthrough: Sequence[str] = (), grid: dict[str, list[Any]] | None = None,
              base_config: str | None = None, ray_address: str | None = None, ray_cpus: int | None = None,
              cpus_per_trial: int = 1, resume: bool = False, force: bool = False,
              validate: Any = None, echo: Any = print) -> dict[str, Any]:
    """Run every trial (seed x grid point) of a sweep into out/runs/ (serially, or as Ray Tune trials of
    cpus_per_trial CPUs each), then write the sweep summary into out. `trainer` is the training script
    (train.py) and its leading arguments, run as `python TRAINER ARGS`; `validate(argv)` checks a trial's
    arguments before anything runs. resume continues a killed sweep (Ray: Tune's experiment restore of
    out/tune; serially: each unfinished run from its newest checkpoint); force starts it again."""
    import os
    import shutil

    out = Path(out).resolve()
    grid = grid or {}
    if isinstance(cpus_per_trial, bool) or not isinstance(cpus_per_trial, int) or cpus_per_trial < 1:
        raise SweepError(f"--cpus-per-trial {cpus_per_trial!r}: must be a positive integer")
    if resume and force:
        raise SweepError("--resume and --force exclude each other")
    trials, configs = plan_trials(task=task, seeds=seeds, grid=grid, base_config=base_config, sweep=out,
                                  passthrough=strip_sweep_options(passthrough), threads=cpus_per_trial)
    if validate is not None:
        for t in trials:
            validate(t["argv"])
    if ray_address is not None:
        require_tune()  # before anything is written
    record = {"task": task, "seeds": list(seeds), "grid": grid, "trainer": [str(p) for p in trainer],
              "cpus_per_trial": cpus_per_trial, "trials": trials}
    if resume:
        if not (out / SWEEP_FILE).is_file():
            raise SweepError(f"--resume: {out} has no {SWEEP_FILE}: not a sweep folder")
        old = _read_json(out / SWEEP_FILE)
        if old.get("trials") != json.loads(json.dumps(trials)):
            raise SweepError(f"--resume: the trials differ from those of the sweep in {out} (same --seeds, --grid "
                             "and training options, please)")
    elif out.exists() and any(out.iterdir()):
        if not force:
            raise SweepError(f"sweep folder {str(out)!r} exists and is not empty: use --resume to finish it, --force "
                             "to start it again, or another --out")
        shutil.rmtree(out)
    for path, text in configs.items():
        with atomic_file(Path(path)) as tmp:
            tmp.write_text(text)
    record["executor"] = "serial (this process)" if ray_address is None else f"Ray Tune ({ray_address})"
    write_json(out / SWEEP_FILE, record)
    cwd = os.getcwd()
    if ray_address is None:
        for k, t in enumerate(trials):
            done = trial_done(Path(t["out"]), t["argv"])
            echo(f"trial {k + 1}/{len(trials)} {t['name']}: " + ("done already" if done else "training"))
            run_trial(t, list(trainer), cpus_per_trial, cwd)
    else:
        _run_tune(trials, list(trainer), cpus_per_trial, cwd, out, ray_address, ray_cpus, resume)
    missing = [t["name"] for t in trials if not trial_done(Path(t["out"]), t["argv"])]
    if missing:
        raise RuntimeError(f"sweep {out}: trials not finished: {', '.join(missing)} (see {out / LOGS_DIR})")
    group_by = [k if k != "config" else "source" for k in grid]
    return write_summary([Path(t["out"]) for t in trials], out, group_by, force=True,
                         extra={"sweep": {k: record[k] for k in ("task", "seeds", "grid", "executor",
                                                                  "cpus_per_trial")}})


def require_tune() -> Any:
    """ray.tune, or a one-line error naming the extra to install."""
    from heliman_env.bench.distributed import EXTRA_HINT

    try:
        from ray import tune
    except ImportError:
        raise SweepError(f"--ray: Ray Tune is not installed; {EXTRA_HINT}") from None
    return tune


def _run_tune(trials: list[dict[str, Any]], trainer: list[str], threads: int, cwd: str, out: Path, address: str,
              ray_cpus: int | None, resume: bool) -> None:
    from heliman_env.bench.distributed import connect

    tune = require_tune()
    try:
        ray, started = connect(address, ray_cpus)
    except ValueError as exc:  # a bad --ray address or --ray-cpus: one line
        raise SweepError(str(exc)) from None
    try:
        trainable = tune.with_resources(_tune_trial, {"cpu": threads})
        state = out / TUNE_DIR
        if resume and tune.Tuner.can_restore(str(state)):
            tuner = tune.Tuner.restore(str(state), trainable, resume_unfinished=True, resume_errored=True)
        else:
            space = {"trial": tune.grid_search(trials), "trainer": trainer, "threads": threads, "cwd": cwd}
            tuner = tune.Tuner(trainable, param_space=space,
                               tune_config=tune.TuneConfig(reuse_actors=False, trial_name_creator=_trial_name,
                                                           trial_dirname_creator=_trial_name),
                               run_config=tune.RunConfig(name=TUNE_DIR, storage_path=str(out), verbose=1,
                                                         failure_config=tune.FailureConfig(max_failures=1)))
        results = tuner.fit()
        errors = [str(r.error).splitlines()[-1] for r in results if r.error is not None]
        if errors:
            raise RuntimeError(f"sweep {out}: {len(errors)} trial(s) failed: {errors[0]}")
    finally:
        if started:
            ray.shutdown()


SWEEP_FLAGS = ("--seeds", "--grid", "--ray", "--ray-cpus", "--cpus-per-trial")  # train.py's sweep options


def wants_sweep(argv: Sequence[str]) -> bool:
    """A train.py command line with a sweep option (train.py then hands it to `train_main`)."""
    return any(a.split("=", 1)[0] in SWEEP_FLAGS for a in argv)


def add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    """train.py's sweep options."""
    p.add_argument("--seeds", default=None, metavar="LIST",
                   help="a sweep: one run per seed (0,1,2 or 0-4) into OUT/runs/, summarised in OUT")
    p.add_argument("--grid", action="append", default=None, metavar="KEY=V1,V2 | FILE.toml",
                   help="a sweep over config values (repeatable; a .toml with a [grid] table; config=FILE,FILE "
                        "for base configs): every combination, for every seed")
    p.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                   help="run the sweep's trials with Ray Tune: alone, on a new local Ray instance; with an ADDRESS "
                        "(auto, HOST:6379, ray://HOST:10001), on that cluster (extra [ray])")
    p.add_argument("--ray-cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all)")
    p.add_argument("--cpus-per-trial", type=int, default=1,
                   help="CPUs reserved for each trial (its torch, OpenMP and numba threads; default 1)")


def train_main(argv: Sequence[str] | None, trainer: Sequence[str], parse_train_args: Any) -> int:
    """train.py with sweep options (`wants_sweep`): the sweep options are parsed here, every other option by
    train.py's own parser (`parse_train_args`, which also checks each trial's arguments before anything runs);
    `trainer` is train.py's path, run once per trial."""
    argv = list(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(prog="train.py", add_help=False, allow_abbrev=False,
                                usage="train.py TRAIN-OPTIONS --seeds LIST [--grid KEY=V1,V2] [--ray [ADDRESS]]")
    add_sweep_arguments(p)
    if "-h" in argv or "--help" in argv:
        p.print_help()
        print()
    sweep_args, rest = p.parse_known_args(argv)
    if sweep_args.seeds is None and sweep_args.grid is None:
        given = next(a.split("=", 1)[0] for a in argv if a.split("=", 1)[0] in SWEEP_FLAGS)
        p.error(f"{given}: runs a sweep; give --seeds (and/or --grid)")
    args = parse_train_args(rest)  # train.py's own options, with its own errors (exit 2)
    return run_sweep_cli(argparse.Namespace(**vars(args), **vars(sweep_args)), argv, trainer, parse_train_args)


def run_sweep_cli(args: argparse.Namespace, argv: Sequence[str], trainer: Sequence[str], validate: Any) -> int:
    """train.py --seeds/--grid: the sweep from the parsed arguments (train.py's and the sweep's) and the
    command line."""
    try:
        if args.ray_cpus is not None and args.ray is None:
            raise SweepError("--ray-cpus: only with --ray")
        if any(a == "--seed" or a.startswith("--seed=") for a in argv):
            raise SweepError("--seed: a sweep takes --seeds")
        seeds = parse_seeds(args.seeds) if args.seeds is not None else [args.seed]
        summary = run_sweep(task=args.task, seeds=seeds, out=args.out, trainer=trainer, passthrough=argv,
                            grid=parse_grid(args.grid or []), base_config=args.config, ray_address=args.ray,
                            ray_cpus=args.ray_cpus, cpus_per_trial=args.cpus_per_trial, resume=args.resume,
                            force=args.force, validate=validate)
    except SweepError as exc:
        print(f"train.py: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:  # a trial's training failed: its log says why
        print(f"train.py: {exc}", file=sys.stderr)
        return 1
    print(summary_markdown(summary))
    print(f"wrote {args.out}: runs/ ({len(summary['runs'])} run folders), summary.json, summary.md, "
          "learning_curves.png")
    return 0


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
