"""Policies and checkpoints as data: weights, numbers and JSON, never pickles.

A saved model is a folder with

- `policy.pt`: the SB3 policy's `state_dict` (tensors only), read back with `torch.load(weights_only=True)`;
- `optimizer.pt` (checkpoints, for resuming): the optimizer's state_dict, read the same way;
- `normalization.npz`: VecNormalize's running statistics and settings, read with `np.load(allow_pickle=False)`;
- `manifest.json`: the format, the algorithm, the observation and action shapes, the policy's keyword
  arguments as data (layer widths, activation by name, initial log std), the timesteps, and the SHA-256 of
  each file, checked on every load.

The policy is rebuilt from the manifest (the algorithm's own MlpPolicy class) and the weights loaded into it,
so loading a run folder, a shipped or a shared policy executes nothing from the folder. SB3's own
`model.zip` (its `data` entry is cloudpickle) and `vecnormalize.pkl` are pickles: they are refused, and
`python -m agents.convert --trust-pickle SRC DST` converts a folder you trust (agents/convert.py);
agents/zoo.py reads the weights of an rl-zoo3 run's model.zip without unpickling.

An off-policy checkpoint (SAC, TD3, TQC) holds the policy (actor, critics, target critics), the optimizers
and the learned entropy coefficient, not the replay buffer: a resumed off-policy run refills its buffer.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from heliman_env.io import atomic_file

FORMAT = "heliman-policy/1"
POLICY_FILE = "policy.pt"
OPTIMIZER_FILE = "optimizer.pt"
NORMALIZATION_FILE = "normalization.npz"
MANIFEST_FILE = "manifest.json"
PICKLED_FILES = ("model.zip", "vecnormalize.pkl")
ACTIVATIONS = ("tanh", "relu", "elu")


class PolicyFileError(ValueError):
    """A policy folder is missing, damaged, pickled or from another format; the message names the file."""


POLICY_ALIASES = {"recurrent_ppo": "MlpLstmPolicy"}
"""The SB3 policy alias of each algorithm (MlpPolicy unless named here)."""
CONTRIB_ALGORITHMS = ("recurrent_ppo", "tqc")


def _algorithms() -> dict[str, Any]:
    from stable_baselines3 import A2C, PPO, SAC, TD3

    # ppo_lagrangian trains a PPO model on the cost-penalised reward (agents/lagrangian.py)
    algos: dict[str, Any] = {"ppo": PPO, "ppo_lagrangian": PPO, "a2c": A2C, "sac": SAC, "td3": TD3}
    try:
        from sb3_contrib import TQC, RecurrentPPO

        algos["tqc"] = TQC
        algos["recurrent_ppo"] = RecurrentPPO
    except ImportError:  # sb3-contrib is an optional extra
        pass
    return algos


def algorithm_class(name: str) -> Any:
    algos = _algorithms()
    if name not in algos:
        extra = " (install sb3-contrib: pip install 'heliman-gym[contrib]')" if name in CONTRIB_ALGORITHMS else ""
        raise PolicyFileError(f"algorithm {name!r}: allowed {sorted(algos)}{extra}")
    return algos[name]


def optimizers(model: Any) -> dict[str, Any]:
    """The model's optimizers by role: "policy" for the on-policy algorithms (one optimizer), "actor",
    "critic" and, with a learned entropy coefficient, "ent_coef" for the off-policy ones."""
    if getattr(model.policy, "optimizer", None) is not None:
        return {"policy": model.policy.optimizer}
    out = {"actor": model.actor.optimizer, "critic": model.critic.optimizer}
    if getattr(model, "ent_coef_optimizer", None) is not None:
        out["ent_coef"] = model.ent_coef_optimizer
    return out


def optimizer_state(model: Any) -> dict[str, Any]:
    """The optimizers' state as tensors and numbers (an on-policy model's is its one state_dict, as
    before; an off-policy model's is keyed by role, with the learned log entropy coefficient)."""
    opts = optimizers(model)
    if set(opts) == {"policy"}:
        return opts["policy"].state_dict()
    state: dict[str, Any] = {k: o.state_dict() for k, o in opts.items()}
    if getattr(model, "log_ent_coef", None) is not None:
        state["log_ent_coef"] = model.log_ent_coef.detach().clone()
    return state


