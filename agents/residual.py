"""Agent structure shared by training and the harness: an optional classical base controller that the PPO
policy corrects (residual policy learning), and a peak-probe-force term in the reward.

`AgentStructure` holds the arithmetic and the per-env memory (the base controller's state and the
episode's running peak probe force); `ResidualVectorEnv`, a `gymnasium.vector.VectorWrapper` over the native
batched env, applies it. The same wrapper serves in both places:

- training (train.py wraps the native env, then the SB3 adapter), and
- evaluation (`agents.policy.PPOPolicy` wraps the harness's env in `setup` and calls the wrapper's
  `policy_observation` and `env_actions` for each step of `heliman bench` and `heliman simulate`).

The base controller is given as an object (any heliman_env.controllers.Controller, for example
`make_controller("pid")`).

Observation of the policy: the env's observation, then (with a base controller) the base controller's
two RSD velocity actions, then the episode's running peak probe force / RSD force limit. Action of the
policy: with a base controller, a correction r in [-1, 1] of each of the two RSD velocity actions b (float
and steer are the base's), either "additive", b + residual_scale r, or "scaled", b (1 + residual_scale r)
(the policy scales the base's commands by 1 -/+ residual_scale: it cannot command motion where the base
commands rest, nor stop a motion the base commands, so the base's stop and hold are kept); the result is
clipped to [-1, 1], or "scaled_fore_aft": scaled fore-aft, additive lateral (the base's stop along the
track is kept, and the policy can still move the claw sideways where the base holds it, e.g. to yield to
a crosswind load). Without a base controller, the env's own four actions.

Reward: the env's reward minus `peak_force_weight` x (increase of the running peak probe force) / force
limit, so an episode pays `peak_force_weight` x peak / limit in total: the benchmark's peak-force metric,
bounded by the weight (kept below the env's failure penalty so that failing never pays).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from heliman_env.controllers import Controller, controller_names, make_controller

CORRECTIONS = ("additive", "scaled", "scaled_fore_aft")
RSD_ACTIONS = 2  # rsd_vx, rsd_vy: the components a residual corrects


def check_settings(base: str, correction: str, residual_scale: float, peak_force_weight: float) -> None:
    """ValueError naming the `[agent]` key, its value and what is allowed, for a bad setting (the base is
    "none" or a controller name of the registry, heliman_env.controllers)."""
    names = controller_names()
    if base != "none" and base not in names:
        raise ValueError(f"agent.base = {base!r}: allowed 'none' or a registered controller {names}")
    if correction not in CORRECTIONS:
        raise ValueError(f"agent.correction = {correction!r}: allowed {list(CORRECTIONS)}")
    if not (np.isfinite(residual_scale) and residual_scale > 0):
        raise ValueError(f"agent.residual_scale = {residual_scale!r}: must be positive")
    if correction.startswith("scaled") and not residual_scale < 1.0:
        raise ValueError(f"agent.residual_scale = {residual_scale!r}: a scaled correction needs < 1")
    if not (np.isfinite(peak_force_weight) and peak_force_weight >= 0):
        raise ValueError(f"agent.peak_force_weight = {peak_force_weight!r}: must be >= 0")


class AgentStructure:
    """Base controller, residual combination and running peak force for N envs (see module docstring)."""

    def __init__(
        self,
        base: Controller | None = None,
        residual_scale: float = 0.5,
        peak_force_weight: float = 0.0,
        correction: str = "additive",
        base_name: str | None = None,
    ) -> None:
        self.base_name = base_name or ("none" if base is None else str(getattr(base, "name", type(base).__name__)))
        check_settings("none", correction, residual_scale, peak_force_weight)
        self.residual_scale = float(residual_scale)
        self.peak_force_weight = float(peak_force_weight)
        self.correction = correction
        self.base = base

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> AgentStructure:
        """The structure of a training config's [agent] table, its base controller made by the registry."""
        a = cfg.get("agent", {})
        name = a.get("base", "none")
        base = None if name == "none" else make_controller(name)
        return cls(base, a.get("residual_scale", 0.5), a.get("peak_force_weight", 0.0),
                   a.get("correction", "additive"), base_name=name)

    @property
    def active(self) -> bool:
        """Whether the policy's observation or action differ from the env's."""
        return self.base is not None or self.peak_force_weight > 0

    @property
    def extra_obs(self) -> int:
        return (RSD_ACTIONS if self.base is not None else 0) + 1

    def policy_action_dim(self, env_action_dim: int) -> int:
        return RSD_ACTIONS if self.base is not None else env_action_dim

    def setup(self, env: Any) -> None:
        """Bind to a native HeliMan vector env (`env.unwrapped.core`)."""
        core = env.unwrapped.core
        self.num_envs = int(env.num_envs)
        self.force_max = float(core.deck.rsd_max_force)
        self.peak = np.zeros(self.num_envs)
        self.base_action = np.zeros((self.num_envs, 4), dtype=np.float32)
        if self.base is not None:
            self.base.setup(env)

    def reset(self, mask: np.ndarray | None = None) -> None:
        m = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        self.peak[m] = 0.0
        if self.base is not None:
            self.base.reset(m)

    def peak_increase(self, force: np.ndarray) -> np.ndarray:
        """Raise the running peaks to `force` (N); the increase of each, as a fraction of the force limit."""
        new = np.maximum(self.peak, force)
        rise = (new - self.peak) / self.force_max
        self.peak = new
        return rise

    def observe(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        """The policy's observation for env observation `obs` and info arrays `info` (advances the base
        controller by one step: call once per control step)."""
        self.peak_increase(np.asarray(info["probe_force_magnitude"], dtype=np.float64))
        if self.base is not None:
            self.base_action = np.asarray(self.base(obs, info), dtype=np.float32)
        return self.augment(obs, self.base_action, self.peak)

    def augment(self, obs: np.ndarray, base_action: np.ndarray, peak: np.ndarray) -> np.ndarray:
        cols = [np.asarray(obs, dtype=np.float32)]
        if self.base is not None:
            cols.append(base_action[..., :RSD_ACTIONS].astype(np.float32))
        cols.append((np.asarray(peak) / self.force_max).astype(np.float32)[..., None])
        return np.concatenate(cols, axis=-1)

    def combine(self, policy_action: np.ndarray) -> np.ndarray:
        """Env actions (N, 4) from the policy's actions for the base actions of the last `observe`."""
        a = np.clip(np.asarray(policy_action, dtype=np.float32), -1.0, 1.0)
        if self.base is None:
            return a
        out = self.base_action.copy()
        b = out[:, :RSD_ACTIONS]
        r = self.residual_scale * a[:, :RSD_ACTIONS]
        if self.correction == "scaled":
            out[:, :RSD_ACTIONS] = b * (1.0 + r)
        elif self.correction == "scaled_fore_aft":
            out[:, 0] = b[:, 0] * (1.0 + r[:, 0])
            out[:, 1] = b[:, 1] + r[:, 1]
        else:
            out[:, :RSD_ACTIONS] = b + r
        out[:, :RSD_ACTIONS] = np.clip(out[:, :RSD_ACTIONS], -1.0, 1.0)
        return out

    def describe(self) -> dict[str, Any]:
        return {
            "base": self.base_name,
            "correction": self.correction,
            "residual_scale": self.residual_scale,
            "peak_force_weight": self.peak_force_weight,
        }


class ResidualVectorEnv(gym.vector.VectorWrapper):
    """The policy's view of a native HeliMan vector env under an agent structure: observations augmented
    with the base controller's RSD actions and the running peak force, actions the corrections, rewards
    less the peak-force term (see the module docstring). Same-step autoreset, final_obs augmented."""

    def __init__(self, env: gym.vector.VectorEnv, structure: AgentStructure) -> None:
        if env.metadata.get("autoreset_mode") is not AutoresetMode.SAME_STEP:
            raise ValueError("ResidualVectorEnv needs a vector env with same-step autoreset (autoreset_mode="
                             f"\"same_step\"), got {env.metadata.get('autoreset_mode')!r}")
        super().__init__(env)
        self.structure = structure
        structure.setup(env)
        n_obs = env.single_observation_space.shape[0] + structure.extra_obs
        n_act = structure.policy_action_dim(env.single_action_space.shape[0])
        self.single_observation_space = gym.spaces.Box(-np.inf, np.inf, (n_obs,), dtype=np.float32)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (n_act,), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    def policy_observation(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        """The policy's observation for the env's (advances the base controller: once per control step)."""
        return self.structure.observe(obs, info)

    def env_actions(self, policy_actions: np.ndarray) -> np.ndarray:
        """The env's actions (N, 4) for the policy's, with the base actions of the last observation."""
        return self.structure.combine(policy_actions)

    def reset(self, *, seed: Any = None, options: dict | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        self.structure.reset()
        return self.policy_observation(obs, info), info

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        s = self.structure
        obs, rewards, terminated, truncated, info = self.env.step(self.env_actions(actions))
        done = terminated | truncated
        force = np.asarray(info["probe_force_magnitude"], dtype=np.float64).copy()
        if done.any():  # the episode's last step, not the new episode's first state
            force[done] = np.asarray(info["final_info"]["probe_force_magnitude"], dtype=np.float64)[done]
        rise = s.peak_increase(force)
        rewards = rewards - s.peak_force_weight * rise
        if done.any():
            final = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(done):
                # the base action at the terminal state is not computed (that would advance the base controller
                # of the ended episode): the one of the last step stands in for the bootstrap
                final[i] = s.augment(info["final_obs"][i], s.base_action[i], s.peak[i])
            info = {**info, "final_obs": final}
            s.reset(done)
        return self.policy_observation(obs, info), rewards, terminated, truncated, info
