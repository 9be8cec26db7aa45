"""Training callbacks of train.py for every algorithm: the task's own scalars for TensorBoard and the wall
budget; and those of a run's own (agents/training.py): the critic warm-up of a residual policy, the start
curriculum, the evaluation on fixed scenarios and the checkpoints written as data.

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

import csv
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

from heliman_env.envs import Task
from heliman_env.io import write_csv

from .runs import EVAL_CLOCK, read_curriculum, read_evaluations, read_numbers_csv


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


class SaveModel(Protocol):
    """How a callback saves the run's model: into `folder`, with the optimizer's state or without."""

    def __call__(self, folder: Path, with_optimizer: bool) -> None: ...


class CriticWarmup(BaseCallback):
    """Holds the actor (policy layers, action head, log std) fixed for the first `steps` env steps while the
    value function learns: a residual policy starts as its base controller, and policy gradients from an
    untrained critic would only push it away from it."""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = steps

    def _actor_parameters(self) -> list[Any]:
        pol = self.model.policy
        return [*pol.mlp_extractor.policy_net.parameters(), *pol.action_net.parameters(), pol.log_std]

    def _on_rollout_end(self) -> None:
        frozen = self.model.num_timesteps < self.steps
        for param in self._actor_parameters():
            param.requires_grad_(not frozen)

    def _on_step(self) -> bool:
        return True


def schedule_factor(timesteps: int, start: int, end: int, initial: float) -> float:
    """The reward schedule's factor at `timesteps`: `initial` until `start`, rising linearly to 1 at `end`."""
    if timesteps <= start:
        return float(initial)
    if timesteps >= end:
        return 1.0
    return float(initial) + (1.0 - float(initial)) * (timesteps - start) / (end - start)


class RewardSchedule(BaseCallback):
    """A training-side reward schedule ([reward_schedule] of the config): the weights of the named reward
    terms scaled by schedule_factor (from `initial` at `start` env steps to 1 at `end`) in the training envs,
    set before every rollout; from `end` on the training reward is the task's (with the config's
    [env] reward_weights). The evaluations and benchmarks always use the task's reward. The factor follows
    the run's env steps, so a resumed run continues it."""

    def __init__(self, weights: dict[str, float], *, start: int, end: int, initial: float) -> None:
        super().__init__()
        self.weights = dict(weights)  # the scheduled terms' final weights
        self.start, self.end, self.initial = int(start), int(end), float(initial)
        self.factor: float | None = None

    def _apply(self) -> None:
        factor = schedule_factor(self.model.num_timesteps, self.start, self.end, self.initial)
        if factor != self.factor:
            self.training_env.env_method("set_reward_weights", {k: factor * w for k, w in self.weights.items()})
            self.factor = factor
            self.logger.record("train/reward_schedule", factor)

    def _on_training_start(self) -> None:
        self._apply()

    def _on_rollout_start(self) -> None:
        self._apply()

    def _on_step(self) -> bool:
        return True


class Curriculum(BaseCallback):
    """The training-side start curriculum ([curriculum] of the config): the training envs' start ranges
    shrunk to `start_scale` of their width about their middles, widened by `step` whenever the success rate
    of the last `window` training episodes reaches `success_rate`, up to the task's own distribution. The
    scale and the rate are logged to `log` (the run's curriculum.csv; a resumed run continues from the last
    scale). Evaluation and benchmark episodes always start from the task's full distribution."""

    def __init__(self, log: Path, *, start_scale: float, step: float, window: int, success_rate: float) -> None:
        super().__init__()
        self.log = log
        self.start_scale = float(start_scale)
        self.scale_step = float(step)
        self.window = int(window)
        self.success_rate = success_rate

    def _on_training_start(self) -> None:
        self.scale = self.start_scale
        if self.log.is_file():
            rows = read_curriculum(self.log)
            if rows:
                self.scale = rows[-1][1]
        self.outcomes: list[bool] = []
        self._apply()

    def _apply(self) -> None:
        self.training_env.env_method("set_start_scale", self.scale)
        new = not self.log.is_file()
        with self.log.open("a", newline="") as fh:
            w = csv.writer(fh)
            if new:
                w.writerow(["timesteps", "start_scale", "train_success_rate"])
            rate = sum(self.outcomes) / len(self.outcomes) if self.outcomes else float("nan")
            w.writerow([self.num_timesteps, self.scale, rate])

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"]):
            if done:
                self.outcomes.append(bool(info.get("is_success", False)))
        window = self.window
        if self.scale < 1.0 and len(self.outcomes) >= window:
            if sum(self.outcomes[-window:]) / window >= self.success_rate:
                self.scale = min(1.0, self.scale + self.scale_step)
                self._apply()
                self.outcomes = []
        return True


