"""The SB3 algorithms train.py trains, built from a resolved config (agents/config.py).

`build_model(cfg, env, ...)` makes the model of `cfg["algo"]` (PPO, A2C and SAC, TD3 from
stable-baselines3; RecurrentPPO and TQC from sb3-contrib, the [contrib] extra) with the config's
hyperparameters; `policy_kwargs_data(cfg)` gives the policy's keyword arguments as data for the saved
model's manifest (agents/checkpoint.py rebuilds the policy from them, so a run of any of these algorithms
loads without unpickling).
"""

from __future__ import annotations

from typing import Any

from .config import ALGORITHMS, MAX_ROLLOUT, ON_POLICY, ConfigError

CONTRIB = ("recurrent_ppo", "tqc")
POLICY_ALIAS = {"recurrent_ppo": "MlpLstmPolicy"}
"""The SB3 policy class alias of each algorithm (MlpPolicy unless named here)."""
_ON_POLICY_ALGO_KEYS = {
    "ppo": ("learning_rate", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range", "ent_coef",
            "vf_coef", "max_grad_norm"),
    "a2c": ("learning_rate", "n_steps", "gamma", "gae_lambda", "ent_coef", "vf_coef", "max_grad_norm",
            "use_rms_prop", "normalize_advantage"),
}  # fmt: skip
_ON_POLICY_ALGO_KEYS["recurrent_ppo"] = _ON_POLICY_ALGO_KEYS["ppo"]
_ON_POLICY_ALGO_KEYS["ppo_lagrangian"] = _ON_POLICY_ALGO_KEYS["ppo"]
_OFF_POLICY_ALGO_KEYS = ("learning_rate", "buffer_size", "learning_starts", "batch_size", "tau", "gamma",
                         "train_freq", "gradient_steps")
_EXTRA_ALGO_KEYS = {"sac": ("ent_coef",), "tqc": ("ent_coef", "top_quantiles_to_drop_per_net"),
                    "td3": ("policy_delay", "target_policy_noise", "target_noise_clip")}


def algorithm_class(algo: str) -> Any:
    """The SB3 class of `algo`; a clear error naming the extra if sb3-contrib is missing."""
    if algo not in ALGORITHMS:
        raise ConfigError(f"--algo {algo!r}: allowed {list(ALGORITHMS)}")
    if algo in CONTRIB:
        try:
            import sb3_contrib
        except ImportError:
            raise ConfigError(f"--algo {algo}: needs sb3-contrib: pip install 'heliman-gym[contrib]'") from None
        return {"recurrent_ppo": sb3_contrib.RecurrentPPO, "tqc": sb3_contrib.TQC}[algo]
    import stable_baselines3 as sb3

    # ppo_lagrangian is PPO on the cost-penalised reward (agents/lagrangian.py): the same model and policy
    return {"ppo": sb3.PPO, "ppo_lagrangian": sb3.PPO, "a2c": sb3.A2C, "sac": sb3.SAC, "td3": sb3.TD3}[algo]


def policy_kwargs_data(cfg: dict[str, Any]) -> dict[str, Any]:
    """The policy's keyword arguments as data (layer widths, activation by name, ...), for the manifest."""
    algo = cfg.get("algo", "ppo")
    p = cfg[algo]
    arch = [int(n) for n in p["net_arch"]]
    data: dict[str, Any] = {"activation": p["activation"]}
    if algo in ON_POLICY:
        data["net_arch"] = {"pi": arch, "vf": list(arch)}
        data["log_std_init"] = float(p["log_std_init"])
    else:
        data["net_arch"] = arch
        if "log_std_init" in p:
            data["log_std_init"] = float(p["log_std_init"])
    if algo == "recurrent_ppo":
        data.update(lstm_hidden_size=int(p["lstm_hidden_size"]), n_lstm_layers=int(p["n_lstm_layers"]),
                    enable_critic_lstm=bool(p["enable_critic_lstm"]))
    if algo == "tqc":
        data.update(n_quantiles=int(p["n_quantiles"]), n_critics=int(p["n_critics"]))
    return data


