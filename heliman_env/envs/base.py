"""The Gymnasium classes shared by every task: a single `gymnasium.Env` and a native
`gymnasium.vector.VectorEnv`, both thin layers over `TaskCore` (one batched plant). The registry
(registry.register_task) makes one subclass of each per task, with the task as the class attribute `task`."""

from __future__ import annotations

import inspect
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from ..model.params import ParameterError, short_repr
from .core import MAX_NUM_ENVS, TaskCore, check_seed, real_actions
from .observation import OBS_BOUND
from .task import Task

RENDER_FPS = 10


def _spaces(core: TaskCore) -> tuple[spaces.Box, spaces.Box]:
    obs = spaces.Box(-OBS_BOUND, OBS_BOUND, shape=(core.obs_dim,), dtype=np.float32)
    act = spaces.Box(-1.0, 1.0, shape=(core.action_dim,), dtype=np.float32)
    return obs, act


ENV_ARGUMENTS = tuple(n for n in inspect.signature(TaskCore).parameters if n not in ("task", "num_envs"))


def _core(task: Task, num_envs: int, kwargs: dict[str, Any]) -> TaskCore:
    """The task core of an env; an unknown argument is a ParameterError naming the allowed ones."""
    unknown = sorted(set(kwargs) - set(ENV_ARGUMENTS), key=str)
    if unknown:
        raise ParameterError(f"{task.env_id}: unknown argument {short_repr(unknown[0])}; allowed: "
                             f"render_mode, {', '.join(ENV_ARGUMENTS)}")
    return TaskCore(task, num_envs, **{**task.defaults, **kwargs})


class HeliManEnv(gym.Env):
    """Base single environment; `register_task` subclasses it with the task and its docstring."""

    task: ClassVar[Task]
    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": RENDER_FPS}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ParameterError(f"render_mode={short_repr(render_mode)}: allowed {self.metadata['render_modes']} "
                                 "or None")
        self.render_mode = render_mode
        self.core = _core(self.task, 1, kwargs)
        self.observation_space, self.action_space = _spaces(self.core)
        self._renderer = None

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        seed = check_seed(seed)
        options = self.core.check_reset_options(options)  # before the generator is re-seeded
        super().reset(seed=seed)
        ids = np.array([0])
        self.core.rngs[0] = self.np_random  # Gymnasium's generator (re-created when a seed is given)
        self.core.reset_envs(ids, options)
        self.core.observe_reset(ids)
        if self.render_mode == "human":
            self.render()
        return self.core.buf["obs"][0].copy(), self.core.single_info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        a = real_actions(action, f"{self.action_space.shape} numbers {list(self.core.action_names)} in [-1, 1]")
        if a.shape != self.action_space.shape:
            raise ParameterError(f"action of shape {a.shape}: expected {self.action_space.shape} "
                                 f"{list(self.core.action_names)} in [-1, 1]")
        self.core.step(a.reshape(1, -1))
        b = self.core.buf
        info = self.core.single_info()
        if self.render_mode == "human":
            self.render()
        return (b["obs"][0].copy(), float(b["reward"][0]), bool(b["terminated"][0]), bool(b["truncated"][0]), info)

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self._renderer is None:
            from ..view.render import TopDownRenderer

            self._renderer = TopDownRenderer(self.core.aircraft, self.core.deck)
        frame = self._renderer.draw(self.core.plant, 0, extra_lines=[f"task: {self.task.env_id}"])
        if self.render_mode == "human":
            self._renderer.show(frame)
            return None
        return frame

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None  # pygame surfaces do not pickle; a copy opens its own renderer when asked
        return state

    def set_start_scale(self, scale: float) -> None:
        """A training-side curriculum: the start ranges shrunk about their middles (TaskCore.set_start_scale)."""
        self.core.set_start_scale(scale)

    def set_reward_weights(self, weights: dict[str, float] | None) -> None:
        """A training-side reward schedule: term weights replaced from the next step (TaskCore.set_reward_weights)."""
        self.core.set_reward_weights(weights)

    @property
    def plant(self):
        return self.core.plant


AUTORESET_MODES = (AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP)


