"""Training callbacks of train.py for every algorithm: the task's own scalars for TensorBoard and the wall
budget.

`TaskScalars` logs, per finished training episode and averaged by SB3's logger until each dump (every
PPO rollout; every `log_interval` episodes for the off-policy algorithms):

- `heliman/success_rate` and `heliman/success_rate/CONDITION` (the episode's condition, a mixture's
  component: info["condition"]),
- `heliman/peak_probe_force_kN`: the largest probe force magnitude of the episode's physics steps, kN,
- `heliman/cost/TERM`: the episode's count of steps over each safety threshold (info["cost_TERM"], the
  task's declared cost terms) and `heliman/cost/total`, their sum,
- `heliman/episode_cost`: info["episode_cost"] at the episode's end, where the env reports it,
- `heliman/failure/REASON`: the fraction of episodes ending in each of the task's failures (numerical and
  its declared ones),
- `heliman/reward/TERM`: the episode's sum of each of the task's reward terms (info["reward_TERM"], the
  penalties negative), the env's reward before any normalisation; their total is SB3's
  `rollout/ep_rew_mean` of the same episodes.

The term names are the task's own (its declarations, envs/terms.py), read from the training env.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from heliman_env.envs import Task


def task_info_keys(task: Task) -> tuple[str, ...]:
    """The info entries TaskScalars reads at every step (added to the SB3 adapter's per-step info)."""
    return ("peak_probe_force", "condition", *(f"cost_{c.name}" for c in task.costs),
            *(f"reward_{t.name}" for t in task.reward))


class TensorBoardError(ValueError):
    """--tensorboard cannot work: the package is missing or the folder cannot be written."""


def check_tensorboard(folder: str | Path) -> Path:
    """The TensorBoard log folder, checked before a run writes anything: the tensorboard package importable
    (SB3 writes through torch.utils.tensorboard) and the folder creatable and writable."""
    try:
        import tensorboard  # noqa: F401
        from torch.utils.tensorboard import SummaryWriter  # noqa: F401
    except ImportError:
        raise TensorBoardError("--tensorboard: the tensorboard package is not installed: "
                               "pip install 'heliman-gym[tensorboard]'") from None
    path = Path(folder)
    if path.exists() and not path.is_dir():
        raise TensorBoardError(f"--tensorboard {str(path)!r}: exists and is not a folder")
    existing = path.absolute()
    while not existing.exists():
        existing = existing.parent
    try:  # a probe folder made and removed where the log folder would be made (permissions alone can lie)
        if not existing.is_dir():
            raise OSError(f"{existing} is not a folder")
        os.rmdir(tempfile.mkdtemp(prefix=".tensorboard-check-", dir=existing))
    except OSError as exc:
        raise TensorBoardError(f"--tensorboard {str(path)!r}: cannot create it in {str(existing)!r} ({exc})") from None
    return path


class TaskScalars(BaseCallback):
    """The task's scalars per training episode (see the module docstring)."""

    def _on_training_start(self) -> None:
        n = self.training_env.num_envs
        self.cost_names = tuple(self.training_env.get_attr("cost_names", [0])[0])
        self.reward_names = tuple(self.training_env.get_attr("reward_names", [0])[0])
        self.failure_names = tuple(self.training_env.get_attr("task", [0])[0].failure_names[1:])
        self.cost_keys = tuple(f"cost_{n}" for n in self.cost_names)
        self.reward_keys = tuple(f"reward_{n}" for n in self.reward_names)
        self.peak = np.zeros(n)
        self.costs = np.zeros((n, len(self.cost_keys)))
        self.rewards = np.zeros((n, len(self.reward_keys)))

    def _on_step(self) -> bool:
        infos, dones = self.locals["infos"], self.locals["dones"]
        for i, info in enumerate(infos):
            self.peak[i] = max(self.peak[i], float(info.get("peak_probe_force", 0.0)))
            for k, key in enumerate(self.cost_keys):
                self.costs[i, k] += float(info.get(key, 0.0))
            for k, key in enumerate(self.reward_keys):
                self.rewards[i, k] += float(info.get(key, 0.0))
            if dones[i]:
                self._episode(i, info)
        return True

    def _episode(self, i: int, info: dict[str, Any]) -> None:
        record = self.logger.record_mean
        success = float(bool(info.get("is_success", False)))
        record("heliman/success_rate", success)
        if info.get("condition"):
            record(f"heliman/success_rate/{info['condition']}", success)
        record("heliman/peak_probe_force_kN", self.peak[i] / 1e3)
        for k, name in enumerate(self.cost_names):
            record(f"heliman/cost/{name}", self.costs[i, k])
        record("heliman/cost/total", float(self.costs[i].sum()))
        if "episode_cost" in info:
            record("heliman/episode_cost", float(info["episode_cost"]))
        failure = str(info.get("failure", "") or "")
        for reason in self.failure_names:
            record(f"heliman/failure/{reason}", float(failure == reason))
        for k, name in enumerate(self.reward_names):
            record(f"heliman/reward/{name}", self.rewards[i, k])
        self.peak[i] = 0.0
        self.costs[i] = 0.0
        self.rewards[i] = 0.0


class WallBudget(BaseCallback):
    """Stops training once `seconds` of wall time have passed since it started, less the time
    `excluded()` reports (the evaluations), so that algorithms compared at one budget get the same time to
    collect and learn."""

    def __init__(self, seconds: float, excluded: Callable[[], float] = lambda: 0.0) -> None:
        super().__init__()
        self.seconds = float(seconds)
        self.excluded = excluded
        self.stopped_at: int | None = None

    def _on_training_start(self) -> None:
        self.t0 = time.perf_counter()

    def _on_step(self) -> bool:
        if time.perf_counter() - self.t0 - self.excluded() >= self.seconds:
            self.stopped_at = int(self.num_timesteps)
            return False
        return True
