"""Training configuration: defaults, TOML loading with validation, and the SB3 objects it builds.

A config has the shared sections ([env], [normalize], [eval], [checkpoint], [agent], [curriculum], [log])
and one section of hyperparameters named after its algorithm: [ppo], [a2c], [recurrent_ppo], [sac], [td3]
or [tqc] (ALGORITHM_DEFAULTS). PPO's per-task configs are agents/configs/TASK.toml; the other algorithms'
are agents/configs/ALGO/TASK.toml. agents/algos.py builds the SB3 model from the resolved config."""

from __future__ import annotations

import math
from copy import deepcopy
from pathlib import Path
from typing import Any

from heliman_env.model.params.schema import ParameterError, read_json_file, read_toml_file, short_repr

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
    # a training-side reward schedule (agents/callbacks.py RewardSchedule): the weights of `terms` scaled from
    # `initial` at `start` env steps linearly to 1 at `end`
    "reward_schedule": {"enabled": False, "terms": [], "start": 0, "end": 1_000_000, "initial": 0.0},
    # --algo ppo_lagrangian (agents/lagrangian.py): the episode-cost budget ("task": the task's cost_budget, s)
    # and the multiplier's update gains (lr the integral gain; kp, kd those of the PID Lagrangian)
    "lagrangian": {"cost_budget": "task", "lr": 0.05, "kp": 0.0, "kd": 0.0},
}  # fmt: skip

_KINDS: dict[str, dict[str, tuple[type, ...]]] = {
    "env": {"disturbance": (str,), "control_period": (float, int), "actions": (str,), "reward_weights": (dict,)},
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
    "reward_schedule": {"enabled": (bool,), "terms": (list,), "start": (int,), "end": (int,), "initial": (float, int)},
    "lagrangian": {"cost_budget": (str, float, int), "lr": (float, int), "kp": (float, int), "kd": (float, int)},
}  # fmt: skip
ACTIVATIONS = ("tanh", "relu", "elu")
MAX_REWARD_WEIGHTS = 64
MAX_SCHEDULE_STEPS = 10**12
"""env.reward_weights: at most this many terms reweighted (the env checks the names against its task)."""

# Sizes a config (and a saved policy's manifest, agents/checkpoint.py) may set, each bounded so that a file
# cannot make train.py or a policy's loader allocate without limit (docs/security.md gives the reasons).
MAX_LAYER_WIDTH = 4096  # the shipped configs use 128 and 256; a 4096 x 4096 layer is 64 MiB of float32
MAX_LAYERS = 8  # hidden layers per network (the shipped configs: 2)
MAX_OBSERVATION = 4096  # observation columns of a saved policy (the tasks have 33 to 40)
MAX_ACTIONS = 64  # action components of a saved policy (the tasks have 2 or 4)
MAX_LSTM_LAYERS = 4
MAX_CRITICS = 10  # critics of SAC, TD3, TQC (SB3's default 2)
MAX_QUANTILES = 100  # quantiles per critic of TQC (the default 25)
MAX_ROLLOUT = 2**20  # n_steps x n_envs of an on-policy rollout: 128 times the shipped 256 x 32
MAX_BUFFER = 4_000_000  # off-policy replay buffer: 13 times the default 300,000; 1.3 GB of 40-column obs
MAX_BATCH = 2**16  # off-policy minibatch
MAX_EPOCHS = 1000  # PPO epochs per rollout (the shipped 5)
MAX_STEPS = 10**12  # any count of env steps (frequencies, learning starts, warm-up)
MAX_UPDATES = 1000  # train_freq, gradient_steps, policy_delay: updates or steps per collection
MAX_EVAL_EPISODES = 1000  # eval.episodes: the evaluation env has one env per episode
MAX_WINDOW = 10**6  # curriculum.window: episodes kept
MAX_SEED = 100  # train.py --seed and --seeds: training seeds stay below 100,000, under the bench suites' seeds
MAX_THREADS = 256  # --torch-threads, --cpus-per-trial: threads torch starts (the machines in use have 2 to 64 cores)

ALGORITHMS = ("ppo", "ppo_lagrangian", "a2c", "recurrent_ppo", "sac", "td3", "tqc")
"""The algorithms train.py trains (recurrent_ppo and tqc from sb3-contrib, the [contrib] extra)."""
ON_POLICY = ("ppo", "ppo_lagrangian", "a2c", "recurrent_ppo")
_NET_KINDS: dict[str, tuple[type, ...]] = {"net_arch": (list,), "activation": (str,)}
_OFF_POLICY_KINDS: dict[str, tuple[type, ...]] = {
    "learning_rate": (float, int), "buffer_size": (int,), "learning_starts": (int,), "batch_size": (int,),
    "tau": (float,), "gamma": (float,), "train_freq": (int,), "gradient_steps": (int,), **_NET_KINDS}
