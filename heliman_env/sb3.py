"""stable-baselines3 `VecEnv` over the native batched env (no per-env Python in the physics).

SB3 conventions: `reset()` returns observations only; `step_wait()` returns (obs, rewards, dones, infos)
with `infos[i]["terminal_observation"]` and `infos[i]["TimeLimit.truncated"]` on done envs, the obs of a
done env being the first of its next episode; `seed(s)` seeds env i with s + i at the next reset. Works
with VecNormalize and VecMonitor.

SB3's convention is Gymnasium's same-step autoreset: `make_sb3_vec_env` builds the native env with
`autoreset_mode="same_step"` (whatever the native env's default, next-step as Gymnasium's), and the
adapter refuses a vector env in another mode.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from .envs.registry import get_task

STEP_INFO_KEYS = ("is_success", "cost", "failure")


class HeliManSB3VecEnv(VecEnv):
    """Adapter from a HeliMan native `gymnasium.vector.VectorEnv` to SB3's `VecEnv`.

    Per step each info dict carries `STEP_INFO_KEYS` (cheap for large N); a done env's dict carries the
    whole final info of its episode's last step."""

    def __init__(self, venv: gym.vector.VectorEnv, info_keys: Sequence[str] = STEP_INFO_KEYS) -> None:
        mode = venv.metadata.get("autoreset_mode")
        if mode is not AutoresetMode.SAME_STEP:
            raise ValueError(f"HeliManSB3VecEnv needs a vector env with same-step autoreset (SB3's convention), got "
                             f"autoreset_mode={mode!r}: make it with autoreset_mode=\"same_step\"")
        self.venv = venv
        self.info_keys = tuple(info_keys)
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self._actions: np.ndarray | None = None
        self.render_mode = venv.render_mode

    def reset(self) -> np.ndarray:
        seeds = list(self._seeds)
        options = self._options[0] if self._options and self._options[0] else None
        obs, infos = self.venv.reset(seed=seeds if any(s is not None for s in seeds) else None, options=options)
        self.reset_infos = [{k: infos[k][i] for k in self.info_keys if k in infos} for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, terminated, truncated, infos = self.venv.step(self._actions)
        dones = terminated | truncated
        cols = {k: infos[k] for k in self.info_keys if k in infos}
        out: list[dict[str, Any]] = [{k: v[i] for k, v in cols.items()} for i in range(self.num_envs)]
        if dones.any():
            final = infos["final_info"]
            for i in np.flatnonzero(dones):
                d = {k: v[i] for k, v in final.items() if not k.startswith("_")}
                d["terminal_observation"] = infos["final_obs"][i]
                d["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                out[i] = d
        return obs, rewards.astype(np.float32), dones, out

    def close(self) -> None:
        self.venv.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        frames = self.venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs

    def _indices(self, indices: VecEnvIndices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        target = self.venv.unwrapped
        value = getattr(target, attr_name) if hasattr(target, attr_name) else getattr(target.core, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv.unwrapped, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        result = getattr(self.venv.unwrapped, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]


def make_sb3_vec_env(task: str, num_envs: int = 1, seed: int | None = None,
                     wrap: Callable[[gym.vector.VectorEnv], gym.vector.VectorEnv] | None = None,
                     info_keys: Sequence[str] = STEP_INFO_KEYS, **kwargs: Any) -> HeliManSB3VecEnv:
    """An SB3 VecEnv of `num_envs` aircraft for a registered task (short name, its latest version, or a full
    env id); `wrap` is applied to the native vector env before the adapter (a gymnasium VectorWrapper with
    same-step autoreset, e.g. agents.residual.ResidualVectorEnv); `info_keys` are the info entries of every
    step's info dicts (a done env's carries its whole final info); kwargs go to the environment
    (control_period, disturbance, randomisation, ...)."""
    env_id = get_task(task).env_id
    kwargs.setdefault("autoreset_mode", AutoresetMode.SAME_STEP)
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    env = HeliManSB3VecEnv(wrap(venv) if wrap is not None else venv, info_keys)
    if seed is not None:
        env.seed(seed)
    return env
