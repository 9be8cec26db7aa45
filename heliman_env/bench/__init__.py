"""Benchmark harness: versioned scenario suites, the controller interface, per-episode metrics and the
`heliman bench` command (see docs/benchmarks.md)."""

from .controller import CONTROLLERS, Controller, RandomController, ZeroController, make_controller
from .metrics import EPISODE_COLUMNS, EpisodeAccumulator, summarise, worst_episode
from .runner import BenchResult, run_bench
from .suite import Suite, load_suite

__all__ = [
    "CONTROLLERS",
    "EPISODE_COLUMNS",
    "BenchResult",
    "Controller",
    "EpisodeAccumulator",
    "RandomController",
    "Suite",
    "ZeroController",
    "load_suite",
    "make_controller",
    "run_bench",
    "summarise",
    "worst_episode",
]
