"""PPO agents for HeliMan-Gym: per-task configs (agents/configs), training (../train.py), and
`load_policy(run)` giving a batched policy the benchmark harness runs (`--controller ppo:RUN`).

Installed as `heliman_gym.agents`; in a source checkout `agents` is the same package (heliman_gym)."""

if __name__ == "agents":  # the source checkout's old top-level name: the modules of heliman_gym.agents
    import heliman_gym

    heliman_gym.alias(__name__)
else:
    from .policy import PPOPolicy, load_policy

    __all__ = ["PPOPolicy", "load_policy"]
