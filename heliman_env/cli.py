"""`heliman` command line: argument parsing only; each subcommand's work lives in its module."""

from __future__ import annotations

import argparse
import os
import sys
from importlib import metadata

from .errors import HeliManInputError

COMMAND_GROUP = "heliman.commands"
"""Entry points of this group add sub-commands (an object with `name`, `help`, `add_arguments(parser)` and
`run(args) -> int`): `heliman train` comes from agents/ this way, so that heliman_env imports no agent."""


def _simulate(args: argparse.Namespace) -> int:
    from .sim.simulate import run_simulate_cli

    return run_simulate_cli(args)


def _play(args: argparse.Namespace) -> int:
    from .sim.play import run_play_cli

    return run_play_cli(args)


def _speed(args: argparse.Namespace) -> int:
    from .speed import run_speed_cli

    return run_speed_cli(args)


def _bench(args: argparse.Namespace) -> int:
    from .bench.cli import run_bench_cli

    return run_bench_cli(args)


def _validate(args: argparse.Namespace) -> int:
    from .sim.validation import run_validate_cli

    return run_validate_cli(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="heliman", description="HeliMan shipboard helicopter handling simulator")
    sub = parser.add_subparsers(dest="command", required=True)

    sim = sub.add_parser("simulate", help="run a scenario and write its time history and plots")
    sim.add_argument("scenario", nargs="?", default="default",
                     help="scenario TOML file or packaged scenario name (default: %(default)s)")
    sim.add_argument("--out", default="runs/simulate", help="output folder (default: %(default)s)")
    sim.add_argument("--force", action="store_true", help="overwrite an existing output folder")
    src = sim.add_mutually_exclusive_group()
    src.add_argument("--controls", default=None, help="control table CSV (overrides the scenario's control)")
    src.add_argument("--controller", default=None,
                     help="drive with a controller: a registered name (pid, lqr, operator, zero, random, ppo:RUN, "
                          "sb3:ALGO:RUN) "
                          "or path/to/file.py:Class")
    sim.add_argument("--plot", action="store_true", default=True, help="write history.png (default)")
    sim.add_argument("--no-plot", action="store_true", help="skip the plots")
    sim.add_argument("--video", action="store_true", help="also write an animation of the top-down view")
    sim.add_argument("--video-format", choices=("gif", "mp4"), default="gif",
                     help="animation.gif (default) or animation.mp4 (H.264, imageio's ffmpeg writer)")
    sim.add_argument("--duration", type=float, default=None, help="override the scenario duration, s")
    sim.set_defaults(func=_simulate)

    play = sub.add_parser("play", help="fly the RSD interactively (gamepad or keyboard) and record the inputs")
    play.add_argument("scenario", nargs="?", default="default", help="scenario TOML file or packaged name")
    play.add_argument("--out", default="runs/play", help="output folder (default: %(default)s)")
    play.add_argument("--force", action="store_true", help="overwrite an existing output folder")
    play.add_argument("--duration", type=float, default=None, help="override the scenario duration, s")
    play.add_argument("--speed", type=float, default=1.0, help="simulated seconds per wall second (default 1)")
    play.add_argument("--headless", action="store_true", help="SDL dummy driver, no pacing (tests, CI)")
    play.set_defaults(func=_play)

    speed = sub.add_parser("speed", help="benchmark the plant (and envs) on this machine")
    from .speed import add_speed_arguments

    add_speed_arguments(speed)
    speed.set_defaults(func=_speed)

    from .bench.cli import add_bench_arguments

    bench = sub.add_parser("bench", help="score a controller on a benchmark scenario suite")
    add_bench_arguments(bench)
    bench.set_defaults(func=_bench)

    val = sub.add_parser("validate", help="run the paper's six validation cases and the verification table")
    val.add_argument("--out", default="runs/validate", help="output folder (default: %(default)s)")
    val.add_argument("--short", action="store_true",
                     help="run each case for 10 %% of its duration (CI smoke run): no checks, no docs")
    val.add_argument("--force", action="store_true", help="overwrite an existing output folder")
    val.add_argument("--docs", default=None,
                     help="also write validation.md and img/validation/*.png into this folder (e.g. docs in a "
                          "source checkout; needs its docs/templates/validation); default: write only --out")
    val.set_defaults(func=_validate)
    _add_plugin_commands(sub)
    return parser


TRACEBACK_VARIABLE = "HELIMAN_TRACEBACK"
"""Set to 1 to get the traceback of an input error too (debugging)."""


def _unavailable(message: str) -> object:
    def fail(_args: argparse.Namespace) -> int:
        raise HeliManInputError(message)

    return fail


def _add_plugin_commands(sub: argparse._SubParsersAction) -> None:
    """The sub-commands of the installed distributions' COMMAND_GROUP entry points."""
    for entry in sorted(metadata.entry_points(group=COMMAND_GROUP), key=lambda e: e.name):
        if entry.name in sub.choices:
            continue
        try:
            command = entry.load()
        except ImportError as exc:  # its extra is not installed: say so when it is called
            p = sub.add_parser(entry.name, help=f"(not available: {exc})")
            p.set_defaults(func=_unavailable(f"heliman {entry.name} cannot be loaded ({exc}): install the "
                                             "project's [rl] extra"))
            continue
        p = sub.add_parser(entry.name, help=command.help, description=command.help)
        command.add_arguments(p)
        p.set_defaults(func=command.run)


def main(argv: list[str] | None = None) -> int:
    """Run one subcommand. The project's input errors (HeliManInputError: a bad file, option, value or output
    folder, a run gone non-finite) are one line on stderr and exit status 2; anything else is a bug and keeps
    its traceback. Ctrl-C is exit status 130."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except HeliManInputError as exc:
        if os.environ.get(TRACEBACK_VARIABLE, "") not in ("", "0"):
            raise
        message = " ".join(str(exc).split()) or type(exc).__name__
        print(f"heliman {args.command}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"heliman {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
