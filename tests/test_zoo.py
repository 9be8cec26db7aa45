"""rl-zoo3: the shipped hyperparameter files cover every task for PPO, SAC and TQC; rl-zoo3 trains with them
(a short smoke run) on the native batched env through the hook heliman_env.zoo.NativeVecEnv, which steps
exactly as rl-zoo3's own DummyVecEnv; the run loads as data ("sb3:ppo:RUN"), its pickled normalisation is
refused with the conversion command, and the trusted conversion acts as SB3's own loader."""

from __future__ import annotations

import inspect
import shutil
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import heliman_env  # noqa: F401
from heliman_env.envs.registry import TASKS, get_task
from heliman_env.zoo import ZOO_ALGORITHMS, NativeVecEnv, hyperparams_file
from tests import ROOT

pytest.importorskip("rl_zoo3", reason="rl-zoo3 is in the [zoo] extra")

ZOO_KEYS = {"n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "vec_env_wrapper", "policy_kwargs"}


@pytest.mark.parametrize("algo", ZOO_ALGORITHMS)
def test_the_shipped_hyperparameters_name_registered_tasks_with_keys_the_algorithm_takes(algo: str) -> None:
    """Every entry is a registered env id or `default` (which serves every task without an entry)."""
    from rl_zoo3.utils import ALGOS

    data = yaml.safe_load(hyperparams_file(algo).read_text())
    assert "default" in data and set(data) - {"default"} <= set(TASKS)
    accepted = set(inspect.signature(ALGOS[algo].__init__).parameters)
    for env_id, h in data.items():
        assert set(h) - ZOO_KEYS <= accepted, (env_id, set(h) - ZOO_KEYS - accepted)
        assert h["vec_env_wrapper"] == "heliman_env.zoo.NativeVecEnv"
        assert h["env_kwargs"]["control_period"] == 0.5 and h["env_kwargs"]["actions"] == "full"
        gym.make(env_id if env_id != "default" else get_task("traverse").env_id, **h["env_kwargs"]).close()


def test_the_native_hook_steps_as_rl_zoo3s_dummy_vec_env() -> None:
    from stable_baselines3.common.env_util import make_vec_env

    def envs():
        spec = gym.spec("HeliMan/Traverse-v1")
        return make_vec_env(lambda **kw: spec.make(**kw), n_envs=3, seed=7,
                            env_kwargs={"control_period": 0.5, "max_episode_steps": 4})

    dummy, native = envs(), NativeVecEnv(envs())
    assert native.num_envs == 3 and native.env_kwargs["control_period"] == 0.5
    obs_d, obs_n = dummy.reset(), native.reset()
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(9):
        np.testing.assert_array_equal(obs_d, obs_n)
        a = rng.uniform(-1, 1, (3, 4)).astype(np.float32)
        obs_d, r_d, done_d, info_d = dummy.step(a)
        obs_n, r_n, done_n, info_n = native.step(a)
        np.testing.assert_array_equal(r_d, r_n)
        np.testing.assert_array_equal(done_d, done_n)
        for i in np.flatnonzero(done_d):
            np.testing.assert_array_equal(info_d[i]["terminal_observation"], info_n[i]["terminal_observation"])
            assert info_n[i]["episode"]["l"] == info_d[i]["episode"]["l"]  # the VecMonitor's episode record
            ends += 1
    assert ends >= 3


@pytest.fixture(scope="module")
def zoo_run(tmp_path_factory) -> Path:
    """A short rl-zoo3 PPO run with the shipped hyperparameters (normalised, on the native env)."""
    logs = tmp_path_factory.mktemp("zoo")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "HeliMan/Traverse-v1", "--gym-packages",
           "heliman_env", "--conf-file", str(hyperparams_file("ppo")), "-n", "256", "--eval-freq", "-1",
           "--log-folder", str(logs), "--seed", "3", "-params", "n_envs:2", "n_steps:64", "batch_size:64",
           "n_epochs:1", "policy_kwargs:dict(net_arch=[16])"]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    run = logs / "ppo" / "HeliMan-Traverse-v1_1"
    assert (run / "HeliMan-Traverse-v1.zip").is_file() and (run / "HeliMan-Traverse-v1" / "vecnormalize.pkl").is_file()
    # one VecMonitor records both envs: no header-only Monitor file of the envs the hook replaced
    assert sorted(f.name for f in run.glob("*monitor.csv")) == ["0.monitor.csv"]
    return run


