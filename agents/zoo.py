"""rl-zoo3 run folders read as data: the policy's weights from the model zip's `policy.pth` (torch
`weights_only`), the architecture and spaces from the plain fields of the zip's `data` JSON, the env id,
algorithm and env settings from `args.yml` and `config.yml`, never unpickling or importing anything.

An rl-zoo3 run folder (`logs/ALGO/ENV_ID/`, ENV the env id with "/" as "-") holds `ENV.zip` (the final model),
maybe `best_model.zip`, and the folder `ENV/` with `config.yml` (the hyperparameters, env_kwargs among
them), `args.yml` (the command's arguments) and, for a normalised run, `vecnormalize.pkl`, a pickle: such
a run is refused with the command that converts it (`python -m agents.convert --trust-pickle RUN DST`).

SB3 writes each non-JSON value of `data` as {":type:", ":serialized:" (cloudpickle), and the object's
fields that are JSON}; only those plain fields are read here (the ":serialized:" entries are never
decoded). rl-zoo3 writes its yaml files with `!!python/object/apply:collections.OrderedDict` tags: the
reader takes such a node as the list of pairs it is, without constructing any Python object.
"""

from __future__ import annotations

import io
import json
import re
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from heliman_env.model.params import short_repr

from .checkpoint import ACTIVATIONS, MAX_FILE_BYTES, PolicyFileError

MAX_YAML_BYTES = 2**20  # an rl-zoo3 args.yml or config.yml: a few kB
ORDERED_DICT_TAG = "tag:yaml.org,2002:python/object/apply:collections.OrderedDict"
PLAIN_POLICY_KWARGS = ("net_arch", "log_std_init", "ortho_init", "squash_output", "use_expln", "full_std",
                       "use_sde", "share_features_extractor", "n_quantiles", "n_critics", "lstm_hidden_size",
                       "n_lstm_layers", "shared_lstm", "enable_critic_lstm", "normalize_images")
"""Policy keyword arguments taken from the zip's plain fields; any other (a custom class) is refused."""


def _yaml() -> object:
    try:
        import yaml
    except ImportError:
        raise PolicyFileError("reading an rl-zoo3 run needs pyyaml: pip install 'heliman-gym[rl]'") from None
    return yaml


def _yaml_loader() -> type:
    yaml = _yaml()

    class ZooLoader(yaml.SafeLoader):
        """SafeLoader that reads rl-zoo3's OrderedDict nodes as plain dicts (their list of pairs), and refuses
        aliases (`*name`: rl-zoo3 writes none, and nested aliases expand without bound)."""

        def compose_node(self, parent: Any, index: Any) -> Any:
            if self.check_event(yaml.AliasEvent):
                mark = self.peek_event().start_mark
                raise yaml.YAMLError(f"aliases are not read (one at line {mark.line + 1}, column {mark.column + 1})")
            return super().compose_node(parent, index)

    def ordered_dict(loader: Any, node: Any) -> dict[str, Any]:
        pairs = loader.construct_sequence(node.value[0], deep=True) if node.value else []
        return {k: v for k, v in pairs}

    ZooLoader.add_constructor(ORDERED_DICT_TAG, ordered_dict)
    return ZooLoader


def read_zoo_yaml(path: Path) -> dict[str, Any]:
    """An rl-zoo3 args.yml or config.yml as a dict (PolicyFileError for any other Python tag)."""
    yaml: Any = _yaml()

    size = path.stat().st_size
    if size > MAX_YAML_BYTES:
        raise PolicyFileError(f"{path}: {size} bytes: an rl-zoo3 settings file is at most {MAX_YAML_BYTES}")
    try:
        data = yaml.load(path.read_text(encoding="utf-8"), Loader=_yaml_loader())  # SafeLoader: plain data only
    except (yaml.YAMLError, UnicodeDecodeError, ValueError, RecursionError) as exc:  # ValueError: huge integers
        raise PolicyFileError(f"{path}: not an rl-zoo3 yaml file of plain data "
                              f"({(str(exc).splitlines() or [type(exc).__name__])[0][:200]})") from None
    if not isinstance(data, dict):
        raise PolicyFileError(f"{path}: expected a mapping, got {type(data).__name__}")
    return data


def _activation(text: Any, where: str) -> str:
    """"<class 'torch.nn.modules.activation.Tanh'>" -> "tanh" (one of ACTIVATIONS)."""
    m = re.fullmatch(r"<class 'torch\.nn\.modules\.activation\.(\w+)'>", str(text))
    name = m.group(1).lower() if m else None
    if name not in ACTIVATIONS:
        raise PolicyFileError(f"{where}: activation {text!r}: allowed torch.nn {[a.title() for a in ACTIVATIONS]}")
    return name


@dataclass
class ZooRun:
    """What an rl-zoo3 run folder says, read as data."""

    folder: Path
    model_zip: Path
    env_id: str
    algorithm: str
    observation_shape: tuple[int, ...]
    action_shape: tuple[int, ...]
    policy_kwargs: dict[str, Any]
    env_kwargs: dict[str, Any] | None
    hyperparams: dict[str, Any] = field(default_factory=dict)
    num_timesteps: int = 0
    params_dir: Path | None = None


def is_zoo_run(path: Path) -> bool:
    """A folder with a model zip and a params folder holding config.yml, or a model zip inside one."""
    path = Path(path)
    if path.is_file() and path.suffix == ".zip":
        path = path.parent
    return path.is_dir() and any(path.glob("*.zip")) and any(path.glob("*/config.yml"))


