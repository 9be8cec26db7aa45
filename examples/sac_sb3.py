"""Training SAC (stable-baselines3) on the native vector env: the SB3 adapter (heliman_env.sb3) over 4
aircraft in one batched plant, the reduced action set (the two RSD velocities), then a short evaluation.
The default step count only shows the loop; real training needs about 10^6 steps (docs/training.md).

    python examples/sac_sb3.py [--steps 2000]
"""

from __future__ import annotations

import argparse

import numpy as np


def main(argv: list[str] | None = None) -> int:
    from stable_baselines3 import SAC

    from heliman_env.sb3 import make_sb3_vec_env

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=2000, help="environment steps (all envs together)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    env = make_sb3_vec_env("traverse", num_envs=4, seed=args.seed, actions="rsd")
    model = SAC("MlpPolicy", env, learning_starts=min(200, args.steps // 2), batch_size=64, buffer_size=50_000,
                train_freq=4, gradient_steps=1, policy_kwargs={"net_arch": [64, 64]}, seed=args.seed, verbose=0)
    model.learn(total_timesteps=args.steps)
    obs = env.reset()
    rewards = np.zeros(env.num_envs)
    for _ in range(50):
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, _done, _info = env.step(action)
        rewards += reward
    print(f"SAC after {args.steps} steps: mean return over the next 50 steps {rewards.mean():+.2f}")
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
