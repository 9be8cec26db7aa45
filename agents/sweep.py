"""Training sweeps and their summaries (docs/distributed.md, docs/training.md): the command lines.

A sweep is several train.py runs that differ in the seed and, optionally, in config values (a grid); each
run is a normal train.py run folder, made by a train.py child process of its own (agents/launch.py
`run_trial`), one after the other or as Ray Tune trials (`run_sweep`, reached through `train.py --seeds ...
[--grid ...] [--ray [ADDRESS]]`: train.py hands such a command line to `train_main` here; agents/trials.py
plans the trials). `summarize` reads finished (or partly finished) run folders as data (agents/runs.py;
JSON, CSV and npz files; nothing is unpickled or imported) and writes into a summary folder
(agents/report.py):

- summary.json: per run (task, seed, group, final evaluation and last fixed-suite evaluation) and, per
  group of runs, per task and for the final success rate also across tasks: the mean, the interquartile
  mean (IQM) and its 95 % stratified bootstrap interval over the seeds (agents/stats.py), and the learning
  curves (mean and 95 % bootstrap interval of the mean across seeds at each evaluation step);
- summary.md: the same as tables;
- learning_curves.png: the evaluation success rate and return against env steps, one band per group.

```
python -m agents.sweep summarize RUN_DIR [RUN_DIR ...] --out SUMMARY_DIR [--group-by KEY,...] [--force]
python -m agents.sweep summarize SWEEP_DIR          # a train.py --seeds sweep: its runs/, written in place
```

Runs are grouped by the values of config keys (`--group-by ppo.learning_rate,source`: dotted keys of the
run's config.json; default: one group), and within a group stratified by task. Only the final success rate
is pooled across tasks (a rate means the same on every task; returns and forces have task-specific scales).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .launch import run_sweep
from .report import summary_markdown, write_summary
from .runs import RUNS_DIR, SweepError, expand_runs
from .trials import parse_grid, parse_seeds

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