def read_zoo_run(path: Path, *, normalization_converted: bool = False) -> ZooRun:
    """The run's model (the final ENV.zip, or the zip given), settings and shapes (no weights yet). A
    normalised run is refused unless `normalization_converted` (agents.convert reads its pickle, trusted)."""
    path = Path(path)
    folder = path.parent if path.is_file() else path
    params = sorted(p.parent for p in folder.glob("*/config.yml"))
    if not params:
        raise PolicyFileError(f"{folder}: no */config.yml (not an rl-zoo3 run folder)")
    params_dir = params[0]
    if path.is_file():
        model_zip = path
    else:
        model_zip = folder / f"{params_dir.name}.zip"
        if not model_zip.is_file():
            model_zip = folder / "best_model.zip"
        if not model_zip.is_file():
            raise PolicyFileError(f"{folder}: neither {params_dir.name}.zip nor best_model.zip")
    config = read_zoo_yaml(params_dir / "config.yml")
    args = read_zoo_yaml(params_dir / "args.yml") if (params_dir / "args.yml").is_file() else {}
    for key in ("frame_stack", "env_wrapper"):
        if config.get(key):
            raise PolicyFileError(f"{params_dir / 'config.yml'}: {key} = {config[key]!r}: the policy saw wrapped "
                                  "observations, which the benchmark harness does not reproduce")
    policy = config.get("policy", "MlpPolicy")
    if policy not in ("MlpPolicy", "MlpLstmPolicy"):
        raise PolicyFileError(f"{params_dir / 'config.yml'}: policy {policy!r}: only MlpPolicy and MlpLstmPolicy load")
    normalize = config.get("normalize", False)
    normalized = normalize not in (False, None, "False", "false") or (params_dir / "vecnormalize.pkl").is_file()
    if normalized and not normalization_converted:
        raise PolicyFileError(
            f"{params_dir / 'vecnormalize.pkl'}: the run's observation normalisation is a pickle (it can execute "
            f"code when loaded); if you trust the run, convert it: python -m agents.convert --trust-pickle {folder} "
            "NEW_FOLDER")
    try:
        with zipfile.ZipFile(model_zip) as zf:
            data = json.loads(read_entry(zf, "data", model_zip))
    except (zipfile.BadZipFile, KeyError, ValueError, RecursionError) as exc:  # ValueError: JSON, UTF-8, huge ints
        raise PolicyFileError(f"{model_zip}: not an SB3 model zip ({type(exc).__name__}: "
                              f"{str(exc)[:200]})") from None
    if not isinstance(data, dict):
        raise PolicyFileError(f"{model_zip}:data: not an SB3 model's data (a JSON object)")
    where = f"{model_zip}:data"

    def shape(key: str) -> tuple[int, ...]:
        entry = data.get(key)
        if not isinstance(entry, dict) or not isinstance(entry.get("_shape"), list):
            raise PolicyFileError(f"{where}: no plain {key} shape (only Box spaces load)")
        if "box" not in str(entry.get(":type:", "")).lower():
            raise PolicyFileError(f"{where}: {key} is {entry.get(':type:')}, only Box spaces load")
        return tuple(entry["_shape"])  # checked with the rest of the policy (checkpoint.check_spec)

    raw = data.get("policy_kwargs", {}) or {}
    kwargs: dict[str, Any] = {}
    for key, value in raw.items():
        if key in (":type:", ":serialized:"):
            continue
        if key == "activation_fn":
            kwargs["activation"] = _activation(value, where)
        elif key in PLAIN_POLICY_KWARGS:
            kwargs[key] = value
        else:
            raise PolicyFileError(f"{where}: policy_kwargs {key}={value!r}: not plain data that rebuilds the policy "
                                  f"(allowed: activation_fn, {', '.join(PLAIN_POLICY_KWARGS)})")
    kwargs.setdefault("activation", "tanh" if args.get("algo", "ppo") in ("ppo", "a2c", "recurrent_ppo")
                      else "relu")
    steps = data.get("num_timesteps", 0) or 0
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
        raise PolicyFileError(f"{where}: num_timesteps = {short_repr(steps)}: expected an integer >= 0")
    env_id = str(args.get("env") or params_dir.name.replace("-", "/", 1))
    env_kwargs = config.get("env_kwargs")
    if isinstance(env_kwargs, str):
        raise PolicyFileError(f"{params_dir / 'config.yml'}: env_kwargs {env_kwargs!r} is code, not data")
    return ZooRun(folder=folder, model_zip=model_zip, env_id=env_id, algorithm=str(args.get("algo", "")),
                  observation_shape=shape("observation_space"), action_shape=shape("action_space"),
                  policy_kwargs=kwargs, env_kwargs=dict(env_kwargs) if env_kwargs else None, hyperparams=config,
                  num_timesteps=steps, params_dir=params_dir)


def read_entry(zf: zipfile.ZipFile, name: str, where: Path) -> bytes:
    """An entry of a model zip, its uncompressed size checked first (at most MAX_FILE_BYTES: a zip that
    inflates without limit is refused unread)."""
    size = zf.getinfo(name).file_size
    if size > MAX_FILE_BYTES:
        raise PolicyFileError(f"{where}:{name}: {size} bytes uncompressed: at most {MAX_FILE_BYTES}")
    return zf.read(name)


def load_zoo_weights(run: ZooRun) -> dict[str, Any]:
    """The policy's state_dict from the zip's policy.pth, read with torch weights_only."""
    import torch

    try:
        with zipfile.ZipFile(run.model_zip) as zf:
            raw = read_entry(zf, "policy.pth", run.model_zip)
        return torch.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
    except Exception as exc:  # a damaged zip, or a file with objects beyond tensors
        raise PolicyFileError(f"{run.model_zip}:policy.pth: not a readable weights file "
                              f"({type(exc).__name__}: {exc})") from None