def _autoreset_mode(mode: AutoresetMode | str) -> AutoresetMode:
    """An AutoresetMode from a member or a name ("same_step", "NextStep", ...)."""
    if isinstance(mode, str) and not isinstance(mode, AutoresetMode):
        names = {"samestep": AutoresetMode.SAME_STEP, "nextstep": AutoresetMode.NEXT_STEP}
        mode = names.get(mode.replace("_", "").replace("-", "").lower(), mode)
    if mode not in AUTORESET_MODES:
        raise ParameterError(f"autoreset_mode={mode!r}: allowed {[m.value for m in AUTORESET_MODES]} (or the "
                         "gymnasium.vector.AutoresetMode members)")
    return mode


class HeliManVectorEnv(gym.vector.VectorEnv):
    """Base native vector environment: N aircraft in one batched plant.

    `autoreset_mode` (Gymnasium's vector conventions, https://farama.org/Vector-Autoreset-Mode):

    - NEXT_STEP (default, as Gymnasium's own vector envs): the ending `step` returns the episode's last
      observation and info; the next `step` resets that env instead of applying its action, returning its
      first observation, reward 0 and terminated = truncated = False. Gymnasium's vector wrappers
      (NormalizeObservation, NormalizeReward, ClipAction, RecordEpisodeStatistics, every
      VectorObservationWrapper) take this mode. The batched plant advances every row in one call: the
      ended env's row is stepped with a zero command and then overwritten by the reset, so its action has
      no effect.
    - SAME_STEP: an env whose episode ends is reset within the same `step`, which returns its new
      episode's first observation, with the last one in `info["final_obs"]` and the last info in
      `info["final_info"]` (masks `_final_obs`, `_final_info`). SB3's adapter (heliman_env.sb3, and so
      train.py and rl-zoo3's hook) and the benchmark harness build their envs in this mode, SB3's own
      convention; Gymnasium's stateful vector wrappers refuse it.

    Each env's episodes, and so each env's sequence of (observation, action, reward) within them, are bit
    for bit the same in either mode (tests/envs/test_vector_wrappers.py).

    Version history: the default is NEXT_STEP, Gymnasium's, since the release after HeliMan-Gym 0.2.0
    (0.2.0 defaulted to SAME_STEP: pass `autoreset_mode="same_step"` for it)."""

    task: ClassVar[Task]
    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": RENDER_FPS,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(self, num_envs: int = 1, render_mode: str | None = None,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP, **kwargs: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ParameterError(f"render_mode={short_repr(render_mode)}: allowed {self.metadata['render_modes']} "
                                 "or None")
        if isinstance(num_envs, (bool, np.bool_)) or not isinstance(num_envs, (int, np.integer)) or not (
                1 <= num_envs <= MAX_NUM_ENVS):
            raise ParameterError(f"num_envs={short_repr(num_envs)}: must be an integer from 1 to {MAX_NUM_ENVS}")
        self.autoreset_mode = _autoreset_mode(autoreset_mode)
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        self._pending_reset = np.zeros(int(num_envs), dtype=bool)  # NEXT_STEP: envs to reset at the next step
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.core = _core(self.task, self.num_envs, kwargs)
        self.single_observation_space, self.single_action_space = _spaces(self.core)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._all = np.arange(self.num_envs)
        self._renderer = None

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """Reset all envs, or those of options["reset_mask"] (a bool array of shape (num_envs,)); seed: None,
        an integer (env i gets seed + i) or one integer or None per env."""
        seeds = self._check_seeds(seed)
        ids = self._all
        if options is not None and not isinstance(options, dict):
            raise ParameterError(f"reset options={short_repr(options)}: expected a dict")
        if options and "reset_mask" in options:
            options = dict(options)
            raw = options.pop("reset_mask")
            try:
                mask = np.asarray(raw)
            except ValueError:  # ragged nested sequences
                raise ParameterError(f"reset option reset_mask={short_repr(raw)}: expected a bool array of shape "
                                     f"({self.num_envs},)") from None
            if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
                raise ParameterError(f"reset option reset_mask of dtype {mask.dtype} and shape {mask.shape}: expected "
                                     f"a bool array of shape ({self.num_envs},)")
            ids = np.flatnonzero(mask)
        options = self.core.check_reset_options(options)  # before any generator is re-seeded
        super().reset(seed=seeds if isinstance(seeds, int) else None)
        if isinstance(seeds, list):
            for i in ids:
                if seeds[i] is not None:
                    self.core.seed(seeds[i], np.array([i]))
        elif seeds is not None:
            for i in ids:  # env i gets seed + i, also under a reset_mask (as SyncVectorEnv does)
                self.core.seed(seeds + int(i), np.array([i]))
        self.core.reset_envs(ids, options)
        self.core.observe_reset(ids)
        self._pending_reset[ids] = False
        return self.core.buf["obs"].copy(), self._vector_info(self.core.info_arrays())

    def _check_seeds(self, seed: Any) -> int | list[int | None] | None:
        if isinstance(seed, (list, tuple, np.ndarray)):
            if len(seed) != self.num_envs:
                raise ParameterError(f"{len(seed)} seeds given for {self.num_envs} envs")
            return [check_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
        return check_seed(seed)

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        core = self.core
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            return self._step_next_step_reset(actions)
        core.step(actions)
        b = core.buf
        rewards = b["reward"].copy()
        terminated = b["terminated"].copy()
        truncated = b["truncated"].copy()
        done = terminated | truncated
        info_arrays = core.info_arrays()
        infos = self._vector_info(info_arrays)
        if done.any():
            ids = np.flatnonzero(done)
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in ids:
                final_obs[i] = b["obs"][i].copy()
            infos["final_obs"] = final_obs
            infos["_final_obs"] = done.copy()
            infos["final_info"] = self._vector_info(info_arrays, mask=done)
            infos["_final_info"] = done.copy()
            core.reset_envs(ids)
            core.observe_reset(ids)
            reset_info = core.info_arrays()
            for k, v in reset_info.items():
                infos[k][ids] = v[ids]
        return b["obs"].copy(), rewards, terminated, truncated, infos

    def _step_next_step_reset(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        """One step with next-step autoreset (see the class docstring)."""
        core = self.core
        pending = self._pending_reset
        a = core.validate_actions(actions)  # every env's action checked, the ignored ones too
        if pending.any():
            a[pending] = 0.0
        core.step(a)
        b = core.buf
        if pending.any():
            ids = np.flatnonzero(pending)
            core.reset_envs(ids)
            core.observe_reset(ids)  # reward 0, not terminated or truncated
        terminated = b["terminated"].copy()
        truncated = b["truncated"].copy()
        self._pending_reset = terminated | truncated
        return b["obs"].copy(), b["reward"].copy(), terminated, truncated, self._vector_info(core.info_arrays())

    def _vector_info(self, arrays: dict[str, np.ndarray], mask: np.ndarray | None = None) -> dict[str, Any]:
        m = np.ones(self.num_envs, dtype=bool) if mask is None else mask
        out: dict[str, Any] = {}
        for k, v in arrays.items():
            # info_arrays hands out fresh arrays, so they go out as they are
            out[k] = v if mask is None else np.where(m.reshape(-1, *([1] * (v.ndim - 1))), v, np.zeros_like(v))
            out[f"_{k}"] = m.copy()
        return out

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._renderer is None:
            from ..view.render import TopDownRenderer

            self._renderer = TopDownRenderer(self.core.aircraft, self.core.deck)
        return tuple(self._renderer.draw(self.core.plant, i, extra_lines=[f"task: {self.task.env_id}", f"env {i}"])
                     for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state

    def set_start_scale(self, scale: float) -> None:
        """A training-side curriculum: the start ranges shrunk about their middles (TaskCore.set_start_scale)."""
        self.core.set_start_scale(scale)

    def set_reward_weights(self, weights: dict[str, float] | None) -> None:
        """A training-side reward schedule: term weights replaced from the next step (TaskCore.set_reward_weights)."""
        self.core.set_reward_weights(weights)

    @property
    def plant(self):
        return self.core.plant