_OFF_POLICY_DEFAULTS: dict[str, Any] = {
    "learning_rate": 3e-4, "buffer_size": 300_000, "learning_starts": 5_000, "batch_size": 256, "tau": 0.005,
    "gamma": 0.99, "train_freq": 1, "gradient_steps": 1, "net_arch": [256, 256], "activation": "relu"}
ALGORITHM_KINDS: dict[str, dict[str, tuple[type, ...]]] = {
    "ppo": _KINDS["ppo"],
    "ppo_lagrangian": _KINDS["ppo"],
    "a2c": {"learning_rate": (float, int), "n_steps": (int,), "gamma": (float,), "gae_lambda": (float,),
            "ent_coef": (float, int), "vf_coef": (float, int), "max_grad_norm": (float, int),
            "use_rms_prop": (bool,), "normalize_advantage": (bool,), "log_std_init": (float, int), **_NET_KINDS},
    "recurrent_ppo": {**_KINDS["ppo"], "lstm_hidden_size": (int,), "n_lstm_layers": (int,),
                      "enable_critic_lstm": (bool,)},
    "sac": {**_OFF_POLICY_KINDS, "ent_coef": (str, float), "log_std_init": (float, int)},
    "td3": {**_OFF_POLICY_KINDS, "policy_delay": (int,), "target_policy_noise": (float,),
            "target_noise_clip": (float,), "action_noise_std": (float, int)},
    "tqc": {**_OFF_POLICY_KINDS, "ent_coef": (str, float), "log_std_init": (float, int), "n_quantiles": (int,),
            "n_critics": (int,), "top_quantiles_to_drop_per_net": (int,)},
}  # fmt: skip
"""The hyperparameters of each algorithm's section and their types."""
ALGORITHM_DEFAULTS: dict[str, dict[str, Any]] = {
    "ppo": DEFAULTS["ppo"],
    "ppo_lagrangian": DEFAULTS["ppo"],
    "a2c": {"learning_rate": 7e-4, "n_steps": 8, "gamma": 0.99, "gae_lambda": 1.0, "ent_coef": 0.0, "vf_coef": 0.5,
            "max_grad_norm": 0.5, "use_rms_prop": True, "normalize_advantage": False, "log_std_init": -0.5,
            "net_arch": [128, 128], "activation": "tanh"},
    "recurrent_ppo": {**DEFAULTS["ppo"], "n_steps": 128, "batch_size": 512, "lstm_hidden_size": 64,
                      "n_lstm_layers": 1, "enable_critic_lstm": True},
    "sac": {**_OFF_POLICY_DEFAULTS, "ent_coef": "auto", "log_std_init": -3.0},
    "td3": {**_OFF_POLICY_DEFAULTS, "policy_delay": 2, "target_policy_noise": 0.2, "target_noise_clip": 0.5,
            "action_noise_std": 0.1},
    "tqc": {**_OFF_POLICY_DEFAULTS, "ent_coef": "auto", "log_std_init": -3.0, "n_quantiles": 25, "n_critics": 2,
            "top_quantiles_to_drop_per_net": 2},
}  # fmt: skip
"""Each algorithm's defaults (PPO's are DEFAULTS["ppo"]; the others follow SB3's and rl-zoo3's usual values)."""


class ConfigError(ValueError):
    """A training config is invalid; the message names the file, the key, the value and what is allowed."""


def default_config_path(task: str, algo: str = "ppo") -> Path:
    """agents/configs/TASK.toml for PPO, agents/configs/ALGO/TASK.toml for the other algorithms."""
    return CONFIG_DIR / f"{task}.toml" if algo == "ppo" else CONFIG_DIR / algo / f"{task}.toml"


def _check_algorithm(algo: str) -> None:
    if algo not in ALGORITHMS:
        raise ConfigError(f"--algo {algo!r}: allowed {list(ALGORITHMS)}")