class FixedSuiteEval(EvalCallback):
    """EvalCallback that replays the same evaluation scenarios each time (`eval_env` seeded with `eval_seed`
    before each), counts its wall time apart (its env steps and policy calls are neither training env time
    nor learner time) and keeps the policy best on them in FOLDER/best/ as data (`save`). `folder` is the
    run's eval/ folder (also SB3's log_path: evaluations.npz), where clock.csv records the wall clock at
    each evaluation; the other keyword arguments are EvalCallback's."""

    def __init__(self, eval_env: Any, *, folder: Path, save: SaveModel, eval_seed: int, **kwargs: Any) -> None:
        super().__init__(eval_env, log_path=str(folder), **kwargs)
        self.folder = folder
        self.save_model = save
        self.eval_seed = eval_seed
        self.seconds = 0.0
        self.saved_best = -float("inf")

    def keep_evaluations(self, done_steps: int) -> None:
        """A resumed run keeps the earlier segments' evaluations up to `done_steps` (EvalCallback rewrites
        evaluations.npz from its own lists)."""
        previous = self.folder / "evaluations.npz"
        if not previous.is_file():
            return
        old = read_evaluations(previous)  # checked: numbers of matching shapes, no pickles
        keep = old["timesteps"] <= done_steps
        self.evaluations_timesteps = [int(t) for t in old["timesteps"][keep]]
        self.evaluations_results = [list(r) for r in old["results"][keep]]
        self.evaluations_length = [list(r) for r in old["ep_lengths"][keep]]
        if "successes" in old and old["successes"].size:
            self.evaluations_successes = [list(r) for r in old["successes"][keep]]

    def _on_training_start(self) -> None:
        super()._on_training_start()
        self.segment_start = time.perf_counter()
        # (env steps, wall s, eval s so far), counted over the run's segments: a resumed run keeps the
        # rows up to the checkpoint it resumed from (the steps after it are trained again) and goes on
        # from the wall and evaluation time of the last of them
        self.clock: list[tuple[float, ...]] = []
        self.clock_offset = (0.0, 0.0)
        if (self.folder / "clock.csv").is_file():
            rows = read_numbers_csv(self.folder / "clock.csv", EVAL_CLOCK)
            self.clock = [r for r in rows if r[0] <= self.num_timesteps]
            if self.clock:
                self.clock_offset = (self.clock[-1][1], self.clock[-1][2])

    def _on_step(self) -> bool:
        if not (self.eval_freq > 0 and self.n_calls % self.eval_freq == 0):
            return super()._on_step()
        self.eval_env.seed(self.eval_seed)
        t = time.perf_counter()
        try:
            go_on = super()._on_step()
            if self.best_mean_reward > self.saved_best:
                self.saved_best = self.best_mean_reward
                self.save_model(self.folder / "best", with_optimizer=False)
            return go_on
        finally:
            self.seconds += time.perf_counter() - t
            # wall clock at each evaluation, for the time to a success rate (docs/training.md)
            wall, evals = self.clock_offset
            self.clock.append((int(self.num_timesteps), wall + time.perf_counter() - self.segment_start,
                               evals + self.seconds))
            write_csv(self.folder / "clock.csv", ["timesteps", "wall_s", "eval_s"], self.clock)


class SafeCheckpoint(BaseCallback):
    """Every `freq` calls: the model, its optimizer and normalization as data in FOLDER/step_N/ (`folder`: the
    run's checkpoints/), staged and renamed into place, each file read back and hashed (`save`:
    agents/checkpoint.save_model)."""

    def __init__(self, freq: int, folder: Path, save: SaveModel) -> None:
        super().__init__()
        self.freq = freq
        self.folder = folder
        self.save_model = save

    def _on_step(self) -> bool:
        if self.n_calls % self.freq == 0:
            final = self.folder / f"step_{self.num_timesteps:012d}"
            staging = self.folder / f".{final.name}.partial"
            shutil.rmtree(staging, ignore_errors=True)
            self.save_model(staging, with_optimizer=True)
            shutil.rmtree(final, ignore_errors=True)
            os.replace(staging, final)
        return True
