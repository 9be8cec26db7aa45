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
import itertools
import json
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from heliman_env.errors import HeliManInputError
from heliman_env.io import atomic_file
from heliman_env.model.params import finite_number, short_repr
from heliman_env.model.params.schema import key_text, read_json_file

FORMAT = "heliman-policy/1"
POLICY_FILE = "policy.pt"
OPTIMIZER_FILE = "optimizer.pt"
NORMALIZATION_FILE = "normalization.npz"
MANIFEST_FILE = "manifest.json"
PICKLED_FILES = ("model.zip", "vecnormalize.pkl")
ACTIVATIONS = ("tanh", "relu", "elu")


class PolicyFileError(HeliManInputError):
    """A policy folder is missing, damaged, pickled or from another format; the message names the file."""


MAX_FILE_BYTES = 256 * 2**20
"""Largest file a policy folder lists (policy.pt, optimizer.pt, normalization.npz), 256 MiB: the shipped
policies' weights are 0.1 MB, an off-policy checkpoint of 256-wide networks with its optimizers about 10 MB."""
MAX_TIMESTEPS = 10**15
"""Largest `num_timesteps` a manifest may record (a billion times the shipped policies' 2 M)."""
SETTINGS_KINDS = {"control_period": "seconds", "physics_dt": "seconds", "switch_time": "seconds",
                  "actions": "name", "disturbance": "name"}
"""The env record of a manifest: what each entry must be."""
KNOWN_FILES = (POLICY_FILE, OPTIMIZER_FILE, NORMALIZATION_FILE)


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


POLICY_KWARGS = ("activation", "net_arch", "log_std_init", "ortho_init", "squash_output", "use_expln", "full_std",
                 "use_sde", "share_features_extractor", "n_quantiles", "n_critics", "lstm_hidden_size",
                 "n_lstm_layers", "shared_lstm", "enable_critic_lstm", "normalize_images")
"""The policy keyword arguments a manifest (or an rl-zoo3 zip, agents/zoo.py) may give, as data."""
_FLAG_KWARGS = ("ortho_init", "squash_output", "use_expln", "full_std", "use_sde", "share_features_extractor",
                "shared_lstm", "enable_critic_lstm", "normalize_images")


