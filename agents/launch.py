"""Running a training sweep: each trial's train.py in a child process of its own (`run_trial`: resumed from
its newest checkpoint when its run folder has one, skipped when it is finished), one after the other or as
Ray Tune trials, then the summary of their run folders (`run_sweep`; agents/trials.py plans the trials,
agents/report.py writes the summary). A sweep folder holds runs/, logs/ (each trial's train.py output),
configs/ (with a grid), sweep.json (the trials and how they ran) and, on Ray, tune/ (Tune's experiment
state, for --resume)."""

from __future__ import annotations

import ctypes
import json
import math
import os
import shutil
import signal
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from heliman_env.errors import OutputError
from heliman_env.io import atomic_file, resolve_output_folder, write_json

from .config import MAX_THREADS
from .report import write_summary
from .runs import SweepError, read_curve, read_json, read_run, read_timing
from .trials import option_value, plan_trials, strip_sweep_options

SWEEP_FILE = "sweep.json"
TUNE_DIR = "tune"  # Ray Tune's experiment state (for --resume on Ray)
LOGS_DIR = "logs"  # each trial's train.py output
POLL_S = 2.0  # how often a running trial's evaluations are read (progress for Tune)


def trial_done(out: Path, argv: Sequence[str]) -> bool:
    """A trial's run folder is finished: trained to its total (timing.json) and, unless --no-final-eval,
    evaluated (evaluation/summary.json)."""
    timing = out / "timing.json"
    if not timing.is_file():
        return False
    total = int(option_value(argv, "--total-timesteps") or 0)
    if read_timing(timing).get("total_timesteps", -1) < total:
        return False
    return "--no-final-eval" in argv or (out / "evaluation" / "summary.json").is_file()


def _has_checkpoint(out: Path) -> bool:
    return any((d / "manifest.json").is_file() for d in (out / "checkpoints").glob("step_*"))


def _die_with_parent() -> None:  # pragma: no cover - runs in the child between fork and exec
    """A trial's train.py ends when the process that started it dies (Linux: PR_SET_PDEATHSIG), so a killed
    sweep leaves no training writing into a run folder that a resumed sweep will continue."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)
    except OSError:
        pass


def run_trial(trial: dict[str, Any], trainer: Sequence[str], threads: int, cwd: str,
              report: Any = None) -> dict[str, Any]:
    """Run one trial's train.py in a child process (threads: its CPU share, for torch, OpenMP and numba),
    continuing its run folder from the newest checkpoint if one is there (--resume) and skipping it if it
    is finished. report(metrics) gets the newest evaluation while it runs. Returns the run's summary row."""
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
    from ray import tune  # in a Ray worker, which has Ray

    run_trial(config["trial"], config["trainer"], config["threads"], config["cwd"], report=tune.report)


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
    try:  # a loop of links, a name too long: one line
        out = resolve_output_folder(out)
    except OutputError as exc:
        raise SweepError(str(exc)) from None
    grid = grid or {}
    if isinstance(cpus_per_trial, bool) or not isinstance(cpus_per_trial, int) or not (
            1 <= cpus_per_trial <= MAX_THREADS):
        raise SweepError(f"--cpus-per-trial {cpus_per_trial!r}: must be an integer from 1 to {MAX_THREADS}")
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
        old = read_json(out / SWEEP_FILE)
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
    # Ray (an optional extra, seconds to import) and the bench's connection to it only with --ray
    from heliman_env.bench.distributed import EXTRA_HINT

    try:
        from ray import tune
    except ImportError:
        raise SweepError(f"--ray: Ray Tune is not installed; {EXTRA_HINT}") from None
    return tune


def _run_tune(trials: list[dict[str, Any]], trainer: list[str], threads: int, cwd: str, out: Path, address: str,
              ray_cpus: int | None, resume: bool) -> None:
    from heliman_env.bench.distributed import connect  # with --ray only, as in require_tune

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