def load_config(path: str | Path | None, task: str, algo: str = "ppo") -> dict[str, Any]:
    """The resolved config of `algo`: defaults overlaid with the file (default_config_path if None; the
    defaults alone for a registered task without one)."""
    from heliman_env.envs.registry import task_names

    _check_algorithm(algo)
    if task not in task_names():
        raise ConfigError(f"--task {task!r}: allowed {task_names()}")
    if path is None and not default_config_path(task, algo).is_file():
        name = default_config_path(task, algo).relative_to(CONFIG_DIR)
        return check_env_section(resolve_config({}, f"the defaults of agents/config.py (no agents/configs/{name})",
                                                algo), task)
    # a shipped config is named by its place in the repository, not this machine's path to it
    shipped = default_config_path(task, algo).relative_to(CONFIG_DIR)
    source = str(path) if path is not None else f"agents/configs/{shipped}"
    path = Path(path) if path is not None else default_config_path(task, algo)
    if not path.is_file():
        raise ConfigError(f"--config {str(path)!r}: file does not exist")
    try:  # the parameter files' reader: size, UTF-8 and nesting depth checked, the file named
        data = read_toml_file(path, "training config")
    except ParameterError as exc:
        raise ConfigError(str(exc)) from None
    return check_env_section(resolve_config(data, source, algo), task)


def check_env_section(cfg: dict[str, Any], task: str) -> dict[str, Any]:
    """The [env] section against the task, before anything is built or removed: a control period shorter
    than the task's episode and a whole multiple of the physics step, a known action set and condition
    (ConfigError naming the config and the key)."""
    from heliman_env.envs.conditions import get_condition
    from heliman_env.envs.core import ACTION_SETS
    from heliman_env.envs.registry import get_task
    from heliman_env.model import DEFAULT_DT

    src, env = cfg["source"], cfg["env"]
    episode = get_task(task).episode_time
    period = env["control_period"]
    if not period < episode:
        raise ConfigError(f"{src}: env.control_period = {period!r}: must be shorter than the {task} episode "
                          f"({episode:g} s)")
    steps = period / DEFAULT_DT
    if abs(steps - round(steps)) > 1e-9:
        raise ConfigError(f"{src}: env.control_period = {period!r}: must be a whole multiple of the physics step "
                          f"{DEFAULT_DT} s")
    if env["actions"] not in ACTION_SETS:
        raise ConfigError(f"{src}: env.actions = {env['actions']!r}: allowed {list(ACTION_SETS)}")
    try:
        get_condition(env["disturbance"])
    except ParameterError as exc:
        raise ConfigError(f"{src}: env.{exc}") from None
    return cfg


def load_run_config(run: str | Path, task: str, algo_given: str | None = None) -> dict[str, Any]:
    """The resolved config a train.py run folder was made with (its config.json), for --resume."""
    path = Path(run) / "config.json"
    if not path.is_file():
        raise ConfigError(f"--resume: {str(path)!r} does not exist: give --config")
    try:
        data = read_json_file(path, "run config")
    except ParameterError as exc:
        raise ConfigError(f"--resume: {exc}: give --config") from None
    if not isinstance(data, dict):
        raise ConfigError(f"--resume: {str(path)!r} holds no JSON object: give --config")
    if data.get("task", task) != task:
        raise ConfigError(f"--task {task!r}: the run in {str(run)!r} was trained for task {data['task']!r}")
    algo = data.get("algo", "ppo")
    if algo_given is not None and algo_given != algo:
        raise ConfigError(f"--algo {algo_given!r}: the run in {str(run)!r} was trained with --algo {algo!r}")
    sections = {**_KINDS, **ALGORITHM_KINDS}
    cfg = resolve_config({k: v for k, v in data.items() if k in sections and (k in _KINDS or k == algo)
                          and not (k == "ppo" and algo != "ppo")}, str(path), algo)
    check_env_section(cfg, task)
    source = data.get("source", str(path))
    cfg["source"] = source if isinstance(source, str) else str(path)
    return cfg


