"""`heliman bench`: score a controller on a benchmark suite and write episodes.csv, summary.json,
summary.md and plots into the output folder (written as a whole; an existing folder needs --force).

A campaign (`--campaign FILE`, or comma-separated lists of controllers, tasks or suites) writes one such
folder per run into its campaign folder (heliman_env/bench/campaign.py); `--ray [ADDRESS]` runs the
batches as Ray tasks, on a local instance or a cluster (docs/distributed.md), with the same outputs."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..controllers import controller_names
from ..errors import NonFiniteError
from ..io import RunFolder, resolve_output_folder, write_json
from ..model.params import ParameterError, short_repr
from ..model.params.schema import parse_toml_value
from .distributed import LOCAL
from .report import summary_markdown, write_episodes_csv, write_outputs
from .runner import DEFAULT_BATCH, run_bench
from .suite import DEFAULT_VERSION, load_suite


def write_partial_outputs(folder: Path, exc: NonFiniteError, command_line: dict[str, Any]) -> None:
    """episodes.csv of the episodes finished before a run went non-finite, and summary.json saying why it
    stopped (no summary statistics: they would not be the suite's)."""
    episodes = getattr(exc, "episodes", [])
    write_episodes_csv(folder / "episodes.csv", episodes)
    write_json(folder / "summary.json", {"complete": False, "stopped": {"reason": "non-finite", "message": str(exc),
                                                                        **getattr(exc, "where", {})},
                                         "episodes_finished": len(episodes), "command_line": command_line})


def parse_options(pairs: list[str] | None) -> dict[str, Any]:
    """`key=value` strings to keyword arguments; values are read as TOML (numbers, booleans, strings,
    arrays), falling back to the raw string."""
    out: dict[str, Any] = {}
    for item in pairs or []:
        if "=" not in item:
            raise ParameterError(f"--option {short_repr(item)}: expected key=value")
        key, raw = (s.strip() for s in item.split("=", 1))
        if not key.isidentifier():
            raise ParameterError(f"--option {short_repr(item)}: {short_repr(key)} is not a valid option name")
        if key in out:
            raise ParameterError(f"--option {key}: given twice")
        out[key] = parse_toml_value(raw, f"--option {key}")
    return out


def add_bench_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--task", default=None,
                   help="task (registry name; comma-separated for a campaign); required unless --campaign")
    p.add_argument("--controller", default=None,
                   help=f"controller: a registered name ({', '.join(controller_names())}); ppo:RUN for a trained "
                        "run folder (RUN a path or pretrained/NAME), sb3:ALGO:RUN for a run of any SB3 algorithm "
                        "(ppo, a2c, recurrent_ppo, sac, td3, tqc; a train.py or rl-zoo3 run folder); or "
                        "path/to/file.py:Class; comma-separated for a campaign (default: pid)")
    p.add_argument("--suite", default=None,
                   help="condition: calm, windy or sea_state; comma-separated for a campaign (default: calm)")
    p.add_argument("--suite-version", default=DEFAULT_VERSION,
                   help="suite version or suite .toml file (default: %(default)s)")
    p.add_argument("--episodes", type=int, default=None, help="scenarios 0..N-1 of the suite (default: all, 100)")
    p.add_argument("--campaign", default=None, metavar="FILE",
                   help="campaign file (TOML: controllers x tasks x suites, [[run]] tables): one run folder each "
                        "in --out")
    p.add_argument("--out", default=None, help="output folder (default: runs/bench/<controller>-<task>-<suite>; "
                                               "a campaign: runs/campaign/<file name> or runs/campaign)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output folder")
    p.add_argument("--resume", action="store_true", help="campaign: finish the campaign in --out (skips runs done)")
    p.add_argument("--config", default=None, help="controller config file (passed as the config= option)")
    p.add_argument("--option", "-o", action="append", default=[], metavar="KEY=VALUE",
                   help="controller option (repeatable; values parsed as TOML; with a list of controllers, given "
                        "to each)")
    p.add_argument("--batch-size", type=int, default=None,
                   help=f"envs per native vector env, the unit of work on Ray (default: {DEFAULT_BATCH})")
    p.add_argument("--ray", nargs="?", const=LOCAL, default=None, metavar="ADDRESS",
                   help="run the batches as Ray tasks: alone, on a new local Ray instance; with an ADDRESS (auto, "
                        "HOST:6379, ray://HOST:10001), on that cluster (needs the extra [ray])")
    p.add_argument("--ray-cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all)")
    p.add_argument("--no-plot", action="store_true", help="skip the plots")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _names(text: str | None, default: str | None) -> list[str] | None:
    if text is None:
        return None if default is None else [default]
    names = [v.strip() for v in text.split(",") if v.strip()]
    if not names:
        raise ParameterError(f"{text!r}: no names given")
    return names