def load_optimizer_state(model: Any, state: dict[str, Any], path: Path) -> None:
    """Put optimizer_state's output back into a freshly built model of the same algorithm."""
    import torch

    opts = optimizers(model)
    try:
        if set(opts) == {"policy"}:
            opts["policy"].load_state_dict(state)
            return
        for k, o in opts.items():
            o.load_state_dict(state[k])
        if "log_ent_coef" in state and getattr(model, "log_ent_coef", None) is not None:
            with torch.no_grad():
                model.log_ent_coef.copy_(state["log_ent_coef"])
    except (KeyError, ValueError, RuntimeError) as exc:
        raise PolicyFileError(f"{path}: the optimizer state does not fit the model ({type(exc).__name__}: {exc})") \
            from None


def policy_kwargs_to_torch(data: dict[str, Any]) -> dict[str, Any]:
    """The policy keyword arguments of a manifest (data) as SB3 takes them (the activation as a class)."""
    import torch

    kw = dict(data)
    act = kw.pop("activation", "tanh")
    if act not in ACTIVATIONS:
        raise PolicyFileError(f"policy activation {act!r}: allowed {list(ACTIVATIONS)}")
    kw["activation_fn"] = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU, "elu": torch.nn.ELU}[act]
    return kw


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _torch_save(obj: Any, path: Path) -> None:
    import torch

    buf = io.BytesIO()
    torch.save(obj, buf)
    with atomic_file(path) as tmp:
        tmp.write_bytes(buf.getvalue())


def _torch_load(path: Path) -> Any:
    import torch

    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # a damaged file, or one with objects beyond tensors and numbers
        raise PolicyFileError(f"{path}: not a readable weights file ({type(exc).__name__}: {exc})") from None


