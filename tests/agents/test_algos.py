"""Any SB3 algorithm as data: a model of each algorithm train.py builds, saved by agents/checkpoint.py and
loaded as the controller "sb3:ALGO:RUN", acts exactly as the SB3 model itself; the env settings it was
trained under are applied by the harness, and an env of another task version, observation or settings is
refused; an off-policy train.py run resumes with its optimizers."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from agents.algos import build_model, policy_kwargs_data
from agents.checkpoint import Normalization, env_record, read_manifest, save_model
from agents.config import ConfigError, load_config, resolve_config
from agents.policy import BLOCK, pad_rows
from heliman_env.controllers import make_controller
from heliman_env.sb3 import make_sb3_vec_env
from tests import ROOT

sys.path.insert(0, str(ROOT))

SMALL = {"ppo": {"n_steps": 16, "batch_size": 32, "net_arch": [16, 16]},
         "a2c": {"n_steps": 8, "net_arch": [16, 16]},
         "recurrent_ppo": {"n_steps": 16, "batch_size": 32, "net_arch": [16, 16], "lstm_hidden_size": 8},
         "sac": {"net_arch": [16, 16], "learning_starts": 0, "batch_size": 8},
         "td3": {"net_arch": [16, 16], "learning_starts": 0, "batch_size": 8},
         "tqc": {"net_arch": [16, 16], "learning_starts": 0, "batch_size": 8, "n_quantiles": 5,
                 "top_quantiles_to_drop_per_net": 1}}  # fmt: skip



def _saved(algo: str, folder: Path, control_period: float = 0.5):
    """A freshly built (untrained) model of `algo`, saved as data with a made-up normalisation."""
    from stable_baselines3.common.vec_env import VecNormalize

    cfg = resolve_config({algo: SMALL[algo], "env": {"control_period": control_period}}, "test", algo)
    venv = make_sb3_vec_env("traverse", 2, seed=0, control_period=control_period)
    env = VecNormalize(venv, gamma=0.99)
    env.reset()
    env.obs_rms.mean = np.linspace(-0.5, 0.5, env.observation_space.shape[0])
    env.obs_rms.var = np.linspace(0.5, 2.0, env.observation_space.shape[0])
    model = build_model(cfg, env, seed=1, n_envs=2)
    save_model(model, folder, algorithm=algo, policy_kwargs=policy_kwargs_data(cfg),
               normalization=Normalization.of(env), extra={"task": "traverse", **env_record(venv.venv.unwrapped.core)})
    return model, env


@pytest.mark.parametrize("algo", ["ppo", "a2c", "recurrent_ppo", "sac", "td3", "tqc"])
def test_every_algorithm_loads_as_data_and_acts_as_the_sb3_model(algo: str, tmp_path: Path) -> None:
    model, env = _saved(algo, tmp_path / algo)
    policy = make_controller(f"sb3:{algo}:{tmp_path / algo}")
    policy.reset(np.ones(5, dtype=bool))
    assert policy.algorithm == algo and policy.env_settings["control_period"] == 0.5
    raw = np.random.default_rng(0).normal(size=(5, env.observation_space.shape[0])).astype(np.float32)
    state = None
    starts = np.ones(BLOCK, dtype=bool)  # the padded rows start an episode at every step
    for _ in range(3):  # a recurrent policy carries its state from step to step
        # the policy evaluates its network in blocks of BLOCK rows (its actions do not depend on the batch
        # size): the SB3 model on the same padded block
        block = pad_rows(env.normalize_obs(raw))
        if algo == "recurrent_ppo":
            expected, state = model.predict(block, state=state, episode_start=starts, deterministic=True)
            starts[:5] = False
        else:
            expected, _ = model.predict(block, deterministic=True)
        expected = expected[:5]
        got = policy.act(raw)
        np.testing.assert_array_equal(got, np.clip(expected, -1, 1).astype(np.float32))
        raw = raw + 0.1


def test_the_algorithm_named_must_be_the_runs(tmp_path: Path) -> None:
    _saved("sac", tmp_path / "sac")
    with pytest.raises(ValueError, match=r"holds a 'sac' policy, not 'td3' \(use sb3:sac:"):
        make_controller(f"sb3:td3:{tmp_path / 'sac'}")
    with pytest.raises(ValueError, match=r"algorithm 'dqn': allowed"):
        make_controller(f"sb3:dqn:{tmp_path / 'sac'}")
    with pytest.raises(ValueError, match=r"expected sb3:ALGO:RUN"):
        make_controller("sb3:sac")
    assert make_controller(f"ppo:{tmp_path / 'sac'}").algorithm == "sac"  # ppo:RUN loads any project run


def test_the_harness_applies_the_policys_env_settings_and_refuses_other_ones(tmp_path: Path) -> None:
    from heliman_env.bench.runner import run_bench
    from heliman_env.model import load_aircraft, load_deck
    from heliman_env.sim.loop import TaskStepper

    _saved("sac", tmp_path / "run", control_period=0.5)
    result = run_bench(f"sb3:sac:{tmp_path / 'run'}", "traverse", "calm", episodes=2, record_traces=False)
    assert result.summary["controller_settings"]["env_settings"]["control_period"] == 0.5
    # the traverse episode lasts 150 s: 300 steps of 0.5 s, not 1500 of 0.1 s
    assert max(e["steps"] for e in result.episodes) <= 300
    with pytest.raises(ValueError, match=r"control_period 0.5 in training, 0.1 in this env"):
        run_bench(f"sb3:sac:{tmp_path / 'run'}", "traverse", "calm", episodes=1, record_traces=False,
                  env_kwargs={"control_period": 0.1})
    stepper = TaskStepper("traverse", f"sb3:sac:{tmp_path / 'run'}", aircraft=load_aircraft("sh60b"),
                          deck=load_deck("frigate"), control_period=0.1, physics_dt=0.01, seed=0, reset_options={})
    with pytest.raises(ValueError, match=r"control_period 0.5 in training, 0.1"):
        stepper.start()  # the simulator's controller setup


def test_another_task_version_or_observation_is_refused(tmp_path: Path) -> None:
    from heliman_env.bench.runner import run_bench

    _saved("td3", tmp_path / "run")
    manifest_path = tmp_path / "run" / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    for change, message in (({"env_id": "HeliMan/Traverse-v0"}, r"trained on HeliMan/Traverse-v0, the env is "
                                                                 r"HeliMan/Traverse-v2"),
                            ({"observation": list(reversed(manifest["observation"]))}, r"columns differ")):
        manifest_path.write_text(json.dumps({**manifest, **change}))
        with pytest.raises(ValueError, match=message):
            run_bench(f"sb3:td3:{tmp_path / 'run'}", "traverse", "calm", episodes=1, record_traces=False)


def test_configs_per_algorithm(tmp_path: Path) -> None:
    for algo in ("a2c", "recurrent_ppo", "sac", "td3", "tqc"):
        for task in ("traverse", "straighten", "stow"):  # a shipped config per algorithm and task
            assert (ROOT / "agents" / "configs" / algo / f"{task}.toml").is_file(), (algo, task)
            cfg = load_config(None, task, algo)
            assert cfg["algo"] == algo and cfg["env"]["control_period"] == 0.5 and algo in cfg
            assert "ppo" not in cfg
    bad = tmp_path / "bad.toml"
    bad.write_text("[ppo]\nn_steps = 8\n")
    with pytest.raises(ConfigError, match=r"section \[ppo\] is for --algo ppo, this run is --algo sac"):
        load_config(bad, "traverse", "sac")
    bad.write_text("[sac]\ntau = 1.5\n")
    with pytest.raises(ConfigError, match=r"sac.tau = 1.5: must be in \(0, 1\]"):
        load_config(bad, "traverse", "sac")
    bad.write_text('[tqc]\nent_coef = "often"\n')
    with pytest.raises(ConfigError, match=r"tqc.ent_coef = 'often'"):
        load_config(bad, "traverse", "tqc")
    with pytest.raises(ConfigError, match=r"--algo 'dqn': allowed"):
        load_config(None, "traverse", "dqn")


def test_an_off_policy_run_trains_resumes_and_benches(tmp_path: Path) -> None:
    import train

    cfg = tmp_path / "sac.toml"
    cfg.write_text('[env]\ncontrol_period = 0.5\n[sac]\nnet_arch = [16, 16]\nlearning_starts = 64\nbatch_size = 32\n'
                   '[eval]\nfreq = 128\nepisodes = 2\n[checkpoint]\nfreq = 128\n')
    out = tmp_path / "run"
    common = ["--algo", "sac", "--task", "traverse", "--n-envs", "4", "--seed", "2", "--out", str(out),
              "--config", str(cfg), "--eval-episodes", "2", "--torch-threads", "1"]
    assert train.main([*common, "--total-timesteps", "256"]) == 0
    manifest = read_manifest(out)
    assert manifest["algorithm"] == "sac" and manifest["env"]["control_period"] == 0.5
    assert manifest["env_id"] == "HeliMan/Traverse-v2" and manifest["observation"]
    assert train.main([*common, "--total-timesteps", "384", "--resume"]) == 0
    assert read_manifest(out)["num_timesteps"] >= 384
    summary = json.loads((out / "evaluation" / "summary.json").read_text())
    assert summary["controller_settings"]["env_settings"]["control_period"] == 0.5