def _out(given: str | None, default: Path) -> Path:
    """--out as given (checked like every output folder: '' is refused, not taken for the default), else the
    default folder; checked now, before any work."""
    out = default if given is None else Path(given)
    resolve_output_folder(given if given is not None else default)
    return out


def run_bench_cli(args: argparse.Namespace) -> int:
    options = parse_options(args.option)
    if args.config is not None:
        if not Path(args.config).exists():
            raise ParameterError(f"--config {args.config!r}: no such file")
        options["config"] = args.config
    if args.episodes is not None and args.episodes < 1:
        raise ParameterError(f"--episodes {args.episodes}: must be at least 1")
    if args.batch_size is not None and args.batch_size < 1:
        raise ParameterError(f"--batch-size {args.batch_size}: must be at least 1")
    if args.ray_cpus is not None and args.ray is None:
        raise ParameterError("--ray-cpus: only with --ray")
    if args.campaign is not None:
        given = [f"--{k.replace('_', '-')}" for k in ("task", "controller", "suite", "episodes", "config", "batch_size")
                 if getattr(args, k) is not None] + (["--option"] if args.option else [])
        if given:
            raise ParameterError(f"--campaign: {given[0]} is set in the campaign file, not on the command line")
        from .campaign import load_campaign

        jobs, settings = load_campaign(args.campaign)
        out = _out(args.out, Path("runs") / "campaign" / Path(args.campaign).stem)
        return _campaign(args, jobs, out, settings["source"], settings["plots"] and not args.no_plot)
    if args.task is None:
        raise ParameterError("--task: required (or give --campaign FILE)")
    controllers = _names(args.controller, "pid")
    task_names = _names(args.task, None)
    suites = _names(args.suite, "calm")
    batch_size = args.batch_size or DEFAULT_BATCH
    if len(controllers) * len(task_names) * len(suites) > 1:
        from .campaign import jobs_from_product

        jobs = jobs_from_product(controllers, task_names, suites, episodes=args.episodes,
                                 version=args.suite_version, batch_size=batch_size,
                                 options={c: options for c in controllers}, allow_files=True)
        out = _out(args.out, Path("runs") / "campaign")
        return _campaign(args, jobs, out, "command line", not args.no_plot)
    if args.resume:
        raise ParameterError("--resume: finishes a campaign (--campaign FILE or lists of controllers, tasks or suites)")
    controller, task, suite = controllers[0], task_names[0], suites[0]
    out = _out(args.out, Path("runs") / "bench" / f"{controller.replace(':', '_').replace('/', '_')}-{task}-{suite}")
    command_line = {k: v for k, v in sorted(vars(args).items()) if k != "func"}
    if args.ray is not None:
        from .campaign import BenchJob, check_jobs, run_jobs

        job = BenchJob(controller, task, suite, args.episodes, args.suite_version, batch_size, options,
                       allow_files=True)
        check_jobs([job])
        folder = RunFolder(out, force=args.force)
        try:
            (summary,) = run_jobs([job], [out], plots=not args.no_plot, force=args.force, ray_address=args.ray,
                                  ray_cpus=args.ray_cpus, folders=[folder])
        except NonFiniteError as exc:  # as a local run: the episodes before it and why it stopped
            with folder as staging:
                write_partial_outputs(staging, exc, command_line)
            raise
    else:
        load_suite(task, suite, args.suite_version).seeds(args.episodes)  # a bad suite fails before the claim
        with RunFolder(out, force=args.force) as staging:
            try:
                result = run_bench(controller, task, suite, episodes=args.episodes, version=args.suite_version,
                                   batch_size=batch_size, options=options, record_traces=not args.no_plot,
                                   progress=not args.no_progress, allow_files=True)
            except NonFiniteError as exc:
                # Keep what was scored up to the non-finite step, and say why the run stopped.
                stopped = exc
                write_partial_outputs(staging, exc, command_line)
            else:
                stopped = None
                result.summary["command_line"] = command_line
                write_outputs(staging, result, plots=not args.no_plot)
        if stopped is not None:
            raise stopped
        summary = result.summary
    print(summary_markdown(summary))
    print(f"wrote {out}/episodes.csv, costs.csv, summary.json, summary.md" + ("" if args.no_plot else
          ", distributions.png, worst_episode.png"))
    return 0


def _campaign(args: argparse.Namespace, jobs: list[Any], out: Path, source: str, plots: bool) -> int:
    import time

    from .campaign import run_campaign

    t0 = time.perf_counter()
    summaries = run_campaign(jobs, out, source=source, plots=plots, force=args.force, resume=args.resume,
                             ray_address=args.ray, ray_cpus=args.ray_cpus)
    print(f"wrote {out}: {len(summaries)} runs (campaign.json, summary.md, one folder per run) in "
          f"{time.perf_counter() - t0:.0f} s")
    return 0
