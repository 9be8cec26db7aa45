"""A new task is one file plus one registry line: tests/envs/park_task.py defines "park" (with a reward term
of its own), and the fixture adds its module to registry.SHIPPED_TASK_MODULES and registers the shipped
set, as importing heliman_env.envs does. Everything that lists tasks then has it: gym.make and the native
vector env, the SB3 adapter, `heliman bench` with the PID baseline (which picks its phases from the task's
manoeuvre), rl-zoo3's hyperparameters (the shipped files' `default`), a train.py smoke run, the
leaderboard campaign, the golden bench runs and the benchmarks' task lists. No other file names it."""

from __future__ import annotations

import json
import math
import sys

import gymnasium as gym
import numpy as np
import pytest

from heliman_env.envs import registry
from heliman_env.model import readout
from tests import ROOT
from tests.envs.park_task import PARK

sys.path.insert(0, str(ROOT))


@pytest.fixture(scope="module")
def park():
    """The one registry line, for this module's tests; removed afterwards (other tests list the tasks)."""
    shipped = registry.SHIPPED_TASK_MODULES
    registry.SHIPPED_TASK_MODULES = (*shipped, "tests.envs.park_task")
    registry.register_shipped()
    yield PARK
    registry.SHIPPED_TASK_MODULES = shipped
    registry.unregister_task(PARK)


def test_gym_make_and_the_native_vector_env(park):
    env = gym.make(park.env_id)
    obs, info = env.reset(seed=5)
    core = env.unwrapped.core
    assert core.max_episode_steps == 80 and env.observation_space.contains(obs)  # 40 s at 0.5 s
    assert obs.shape == (33,) and core.observation.columns[:2] == ("x_to_goal", "probe_lateral")
    x0 = info["x"]
    assert core.goal[0].tolist() == [pytest.approx(x0 + 3.0), 0.0, 0.0, 3.0]  # and the distance
    assert "## Description" in type(env.unwrapped).__doc__ and "## Version History" in type(env.unwrapped).__doc__
    assert "`probe_offset`" in type(env.unwrapped).__doc__  # its reward table, from its declaration
    _, reward, _, _, info = env.step(np.array([0.0, 1.0, 0.0, 0.0], dtype=np.float32))
    # its own term: 2 per s times |probe y| (the goal is on the track), times the 0.5 s period, negative
    probe_y = core.plant.readout[0, readout.column("probe_y")]
    assert probe_y != 0.0 and info["reward_probe_offset"] == pytest.approx(-2.0 * 0.5 * abs(probe_y), rel=1e-12)
    assert sum(info[f"reward_{t.name}"] for t in park.reward) == reward
    venv = gym.make_vec(park.env_id, num_envs=3, vectorization_mode="vector_entry_point")
    vobs, _ = venv.reset(seed=5)
    assert vobs[0].tobytes() == obs.tobytes()  # sub-env 0 seeded 5 is the single env seeded 5
    for _ in range(3):
        vobs, rewards, *_ = venv.step(np.zeros((3, 4), dtype=np.float32))
    assert vobs.shape == (3, 33) and np.isfinite(rewards).all()
    venv.close()
    env.close()


def test_the_sb3_adapter(park):
    from heliman_env.sb3 import make_sb3_vec_env

    venv = make_sb3_vec_env("park", 2, seed=1)
    obs = venv.reset()
    venv.step_async(np.zeros((2, 4), dtype=np.float32))
    obs, _rewards, dones, infos = venv.step_wait()
    assert obs.shape == (2, 33) and len(infos) == 2 and not dones.any()
    venv.close()


def test_heliman_bench_with_the_pid_baseline(park, tmp_path, capsys):
    from heliman_env.cli import main

    out = tmp_path / "bench"
    assert main(["bench", "--task", "park", "--controller", "pid", "--episodes", "3", "--out", str(out),
                 "--suite-version", "v2", "--no-plot", "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["env_id"] == "HeliMan/Park-v1" and summary["suite_base_seed"] == 810_000
    assert summary["success_rate"] == 1.0  # PID tows to the goal and stops (its traverse phase)
    assert all(math.isfinite(v) for v in (summary["mean_time_s"], summary["peak_probe_force_kN"]))
    capsys.readouterr()


def test_rl_zoo3_reads_hyperparameters_for_it(park, tmp_path):
    """rl-zoo3's own ExperimentManager finds and preprocesses the shipped PPO hyperparameters for the new id
    (the files' `default` entry), the native hook included."""
    pytest.importorskip("rl_zoo3")
    import argparse

    from rl_zoo3.exp_manager import ExperimentManager

    from heliman_env.zoo import hyperparams_file

    manager = ExperimentManager(argparse.Namespace(), "ppo", park.env_id, str(tmp_path), n_timesteps=64,
                                config=str(hyperparams_file("ppo")), verbose=0)
    raw, saved = manager.read_hyperparameters()
    hyperparams, _wrapper, _callbacks, vec_wrapper = manager._preprocess_hyperparams(raw)
    assert saved["env_kwargs"]["control_period"] == 0.5 and "n_steps" in hyperparams
    assert vec_wrapper is not None  # heliman_env.zoo.NativeVecEnv, resolved
    gym.make(park.env_id, **saved["env_kwargs"]).close()


def test_a_train_py_smoke_run(park, tmp_path, capsys):
    import train

    out = tmp_path / "run"
    cfg = tmp_path / "park.toml"  # a task without a shipped config trains on the defaults, here made small
    cfg.write_text("[ppo]\nn_steps = 64\nbatch_size = 128\n[eval]\nfreq = 128\nepisodes = 2\n")
    assert train.main(["--task", "park", "--total-timesteps", "256", "--n-envs", "2", "--out", str(out),
                       "--config", str(cfg), "--eval-episodes", "2", "--tensorboard"]) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["task"] == "park" and (out / "policy.pt").is_file() and (out / "manifest.json").is_file()
    assert json.loads((out / "evaluation" / "summary.json").read_text())["episodes"] == 2
    capsys.readouterr()


def test_every_task_list_has_it(park):
    from benchmarks import leaderboard as LB
    from benchmarks import ppo_campaign
    from heliman_env.bench.campaign import jobs_from_product
    from tests.golden.outputs import bench_runs

    # park is a version-1 task: the leaderboard of the suite that scores that task version (v2) has it
    assert "park" in LB.suite_tasks("v2") and "park" in ppo_campaign.campaign_tasks()
    assert any(j.task == "park" for j in LB.leaderboard_jobs(["pid"], list(LB.suite_tasks("v2")), ["calm"], 1, "v2"))
    assert "park" not in LB.leaderboard_tasks()  # suite v4 scores the version-2 tasks
    assert any(j.task == "park" for j in jobs_from_product(["pid"], version="v2"))
    assert not any(j.task == "park" for j in jobs_from_product(["pid"]))  # the default suite scores v2 tasks
    assert ("park", "calm") in bench_runs()
