"""PPO training configuration: defaults, TOML loading with validation, and the SB3 objects it builds."""

from __future__ import annotations

import math
import sys
from copy import deepcopy
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

CONFIG_DIR = Path(__file__).parent / "configs"

DEFAULTS: dict[str, dict[str, Any]] = {
    "env": {"disturbance": "mixed", "control_period": 0.5, "actions": "full"},
    "ppo": {
        "learning_rate": 3e-4, "n_steps": 256, "batch_size": 4096, "n_epochs": 5, "gamma": 0.99,
        "gae_lambda": 0.95, "clip_range": 0.2, "ent_coef": 0.0, "vf_coef": 0.5, "max_grad_norm": 0.5,
        "log_std_init": -1.0, "net_arch": [128, 128], "activation": "tanh",
    },
    "normalize": {"norm_obs": True, "norm_reward": True, "clip_obs": 10.0, "gamma": 0.99},
    "eval": {"freq": 163840, "episodes": 32},
    "checkpoint": {"freq": 655360},
    "agent": {"base": "none", "correction": "additive", "residual_scale": 0.5, "peak_force_weight": 0.0,
              "critic_warmup_steps": 0},
    "curriculum": {"enabled": False, "start_scale": 0.2, "step": 0.1, "success_rate": 0.5, "window": 200},
}  # fmt: skip

_KINDS: dict[str, dict[str, tuple[type, ...]]] = {
    "env": {"disturbance": (str,), "control_period": (float, int), "actions": (str,)},
    "ppo": {"learning_rate": (float, int), "n_steps": (int,), "batch_size": (int,), "n_epochs": (int,),
            "gamma": (float,), "gae_lambda": (float,), "clip_range": (float,), "ent_coef": (float, int),
            "vf_coef": (float, int), "max_grad_norm": (float, int), "log_std_init": (float, int),
            "net_arch": (list,), "activation": (str,)},
    "normalize": {"norm_obs": (bool,), "norm_reward": (bool,), "clip_obs": (float, int), "gamma": (float,)},
    "eval": {"freq": (int,), "episodes": (int,)},
    "checkpoint": {"freq": (int,)},
    "agent": {"base": (str,), "correction": (str,), "residual_scale": (float, int), "peak_force_weight": (float, int),
              "critic_warmup_steps": (int,)},
    "curriculum": {"enabled": (bool,), "start_scale": (float, int), "step": (float, int), "success_rate": (float,),
                   "window": (int,)},
}  # fmt: skip
ACTIVATIONS = ("tanh", "relu", "elu")


class ConfigError(ValueError):
    """A training config is invalid; the message names the file, the key, the value and what is allowed."""


def default_config_path(task: str) -> Path:
    return CONFIG_DIR / f"{task}.toml"


def load_config(path: str | Path | None, task: str) -> dict[str, Any]:
    """The resolved config: defaults overlaid with the file (agents/configs/TASK.toml if None; the defaults
    alone for a registered task without one)."""
    from heliman_env.envs.registry import task_names

    if task not in task_names():
        raise ConfigError(f"--task {task!r}: allowed {task_names()}")
    if path is None and not default_config_path(task).is_file():
        return resolve_config({}, f"the defaults of agents/config.py (no {default_config_path(task).name})")
    path = Path(path) if path is not None else default_config_path(task)
    if not path.is_file():
        raise ConfigError(f"--config {str(path)!r}: file does not exist")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    return resolve_config(data, str(path))


def load_run_config(run: str | Path, task: str) -> dict[str, Any]:
    """The resolved config a train.py run folder was made with (its config.json), for --resume."""
    import json

    path = Path(run) / "config.json"
    if not path.is_file():
        raise ConfigError(f"--resume: {str(path)!r} does not exist: give --config")
    data = json.loads(path.read_text())
    if data.get("task", task) != task:
        raise ConfigError(f"--task {task!r}: the run in {str(run)!r} was trained for task {data['task']!r}")
    cfg = resolve_config({k: v for k, v in data.items() if k in _KINDS}, str(path))
    cfg["source"] = data.get("source", str(path))
    return cfg


