"""A trained run as a batched controller for the benchmark harness and the simulator, loaded as data
(agents/checkpoint.py: weights, normalization numbers and JSON; agents/zoo.py for rl-zoo3 run folders;
nothing from the folder is executed or unpickled).

Two controller names: "ppo:RUN" (kept from earlier releases: a train.py run folder of any algorithm, the
algorithm read from its manifest) and "sb3:ALGO:RUN" (ALGO one of ppo, a2c, recurrent_ppo, sac, td3, tqc;
RUN a train.py run folder or an rl-zoo3 run folder `logs/ALGO/ENV_ID`, its algorithm checked against
ALGO). The policy carries the env settings it was trained under (`env_settings`: control period, physics
step, action set, switch time), which the benchmark harness applies; `setup(env)` refuses an env whose
task version, observation columns or settings differ from the policy's.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np

from heliman_env.controllers import Controller
from heliman_env.model.params import finite_number, short_repr
from heliman_env.model.params.schema import read_json_file

from .checkpoint import (
    ENV_SETTING_KEYS,
    NORMALIZATION_FILE,
    Normalization,
    PolicyFileError,
    build_policy,
    check_env_record,
    load_policy_module,
    read_manifest,
)
from .residual import AgentStructure, ResidualVectorEnv, check_settings

CONFIG_FILE = "config.json"
SB3_ALGORITHMS = ("ppo", "a2c", "recurrent_ppo", "sac", "td3", "tqc")


class PPOPolicy(Controller):
    """`policy(obs, info) -> actions` for N envs at once: the saved observation normalisation, then the
    policy's deterministic action (or sampled, with deterministic=False), clipped to [-1, 1]. A run trained
    with an agent structure (`[agent]` in its config: a base controller that the policy corrects, the
    running peak force in the observation) is evaluated through the same wrapper (agents.residual); a
    recurrent policy keeps its LSTM state per env, cleared by `reset(mask)`.

    Registered as the controller "ppo:RUN" (RUN: a run folder, or a name under agents/pretrained: see
    `resolve_run`). The algorithm is the manifest's, so a run of any algorithm train.py trains loads the
    same way; `algo` (as "sb3:ALGO:RUN" gives it) requires that algorithm, and also reads rl-zoo3 runs."""

    action_mode = "velocity"
    takes_argument = True

    def __init__(self, run: str | Path, deterministic: bool = True, device: str = "cpu",
                 algo: str | None = None) -> None:
        from .zoo import is_zoo_run

        folder = resolve_run(run)
        self.run = folder
        self.deterministic = deterministic
        self.name = f"sb3:{algo}:{run}" if algo else f"ppo:{run}"
        self.config: dict[str, Any] = {}
        self.normalize: Normalization | None = None
        self.observation_columns: list[str] | None = None
        if not (folder / "manifest.json").is_file() and is_zoo_run(folder):
            self._load_zoo(folder, device)
        else:
            self._load_project(folder, device)
        if algo is not None and algo != self.algorithm:
            raise PolicyFileError(f"{self.name}: {folder} holds a {self.algorithm!r} policy, not {algo!r} "
                                  f"(use sb3:{self.algorithm}:{run})")
        self.actions = self.env_settings.get("actions", "full")
        self.structure = AgentStructure.from_config(self.config)
        self.recurrent = self.algorithm == "recurrent_ppo"
        self._lstm_state: Any = None
        self._episode_start: np.ndarray | None = None

    def _load_project(self, folder: Path, device: str) -> None:
        """A train.py run folder (or a converted one): manifest.json, policy.pt, normalization.npz."""
        self.manifest = read_manifest(folder)
        self.algorithm = str(self.manifest["algorithm"])
        if (folder / CONFIG_FILE).is_file():  # read and checked before any weights are built
            self.config = read_run_config(folder / CONFIG_FILE)
        self.trained_env_id = self.manifest.get("env_id") or self.config.get("env_id")
        # the manifest's env record (this release on); older runs: the [env] table of config.json
        recorded = self.manifest.get("env") or self.config.get("env") or {}
        self.env_settings = {k: recorded[k] for k in ENV_SETTING_KEYS if k in recorded}
        check_env_settings(self.env_settings, self.trained_env_id, f"{folder}: env")
        self.policy = load_policy_module(folder, self.manifest, device)
        if NORMALIZATION_FILE in self.manifest["files"]:
            self.normalize = Normalization.load(folder / NORMALIZATION_FILE)
            if self.normalize.obs_mean is not None and self.normalize.obs_mean.shape != tuple(
                    self.manifest["observation_shape"]):
                raise PolicyFileError(f"{folder / NORMALIZATION_FILE}: normalises observations of shape "
                                      f"{self.normalize.obs_mean.shape}, the policy takes "
                                      f"{tuple(self.manifest['observation_shape'])}")
        self.observation_columns = self.manifest.get("observation")
        if not recorded:
            warnings.warn(f"{folder}: no env settings recorded; assuming the task's defaults", stacklevel=3)

    def _load_zoo(self, folder: Path, device: str) -> None:
        """An rl-zoo3 run folder: weights from the model zip, settings from its yaml files (agents/zoo.py)."""
        from .zoo import load_zoo_weights, read_zoo_run

        run = read_zoo_run(folder)
        self.algorithm = run.algorithm
        spec = {"algorithm": run.algorithm, "observation_shape": list(run.observation_shape),
                "action_shape": list(run.action_shape), "policy_kwargs": run.policy_kwargs}
        self.policy = build_policy(spec, load_zoo_weights(run), f"{run.model_zip}:policy.pth", device)
        self.manifest = {**spec, "files": {}, "env_id": run.env_id, "num_timesteps": run.num_timesteps,
                         "source": "rl-zoo3", "model": str(run.model_zip)}
        self.trained_env_id = run.env_id
        recorded = run.env_kwargs or {}
        unknown = sorted(set(recorded) - {*ENV_SETTING_KEYS, "disturbance", "conditions", "randomisation",
                                          "reward_weights", "max_episode_steps"})
        if unknown:
            raise PolicyFileError(f"{folder}: env_kwargs {unknown} cannot be reproduced by the benchmark harness")
        self.env_settings = {k: recorded[k] for k in ENV_SETTING_KEYS if k in recorded}
        check_env_settings(self.env_settings, self.trained_env_id, f"{run.params_dir / 'config.yml'}: env_kwargs")
        if run.env_kwargs is None:
            warnings.warn(f"{folder}: the rl-zoo3 run records no env_kwargs; assuming the task's defaults",
                          stacklevel=3)

    def setup(self, env: Any) -> None:
        super().setup(env)
        self.wrapper = ResidualVectorEnv(env, self.structure) if self.structure.active else None
        self.check_env(env)
        self._lstm_state = None
        self._episode_start = np.ones(self.num_envs, dtype=bool)

    def check_env(self, env: Any) -> None:
        """Refuse an env the policy was not trained for: another task or task version, other observation
        columns or shape, other env settings (ValueError listing each difference)."""
        core = env.unwrapped.core
        here = core.describe()
        problems = []
        if self.trained_env_id and self.trained_env_id != here["task"]:
            problems.append(f"trained on {self.trained_env_id}, the env is {here['task']}")
        expected = tuple(self.manifest["observation_shape"])
        got = (self.wrapper or env).single_observation_space.shape
        if expected != got:
            problems.append(f"it takes observations of shape {expected}, the env gives {got}")
        elif self.observation_columns is not None and list(self.observation_columns) != list(here["observation"]):
            problems.append("the observation's columns differ from the env's")
        for key, value in self.env_settings.items():
            if here[key] != value and not (isinstance(value, float) and abs(here[key] - value) < 1e-12):
                problems.append(f"{key} {value!r} in training, {here[key]!r} in this env")
        if problems:
            raise PolicyFileError(f"{self.name}: " + "; ".join(problems))

    def reset(self, mask: np.ndarray | None = None) -> None:
        """Clear the agent structure's memory (base controller, running peak) and the recurrent state of the
        envs in mask."""
        if getattr(self, "wrapper", None) is not None:
            self.structure.reset(mask)
        if self._episode_start is not None:
            self._episode_start[slice(None) if mask is None else np.asarray(mask, dtype=bool)] = True

    def act(self, obs: np.ndarray, info: dict[str, Any] | None = None) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float32)
        wrapper = getattr(self, "wrapper", None)
        if wrapper is not None:
            if info is None or "probe_force_magnitude" not in info:
                raise ValueError(f"{self.name}: this policy needs the env's info arrays (probe_force_magnitude)")
            x = wrapper.policy_observation(x, info)
        if self.normalize is not None:
            x = self.normalize.normalize_obs(x)
        if self.recurrent:
            starts = self._episode_start if self._episode_start is not None else np.ones(len(x), dtype=bool)
            actions, self._lstm_state = self._predict_recurrent(x, starts)
            self._episode_start = np.zeros(len(x), dtype=bool)
        else:
            actions = self._predict(x)
        actions = np.clip(actions, -1.0, 1.0).astype(np.float32)
        return wrapper.env_actions(actions) if wrapper is not None else actions

    def _blocks(self, n: int) -> range:
        return range(0, n, BLOCK)

    def _predict(self, x: np.ndarray) -> np.ndarray:
        """The policy's actions for the rows of x, BLOCK rows at a time (the last block padded with zeros):
        torch's matrix products pick their kernels by the number of rows, so every row goes through the
        same kernels, and gets the same action bit for bit, whatever the batch it comes in."""
        out = []
        for i in self._blocks(len(x)):
            block = pad_rows(x[i : i + BLOCK])
            actions, _ = self.policy.predict(block, deterministic=self.deterministic)
            out.append(actions[: min(BLOCK, len(x) - i)])
        return np.concatenate(out) if out else np.zeros((0, *self.manifest["action_shape"]), dtype=np.float32)

    def _predict_recurrent(self, x: np.ndarray, starts: np.ndarray) -> tuple[np.ndarray, Any]:
        """_predict for a recurrent policy: its LSTM states (layers, envs, hidden) split and padded the same
        way (the padded rows start episodes)."""
        n = len(x)
        state = self._lstm_state
        out, states = [], []
        for i in self._blocks(n):
            k = min(BLOCK, n - i)
            block_state = None if state is None else tuple(pad_rows(s[:, i : i + k], axis=1) for s in state)
            block_starts = np.ones(BLOCK, dtype=bool)
            block_starts[:k] = starts[i : i + k]
            actions, new = self.policy.predict(pad_rows(x[i : i + k]), state=block_state, episode_start=block_starts,
                                               deterministic=self.deterministic)
            out.append(actions[:k])
            states.append(tuple(s[:, :k] for s in new))
        joined = tuple(np.concatenate([s[j] for s in states], axis=1) for j in range(2)) if states else None
        return np.concatenate(out), joined

    def __call__(self, obs: np.ndarray, info: dict[str, Any] | None = None) -> np.ndarray:
        return self.act(obs, info)

    def describe(self) -> dict[str, Any]:
        return {"run": str(self.run), "algorithm": self.algorithm, "deterministic": self.deterministic,
                "env_settings": dict(self.env_settings), **self.structure.describe()}


BLOCK = 128
"""Rows of one forward pass of a policy (agents.policy.PPOPolicy): a batch is evaluated in blocks of this
many rows, the last one padded, so that its actions do not depend on the batch size (docs/distributed.md).
128 holds the bench's default batch of 100 in one pass (as fast as before); a batch of 1 to 3 envs pays for
the padding (a bench run at batch size 3 about a third slower)."""


def pad_rows(a: np.ndarray, axis: int = 0) -> np.ndarray:
    """`a` padded with zeros to BLOCK rows along `axis`."""
    missing = BLOCK - a.shape[axis]
    if missing <= 0:
        return a
    shape = list(a.shape)
    shape[axis] = missing
    return np.concatenate([a, np.zeros(shape, dtype=a.dtype)], axis=axis)


class SB3Policy(PPOPolicy):
    """The controller "sb3:ALGO:RUN": PPOPolicy of the run RUN, whose algorithm must be ALGO (a train.py
    run folder, or an rl-zoo3 run folder such as logs/sac/HeliMan-Traverse-v1_1)."""

    def __init__(self, spec: str, deterministic: bool = True, device: str = "cpu") -> None:
        algo, sep, run = str(spec).partition(":")
        if not sep or not run:
            raise PolicyFileError(f"controller sb3:{spec}: expected sb3:ALGO:RUN, ALGO one of {list(SB3_ALGORITHMS)}")
        if algo not in SB3_ALGORITHMS:
            raise PolicyFileError(f"controller sb3:{spec}: algorithm {algo!r}: allowed {list(SB3_ALGORITHMS)}")
        super().__init__(run, deterministic=deterministic, device=device, algo=algo)


def read_run_config(path: Path) -> dict[str, Any]:
    """A policy folder's config.json, as far as loading the policy reads it: an object whose `[agent]`
    structure passes the training config's checks (agents.residual.check_settings: the base controller a
    registered name that takes no argument, so a folder cannot name a policy, itself included) and whose
    `[env]` record holds plain settings."""
    config = read_json_file(path, "run config", PolicyFileError)
    if not isinstance(config, dict):
        raise PolicyFileError(f"{path}: not a run config (a JSON object)")
    agent = config.get("agent", {})
    if not isinstance(agent, dict):
        raise PolicyFileError(f"{path}: agent = {short_repr(agent)}: expected an object")
    settings = {"base": "none", "correction": "additive", "residual_scale": 0.5, "peak_force_weight": 0.0, **agent}
    try:
        if not all(isinstance(settings[k], str) for k in ("base", "correction")) or not all(
                finite_number(settings[k]) is not None for k in ("residual_scale", "peak_force_weight")):
            raise ValueError(f"agent = {short_repr(agent)}: base and correction names, residual_scale and "
                             "peak_force_weight numbers")
        check_settings(settings["base"], settings["correction"], settings["residual_scale"],
                       settings["peak_force_weight"])
    except ValueError as exc:
        raise PolicyFileError(f"{path}: {exc}") from None
    if "env" in config:
        check_env_record(config["env"], f"{path}: env")
    return config


def check_env_settings(settings: dict[str, Any], env_id: Any, where: str) -> None:
    """The env settings a policy carries, which the harness applies (ENV_SETTING_KEYS): positive seconds
    and names (check_env_record), and a control period shorter than the episode of the task it was trained on
    (a registered env id)."""
    from heliman_env.envs.registry import TASKS

    check_env_record(settings, where)
    task = TASKS.get(env_id) if isinstance(env_id, str) else None
    period = settings.get("control_period")
    if task is not None and period is not None and not period < task.episode_time:
        raise PolicyFileError(f"{where}.control_period = {short_repr(period)}: must be shorter than the {task.name} "
                              f"episode ({task.episode_time:g} s)")


PRETRAINED = Path(__file__).resolve().parent / "pretrained"


def resolve_run(run: str | Path) -> Path:
    """A run folder: a path, or "pretrained/NAME" (or NAME) for a policy shipped in agents/pretrained (found
    from any working directory, as package data)."""
    p = Path(run)
    if p.is_dir() or (p.is_file() and p.suffix == ".zip"):  # a run folder, or an rl-zoo3 model zip in one
        return p
    name = str(run).removeprefix("pretrained/")
    shipped = PRETRAINED / name
    if shipped.is_dir():
        return shipped
    available = sorted(d.name for d in PRETRAINED.iterdir() if d.is_dir()) if PRETRAINED.is_dir() else []
    raise PolicyFileError(f"policy {str(run)!r}: no such run folder (shipped policies: "
                          f"{['pretrained/' + n for n in available]})")


def load_policy(path: str | Path, deterministic: bool = True, algo: str | None = None) -> PPOPolicy:
    """The batched policy of a run folder (train.py's, a shipped one "pretrained/NAME", or with `algo` an
    rl-zoo3 run folder)."""
    return PPOPolicy(path, deterministic=deterministic, algo=algo)
