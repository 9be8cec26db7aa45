"""What each registered task version declares (its observation columns and its reward, cost and failure
terms), recorded in tests/golden/task_terms.json: a released version never changes them (a change is a new
version, which records its own entry with `python -m tests.golden.task_terms --update`)."""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict
from pathlib import Path

RECORD = Path(__file__).resolve().parent / "task_terms.json"


def declarations() -> dict[str, dict[str, object]]:
    """Per env id: observation columns (default aircraft), reward, cost and failure terms, budget, time."""
    from heliman_env.envs.registry import TASKS
    from heliman_env.envs.task import Task
    from heliman_env.model import load_aircraft

    tires = tuple(t.name for t in load_aircraft().tires)

    def one(task: Task) -> dict[str, object]:
        from heliman_env.envs.observation import ObservationSpec

        return {"observation": list(ObservationSpec(task.observation, tires).columns),
                "reward": [asdict(t) for t in task.reward], "costs": [asdict(c) for c in task.costs],
                "failures": [asdict(f) for f in task.failures], "cost_budget": task.cost_budget,
                "episode_time": task.episode_time, "hold_time": task.hold_time}

    return {env_id: one(task) for env_id, task in TASKS.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--update", action="store_true", help="record the registered versions not yet recorded")
    args = ap.parse_args(argv)
    recorded = json.loads(RECORD.read_text()) if RECORD.is_file() else {}
    now = json.loads(json.dumps(declarations()))
    if args.update:
        RECORD.write_text(json.dumps({**now, **recorded}, indent=1, sort_keys=True) + "\n")
        print(f"wrote {RECORD}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