def resolve_config(data: dict[str, Any], src: str) -> dict[str, Any]:
    """Defaults overlaid with `data` (sections of keys), each key and value checked; `src` names the origin
    in the error messages."""
    path = src
    cfg = deepcopy(DEFAULTS)
    for section, values in data.items():
        if section not in _KINDS:
            raise ConfigError(f"{path}: unknown section [{section}]; allowed: {', '.join(_KINDS)}")
        if not isinstance(values, dict):
            raise ConfigError(f"{path}: [{section}] must be a table")
        for key, value in values.items():
            if key not in _KINDS[section]:
                raise ConfigError(f"{path}: unknown key {section}.{key}; allowed: {', '.join(_KINDS[section])}")
            kinds = _KINDS[section][key]
            if (isinstance(value, bool) and bool not in kinds) or not isinstance(value, kinds):
                expected = " or ".join(k.__name__ for k in kinds)
                raise ConfigError(f"{path}: {section}.{key} = {value!r}: expected {expected}")
            cfg[section][key] = value
    _validate(cfg, str(path))
    cfg["source"] = str(path)
    return cfg


def _validate(cfg: dict[str, Any], src: str) -> None:
    p = cfg["ppo"]
    positive = [("ppo", "learning_rate"), ("ppo", "n_steps"), ("ppo", "batch_size"), ("ppo", "n_epochs"),
                ("ppo", "clip_range"), ("eval", "freq"), ("eval", "episodes"), ("checkpoint", "freq"),
                ("env", "control_period")]
    for section, key in positive:
        v = cfg[section][key]
        if not (math.isfinite(v) and v > 0):
            raise ConfigError(f"{src}: {section}.{key} = {v!r}: must be positive")
    for key in ("gamma", "gae_lambda"):
        if not 0.0 < p[key] <= 1.0:
            raise ConfigError(f"{src}: ppo.{key} = {p[key]!r}: must be in (0, 1]")
    a = cfg["agent"]
    from .residual import check_settings

    try:
        check_settings(a["base"], a["correction"], a["residual_scale"], a["peak_force_weight"])
    except ValueError as exc:
        raise ConfigError(f"{src}: {exc}") from None
    if a["critic_warmup_steps"] < 0:
        raise ConfigError(f"{src}: agent.critic_warmup_steps = {a['critic_warmup_steps']!r}: must be >= 0")
    c = cfg["curriculum"]
    for key in ("start_scale", "step", "success_rate"):
        if not 0.0 < c[key] <= 1.0:
            raise ConfigError(f"{src}: curriculum.{key} = {c[key]!r}: must be in (0, 1]")
    if c["window"] < 1:
        raise ConfigError(f"{src}: curriculum.window = {c['window']!r}: must be at least 1")
    if p["activation"] not in ACTIVATIONS:
        raise ConfigError(f"{src}: ppo.activation = {p['activation']!r}: allowed {list(ACTIVATIONS)}")
    if not p["net_arch"] or not all(isinstance(n, int) and n > 0 for n in p["net_arch"]):
        raise ConfigError(f"{src}: ppo.net_arch = {p['net_arch']!r}: a list of positive layer widths")


def policy_kwargs_data(cfg: dict[str, Any]) -> dict[str, Any]:
    """The policy's keyword arguments as data, for a saved model's manifest (agents/checkpoint.py)."""
    p = cfg["ppo"]
    return {"net_arch": {"pi": list(p["net_arch"]), "vf": list(p["net_arch"])}, "activation": p["activation"],
            "log_std_init": float(p["log_std_init"])}


def ppo_kwargs(cfg: dict[str, Any], n_envs: int) -> dict[str, Any]:
    """Keyword arguments for stable_baselines3.PPO from the resolved config."""
    import torch

    p = dict(cfg["ppo"])
    act = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU, "elu": torch.nn.ELU}[p.pop("activation")]
    arch = p.pop("net_arch")
    log_std = p.pop("log_std_init")
    rollout = p["n_steps"] * n_envs
    if rollout % p["batch_size"] != 0 and p["batch_size"] > rollout:
        raise ConfigError(f"ppo.batch_size = {p['batch_size']} exceeds the rollout n_steps x n_envs = "
                          f"{p['n_steps']} x {n_envs} = {rollout}: use more --n-envs or a config with "
                          f"ppo.batch_size <= {rollout}")
    p["policy_kwargs"] = {"net_arch": {"pi": list(arch), "vf": list(arch)}, "activation_fn": act,
                          "log_std_init": float(log_std)}
    return p
