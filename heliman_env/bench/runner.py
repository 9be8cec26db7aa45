"""Run a controller on a benchmark suite with the native vector env.

The suite's scenarios are run in batches of up to `batch_size` envs of one native vector env (all 100
at once by default). Each env plays exactly one episode: when it ends (same-step autoreset), its final
info is scored, the controller's `reset(mask)` is called for it, and whatever it does afterwards is
ignored. Padded envs of a short last batch are ignored from the start.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

import gymnasium as gym
import numpy as np

from .._version import __version__
from ..controllers import controller_name, make_controller
from ..envs.wrappers import JoystickVectorActions
from .metrics import TRACE_FIELDS, EpisodeAccumulator, summarise, worst_episode
from .suite import DEFAULT_VERSION, Suite, load_suite

DEFAULT_BATCH = 100


@dataclass
class BenchResult:
    """Episodes, summary and (optionally) the per-step traces of a bench run."""

    suite: Suite
    controller: str
    episodes: list[dict[str, Any]]
    summary: dict[str, Any]
    traces: dict[int, dict[str, np.ndarray]] = field(default_factory=dict)  # episode index -> fields
    deck: Any = None
    aircraft: Any = None

    def worst(self) -> dict[str, Any] | None:
        return worst_episode(self.episodes)


def _merge_final_info(info: dict[str, Any], done: np.ndarray) -> dict[str, Any]:
    """The info of every env after the step: for envs that ended, their final info (the vector env has
    already reset them, and `info` holds their new episode's first state)."""
    if not done.any() or "final_info" not in info:
        return info
    final = info["final_info"]
    merged = {}
    for k, v in info.items():
        if k.startswith("_") or k in ("final_info", "final_obs"):
            continue
        if k in final:
            fv = final[k]
            mask = done.reshape(-1, *([1] * (np.ndim(v) - 1)))
            merged[k] = np.where(mask, fv, v)
        else:
            merged[k] = v
    return merged


def run_bench(controller: Any, task: str, suite: str = "calm", *, episodes: int | None = None,
              version: str = DEFAULT_VERSION, batch_size: int = DEFAULT_BATCH, options: dict | None = None,
              record_traces: bool = True, progress: bool = False, env_kwargs: dict | None = None,
              seed_offset: int = 0, allow_files: bool = False) -> BenchResult:
    """Score a controller (registered name, class or instance; with allow_files, the command line's
    path/to/file.py:Class) on the suite `task`/`suite`.

    Returns a BenchResult with one dict per episode (metrics.EPISODE_COLUMNS) and the summary.
    `seed_offset` shifts the suite's base seed: scenarios outside the benchmark, for tuning (recorded in
    the summary; benchmark numbers use 0)."""
    spec = load_suite(task, suite, version)
    if seed_offset:
        spec = replace(spec, base_seed=spec.base_seed + int(seed_offset))
    seeds = spec.seeds(episodes)
    n_total = len(seeds)
    if not isinstance(batch_size, int) or batch_size < 1:
        raise ValueError(f"batch_size={batch_size!r}: must be a positive integer")
    ctrl = make_controller(controller, options, allow_files=allow_files)
    name = controller_name(ctrl, controller)
    kw = spec.env_kwargs()
    kw["actions"] = getattr(ctrl, "actions", "full")
    kw.update(getattr(ctrl, "env_settings", None) or {})  # a trained policy's control period, action set, ...
    kw.update(env_kwargs or {})
    n_envs = min(batch_size, n_total)
    env = gym.make_vec(spec.env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **kw)
    if getattr(ctrl, "action_mode", "velocity") == "joystick":
        env = JoystickVectorActions(env)
    core = env.unwrapped.core
    force_max = float(core.deck.rsd_max_force)
    t0 = time.perf_counter()
    if hasattr(ctrl, "setup"):
        ctrl.setup(env)
    all_episodes: list[dict[str, Any]] = []
    traces: dict[int, dict[str, np.ndarray]] = {}
    bar = None
    if progress:
        from tqdm import tqdm

        n_batches = -(-n_total // n_envs)
        bar = tqdm(total=n_batches * core.max_episode_steps, unit="step", desc=f"{name} {spec.name}",
                   leave=False)
        done_count = 0
    try:
        for first in range(0, n_total, n_envs):
            batch_seeds = seeds[first : first + n_envs]
            real = len(batch_seeds)
            pad = [seeds[-1] + 1 + k for k in range(n_envs - real)]
            obs, info = env.reset(seed=batch_seeds + pad)
            if hasattr(ctrl, "reset"):
                ctrl.reset(np.ones(n_envs, dtype=bool))
            acc = EpisodeAccumulator(n_envs, core.control_period, force_max, record_traces, core.max_episode_steps)
            acc.start(info)
            live = np.zeros(n_envs, dtype=bool)
            live[:real] = True
            acc.finished[real:] = True
            plant = core.plant
            steps = 0
            while live.any():
                actions = np.asarray(ctrl(obs, info), dtype=np.float32)
                obs, rewards, terminated, truncated, info = env.step(actions)
                steps += 1
                done = terminated | truncated
                step_info = _merge_final_info(info, done)
                # the plant's force-limit flag of the step is valid for envs that were not reset
                acc.update(step_info, actions, rewards, live, np.where(done, False, plant.force_limited))
                ended = done & live
                acc.finish(ended, truncated)
                live &= ~done
                if done.any() and hasattr(ctrl, "reset"):
                    ctrl.reset(done)
                if bar is not None:
                    done_count += int(ended.sum())
                    bar.update(1)
                    if ended.any():
                        bar.set_postfix(episodes=f"{done_count}/{n_total}")
                if steps > core.max_episode_steps + 1:
                    raise RuntimeError("bench: episodes did not end within the horizon")
            if bar is not None:
                bar.update(max(0, core.max_episode_steps - steps))
            eps = acc.episodes(batch_seeds + pad, first, mask=np.arange(n_envs) < real)
            all_episodes.extend(eps)
            if record_traces and acc.traces is not None:
                for i in range(real):
                    rows = acc.traces[:, i]
                    keep = np.isfinite(rows[:, 0])
                    traces[first + i] = {f: rows[keep, k].astype(float) for k, f in enumerate(TRACE_FIELDS)}
    finally:
        if bar is not None:
            bar.close()
        env.close()
    wall = time.perf_counter() - t0
    summary = summarise(all_episodes, task=task, suite=suite, controller=name, force_max=force_max)
    summary.update({
        "suite_version": spec.version, "suite_base_seed": spec.base_seed, "seed_offset": int(seed_offset),
        "env_id": spec.env_id,
        "env_kwargs": {k: v for k, v in kw.items()}, "heliman_version": __version__,
        "action_mode": getattr(ctrl, "action_mode", "velocity"),
        "rsd_force_limit_kN": force_max / 1e3, "wall_time_s": wall,
        "controller_settings": ctrl.describe() if hasattr(ctrl, "describe") else {},
    })  # fmt: skip
    return BenchResult(spec, name, all_episodes, summary, traces, deck=core.deck, aircraft=core.aircraft)
