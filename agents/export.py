"""Export one's own train.py run to stable-baselines3's own files: `model.zip` (for `PPO.load`, `SAC.load`,
...) and `vecnormalize.pkl` (for `VecNormalize.load`), the trusted direction of the round trip.

```
python -m agents.export RUN OUT [--force]      # RUN: a train.py run folder, or pretrained/NAME
```

```python
import gymnasium as gym, heliman_env
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

venv = VecNormalize.load("OUT/vecnormalize.pkl", DummyVecEnv([lambda: gym.make("HeliMan/Traverse-v2")]))
venv.training, venv.norm_reward = False, False
model = PPO.load("OUT/model.zip", env=venv)
```

The run is read as data, as everywhere else (its manifest's hashes checked, the weights with
`torch.load(weights_only=True)`); the export then writes SB3's formats, which are pickles (`model.zip`'s
`data` entry is cloudpickle, `vecnormalize.pkl` a pickle): they are for your own use, or for people who
trust you, since loading a pickle can execute code. The other direction, SB3 files into this project's
data-only folders, is `python -m agents.convert --trust-pickle` (agents/convert.py); runs of rl-zoo3 load
directly as `sb3:ALGO:RUN` (agents/zoo.py).

The model is built on the run's task with its recorded env settings (control period, physics step, action
set, switch time and training condition: `OUT/export.json` lists them, as the `gym.make` keyword arguments
to pass), the run's hyperparameters (its config.json) and the policy's weights; `num_timesteps` is the
run's. It carries no optimizer state and, for the off-policy algorithms, an empty replay buffer: it is for
prediction and evaluation, or as the start of new training. A run with an agent structure (a residual agent
over a base controller) sees the residual wrapper's observations, not the env's, and is refused.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path
from typing import Any

from .checkpoint import PolicyFileError

MODEL_FILE = "model.zip"
VECNORMALIZE_FILE = "vecnormalize.pkl"
EXPORT_FILE = "export.json"


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _hyperparameters(policy: Any, algo: str, n_envs: int) -> dict[str, Any]:
    """The algorithm's keyword arguments: the run's config (config.json) where it has them, else the
    algorithm's defaults; the policy's keyword arguments always the manifest's (those its weights fit)."""
    from .algos import fit_to_rollout, model_kwargs
    from .checkpoint import policy_kwargs_to_torch
    from .config import resolve_config

    cfg = policy.config if isinstance(policy.config.get(algo), dict) else resolve_config({}, "the defaults", algo)
    cfg = {**cfg, "algo": algo}
    try:
        kw = model_kwargs(fit_to_rollout(cfg, n_envs)[0], n_envs)
    except (KeyError, TypeError, ValueError):  # a config of an older release: the defaults
        cfg = {**resolve_config({}, "the defaults", algo), "algo": algo}
        kw = model_kwargs(fit_to_rollout(cfg, n_envs)[0], n_envs)
    if "buffer_size" in kw:  # an empty buffer all the same: no need to allocate the run's
        kw["buffer_size"] = min(int(kw["buffer_size"]), 10_000)
    kw["policy_kwargs"] = policy_kwargs_to_torch(policy.manifest.get("policy_kwargs", {}))
    return kw


