"""The v2 reward counts what the benchmark counts: on 20 validation scenarios per task (7 calm, 7 windy, 6
sea_state of agents/suites/validation_v2.toml, never a benchmark suite) the mean return orders PID, MPC, the
zero controller and the shipped learned agents of the task as the primary score, safe success, does: of two
controllers whose safe-success counts differ, the one with more safe successes has the larger mean return."""

from __future__ import annotations

import json
import math
from itertools import combinations

import pytest

from agents.policy import PRETRAINED
from heliman_env.bench import run_bench
from heliman_env.bench.suite import load_suite
from tests import ROOT

VALIDATION = ROOT / "agents" / "suites" / "validation_v2.toml"
SCENARIOS = {"calm": 7, "windy": 7, "sea_state": 6}


def shipped_agents(task: str) -> list[str]:
    """The shipped policies trained on the task's version-2 env."""
    env_id = load_suite(task, "calm", str(VALIDATION)).env_id
    return [f"ppo:pretrained/{p.name}" for p in sorted(PRETRAINED.iterdir())
            if (p / "manifest.json").is_file() and json.loads((p / "manifest.json").read_text())["env_id"] == env_id]


def scores(controller: str, task: str) -> tuple[int, float]:
    """(safe successes, mean return) over the task's 20 scenarios."""
    episodes = []
    for condition, n in SCENARIOS.items():
        episodes += run_bench(controller, task, condition, episodes=n, version=str(VALIDATION),
                              record_traces=False).episodes
    assert len(episodes) == 20
    return sum(bool(e["safe_success"]) for e in episodes), sum(e["return"] for e in episodes) / len(episodes)


@pytest.mark.slow
@pytest.mark.parametrize("task", ["straighten", "traverse", "stow"])
def test_mean_return_orders_the_controllers_as_safe_success_does(task: str) -> None:
    controllers = ["pid", "mpc", "zero", *shipped_agents(task)]
    table = {c: scores(c, task) for c in controllers}
    assert all(math.isfinite(r) for _, r in table.values())
    assert table["zero"][0] == 0 and table["pid"][0] > 0  # the order has two ends
    wrong = [f"{a} ({sa} safe, return {ra:.2f}) against {b} ({sb} safe, return {rb:.2f})"
             for (a, (sa, ra)), (b, (sb, rb)) in combinations(table.items(), 2)
             if sa != sb and (sa > sb) != (ra > rb)]
    assert not wrong, wrong
