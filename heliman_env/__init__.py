"""HeliMan-Gym: shipboard helicopter deck-handling simulator and Gymnasium benchmark.

`import heliman_env` registers HeliMan/Straighten-v0, HeliMan/Traverse-v0 and HeliMan/Stow-v0."""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

CONTROL_PERIOD = 0.1
_TASKS = {"Straighten": 1200, "Traverse": 1500, "Stow": 2500}

for _name, _steps in _TASKS.items():
    _id = f"HeliMan/{_name}-v0"
    if _id not in registry:
        register(
            id=_id,
            entry_point=f"heliman_env.envs:{_name}Env",
            vector_entry_point=f"heliman_env.envs:{_name}VectorEnv",
            max_episode_steps=_steps,
        )