@pytest.mark.slow
def test_rl_zoo3_record_video_on_a_run_of_the_shipped_config(zoo_run: Path) -> None:
    """rl-zoo3's record_video (which takes no --gym-packages) through `python -m heliman_env.zoo record_video`:
    the ids registered, the native hook's env rendering rgb_array frames into the video."""
    pytest.importorskip("moviepy", reason="moviepy is in the [render] extra")
    cmd = [sys.executable, "-m", "heliman_env.zoo", "record_video", "--algo", "ppo", "--env", "HeliMan/Traverse-v1",
           "-f", str(zoo_run.parents[1]), "-n", "8", "--seed", "1"]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    videos = list((zoo_run / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


@pytest.mark.slow
def test_an_rl_zoo3_run_loads_as_data_converts_and_benches(zoo_run: Path, tmp_path: Path) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from agents.convert import main as convert
    from agents.policy import pad_rows
    from agents.zoo import read_zoo_yaml
    from heliman_env.bench.runner import run_bench
    from heliman_env.controllers import make_controller

    # the normalised run: its pickle is refused, with the command that converts it
    with pytest.raises(ValueError, match=r"vecnormalize.pkl: .* python -m agents.convert --trust-pickle"):
        make_controller(f"sb3:ppo:{zoo_run}")

    # the same run without its normalisation loads from the zip's weights, no pickle opened
    plain = tmp_path / "plain"
    shutil.copytree(zoo_run, plain)
    (plain / "HeliMan-Traverse-v1" / "vecnormalize.pkl").unlink()
    config = plain / "HeliMan-Traverse-v1" / "config.yml"
    config.write_text(yaml.safe_dump({**read_zoo_yaml(config), "normalize": False}))
    policy = make_controller(f"sb3:ppo:{plain}")
    assert policy.env_settings == {"control_period": 0.5, "actions": "full"}
    assert policy.trained_env_id == "HeliMan/Traverse-v1"
    sb3_model = PPO.load(zoo_run / "HeliMan-Traverse-v1.zip", device="cpu")  # the test's own file: trusted
    obs = np.random.default_rng(1).normal(size=(4, *policy.manifest["observation_shape"])).astype(np.float32)
    block = pad_rows(obs)  # the policy evaluates its network in blocks of BLOCK rows: the SB3 model on the same
    np.testing.assert_array_equal(policy.act(obs), np.clip(sb3_model.predict(block, deterministic=True)[0][:4], -1, 1))
    with pytest.raises(ValueError, match=r"holds a 'ppo' policy, not 'sac'"):
        make_controller(f"sb3:sac:{plain}")

    # the trusted conversion keeps the normalisation and the env settings
    dst = tmp_path / "converted"
    assert convert(["--trust-pickle", str(zoo_run), str(dst)]) == 0
    converted = make_controller(f"sb3:ppo:{dst}")
    assert converted.env_settings["control_period"] == 0.5 and converted.env_settings["actions"] == "full"
    venv = DummyVecEnv([lambda: gym.make("HeliMan/Traverse-v1", control_period=0.5)])
    norm = VecNormalize.load(str(zoo_run / "HeliMan-Traverse-v1" / "vecnormalize.pkl"), venv)
    expected = sb3_model.predict(norm.normalize_obs(obs), deterministic=True)[0]
    np.testing.assert_allclose(converted.act(obs), np.clip(expected, -1, 1), rtol=1e-6, atol=1e-6)
    # trained on Traverse-v1: suite v3 is the newest that scores the v1 tasks
    result = run_bench(f"sb3:ppo:{dst}", "traverse", "calm", episodes=2, version="v3", record_traces=False)
    assert result.summary["controller_settings"]["env_settings"]["control_period"] == 0.5
