"""A trained run as a batched controller for the benchmark harness and the simulator, loaded as data
(agents/checkpoint.py: weights, normalization numbers and JSON; nothing from the folder is executed)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from heliman_env.controllers import Controller

from .checkpoint import NORMALIZATION_FILE, Normalization, PolicyFileError, load_policy_module, read_manifest
from .residual import AgentStructure, ResidualVectorEnv

CONFIG_FILE = "config.json"


class PPOPolicy(Controller):
    """`policy(obs, info) -> actions` for N envs at once: the saved observation normalisation, then the
    policy's deterministic action (or sampled, with deterministic=False), clipped to [-1, 1]. A run trained
    with an agent structure (`[agent]` in its config: a base controller that the policy corrects, the
    running peak force in the observation) is evaluated through the same wrapper (agents.residual).

    Registered as the controller "ppo:RUN" (RUN: the run folder, or a name under agents/pretrained: see
    `resolve_run`). The algorithm is the manifest's, so any algorithm train.py saves loads the same way."""

    action_mode = "velocity"
    takes_argument = True

    def __init__(self, run: str | Path, deterministic: bool = True, device: str = "cpu") -> None:
        folder = resolve_run(run)
        self.run = folder
        self.manifest = read_manifest(folder)
        self.policy = load_policy_module(folder, self.manifest, device)
        self.normalize = None
        if NORMALIZATION_FILE in self.manifest["files"]:
            self.normalize = Normalization.load(folder / NORMALIZATION_FILE)
        self.config: dict[str, Any] = {}
        if (folder / CONFIG_FILE).is_file():
            try:
                self.config = json.loads((folder / CONFIG_FILE).read_text())
            except (json.JSONDecodeError, UnicodeDecodeError) as exc:
                raise PolicyFileError(f"{folder / CONFIG_FILE}: not valid JSON ({exc})") from None
        self.actions = self.config.get("env", {}).get("actions", "full")
        self.structure = AgentStructure.from_config(self.config)
        self.deterministic = deterministic
        self.name = f"ppo:{run}"

    def setup(self, env: Any) -> None:
        super().setup(env)
        self.wrapper = ResidualVectorEnv(env, self.structure) if self.structure.active else None
        expected = tuple(self.manifest["observation_shape"])
        got = (self.wrapper or env).single_observation_space.shape
        if expected != got:
            raise ValueError(f"{self.name}: the policy takes observations of shape {expected}, the env gives {got} "
                             f"(trained on {self.config.get('env_id', 'another task version')})")

    def reset(self, mask: np.ndarray | None = None) -> None:
        """Clear the agent structure's memory (base controller, running peak) of the envs in mask."""
        if getattr(self, "wrapper", None) is not None:
            self.structure.reset(mask)

    def act(self, obs: np.ndarray, info: dict[str, Any] | None = None) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float32)
        wrapper = getattr(self, "wrapper", None)
        if wrapper is not None:
            if info is None or "probe_force_magnitude" not in info:
                raise ValueError(f"{self.name}: this policy needs the env's info arrays (probe_force_magnitude)")
            x = wrapper.policy_observation(x, info)
        if self.normalize is not None:
            x = self.normalize.normalize_obs(x)
        actions, _ = self.policy.predict(x, deterministic=self.deterministic)
        actions = np.clip(actions, -1.0, 1.0).astype(np.float32)
        return wrapper.env_actions(actions) if wrapper is not None else actions

    def __call__(self, obs: np.ndarray, info: dict[str, Any] | None = None) -> np.ndarray:
        return self.act(obs, info)

    def describe(self) -> dict[str, Any]:
        return {"run": str(self.run), "algorithm": self.manifest["algorithm"], "deterministic": self.deterministic,
                **self.structure.describe()}


PRETRAINED = Path(__file__).resolve().parent / "pretrained"


def resolve_run(run: str | Path) -> Path:
    """A run folder: a path, or "pretrained/NAME" (or NAME) for a policy shipped in agents/pretrained (found
    from any working directory, as package data)."""
    p = Path(run)
    if p.is_dir():
        return p
    name = str(run).removeprefix("pretrained/")
    shipped = PRETRAINED / name
    if shipped.is_dir():
        return shipped
    available = sorted(d.name for d in PRETRAINED.iterdir() if d.is_dir()) if PRETRAINED.is_dir() else []
    raise PolicyFileError(f"policy {str(run)!r}: no such run folder (shipped policies: "
                          f"{['pretrained/' + n for n in available]})")


def load_policy(path: str | Path, deterministic: bool = True) -> PPOPolicy:
    """The batched policy of a train.py run folder (or a shipped one, "pretrained/NAME")."""
    return PPOPolicy(path, deterministic=deterministic)
