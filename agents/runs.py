"""train.py run folders as data (the sweep summaries, agents/report.py, and the sweeps, agents/launch.py, read
them): finding them (a run folder, or a sweep folder's runs/), and reading one as a row of numbers and its
learning curve. JSON, CSV and npz files only: nothing is unpickled or imported."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from heliman_env.errors import HeliManInputError
from heliman_env.model.params import finite_number, short_repr
from heliman_env.model.params.schema import read_json_file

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


class SweepError(HeliManInputError):
    """Bad sweep input (a folder that is not a run, an unknown key, an output that exists)."""


class RunFileError(SweepError):
    """A file of a train.py run folder that is not what train.py writes; the message names it and the entry."""


MAX_EVALUATIONS_BYTES = 64 * 2**20
"""eval/evaluations.npz, uncompressed: 64 MiB (a thousand evaluations of a thousand episodes take 24 MB)."""


def read_json(path: Path) -> dict[str, Any]:
    """A JSON object of a run or sweep folder; anything else (not JSON, not an object, too large, nested too
    deeply, an integer too long to read): a RunFileError naming it."""
    data = read_json_file(path, "run file", RunFileError)
    if not isinstance(data, dict):
        raise RunFileError(f"{path}: expected a JSON object, not {type(data).__name__}")
    return data


def read_timing(path: Path) -> dict[str, Any]:
    """timing.json of a run: an object whose total_timesteps, if given, is an integer >= 0."""
    timing = read_json(path)
    steps = timing.get("total_timesteps", 0)
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
        raise RunFileError(f"{path}: total_timesteps = {short_repr(steps)}: expected an integer >= 0")
    return timing


def read_evaluations(path: Path) -> dict[str, np.ndarray]:
    """eval/evaluations.npz (SB3's EvalCallback, extended with successes): `timesteps` (K,) and `results`,
    `ep_lengths` (K, E) of finite numbers, `successes` (K, E) or empty; read without pickles (an object array
    is refused), its size bounded before it is inflated."""
    from .checkpoint import read_npz

    data = read_npz(path, MAX_EVALUATIONS_BYTES, "evaluation history", RunFileError)
    for key in ("timesteps", "results", "ep_lengths"):
        if key not in data:
            raise RunFileError(f"{path}: no {key!r} array: not an evaluation history of train.py")
    out: dict[str, np.ndarray] = {}
    for key, a in data.items():
        if key not in ("timesteps", "results", "ep_lengths", "successes"):
            continue
        if a.dtype.kind not in "biuf" or not np.isfinite(a.astype(float)).all():
            raise RunFileError(f"{path}: {key} is {a.dtype} of shape {a.shape}: expected finite numbers")
        out[key] = a
    k = out["timesteps"].shape
    if len(k) != 1 or out["results"].ndim != 2 or out["results"].shape[0] != k[0] or (
            out["ep_lengths"].shape != out["results"].shape):
        raise RunFileError(f"{path}: timesteps {k}, results {out['results'].shape}, ep_lengths "
                           f"{out['ep_lengths'].shape}: expected (K,), (K, E), (K, E)")
    if "successes" in out and out["successes"].size and (out["successes"].ndim != 2
                                                         or out["successes"].shape[0] != k[0]):
        raise RunFileError(f"{path}: successes {out['successes'].shape}: expected ({k[0]}, E)")
    return out


def read_numbers_csv(path: Path, columns: Sequence[str]) -> list[tuple[float, ...]]:
    """A CSV file of train.py with a header of `columns` and rows of as many numbers (nan allowed where a
    rate has no value): clock.csv, curriculum.csv. Anything else: a RunFileError naming the line."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise RunFileError(f"{path}: cannot be read as text ({exc})") from None
    if not lines or [c.strip() for c in lines[0].split(",")] != list(columns):
        raise RunFileError(f"{path}: expected the header {','.join(columns)}")
    rows = []
    for k, line in enumerate(lines[1:], start=2):
        try:
            row = tuple(float(v) for v in line.split(","))
        except ValueError:
            row = ()
        if len(row) != len(columns) or any(math.isinf(v) for v in row):
            raise RunFileError(f"{path}: line {k} {short_repr(line)}: expected {len(columns)} numbers")
        rows.append(row)
    return rows


def read_monitor(path: Path) -> list[tuple[float, float]]:
    """A training monitor file (SB3's Monitor: a `#` line of JSON, then r,l,t columns): (return, length) of
    each episode. Anything else: a RunFileError naming the line."""
    try:
        lines = [line for line in path.read_text(encoding="utf-8").splitlines() if not line.startswith("#")]
    except (OSError, UnicodeDecodeError) as exc:
        raise RunFileError(f"{path}: cannot be read as text ({exc})") from None
    rows = list(csv.reader(lines))
    header = rows[0] if rows else []
    if "r" not in header or "l" not in header:
        raise RunFileError(f"{path}: expected a header with the columns r and l (an SB3 monitor file)")
    r, ln = header.index("r"), header.index("l")
    out = []
    for k, row in enumerate(rows[1:], start=2):
        try:
            ret, length = float(row[r]), float(row[ln])
        except (ValueError, IndexError):
            ret = length = math.nan
        if not (math.isfinite(ret) and math.isfinite(length) and length >= 0):
            raise RunFileError(f"{path}: episode row {k}: {short_repr(','.join(row))}: expected a finite return and "
                               "a length >= 0")
        out.append((ret, length))
    return out


EVAL_CLOCK = ("timesteps", "wall_s", "eval_s")
CURRICULUM = ("timesteps", "start_scale", "train_success_rate")


def check_resumable(out: Path) -> None:
    """Every file of a run folder that a resumed run reads and extends, read now, before training starts
    (a garbage file is a RunFileError naming it, not a traceback once training has finished)."""
    for path in sorted(out.glob("*monitor.csv")):
        read_monitor(path)
    readers = {out / "timing.json": read_timing, out / "eval" / "evaluations.npz": read_evaluations,
               out / "eval" / "clock.csv": lambda p: read_numbers_csv(p, EVAL_CLOCK),
               out / "curriculum.csv": lambda p: read_curriculum(p)}
    for path, read in readers.items():
        if path.is_file():
            read(path)


def read_curriculum(path: Path) -> list[tuple[float, ...]]:
    """curriculum.csv: its rows, each start scale in (0, 1]."""
    rows = read_numbers_csv(path, CURRICULUM)
    for k, row in enumerate(rows, start=2):
        if not 0.0 < row[1] <= 1.0:
            raise RunFileError(f"{path}: line {k}: start_scale = {row[1]!r}: must be in (0, 1]")
    return rows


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
    data = read_evaluations(path)
    t = np.asarray(data["timesteps"], dtype=float)
    results = np.asarray(data["results"], dtype=float)
    ret = results.mean(axis=1) if results.shape[1] else np.full(t.shape, np.nan)
    succ = np.full(t.shape, np.nan)
    if "successes" in data and data["successes"].size:
        succ = np.asarray(data["successes"], dtype=float).mean(axis=1)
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
    if not isinstance(config["task"], str) or isinstance(config["seed"], bool) or not isinstance(config["seed"], int):
        raise RunFileError(f"{run / 'config.json'}: task {short_repr(config['task'])}, seed "
                           f"{short_repr(config['seed'])}: expected a name and an integer")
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
    for key in ("final_success_rate", "final_mean_return", "final_peak_probe_force_kN"):
        if row[key] is not None and finite_number(row[key]) is None:
            raise RunFileError(f"{final}: {key.removeprefix('final_')} = {short_repr(row[key])}: expected a number")
    row["trained_timesteps"] = read_timing(timing).get("total_timesteps") if timing.is_file() else None
    row["status"] = "complete" if timing.is_file() else "incomplete"
    return row