def _count(value: Any, where: str, key: str, low: int, high: int, why: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise PolicyFileError(f"{where}: {key} = {short_repr(value)}: expected an integer from {low} to {high} "
                              f"({why})")
    return value


def check_spec(spec: dict[str, Any], where: Path | str) -> None:
    """The policy a manifest (or an rl-zoo3 run) describes, checked before anything is built from it: a known
    algorithm, one-dimensional observation and action shapes and the policy's keyword arguments as data, each
    size within its bound (agents/config.py: MAX_OBSERVATION, MAX_ACTIONS, MAX_LAYERS, MAX_LAYER_WIDTH, ...),
    so that a shared folder cannot make the loader allocate without limit (PolicyFileError naming `where`)."""
    from .config import (
        ALGORITHMS,
        MAX_ACTIONS,
        MAX_CRITICS,
        MAX_LAYER_WIDTH,
        MAX_LAYERS,
        MAX_LSTM_LAYERS,
        MAX_OBSERVATION,
        MAX_QUANTILES,
    )

    algo = spec.get("algorithm")
    if not isinstance(algo, str) or algo not in ALGORITHMS:
        raise PolicyFileError(f"{where}: algorithm = {short_repr(algo)}: allowed {list(ALGORITHMS)}")
    for key, bound in (("observation_shape", MAX_OBSERVATION), ("action_shape", MAX_ACTIONS)):
        shape = spec.get(key)
        if not isinstance(shape, (list, tuple)) or len(shape) != 1:
            raise PolicyFileError(f"{where}: {key} = {short_repr(shape)}: expected [N], one dimension")
        _count(shape[0], where, f"{key}[0]", 1, bound, "the bound of agents/config.py")
    kw = spec.get("policy_kwargs", {})
    if not isinstance(kw, dict):
        raise PolicyFileError(f"{where}: policy_kwargs = {short_repr(kw)}: expected an object")
    unknown = sorted((k for k in kw if k not in POLICY_KWARGS), key=str)
    if unknown:
        raise PolicyFileError(f"{where}: policy_kwargs {key_text(unknown[0])}: allowed {list(POLICY_KWARGS)}")
    arch = kw.get("net_arch", [])
    nets = arch if isinstance(arch, dict) else {"net_arch": arch}
    if isinstance(arch, dict) and not set(arch) <= {"pi", "vf", "qf"}:
        raise PolicyFileError(f"{where}: policy_kwargs.net_arch = {short_repr(arch)}: a list of layer widths or "
                              "an object of pi, vf (and qf) lists")
    for name, widths in nets.items():
        label = "policy_kwargs.net_arch" + ("" if name == "net_arch" else f".{name}")
        if not isinstance(widths, list) or len(widths) > MAX_LAYERS:
            raise PolicyFileError(f"{where}: {label} = {short_repr(widths)}: a list of at most {MAX_LAYERS} layer "
                                  "widths")
        for k, width in enumerate(widths):
            _count(width, where, f"{label}[{k}]", 1, MAX_LAYER_WIDTH, "the bound of agents/config.py")
    for key, low, high in (("lstm_hidden_size", 1, MAX_LAYER_WIDTH), ("n_lstm_layers", 1, MAX_LSTM_LAYERS),
                           ("n_critics", 1, MAX_CRITICS), ("n_quantiles", 1, MAX_QUANTILES)):
        if key in kw:
            _count(kw[key], where, f"policy_kwargs.{key}", low, high, "the bound of agents/config.py")
    if "log_std_init" in kw and (finite_number(kw["log_std_init"]) is None or abs(kw["log_std_init"]) > 20):
        raise PolicyFileError(f"{where}: policy_kwargs.log_std_init = {short_repr(kw['log_std_init'])}: a number "
                              "within +-20")
    for key in _FLAG_KWARGS:
        if key in kw and not isinstance(kw[key], bool):
            raise PolicyFileError(f"{where}: policy_kwargs.{key} = {short_repr(kw[key])}: expected true or false")


def implied_parameters(spec: dict[str, Any]) -> int:
    """A lower bound of the weights the policy of `spec` holds: its networks' layers (obs -> widths, the
    critics' (obs + action) -> widths each) and LSTM, which the weights file must hold too."""
    obs, act = int(spec["observation_shape"][0]), int(spec["action_shape"][0])
    kw = spec.get("policy_kwargs", {})
    arch = kw.get("net_arch", [])

    def chain(first: int, widths: list[int]) -> int:
        sizes = [first, *widths]
        return sum(a * b for a, b in itertools.pairwise(sizes))

    on_policy = spec["algorithm"] in ("ppo", "a2c", "recurrent_ppo")
    lstm = int(kw.get("lstm_hidden_size", 0) or 0) if spec["algorithm"] == "recurrent_ppo" else 0
    first = lstm or obs
    total = 4 * lstm * (obs + lstm) * int(kw.get("n_lstm_layers", 1)) if lstm else 0
    if isinstance(arch, dict):
        total += chain(first, arch.get("pi", [])) + chain(first, arch.get("vf", []))
        if not on_policy:
            total += int(kw.get("n_critics", 2)) * chain(obs + act, arch.get("qf", []))
    else:
        total += chain(first, arch) * (1 if on_policy else 1 + int(kw.get("n_critics", 2)))
    return total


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
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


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


MAX_NORMALIZATION_BYTES = 2**20
"""The arrays of a normalization.npz, uncompressed: 1 MiB (4096 observation columns' means and variances take
64 KiB)."""


def read_npz(path: Path, max_bytes: int, what: str, error: type[Exception]) -> dict[str, np.ndarray]:
    """The arrays of an .npz file, read with `allow_pickle=False` (object arrays refused) after checking
    their uncompressed size (at most `max_bytes` in all: a file that inflates without limit is refused
    unread); `error` naming the file otherwise."""
    try:
        with zipfile.ZipFile(path) as zf:
            size = sum(info.file_size for info in zf.infolist())
        if size > max_bytes:
            raise error(f"{path}: {size} bytes of arrays: a {what} holds at most {max_bytes}")
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except error:
        raise
    except Exception as exc:  # not a zip, a damaged member, an object array, ...
        raise error(f"{path}: not a readable {what} ({type(exc).__name__}: {str(exc)[:200]})") from None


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
        values = read_npz(path, MAX_NORMALIZATION_BYTES, "normalization file", PolicyFileError)
        fields = cls.__dataclass_fields__
        missing = [k for k in fields if k not in values and k not in ("obs_mean", "obs_var")]
        if missing:
            raise PolicyFileError(f"{path}: missing {missing}")
        kw: dict[str, Any] = {}
        for k in fields:
            if k in values and (values[k].dtype.kind not in "biuf" or (k not in ("obs_mean", "obs_var")
                                                                       and values[k].size != 1)):
                raise PolicyFileError(f"{path}: {k} is {values[k].dtype} of shape {values[k].shape}: expected "
                                      + ("a vector of numbers" if k in ("obs_mean", "obs_var") else "one number"))
            if k in ("obs_mean", "obs_var"):
                kw[k] = np.asarray(values[k], dtype=np.float64) if k in values else None
            elif k in ("norm_obs", "norm_reward"):
                kw[k] = bool(values[k].reshape(()))
            else:
                kw[k] = float(values[k].reshape(()))
                if not math.isfinite(kw[k]):
                    raise PolicyFileError(f"{path}: {k} = {kw[k]} is not finite")
        for k in ("obs_mean", "obs_var"):
            if kw[k] is not None and not np.isfinite(kw[k]).all():
                raise PolicyFileError(f"{path}: {k} has non-finite entries")
        mean, var = kw["obs_mean"], kw["obs_var"]
        if (mean is None) != (var is None) or (mean is not None and (mean.ndim != 1 or mean.shape != var.shape)):
            raise PolicyFileError(f"{path}: obs_mean and obs_var must be two vectors of one length")
        if (var is not None and (var < 0).any()) or kw["ret_var"] < 0:
            raise PolicyFileError(f"{path}: a variance is negative")
        if kw["epsilon"] <= 0 or kw["clip_obs"] <= 0:
            raise PolicyFileError(f"{path}: epsilon and clip_obs must be positive")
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
    """The manifest of a model folder, checked (check_manifest), its files present in the folder itself and
    matching their hashes (PolicyFileError naming the file otherwise; a pickled SB3 folder gets the
    conversion hint)."""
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
    manifest = read_json_file(path, "policy manifest", PolicyFileError)
    check_manifest(manifest, path)
    files = manifest["files"]
    for name in need:
        if name not in files:
            raise PolicyFileError(f"{folder}: the manifest lists no {name}")
    for name, digest in files.items():
        f = folder / name
        if f.is_symlink() or not f.is_file():
            raise PolicyFileError(f"{f}: missing (listed in {MANIFEST_FILE}; a policy folder holds its files "
                                  "itself, not links to them)")
        size = f.stat().st_size
        if size > MAX_FILE_BYTES:
            raise PolicyFileError(f"{f}: {size} bytes: a policy folder's file is at most {MAX_FILE_BYTES} bytes")
        if _sha256(f) != digest:
            raise PolicyFileError(f"{f}: damaged (its SHA-256 differs from {MANIFEST_FILE})")
    return manifest


def check_manifest(manifest: Any, path: Path | str) -> None:
    """Every entry of a manifest that the loader uses, checked (the hashes cover the files, not these):
    the format, the files (names of KNOWN_FILES, each with a SHA-256 in hex), the policy (check_spec), the
    timesteps, the env record (positive finite seconds, names) and the observation's columns."""
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise PolicyFileError(f"{path}: format {manifest.get('format') if isinstance(manifest, dict) else None!r}, "
                              f"expected {FORMAT!r}")
    files = manifest.get("files")
    if not isinstance(files, dict) or not files:
        raise PolicyFileError(f"{path}: files = {short_repr(files)}: expected an object of file name: SHA-256")
    for name, digest in files.items():
        if name not in KNOWN_FILES:
            raise PolicyFileError(f"{path}: files lists {short_repr(name)}: a policy folder holds only "
                                  f"{list(KNOWN_FILES)}, each in the folder itself")
        if not (isinstance(digest, str) and len(digest) == 64 and all(c in "0123456789abcdef" for c in digest)):
            raise PolicyFileError(f"{path}: files.{name} = {short_repr(digest)}: expected a SHA-256 in hex")
    check_spec(manifest, path)
    steps = manifest.get("num_timesteps")
    if isinstance(steps, bool) or not isinstance(steps, int) or not 0 <= steps <= MAX_TIMESTEPS:
        raise PolicyFileError(f"{path}: num_timesteps = {short_repr(steps)}: expected an integer from 0 to "
                              f"{MAX_TIMESTEPS}")
    check_env_record(manifest.get("env", {}), f"{path}: env")
    for key in ("env_id", "task"):
        if key in manifest and not isinstance(manifest[key], str):
            raise PolicyFileError(f"{path}: {key} = {short_repr(manifest[key])}: expected a name")
    columns = manifest.get("observation")  # the env's columns (an agent structure adds its own to them)
    if columns is not None and (not isinstance(columns, list) or len(columns) > manifest["observation_shape"][0]
                                or not all(isinstance(c, str) for c in columns)):
        raise PolicyFileError(f"{path}: observation = {short_repr(columns)}: expected the names of the env's "
                              f"observation columns (at most {manifest['observation_shape'][0]})")


def check_env_record(record: Any, where: str) -> dict[str, Any]:
    """The env settings a policy records (its manifest's `env`, an older run's config.json `[env]`): an
    object whose known entries are positive finite seconds or names (SETTINGS_KINDS); other entries (a
    training config's) are left to the env's own checks."""
    if not isinstance(record, dict):
        raise PolicyFileError(f"{where} = {short_repr(record)}: expected an object of env settings")
    for key, kind in SETTINGS_KINDS.items():
        if key not in record:
            continue
        value = record[key]
        ok = (finite_number(value) is not None and value > 0) if kind == "seconds" else isinstance(value, str)
        if not ok:
            raise PolicyFileError(f"{where}.{key} = {short_repr(value)}: expected "
                                  + ("a positive number of seconds" if kind == "seconds" else "a name"))
    return record


def load_policy_module(folder: Path, manifest: dict[str, Any], device: str = "cpu") -> Any:
    """The SB3 policy (torch module) of a model folder, rebuilt from its manifest, weights loaded."""
    return build_policy(manifest, _torch_load(Path(folder) / POLICY_FILE), Path(folder) / POLICY_FILE, device)


def build_policy(spec: dict[str, Any], state: dict[str, Any], where: Path | str, device: str = "cpu") -> Any:
    """The SB3 policy of `spec` (a manifest's algorithm, observation_shape, action_shape and policy_kwargs as
    data) with the weights `state` loaded; `where` names the weights in errors."""
    import gymnasium as gym
    import torch

    check_spec(spec, where)
    held = sum(int(t.numel()) for t in state.values() if hasattr(t, "numel")) if isinstance(state, dict) else 0
    needed = implied_parameters(spec)
    if needed > held:
        raise PolicyFileError(f"{where}: the policy the manifest describes has at least {needed} weights, the file "
                              f"holds {held}: the manifest does not describe these weights")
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
    model.num_timesteps = manifest["num_timesteps"]  # an integer >= 0 (check_manifest)
    return model.num_timesteps
