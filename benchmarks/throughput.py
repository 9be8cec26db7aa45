"""End-to-end PPO training throughput on this machine, measured side by side in one run (a benchmark, not
a test):

1. the learner-bound limit: the same PPO settings on Gymnasium's CartPole-v1 (an almost free env; the
   figure the learning issue quotes), and on a null env with HeliMan's own spaces (zeros returned at once:
   the exact cost of this policy's rollouts and updates);
2. HeliMan's native vector env through the SB3 adapter with VecNormalize, as train.py runs it, serial and
   with the plant step shared between numba's two threads;
3. the same task's single envs under SB3's DummyVecEnv (Gymnasium's SyncVectorEnv does the same job);
4. what train.py runs by default on this machine: the plant on numba's threads and the learner on two torch
   threads (the cores serve the env step and the update in turn), beside CartPole with two torch threads.

Each figure is env steps per second of wall time over `--steps` env steps of `model.learn` after one
warm-up rollout; rows 1-3 with 1 torch thread (the learner-bound limit as the learning issue defines it:
the learner on one thread, the second core serving the threaded plant). Printed as a table and, with
--json, written to a file.

    python benchmarks/throughput.py                          # the shipped Traverse config, 500,000 steps each
    python benchmarks/throughput.py --task straighten --steps 200000 --json runs/throughput.json
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _ppo(env: Any, cfg: dict[str, Any], n_envs: int, seed: int = 0) -> Any:
    from stable_baselines3 import PPO

    from agents.config import ppo_kwargs

    kwargs = ppo_kwargs(cfg, n_envs)
    return PPO("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **kwargs)


def _rate(env: Any, cfg: dict[str, Any], n_envs: int, steps: int, env_timer: Any = None) -> dict[str, float]:
    """Env steps per second of model.learn(steps) after one warm-up rollout (and the env's share)."""
    model = _ppo(env, cfg, n_envs)
    model.learn(cfg["ppo"]["n_steps"] * n_envs)  # warm-up: compile, allocate
    if env_timer is not None:
        env_timer.env_seconds = 0.0
    t = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    wall = time.perf_counter() - t
    out = {"steps_per_s": steps / wall, "wall_s": wall}
    if env_timer is not None:
        out["env_s"] = env_timer.env_seconds
        out["env_fraction"] = env_timer.env_seconds / wall
    env.close()
    return out


class NullVecEnv:
    """An SB3 VecEnv with the given spaces that returns zeros at once (the learner-bound limit)."""

    def __new__(cls, n: int, observation_space: Any, action_space: Any) -> Any:
        import numpy as np
        from stable_baselines3.common.vec_env.base_vec_env import VecEnv

        class _Null(VecEnv):
            def __init__(self) -> None:
                super().__init__(n, observation_space, action_space)
                self._obs = np.zeros((n, *observation_space.shape), dtype=np.float32)
                self._k = 0

            def reset(self):
                return self._obs.copy()

            def step_async(self, actions):
                pass

            def step_wait(self):
                self._k += 1
                done = np.full(n, self._k % 300 == 0)  # episodes of 300 steps
                infos = [{"terminal_observation": self._obs[0]} if d else {} for d in done]
                return self._obs.copy(), np.zeros(n, dtype=np.float32), done, infos

            def close(self):
                pass

            def get_attr(self, attr_name, indices=None):
                return [None] * n

            def set_attr(self, attr_name, value, indices=None):
                pass

            def env_method(self, method_name, *args, indices=None, **kwargs):
                return [None] * n

            def env_is_wrapped(self, wrapper_class, indices=None):
                return [False] * n

        return _Null()


def measure(task: str, config: str | None, steps: int, n_envs: int) -> dict[str, Any]:
    import gymnasium as gym
    import torch
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from agents.config import load_config
    from heliman_env.envs.registry import get_task
    from heliman_env.sb3 import make_sb3_vec_env
    from train import TimedVecEnv

    torch.set_num_threads(1)
    cfg = load_config(config, task)
    env_kwargs = dict(cfg["env"])
    env_kwargs.setdefault("control_period", get_task(task).defaults.get("control_period", 0.1))
    results: dict[str, Any] = {"task": task, "config": cfg["source"], "n_envs": n_envs, "steps": steps,
                               "ppo": {k: cfg["ppo"][k] for k in ("n_steps", "batch_size", "n_epochs", "net_arch")},
                               "env": env_kwargs}
    cart = make_vec_env("CartPole-v1", n_envs=n_envs, seed=0)
    results["cartpole"] = _rate(VecMonitor(cart), cfg, n_envs, steps)
    probe = make_sb3_vec_env(task, 1, **env_kwargs)
    null = NullVecEnv(n_envs, probe.observation_space, probe.action_space)
    probe.close()
    results["null_env"] = _rate(null, cfg, n_envs, steps)
    norm = cfg["normalize"]

    def native(parallel: bool) -> dict[str, float]:
        """The native env as train.py wraps it (VecMonitor, VecNormalize), its env time measured apart."""
        timer = TimedVecEnv()
        venv = timer.wrap(make_sb3_vec_env(task, n_envs, seed=0, parallel=parallel, **env_kwargs))
        env = VecNormalize(VecMonitor(venv), norm_obs=norm["norm_obs"], norm_reward=norm["norm_reward"],
                           clip_obs=norm["clip_obs"], gamma=norm["gamma"])
        return _rate(env, cfg, n_envs, steps, timer)

    results["native"] = native(False)
    results["native_2_threads"] = native(True)
    env_id = get_task(task).env_id
    timer = TimedVecEnv()
    dummy = timer.wrap(make_vec_env(lambda: gym.make(env_id, **env_kwargs), n_envs=n_envs, seed=0))
    results["dummy_vec_env"] = _rate(VecMonitor(dummy), cfg, n_envs, min(steps, 100_000), timer)
    # train.py's defaults: two torch threads, the plant on numba's threads (agents.training.plant_threads)
    from agents.training import plant_threads

    torch.set_num_threads(max(1, min(2, os.cpu_count() or 1)))
    results["train_defaults"] = {"torch_threads": torch.get_num_threads(), "plant_threads": plant_threads(None)}
    cart = make_vec_env("CartPole-v1", n_envs=n_envs, seed=0)
    results["cartpole_train_threads"] = _rate(VecMonitor(cart), cfg, n_envs, steps)
    results["native_train_defaults"] = native(plant_threads(None) > 1)
    torch.set_num_threads(1)
    best = max(results["native"]["steps_per_s"], results["native_2_threads"]["steps_per_s"])
    results["ratios"] = {"best_native / cartpole": best / results["cartpole"]["steps_per_s"],
                         "best_native / null_env": best / results["null_env"]["steps_per_s"],
                         "best_native / dummy_vec_env": best / results["dummy_vec_env"]["steps_per_s"],
                         "native_train_defaults / cartpole_train_threads":
                             results["native_train_defaults"]["steps_per_s"]
                             / results["cartpole_train_threads"]["steps_per_s"]}
    return results


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="PPO training throughput, side by side")
    ap.add_argument("--task", default="traverse")
    ap.add_argument("--config", default=None, help="training config (default agents/configs/TASK.toml)")
    ap.add_argument("--steps", type=int, default=500_000, help="env steps per measurement")
    ap.add_argument("--n-envs", type=int, default=32)
    ap.add_argument("--json", default=None, help="also write the figures to this file")
    args = ap.parse_args(argv)
    r = measure(args.task, args.config, args.steps, args.n_envs)
    print(f"PPO throughput, {args.task} config {r['config']}: {r['n_envs']} envs, {r['ppo']}, {r['env']}")
    for key in ("cartpole", "null_env", "native", "native_2_threads", "dummy_vec_env", "cartpole_train_threads",
                "native_train_defaults"):
        m = r[key]
        share = f"  (env {100 * m['env_fraction']:.0f} % of wall)" if "env_fraction" in m else ""
        print(f"  {key:18s} {m['steps_per_s']:>10,.0f} env steps/s{share}")
    for k, v in r["ratios"].items():
        print(f"  {k:30s} {v:.2f}")
    if args.json:
        from heliman_env.io import write_json

        write_json(Path(args.json), r)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