def resolve_config(data: dict[str, Any], src: str, algo: str = "ppo") -> dict[str, Any]:
    """Defaults overlaid with `data` (sections of keys), each key and value checked; `src` names the origin
    in the error messages. The hyperparameter section is `algo`'s (a config for another algorithm's is an
    error naming it)."""
    _check_algorithm(algo)
    path = src
    shared = {k: v for k, v in _KINDS.items() if k != "ppo"}
    kinds_of = {**shared, algo: ALGORITHM_KINDS[algo]}
    cfg = {k: deepcopy(v) for k, v in DEFAULTS.items() if k != "ppo"}
    cfg[algo] = deepcopy(ALGORITHM_DEFAULTS[algo])
    for section, values in data.items():
        if section in ALGORITHM_KINDS and section != algo:
            raise ConfigError(f"{path}: section [{section}] is for --algo {section}, this run is --algo {algo} "
                              f"(its section is [{algo}])")
        if section not in kinds_of:
            raise ConfigError(f"{path}: unknown section [{section}]; allowed: {', '.join(kinds_of)}")
        if not isinstance(values, dict):
            raise ConfigError(f"{path}: [{section}] must be a table")
        for key, value in values.items():
            if key not in kinds_of[section]:
                raise ConfigError(f"{path}: unknown key {section}.{key}; allowed: {', '.join(kinds_of[section])}")
            kinds = kinds_of[section][key]
            if (isinstance(value, bool) and bool not in kinds) or not isinstance(value, kinds):
                expected = " or ".join(k.__name__ for k in kinds)
                raise ConfigError(f"{path}: {section}.{key} = {short_repr(value)}: expected {expected}")
            if isinstance(value, int) and not isinstance(value, bool) and abs(value) > MAX_STEPS:
                raise ConfigError(f"{path}: {section}.{key} = {short_repr(value)}: at most {MAX_STEPS} in size")
            cfg[section][key] = value
    _validate(cfg, str(path), algo)
    cfg["algo"] = algo
    cfg["source"] = str(path)
    return cfg


