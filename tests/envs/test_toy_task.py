"""A new task needs one file: this one. It defines "park" (tow an aligned aircraft 3 m along the track and
stop there), registers it, and runs it through gym.make, gym.make_vec with the native vector entry point,
the SB3 adapter, `heliman bench` with the PID baseline (which picks its phases from the task's manoeuvre),
and a train.py smoke run. No other file of the repository names it."""

from __future__ import annotations

import json
import math

import gymnasium as gym
import numpy as np
import pytest
from numba import njit

from heliman_env.envs import quantities as Q
from heliman_env.envs import register_task
from heliman_env.envs.registry import ENV_CLASSES, TASKS, Start, Task, TaskDocs

PARK_DISTANCE = 3.0  # m along the track
TOLERANCE = 0.2  # m
STOPPED = 0.02  # m/s


def goal_ahead(x: float, y: float, heading: float, deck: object) -> tuple[float, float, float]:
    return x + PARK_DISTANCE, 0.0, 0.0


@njit
def park_goal(quantities, env_ids, potential, goal_met):
    for i in env_ids:
        q = quantities[i]
        potential[i] = -abs(q[Q.X_TO_GOAL]) / PARK_DISTANCE
        goal_met[i] = abs(q[Q.X_TO_GOAL]) < TOLERANCE and q[Q.SPEED] < STOPPED


PARK = Task(
    name="park", version=1, summary="Tow an aligned aircraft 3 m along the track and stop", episode_time=40.0,
    start=Start(x=(-0.2, 0.2), y=(-0.05, 0.05), heading_deg=(-0.5, 0.5), castor_deg=(0.0, 0.0), castor_mode=1),
    goal=goal_ahead, goal_kernel=park_goal, manoeuvre=("traverse",), suite_seed=800_000, hold_time=1.0,
    docs=TaskDocs(description="Tow 3 m and stop.", potential="-|x_goal - x| / 3 m.", starting_state="Aligned.",
                  episode_end="Termination: parked and stopped for 1 s.", version_history="- v0: a test task."),
)  # fmt: skip


@pytest.fixture(scope="module")
def park():
    """Register the task for this module's tests, and remove it afterwards (other tests list the tasks)."""
    if PARK.env_id not in TASKS:
        globals()["ParkEnv"], globals()["ParkVectorEnv"] = register_task(PARK, __name__)
    yield PARK
    TASKS.pop(PARK.env_id, None)
    ENV_CLASSES.pop(PARK.env_id, None)
    gym.envs.registration.registry.pop(PARK.env_id, None)


def test_gym_make_and_the_native_vector_env(park):
    env = gym.make(park.env_id)
    obs, info = env.reset(seed=5)
    assert env.unwrapped.core.max_episode_steps == 400 and env.observation_space.contains(obs)
    x0 = info["x"]
    assert env.unwrapped.core.goal[0].tolist() == [pytest.approx(x0 + 3.0), 0.0, 0.0, 3.0]  # and the distance
    assert "## Description" in type(env.unwrapped).__doc__ and "## Version History" in type(env.unwrapped).__doc__
    venv = gym.make_vec(park.env_id, num_envs=3, vectorization_mode="vector_entry_point")
    vobs, _ = venv.reset(seed=5)
    assert vobs[0].tobytes() == obs.tobytes()  # sub-env 0 seeded 5 is the single env seeded 5
    for _ in range(3):
        vobs, rewards, *_ = venv.step(np.zeros((3, 4), dtype=np.float32))
    assert vobs.shape == (3, env.observation_space.shape[0]) and np.isfinite(rewards).all()
    venv.close()
    env.close()


def test_the_sb3_adapter(park):
    from heliman_env.sb3 import make_sb3_vec_env

    venv = make_sb3_vec_env("park", 2, seed=1)
    obs = venv.reset()
    venv.step_async(np.zeros((2, 4), dtype=np.float32))
    obs, _rewards, dones, infos = venv.step_wait()
    assert obs.shape[0] == 2 and len(infos) == 2 and not dones.any()
    venv.close()


def test_heliman_bench_with_the_pid_baseline(park, tmp_path, capsys):
    from heliman_env.cli import main

    out = tmp_path / "bench"
    assert main(["bench", "--task", "park", "--controller", "pid", "--episodes", "3", "--out", str(out),
                 "--no-plot", "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["env_id"] == "HeliMan/Park-v1" and summary["suite_base_seed"] == 810_000
    assert summary["success_rate"] == 1.0  # PID tows to the goal and stops (its traverse phase)
    assert all(math.isfinite(v) for v in (summary["mean_time_s"], summary["peak_probe_force_kN"]))
    capsys.readouterr()


def test_a_train_py_smoke_run(park, tmp_path, capsys):
    import train

    out = tmp_path / "run"
    cfg = tmp_path / "park.toml"  # a task without a shipped config trains on the defaults, here made small
    cfg.write_text("[ppo]\nn_steps = 64\nbatch_size = 128\n[eval]\nfreq = 128\nepisodes = 2\n")
    assert train.main(["--task", "park", "--total-timesteps", "256", "--n-envs", "2", "--out", str(out),
                       "--config", str(cfg), "--eval-episodes", "2"]) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["task"] == "park" and (out / "policy.pt").is_file() and (out / "manifest.json").is_file()
    assert json.loads((out / "evaluation" / "summary.json").read_text())["episodes"] == 2
    capsys.readouterr()
