"""`heliman bench`: score a controller on a benchmark suite and write episodes.csv, summary.json,
summary.md and plots into the output folder (written as a whole; an existing folder needs --force)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..controllers import controller_names
from ..envs.registry import task_names
from ..io import RunFolder
from ..model.params.schema import tomllib
from .report import summary_markdown, write_outputs
from .runner import run_bench
from .suite import DEFAULT_VERSION


def parse_options(pairs: list[str] | None) -> dict[str, Any]:
    """`key=value` strings to keyword arguments; values are read as TOML (numbers, booleans, strings,
    arrays), falling back to the raw string."""
    out: dict[str, Any] = {}
    for item in pairs or []:
        if "=" not in item:
            raise ValueError(f"controller option {item!r}: expected key=value")
        key, raw = (s.strip() for s in item.split("=", 1))
        if not key.isidentifier():
            raise ValueError(f"controller option {item!r}: {key!r} is not a valid option name")
        try:
            value = tomllib.loads(f"v = {raw}")["v"]
        except tomllib.TOMLDecodeError:
            value = raw
        out[key] = value
    return out


def add_bench_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--task", required=True, choices=task_names(), help="task (registry name)")
    p.add_argument("--controller", default="pid",
                   help=f"controller: a registered name ({', '.join(controller_names())}); ppo:RUN for a trained "
                        "run folder (RUN a path or pretrained/NAME), sb3:ALGO:RUN for a run of any SB3 algorithm "
                        "(ppo, a2c, recurrent_ppo, sac, td3, tqc; a train.py or rl-zoo3 run folder); or "
                        "path/to/file.py:Class (default: %(default)s)")
    p.add_argument("--suite", default="calm", help="condition: calm, windy or sea_state (default: %(default)s)")
    p.add_argument("--suite-version", default=DEFAULT_VERSION,
                   help="suite version or suite .toml file (default: %(default)s)")
    p.add_argument("--episodes", type=int, default=100, help="scenarios 0..N-1 of the suite (default: %(default)s)")
    p.add_argument("--out", default=None, help="output folder (default: runs/bench/<controller>-<task>-<suite>)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output folder")
    p.add_argument("--config", default=None, help="controller config file (passed as the config= option)")
    p.add_argument("--option", "-o", action="append", default=[], metavar="KEY=VALUE",
                   help="controller option (repeatable; values parsed as TOML)")
    p.add_argument("--batch-size", type=int, default=100, help="envs per native vector env (default: %(default)s)")
    p.add_argument("--no-plot", action="store_true", help="skip the plots")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def run_bench_cli(args: argparse.Namespace) -> int:
    options = parse_options(args.option)
    if args.config is not None:
        if not Path(args.config).exists():
            raise FileNotFoundError(f"--config {args.config!r}: no such file")
        options["config"] = args.config
    if args.episodes < 1:
        raise ValueError(f"--episodes {args.episodes}: must be at least 1")
    safe = args.controller.replace(":", "_").replace("/", "_")
    out = Path(args.out or f"runs/bench/{safe}-{args.task}-{args.suite}")
    with RunFolder(out, force=args.force) as staging:
        result = run_bench(args.controller, args.task, args.suite, episodes=args.episodes,
                           version=args.suite_version, batch_size=args.batch_size, options=options,
                           record_traces=not args.no_plot, progress=not args.no_progress, allow_files=True)
        write_outputs(staging, result, plots=not args.no_plot)
    print(summary_markdown(result.summary))
    print(f"wrote {out}/episodes.csv, summary.json, summary.md" + ("" if args.no_plot else
          ", distributions.png, worst_episode.png"))
    return 0
