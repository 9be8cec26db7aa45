"""PPO agents for HeliMan-Gym: per-task configs (agents/configs), training (../train.py), and
`load_policy(run)` giving a batched policy the benchmark harness runs (`--controller ppo:RUN`)."""

from .policy import PPOPolicy, load_policy

__all__ = ["PPOPolicy", "load_policy"]
