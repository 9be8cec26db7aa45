"""train.py run folders as data (the sweep summaries, agents/report.py, and the sweeps, agents/launch.py, read
them): finding them (a run folder, or a sweep folder's runs/), and reading one as a row of numbers and its
learning curve. JSON, CSV and npz files only: nothing is unpickled or imported."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

RUNS_DIR = "runs"  # a sweep folder's run folders (one per trial)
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


class SweepError(ValueError):
    """Bad sweep input (a folder that is not a run, an unknown key, an output that exists)."""


def read_json(path: Path) -> dict[str, Any]:
    """A JSON file of a run or sweep folder; not valid JSON: a SweepError naming it."""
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
    config = read_json(run / "config.json")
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
        s = read_json(final)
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
    row["trained_timesteps"] = read_json(timing).get("total_timesteps") if timing.is_file() else None
    row["status"] = "complete" if timing.is_file() else "incomplete"
    return row
