"""Agent structure shared by training and the harness: an optional classical base controller that the PPO
policy corrects (residual policy learning), and a peak-probe-force term in the reward.

`AgentStructure` holds the per-env memory (the base controller's state and the episode's running peak
probe force) and is used in both places with the same arithmetic:

- training (`ResidualVecEnv`, an SB3 `VecEnvWrapper` over the native batched env), and
- evaluation (`agents.policy.PPOPolicy`, called by `heliman bench` and `heliman simulate`).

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

import numpy as np

BASES = ("none", "pid", "lqr")
CORRECTIONS = ("additive", "scaled", "scaled_fore_aft")
RSD_ACTIONS = 2  # rsd_vx, rsd_vy: the components a residual corrects


def check_settings(base: str, correction: str, residual_scale: float, peak_force_weight: float) -> None:
    """ValueError naming the `[agent]` key, its value and what is allowed, for a bad setting."""
    if base not in BASES:
        raise ValueError(f"agent.base = {base!r}: allowed {list(BASES)}")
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
        base: str = "none",
        residual_scale: float = 0.5,
        peak_force_weight: float = 0.0,
        correction: str = "additive",
    ) -> None:
        check_settings(base, correction, residual_scale, peak_force_weight)
        self.base_name = base
        self.residual_scale = float(residual_scale)
        self.peak_force_weight = float(peak_force_weight)
        self.correction = correction
        self.base = None
        if base != "none":
            from heliman_env.bench.controller import make_controller

            self.base = make_controller(base)

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> AgentStructure:
        a = cfg.get("agent", {})
        return cls(
            a.get("base", "none"),
            a.get("residual_scale", 0.5),
            a.get("peak_force_weight", 0.0),
            a.get("correction", "additive"),
        )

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


def make_residual_vec_env(venv: Any, structure: AgentStructure) -> Any:
    """Wrap a `heliman_env.sb3.HeliManSB3VecEnv` (or a wrapper of one) for the agent structure."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class ResidualVecEnv(VecEnvWrapper):
        """SB3 VecEnv of the policy's observations, actions and rewards (see the module docstring)."""

        def __init__(self, inner: Any) -> None:
            native = inner.unwrapped.venv  # the HeliMan gymnasium vector env under the SB3 adapter
            self.core = native.unwrapped.core
            self.structure = structure
            structure.setup(native)
            n_obs = inner.observation_space.shape[0] + structure.extra_obs
            n_act = structure.policy_action_dim(inner.action_space.shape[0])
            obs_space = gym.spaces.Box(-np.inf, np.inf, (n_obs,), dtype=np.float32)
            act_space = gym.spaces.Box(-1.0, 1.0, (n_act,), dtype=np.float32)
            super().__init__(inner, observation_space=obs_space, action_space=act_space)

        def reset(self) -> np.ndarray:
            obs = self.venv.reset()
            self.structure.reset()
            return self.structure.observe(obs, self.core.info_arrays())

        def step_async(self, actions: np.ndarray) -> None:
            self.venv.step_async(self.structure.combine(actions))

        def step_wait(self) -> Any:
            s = self.structure
            obs, rewards, dones, infos = self.venv.step_wait()
            info = self.core.info_arrays()  # after the same-step autoreset: new episodes for done envs
            force = np.asarray(info["probe_force_magnitude"], dtype=np.float64).copy()
            done_ids = np.flatnonzero(dones)
            for i in done_ids:
                force[i] = float(infos[i]["probe_force_magnitude"])  # the episode's last step
            rise = s.peak_increase(force)
            rewards = rewards - np.float32(s.peak_force_weight) * rise.astype(np.float32)
            for i in done_ids:
                # the base action at the terminal state is not computed (that would advance the base
                # controller of the ended episode): the one of the last step stands in for the bootstrap
                infos[i]["terminal_observation"] = s.augment(
                    infos[i]["terminal_observation"], s.base_action[i], s.peak[i]
                )
            if len(done_ids):
                s.reset(dones)
            return s.observe(obs, info), rewards, dones, infos

    return ResidualVecEnv(venv)