def export_run(run: str | Path, out: str | Path, *, force: bool = False) -> dict[str, Any]:
    """Write `model.zip`, `vecnormalize.pkl` (a run with normalisation) and `export.json` into the folder
    `out` (claimed and written as a whole; an existing one kept unless `force`); returns export.json's data."""
    from stable_baselines3.common.vec_env import VecNormalize

    from heliman_env.envs.registry import get_task
    from heliman_env.io import RunFolder, write_json
    from heliman_env.sb3 import make_sb3_vec_env

    from .algos import POLICY_ALIAS, algorithm_class
    from .checkpoint import NORMALIZATION_FILE
    from .policy import PPOPolicy

    policy = PPOPolicy(run)
    name = f"{run}"
    if policy.manifest.get("source") == "rl-zoo3":
        raise PolicyFileError(f"{name}: an rl-zoo3 run, whose model zip SB3 loads as it is")
    if policy.structure.active:
        raise PolicyFileError(f"{name}: a residual agent over {policy.structure.base_name!r}: its policy sees the "
                              "residual wrapper's observations (agents.residual), which an SB3 model on the env "
                              "would not reproduce; export a plain run")
    algo = policy.algorithm
    env_id = policy.trained_env_id
    if not env_id:
        raise PolicyFileError(f"{name}: the run records no env id")
    get_task(env_id)  # a registered task version
    recorded = policy.manifest.get("env") or policy.config.get("env") or {}
    env_kwargs = {**policy.env_settings}
    if "disturbance" in recorded:
        env_kwargs["disturbance"] = recorded["disturbance"]
    n_envs = int(policy.config.get("n_envs", 1) or 1)
    venv = make_sb3_vec_env(env_id, n_envs, seed=0, **env_kwargs)
    try:
        expected = tuple(policy.manifest["observation_shape"])
        if venv.observation_space.shape != expected:
            raise PolicyFileError(f"{name}: the policy takes observations of shape {expected}, {env_id} with "
                                  f"{env_kwargs} gives {venv.observation_space.shape}")
        norm = policy.normalize
        target = venv
        if norm is not None:
            target = VecNormalize(venv, training=False, norm_obs=norm.norm_obs, norm_reward=norm.norm_reward,
                                  clip_obs=norm.clip_obs, clip_reward=norm.clip_reward, gamma=norm.gamma,
                                  epsilon=norm.epsilon)
            norm.apply_to(target)
        cls = algorithm_class(algo)
        model = cls(POLICY_ALIAS.get(algo, "MlpPolicy"), target, seed=0, device="cpu",
                    **_hyperparameters(policy, algo, n_envs))
        model.policy.load_state_dict(policy.policy.state_dict())
        model.num_timesteps = int(policy.manifest.get("num_timesteps", 0))
        with RunFolder(out, force=force) as staging:
            model.save(staging / MODEL_FILE)
            files = [MODEL_FILE]
            if norm is not None:
                target.save(str(staging / VECNORMALIZE_FILE))
                files.append(VECNORMALIZE_FILE)
            data = {
                "source": str(run), "source_files": {k: v for k, v in policy.manifest["files"].items()
                                                     if k != NORMALIZATION_FILE or norm is not None},
                "algorithm": algo, "env_id": env_id, "gym_make_kwargs": env_kwargs, "n_envs": n_envs,
                "num_timesteps": model.num_timesteps, "observation_columns": policy.observation_columns,
                "files": {f: _sha256(staging / f) for f in files},
                "note": "SB3 pickles written from a run as data: load them only if you trust who made them",
            }
            write_json(staging / EXPORT_FILE, data)
    finally:
        venv.close()
    return data


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog=f"python -m {__package__}.export",
                                description="Export a train.py run to SB3's model.zip and vecnormalize.pkl.")
    p.add_argument("run", help="a train.py run folder, or pretrained/NAME")
    p.add_argument("out", help="the folder to write (model.zip, vecnormalize.pkl, export.json)")
    p.add_argument("--force", action="store_true", help="replace an existing OUT")
    args = p.parse_args(argv)
    from heliman_env.errors import HeliManInputError, OutputError

    try:
        data = export_run(args.run, args.out, force=args.force)
    except (PolicyFileError, OutputError, HeliManInputError) as exc:
        print(f"{p.prog}: error: {exc}", file=sys.stderr)
        return 2
    kwargs = ", ".join(f"{k}={v!r}" for k, v in data["gym_make_kwargs"].items())
    print(f"exported {args.run} ({data['algorithm']}, {data['env_id']}) -> {args.out}: {', '.join(data['files'])}")
    print(f"  env: gym.make({data['env_id']!r}, {kwargs})")
    print(f"  {data['algorithm'].upper() if data['algorithm'] != 'recurrent_ppo' else 'RecurrentPPO'}"
          f".load({str(Path(args.out) / MODEL_FILE)!r}, env=...)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
