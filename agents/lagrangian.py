"""Constrained RL: PPO with a Lagrange multiplier on the episode cost (`--algo ppo_lagrangian`).

The constraint is the task's episode cost, `info["episode_cost"]` (seconds of constraint violation; the v2
tasks count a step whose peak probe force exceeds the force budget, 60 % of the RSD limit, beside tire
sliding, travel-limit hits, lock overloads and hangar clearance), held under a budget d (the task's
`cost_budget` unless the config's `[lagrangian] cost_budget` sets one). The Lagrangian relaxation

    max_pi min_{lambda >= 0}  J_r(pi) - lambda (J_c(pi) - d)

is optimised by PPO on the penalised reward (r - lambda c) / (1 + lambda), c the step's cost (its cost
terms times the control period, so that an episode's c sums to its episode cost), the division keeping the
reward's scale as the multiplier grows, and the multiplier updated after every rollout from the measured
mean episode cost J_c of the episodes that ended in it. This is the reward-penalty form of Tessler et al.
(ICLR 2019, RCPO) with one critic for the penalised return; OmniSafe's PPOLag keeps a second critic for the
cost and combines the advantages as (A_r - lambda A_c) / (1 + lambda), the same objective. The update:

- Lagrangian (gradient ascent on the dual, OmniSafe's `Lagrange`): lambda <- max(0, lambda + lr (J_c - d));
- PID Lagrangian (Stooke, Achiam and Abbeel, ICML 2020): with e = J_c - d, I <- max(0, I + e),
  lambda = max(0, K_p e + K_i I + K_d max(0, J_c - J_c,previous)): the proportional and derivative terms
  damp the oscillation of the integral form (K_p = K_d = 0 and K_i = lr is the Lagrangian above).

Two properties hold by construction and are tested: with a budget every policy meets, the multiplier stays
at 0, the rewards are untouched and the run equals plain PPO bit for bit; with a budget no policy can meet,
the multiplier grows without bound. The multiplier's state is saved with every checkpoint
(`lagrangian.json`) and restored with --resume.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnvWrapper

STATE_FILE = "lagrangian.json"


@dataclass
class LagrangeMultiplier:
    """The multiplier and its update (module docstring): `lr` is the integral gain of the PID form."""

    budget: float
    lr: float = 0.05
    kp: float = 0.0
    kd: float = 0.0
    value: float = 0.0
    integral: float = 0.0
    previous_cost: float = math.nan
    updates: int = 0

    def __post_init__(self) -> None:
        for name in ("budget", "lr", "kp", "kd", "value", "integral"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"lagrangian.{name} = {v!r}: a finite number >= 0")

    def update(self, episode_cost: float) -> float:
        """One update from the mean episode cost J_c of a rollout's finished episodes; returns the multiplier."""
        error = float(episode_cost) - self.budget
        self.integral = max(0.0, self.integral + error)
        rise = 0.0 if math.isnan(self.previous_cost) else max(0.0, episode_cost - self.previous_cost)
        self.value = max(0.0, self.kp * error + self.lr * self.integral + self.kd * rise)
        self.previous_cost = float(episode_cost)
        self.updates += 1
        return self.value

    def state(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_state(cls, data: Any, where: str) -> LagrangeMultiplier:
        """A multiplier from its saved state (JSON data, checked: numbers of the right kind only)."""
        if not isinstance(data, dict) or set(data) != set(cls.__dataclass_fields__):
            raise ValueError(f"{where}: a multiplier state with the keys {sorted(cls.__dataclass_fields__)}")
        previous = data["previous_cost"]
        if previous is not None and not (isinstance(previous, (int, float)) and not isinstance(previous, bool)):
            raise ValueError(f"{where}: previous_cost = {previous!r}: a number")
        if isinstance(data["updates"], bool) or not isinstance(data["updates"], int) or data["updates"] < 0:
            raise ValueError(f"{where}: updates = {data['updates']!r}: an integer >= 0")
        kw = {k: data[k] for k in ("budget", "lr", "kp", "kd", "value", "integral")}
        if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in kw.values()):
            raise ValueError(f"{where}: the multiplier's numbers must be numbers")
        out = cls(**{k: float(v) for k, v in kw.items()})
        out.previous_cost = math.nan if previous is None else float(previous)
        out.updates = int(data["updates"])
        return out


def save_state(multiplier: LagrangeMultiplier, folder: Path) -> None:
    from heliman_env.io import write_json

    state = multiplier.state()
    state["previous_cost"] = None if math.isnan(state["previous_cost"]) else state["previous_cost"]
    write_json(folder / STATE_FILE, state)


def load_state(folder: Path) -> LagrangeMultiplier:
    path = folder / STATE_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: cannot read the multiplier's state ({exc})") from None
    return LagrangeMultiplier.from_state(data, str(path))


class CostPenalty(VecEnvWrapper):
    """Rewards (r - lambda c) / (1 + lambda), c = info["cost"] x the control period (module docstring); keeps
    the episode costs (info["episode_cost"]) of the episodes that end, for the multiplier's update. With
    lambda = 0 the rewards pass through untouched."""

    def __init__(self, venv: Any, multiplier: LagrangeMultiplier, control_period: float) -> None:
        super().__init__(venv)
        self.multiplier = multiplier
        self.control_period = float(control_period)
        self.finished_costs: list[float] = []

    def reset(self) -> Any:
        return self.venv.reset()

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        for done, info in zip(dones, infos, strict=True):
            if done and "episode_cost" in info:
                self.finished_costs.append(float(info["episode_cost"]))
        lam = self.multiplier.value
        if lam > 0.0:
            cost = np.array([float(info.get("cost", 0.0)) for info in infos]) * self.control_period
            rewards = ((rewards - lam * cost) / (1.0 + lam)).astype(rewards.dtype)
        return obs, rewards, dones, infos


class Unpenalised(VecEnvWrapper):
    """The evaluation env's layer where the training env has its CostPenalty: rewards untouched (evaluations
    score the task's own reward), so that SB3's normalisation sync sees the two envs wrapped alike."""

    def reset(self) -> Any:
        return self.venv.reset()

    def step_wait(self) -> Any:
        return self.venv.step_wait()


class MultiplierUpdate(BaseCallback):
    """After every rollout: the multiplier updated from the mean cost of the episodes that ended in it (none
    ended: no update), logged as `lagrangian/multiplier` and `lagrangian/episode_cost`."""

    def __init__(self, penalty: CostPenalty) -> None:
        super().__init__()
        self.penalty = penalty
        self.history: list[tuple[int, float, float]] = []  # (timesteps, mean episode cost, multiplier)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        costs = self.penalty.finished_costs
        if not costs:
            return
        mean = float(np.mean(costs))
        value = self.penalty.multiplier.update(mean)
        costs.clear()
        self.history.append((int(self.num_timesteps), mean, value))
        self.logger.record("lagrangian/multiplier", value)
        self.logger.record("lagrangian/episode_cost", mean)
        self.logger.record("lagrangian/budget", self.penalty.multiplier.budget)