def model_kwargs(cfg: dict[str, Any], n_envs: int) -> dict[str, Any]:
    """Keyword arguments of the algorithm's class from the resolved config."""
    from .checkpoint import policy_kwargs_to_torch

    algo = cfg.get("algo", "ppo")
    p = cfg[algo]
    keys = _ON_POLICY_ALGO_KEYS[algo] if algo in ON_POLICY else (*_OFF_POLICY_ALGO_KEYS, *_EXTRA_ALGO_KEYS[algo])
    kw = {k: p[k] for k in keys}
    if algo in ON_POLICY and p["n_steps"] * n_envs > MAX_ROLLOUT:
        raise ConfigError(f"{algo}.n_steps x --n-envs = {p['n_steps']} x {n_envs} = {p['n_steps'] * n_envs}: the "
                          f"rollout holds at most {MAX_ROLLOUT} steps")
    if "batch_size" in kw and algo in ON_POLICY:
        rollout = p["n_steps"] * n_envs
        if kw["batch_size"] > rollout:
            raise ConfigError(f"{algo}.batch_size = {kw['batch_size']} exceeds the rollout n_steps x n_envs "
                              f"= {p['n_steps']} x {n_envs} = {rollout}: pass --n-envs "
                              f"{-(-kw['batch_size'] // p['n_steps'])} or more, or a config with a smaller "
                              f"batch_size (train.py fits it to the rollout itself: fit_to_rollout)")
    kw["policy_kwargs"] = policy_kwargs_to_torch(policy_kwargs_data(cfg))
    return kw


def build_model(cfg: dict[str, Any], env: Any, *, seed: int, n_envs: int, tensorboard_log: str | None = None,
                verbose: int = 0) -> Any:
    """The SB3 model of cfg["algo"] on `env` (a VecEnv), on the CPU."""
    algo = cfg.get("algo", "ppo")
    cls = algorithm_class(algo)
    kw = model_kwargs(cfg, n_envs)
    if algo == "td3" and cfg[algo]["action_noise_std"] > 0:  # TD3 explores by Gaussian action noise
        import numpy as np
        from stable_baselines3.common.noise import NormalActionNoise

        dim = env.action_space.shape[0]
        kw["action_noise"] = NormalActionNoise(np.zeros(dim), float(cfg[algo]["action_noise_std"]) * np.ones(dim))
    return cls(POLICY_ALIAS.get(algo, "MlpPolicy"), env, seed=seed, device="cpu", verbose=verbose,
               tensorboard_log=tensorboard_log, **kw)


def fit_to_rollout(cfg: dict[str, Any], n_envs: int) -> tuple[dict[str, Any], list[str]]:
    """The config with an on-policy batch_size that exceeds the rollout (n_steps x n_envs: a small --n-envs
    with a config made for 32 envs) lowered to the whole rollout, one minibatch per epoch; and a note
    saying so for each change (none: the config as it is)."""
    algo = cfg.get("algo", "ppo")
    p = cfg.get(algo, {})
    if algo not in ON_POLICY or "batch_size" not in p:
        return cfg, []
    rollout = int(p["n_steps"]) * n_envs
    if p["batch_size"] <= rollout:
        return cfg, []
    note = (f"{algo}.batch_size {p['batch_size']} is more than the rollout of --n-envs {n_envs} x n_steps "
            f"{p['n_steps']} = {rollout} env steps: batch_size {rollout} (the whole rollout) is used")
    return {**cfg, algo: {**p, "batch_size": rollout}}, [note]


def whole_rollouts(cfg: dict[str, Any], n_envs: int, total: int) -> int:
    """The env steps that SB3's `learn(total)` takes: it collects whole rollouts (n_steps x n_envs env steps
    for the on-policy algorithms, train_freq vector steps of n_envs for the off-policy ones), so `total`
    rounded up to a whole number of them."""
    algo = cfg.get("algo", "ppo")
    p = cfg.get(algo, {})
    per = int(p.get("n_steps" if algo in ON_POLICY else "train_freq", 1)) * n_envs
    return -(-int(total) // per) * per