def _validate(cfg: dict[str, Any], src: str, algo: str = "ppo") -> None:
    p = cfg[algo]
    positive = [(algo, k) for k in ("learning_rate", "n_steps", "batch_size", "n_epochs", "clip_range",
                                    "buffer_size", "train_freq", "lstm_hidden_size", "n_lstm_layers",
                                    "n_quantiles", "n_critics", "policy_delay") if k in p]
    positive += [("eval", "freq"), ("eval", "episodes"), ("checkpoint", "freq"), ("env", "control_period")]
    for section, key in positive:
        v = cfg[section][key]
        if not (math.isfinite(v) and v > 0):
            raise ConfigError(f"{src}: {section}.{key} = {v!r}: must be positive")
    for key in ("gamma", "gae_lambda", "tau"):
        if key in p and not 0.0 < p[key] <= 1.0:
            raise ConfigError(f"{src}: {algo}.{key} = {p[key]!r}: must be in (0, 1]")
    for key in ("learning_starts", "target_policy_noise", "target_noise_clip", "action_noise_std",
                "top_quantiles_to_drop_per_net"):
        if key in p and not p[key] >= 0:
            raise ConfigError(f"{src}: {algo}.{key} = {p[key]!r}: must be >= 0")
    if "gradient_steps" in p and (p["gradient_steps"] == 0 or p["gradient_steps"] < -1):
        raise ConfigError(f"{src}: {algo}.gradient_steps = {p['gradient_steps']!r}: a positive number, or -1 "
                          "(as many as env steps collected)")
    if isinstance(p.get("ent_coef"), str) and not (p["ent_coef"] == "auto" or p["ent_coef"].startswith("auto_")):
        raise ConfigError(f"{src}: {algo}.ent_coef = {p['ent_coef']!r}: a number, 'auto' or 'auto_INITIAL'")
    if "top_quantiles_to_drop_per_net" in p and p["top_quantiles_to_drop_per_net"] >= p["n_quantiles"]:
        raise ConfigError(f"{src}: {algo}.top_quantiles_to_drop_per_net = {p['top_quantiles_to_drop_per_net']}: "
                          f"must be less than n_quantiles = {p['n_quantiles']}")
    weights = cfg["env"].get("reward_weights", {})
    if len(weights) > MAX_REWARD_WEIGHTS:
        raise ConfigError(f"{src}: env.reward_weights has {len(weights)} entries: at most {MAX_REWARD_WEIGHTS}")
    for name, w in weights.items():
        if isinstance(w, bool) or not isinstance(w, (float, int)) or not (math.isfinite(w) and abs(w) <= 1e4):
            raise ConfigError(f"{src}: env.reward_weights.{name} = {w!r}: a number in [-10000, 10000] (the "
                              "task's reward terms are named in docs/environments.md)")
    sched = cfg["reward_schedule"]
    if not (0 <= sched["start"] < sched["end"] <= MAX_SCHEDULE_STEPS):
        raise ConfigError(f"{src}: reward_schedule.start = {sched['start']!r}, end = {sched['end']!r}: need "
                          f"0 <= start < end <= {MAX_SCHEDULE_STEPS}")
    if not (math.isfinite(sched["initial"]) and 0.0 <= sched["initial"] <= 1.0):
        raise ConfigError(f"{src}: reward_schedule.initial = {sched['initial']!r}: must be in [0, 1]")
    if len(sched["terms"]) > MAX_REWARD_WEIGHTS or not all(isinstance(t, str) for t in sched["terms"]):
        raise ConfigError(f"{src}: reward_schedule.terms = {sched['terms']!r}: at most {MAX_REWARD_WEIGHTS} term "
                          "names (the task's reward terms, docs/environments.md)")
    if sched["enabled"] and not sched["terms"]:
        raise ConfigError(f"{src}: reward_schedule.enabled with no terms: name the reward terms it scales")
    lag = cfg["lagrangian"]
    budget = lag["cost_budget"]
    if (isinstance(budget, str) and budget != "task") or (not isinstance(budget, str) and not (
            math.isfinite(budget) and budget >= 0)):
        raise ConfigError(f"{src}: lagrangian.cost_budget = {budget!r}: 'task' (the task's cost budget) or a "
                          "number of seconds >= 0")
    for key in ("lr", "kp", "kd"):
        if not (math.isfinite(lag[key]) and 0 <= lag[key] <= 1e3):
            raise ConfigError(f"{src}: lagrangian.{key} = {lag[key]!r}: must be in [0, 1000]")
    a = cfg["agent"]
    from .residual import check_settings

    try:
        check_settings(a["base"], a["correction"], a["residual_scale"], a["peak_force_weight"])
    except ValueError as exc:
        raise ConfigError(f"{src}: {exc}") from None
    if a["critic_warmup_steps"] < 0:
        raise ConfigError(f"{src}: agent.critic_warmup_steps = {a['critic_warmup_steps']!r}: must be >= 0")
    if a["critic_warmup_steps"] and algo != "ppo":
        raise ConfigError(f"{src}: agent.critic_warmup_steps = {a['critic_warmup_steps']!r}: only for --algo ppo")
    c = cfg["curriculum"]
    for key in ("start_scale", "step", "success_rate"):
        if not 0.0 < c[key] <= 1.0:
            raise ConfigError(f"{src}: curriculum.{key} = {c[key]!r}: must be in (0, 1]")
    if c["window"] < 1:
        raise ConfigError(f"{src}: curriculum.window = {c['window']!r}: must be at least 1")
    if p["activation"] not in ACTIVATIONS:
        raise ConfigError(f"{src}: {algo}.activation = {p['activation']!r}: allowed {list(ACTIVATIONS)}")
    arch = p["net_arch"]
    if not arch or len(arch) > MAX_LAYERS or not all(
            isinstance(n, int) and not isinstance(n, bool) and 0 < n <= MAX_LAYER_WIDTH for n in arch):
        raise ConfigError(f"{src}: {algo}.net_arch = {short_repr(arch)}: a list of 1 to {MAX_LAYERS} layer widths, "
                          f"each an integer from 1 to {MAX_LAYER_WIDTH}")
    bounds = [(algo, "n_steps", MAX_ROLLOUT), (algo, "n_epochs", MAX_EPOCHS), (algo, "buffer_size", MAX_BUFFER),
              (algo, "learning_starts", MAX_STEPS), (algo, "train_freq", MAX_UPDATES),
              (algo, "gradient_steps", MAX_UPDATES), (algo, "policy_delay", MAX_UPDATES),
              (algo, "lstm_hidden_size", MAX_LAYER_WIDTH), (algo, "n_lstm_layers", MAX_LSTM_LAYERS),
              (algo, "n_critics", MAX_CRITICS), (algo, "n_quantiles", MAX_QUANTILES),
              ("eval", "freq", MAX_STEPS), ("eval", "episodes", MAX_EVAL_EPISODES), ("checkpoint", "freq", MAX_STEPS),
              ("agent", "critic_warmup_steps", MAX_STEPS), ("curriculum", "window", MAX_WINDOW)]
    if algo not in ON_POLICY:
        bounds.append((algo, "batch_size", min(MAX_BATCH, p.get("buffer_size", MAX_BATCH))))
    for section, key, bound in bounds:
        if key in cfg[section] and cfg[section][key] > bound:
            raise ConfigError(f"{src}: {section}.{key} = {short_repr(cfg[section][key])}: at most {bound} "
                              "(docs/security.md: the bound of every size a config sets)")
    for key in ("learning_rate", "clip_obs"):
        where = algo if key == "learning_rate" else "normalize"
        if not math.isfinite(cfg[where][key]):
            raise ConfigError(f"{src}: {where}.{key} = {cfg[where][key]!r}: must be a finite number")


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