@dataclass
class Normalization:
    """VecNormalize's statistics as numbers: obs' = clip((obs - mean) / sqrt(var + epsilon), +-clip_obs)."""

    obs_mean: np.ndarray | None
    obs_var: np.ndarray | None
    obs_count: float
    ret_mean: float
    ret_var: float
    ret_count: float
    clip_obs: float
    clip_reward: float
    epsilon: float
    gamma: float
    norm_obs: bool
    norm_reward: bool

    @classmethod
    def of(cls, vec_normalize: Any) -> Normalization:
        v = vec_normalize
        return cls(np.asarray(v.obs_rms.mean, dtype=np.float64), np.asarray(v.obs_rms.var, dtype=np.float64),
                   float(v.obs_rms.count), float(np.asarray(v.ret_rms.mean).reshape(-1)[0]),
                   float(np.asarray(v.ret_rms.var).reshape(-1)[0]), float(v.ret_rms.count), float(v.clip_obs),
                   float(v.clip_reward), float(v.epsilon), float(v.gamma), bool(v.norm_obs), bool(v.norm_reward))

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        if not self.norm_obs or self.obs_mean is None:
            return obs
        out = (obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(out, -self.clip_obs, self.clip_obs).astype(np.float32)

    def apply_to(self, vec_normalize: Any) -> None:
        """Put these statistics into a (fresh) VecNormalize, for resuming."""
        v = vec_normalize
        if self.obs_mean is not None:
            if v.obs_rms.mean.shape != self.obs_mean.shape:
                raise PolicyFileError(f"normalization for observations of shape {self.obs_mean.shape}, the env "
                                      f"gives {v.obs_rms.mean.shape}")
            v.obs_rms.mean = self.obs_mean.copy()
            v.obs_rms.var = self.obs_var.copy()
            v.obs_rms.count = self.obs_count
        v.ret_rms.mean = np.float64(self.ret_mean)
        v.ret_rms.var = np.float64(self.ret_var)
        v.ret_rms.count = self.ret_count

    def save(self, path: Path) -> None:
        arrays = {k: np.asarray(v) for k, v in self.__dict__.items() if v is not None}
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        with atomic_file(path) as tmp:
            tmp.write_bytes(buf.getvalue())

    @classmethod
    def load(cls, path: Path) -> Normalization:
        try:
            with np.load(path, allow_pickle=False) as data:
                values = {k: data[k] for k in data.files}
        except Exception as exc:
            raise PolicyFileError(f"{path}: not a readable normalization file ({type(exc).__name__}: {exc})") from None
        fields = cls.__dataclass_fields__
        missing = [k for k in fields if k not in values and k not in ("obs_mean", "obs_var")]
        if missing:
            raise PolicyFileError(f"{path}: missing {missing}")
        kw: dict[str, Any] = {}
        for k in fields:
            if k in ("obs_mean", "obs_var"):
                kw[k] = np.asarray(values[k], dtype=np.float64) if k in values else None
            elif k in ("norm_obs", "norm_reward"):
                kw[k] = bool(values[k])
            else:
                kw[k] = float(values[k])
                if not math.isfinite(kw[k]):
                    raise PolicyFileError(f"{path}: {k} = {kw[k]} is not finite")
        for k in ("obs_mean", "obs_var"):
            if kw[k] is not None and not np.isfinite(kw[k]).all():
                raise PolicyFileError(f"{path}: {k} has non-finite entries")
        return cls(**kw)


def save_model(model: Any, folder: Path, *, algorithm: str, policy_kwargs: dict[str, Any],
               normalization: Normalization | None, with_optimizer: bool = False,
               extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """Write a model as data into `folder` (created if needed); the manifest last, with each file's hash,
    after reading every file back (a damaged write fails here, not at the next load)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    files = {POLICY_FILE: folder / POLICY_FILE}
    _torch_save(model.policy.state_dict(), files[POLICY_FILE])
    if with_optimizer:
        files[OPTIMIZER_FILE] = folder / OPTIMIZER_FILE
        _torch_save(optimizer_state(model), files[OPTIMIZER_FILE])
    if normalization is not None:
        files[NORMALIZATION_FILE] = folder / NORMALIZATION_FILE
        normalization.save(files[NORMALIZATION_FILE])
    # load test: every file reads back as what it should be
    for name, path in files.items():
        if name == NORMALIZATION_FILE:
            Normalization.load(path)
        else:
            _torch_load(path)
    manifest = {
        "format": FORMAT, "algorithm": algorithm,
        "observation_shape": list(model.observation_space.shape), "action_shape": list(model.action_space.shape),
        "policy_kwargs": policy_kwargs, "num_timesteps": int(model.num_timesteps),
        "files": {name: _sha256(path) for name, path in files.items()}, **(extra or {}),
    }
    with atomic_file(folder / MANIFEST_FILE) as tmp:
        tmp.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return manifest


def read_manifest(folder: Path, *, need: tuple[str, ...] = (POLICY_FILE,)) -> dict[str, Any]:
    """The manifest of a model folder, its files present and matching their hashes (PolicyFileError naming
    the file otherwise; a pickled SB3 folder gets the conversion hint)."""
    folder = Path(folder)
    path = folder / MANIFEST_FILE
    if not path.is_file():
        pickled = [n for n in PICKLED_FILES if (folder / n).is_file()]
        if pickled:
            raise PolicyFileError(
                f"{folder}: holds {' and '.join(pickled)}, pickles that can execute code when loaded, and no "
                f"{MANIFEST_FILE}: this release loads weights and JSON only. If you trust the folder, convert it: "
                f"python -m agents.convert --trust-pickle {folder} NEW_FOLDER")
        raise PolicyFileError(f"{folder}: no {MANIFEST_FILE} (not a saved policy or checkpoint)")
    try:
        manifest = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise PolicyFileError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise PolicyFileError(f"{path}: format {manifest.get('format') if isinstance(manifest, dict) else None!r}, "
                              f"expected {FORMAT!r}")
    files = manifest.get("files", {})
    for name in need:
        if name not in files:
            raise PolicyFileError(f"{folder}: the manifest lists no {name}")
    for name, digest in files.items():
        f = folder / name
        if not f.is_file():
            raise PolicyFileError(f"{f}: missing (listed in {MANIFEST_FILE})")
        if _sha256(f) != digest:
            raise PolicyFileError(f"{f}: damaged (its SHA-256 differs from {MANIFEST_FILE})")
    return manifest


def load_policy_module(folder: Path, manifest: dict[str, Any], device: str = "cpu") -> Any:
    """The SB3 policy (torch module) of a model folder, rebuilt from its manifest, weights loaded."""
    return build_policy(manifest, _torch_load(Path(folder) / POLICY_FILE), Path(folder) / POLICY_FILE, device)


def build_policy(spec: dict[str, Any], state: dict[str, Any], where: Path | str, device: str = "cpu") -> Any:
    """The SB3 policy of `spec` (a manifest's algorithm, observation_shape, action_shape and policy_kwargs as
    data) with the weights `state` loaded; `where` names the weights in errors."""
    import gymnasium as gym
    import torch

    cls = algorithm_class(spec["algorithm"])
    policy_cls = cls.policy_aliases[POLICY_ALIASES.get(spec["algorithm"], "MlpPolicy")]
    obs_space = gym.spaces.Box(-np.inf, np.inf, tuple(spec["observation_shape"]), dtype=np.float32)
    act_space = gym.spaces.Box(-1.0, 1.0, tuple(spec["action_shape"]), dtype=np.float32)
    kwargs = policy_kwargs_to_torch(spec.get("policy_kwargs", {}))
    try:
        policy = policy_cls(obs_space, act_space, lambda _: 0.0, **kwargs)
    except TypeError as exc:
        raise PolicyFileError(f"{where}: the policy keyword arguments {sorted(kwargs)} do not fit the "
                              f"{spec['algorithm']} policy ({exc})") from None
    try:
        policy.load_state_dict(state)
    except (RuntimeError, KeyError) as exc:
        raise PolicyFileError(f"{where}: the weights do not fit the manifest's policy ({exc})") from None
    policy.to(torch.device(device))
    policy.set_training_mode(False)
    return policy


ENV_SETTING_KEYS = ("control_period", "physics_dt", "actions", "switch_time")
"""The env settings a policy acts under (TaskCore.describe()): recorded in the manifest's "env", applied by
the benchmark harness and checked by agents.policy before a policy runs."""


def env_record(core: Any) -> dict[str, Any]:
    """What a saved policy records about the env it was trained on: "env_id", "env" (ENV_SETTING_KEYS and the
    training disturbance) and "observation" (the observation's columns)."""
    d = core.describe()
    return {"env_id": d["task"], "env": {**{k: d[k] for k in ENV_SETTING_KEYS}, "disturbance": d["disturbance"]},
            "observation": list(d["observation"])}


def restore_training(model: Any, vec_normalize: Any, folder: Path) -> int:
    """Load a checkpoint folder's weights, optimizer state and normalization into a freshly built model and
    VecNormalize; returns its timesteps."""
    manifest = read_manifest(folder, need=(POLICY_FILE, OPTIMIZER_FILE))
    loaders = ((POLICY_FILE, model.policy.load_state_dict),
               (OPTIMIZER_FILE, lambda state: load_optimizer_state(model, state, Path(folder) / OPTIMIZER_FILE)))
    for name, load in loaders:
        try:
            load(_torch_load(Path(folder) / name))
        except PolicyFileError:
            raise
        except (RuntimeError, KeyError, ValueError) as exc:  # another architecture than the config builds
            raise PolicyFileError(f"{Path(folder) / name}: does not fit the model of this run's config "
                                  f"({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})") from None
    if vec_normalize is not None:
        if NORMALIZATION_FILE not in manifest["files"]:
            raise PolicyFileError(f"{folder}: no {NORMALIZATION_FILE}: a checkpoint of a normalized run without its "
                                  "normalization would restart it from SB3's defaults")
        Normalization.load(Path(folder) / NORMALIZATION_FILE).apply_to(vec_normalize)
    model.num_timesteps = int(manifest["num_timesteps"])
    return model.num_timesteps
