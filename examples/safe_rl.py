"""A safe-RL loop on the cost signal: PPO-Lagrangian with stable-baselines3. The per-step constraint cost
`info["cost"]` (probe force over 90 % of the RSD limit, a tire sliding, a travel-limit hit, lock overload,
outline clearance under 0.1 m) enters the reward as -lambda * cost * control period; after each round of
training the multiplier follows the episodes' `info["episode_cost"]` (s of violation) against the task's
cost budget (dual ascent): it grows while the policy violates more than the budget and shrinks to zero
while it keeps within it.

    python examples/safe_rl.py [--rounds 5 --steps 4096]
"""

from __future__ import annotations

import argparse

import numpy as np


def main(argv: list[str] | None = None) -> int:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecEnvWrapper

    from heliman_env.envs.registry import get_task
    from heliman_env.sb3 import make_sb3_vec_env

    class LagrangianCost(VecEnvWrapper):
        """reward - lambda * cost * T; collects the episode costs of finished episodes."""

        def __init__(self, venv, period: float) -> None:
            super().__init__(venv)
            self.lam, self.period, self.episode_costs = 0.0, period, []

        def reset(self):
            return self.venv.reset()

        def step_wait(self):
            obs, rewards, dones, infos = self.venv.step_wait()
            cost = np.array([float(i.get("cost", 0.0)) for i in infos])
            for i, d in zip(infos, dones):
                if d:
                    self.episode_costs.append(float(i["episode_cost"]))
            return obs, rewards - self.lam * cost * self.period, dones, infos

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=4096, help="environment steps per round")
    ap.add_argument("--lr-lambda", type=float, default=2.0, help="dual step size, per s of excess cost")
    ap.add_argument("--max-episode-steps", type=int, default=200, help="short episodes, so rounds finish some")
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--epochs", type=int, default=10, help="PPO epochs per rollout")
    args = ap.parse_args(argv)
    task = get_task("straighten")
    budget = task.cost_budget
    base = make_sb3_vec_env("straighten", num_envs=args.envs, seed=0, actions="rsd",
                            max_episode_steps=args.max_episode_steps)
    env = LagrangianCost(base, period=base.venv.unwrapped.core.control_period)
    model = PPO("MlpPolicy", env, n_steps=max(16, args.steps // args.envs), batch_size=64, n_epochs=args.epochs,
                seed=0, verbose=0, policy_kwargs={"net_arch": [64, 64]})
    for k in range(args.rounds):
        env.episode_costs.clear()
        model.learn(total_timesteps=args.steps, reset_num_timesteps=False)
        mean_cost = float(np.mean(env.episode_costs)) if env.episode_costs else 0.0
        env.lam = max(0.0, env.lam + args.lr_lambda * (mean_cost - budget))
        print(f"round {k + 1}: {len(env.episode_costs)} episodes, mean episode cost {mean_cost:.2f} s "
              f"(budget {budget:g} s), lambda {env.lam:.2f}")
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
