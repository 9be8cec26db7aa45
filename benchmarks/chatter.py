"""How often a zero-mean Gaussian policy changes the castor mode and the float (a benchmark, not a test): the
exploration of PPO's initial policy, whose actions are N(0, std^2) clipped to [-1, 1], std = exp(log_std_init).

Before v1 the steer action was a rising-edge toggle and float followed the sign of its action, so such a
policy changed the castor mode about 300 times per episode; v1's switches take a state only once their
position has asked for it for `switch_time` (heliman_env/envs/core.py).

    python benchmarks/chatter.py                 # the default std (agents/config.py) and 0.61, each task
    python benchmarks/chatter.py --std 1.0 --control-period 0.25
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def count_changes(
    task: str, std: float, control_period: float | None, n_envs: int = 64, seed: int = 0
) -> dict[str, float]:
    """Castor-mode and float changes per episode of the task's length, over n_envs envs run for one task
    episode time (an env that fails early restarts and goes on counting: the rate is per simulated time)."""
    import gymnasium as gym

    from heliman_env.envs.registry import get_task

    t = get_task(task)
    kw = {} if control_period is None else {"control_period": control_period}
    env = gym.make_vec(t.env_id, num_envs=n_envs, vectorization_mode="vector_entry_point",
                       autoreset_mode="same_step", **kw)
    core = env.unwrapped.core
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    mode = np.zeros(n_envs)
    flt = np.zeros(n_envs)
    prev_mode, prev_float = core.plant.selected_castor_mode.copy(), core.float_on.copy()
    for _ in range(core.max_episode_steps):
        a = np.clip(rng.normal(0.0, std, (n_envs, core.action_dim)), -1.0, 1.0).astype(np.float32)
        _, _, term, trunc, _ = env.step(a)
        now_mode, now_float = core.plant.selected_castor_mode.copy(), core.float_on.copy()
        fresh = term | trunc  # a reset env's switch states are the new episode's, not a change
        mode += (now_mode != prev_mode) & ~fresh
        flt += (now_float != prev_float) & ~fresh
        prev_mode, prev_float = now_mode, now_float
    env.close()
    return {
        "castor_mode_changes": float(mode.mean()),
        "castor_mode_changes_max": float(mode.max()),
        "float_changes": float(flt.mean()),
        "float_changes_max": float(flt.max()),
        "control_period": core.control_period,
        "steps": core.max_episode_steps,
        "switch_steps": core.switch_steps,
    }


def main(argv: list[str] | None = None) -> int:
    from agents.config import DEFAULTS
    from heliman_env.envs.registry import task_names

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--std", type=float, action="append", help="exploration std (repeatable)")
    ap.add_argument("--control-period", type=float, default=None, help="default: the task's")
    ap.add_argument("--tasks", default=",".join(task_names()))
    args = ap.parse_args(argv)
    stds = args.std or [math.exp(DEFAULTS["ppo"]["log_std_init"]), 0.61]
    print(
        "| task | std | control period (s) | switch steps | castor mode changes per episode (mean, max) | "
        "float changes per episode (mean, max) |"
    )
    print("|---|---|---|---|---|---|")
    for task in args.tasks.split(","):
        for std in stds:
            r = count_changes(task, std, args.control_period)
            print(
                f"| {task} | {std:.2f} | {r['control_period']:g} | {r['switch_steps']} | "
                f"{r['castor_mode_changes']:.2f}, {r['castor_mode_changes_max']:.0f} | "
                f"{r['float_changes']:.2f}, {r['float_changes_max']:.0f} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
