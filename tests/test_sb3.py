"""The stable-baselines3 VecEnv adapter: SB3's conventions (terminal_observation, TimeLimit.truncated, seed),
VecMonitor/VecNormalize/VecCheckNan on top, reproducible seeding and a tiny PPO run."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecCheckNan, VecEnv, VecMonitor, VecNormalize

from heliman_env.envs import TraverseEnv
from heliman_env.envs.observation import FEATURE_NAMES
from heliman_env.sb3 import HeliManSB3VecEnv, make_sb3_vec_env

TIME = FEATURE_NAMES.index("time")  # observation columns of the default feature table
SIN_HEADING = FEATURE_NAMES.index("sin_heading_error")


def _actions(steps: int, n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (steps, n, 4)).astype(np.float32)


def test_adapter_is_a_vec_env_with_the_single_spaces():
    env = make_sb3_vec_env("traverse", 4, seed=0)
    assert isinstance(env, VecEnv) and isinstance(env, HeliManSB3VecEnv)
    assert env.num_envs == 4
    assert env.observation_space == TraverseEnv().observation_space
    assert env.action_space == TraverseEnv().action_space
    assert env.get_attr("num_envs") == [4] * 4
    assert env.get_attr("max_episode_steps", [0, 2]) == [300, 300]  # 150 s at 0.5 s
    assert env.env_is_wrapped(VecMonitor) == [False] * 4
    assert make_sb3_vec_env("HeliMan/Stow-v1", 1).num_envs == 1
    with pytest.raises(ValueError, match="task"):
        make_sb3_vec_env("land", 2)
    env.close()


def test_seeding_is_reproducible_and_matches_single_envs():
    a = make_sb3_vec_env("traverse", 4, seed=0, disturbance="windy")
    b = make_sb3_vec_env("traverse", 4, seed=0, disturbance="windy")
    oa, ob = a.reset(), b.reset()
    assert oa.tobytes() == ob.tobytes()
    for i in range(4):  # seed(s) seeds env i with s + i
        assert oa[i].tobytes() == TraverseEnv(disturbance="windy").reset(seed=i)[0].tobytes()
    for act in _actions(50, 4):
        ra, rb = a.step(act), b.step(act)
        assert ra[0].tobytes() == rb[0].tobytes() and ra[1].tobytes() == rb[1].tobytes()
    # seeds are used once: the next reset continues the generators (new episodes)
    assert not np.array_equal(a.reset(), oa)
    a.seed(0)
    assert a.reset().tobytes() == oa.tobytes()
    c = make_sb3_vec_env("traverse", 4, seed=1, disturbance="windy")
    assert not np.array_equal(c.reset(), oa)


def test_done_envs_carry_terminal_observation_and_time_limit_flag():
    env = make_sb3_vec_env("traverse", 3, seed=0, max_episode_steps=15)
    obs = env.reset()
    assert set(env.reset_infos[0]) == {"is_success", "cost", "failure"}
    single = TraverseEnv(max_episode_steps=15)
    single.reset(seed=2)
    n_done = 0
    for t, act in enumerate(_actions(45, 3)):
        obs, rewards, dones, infos = env.step(act)
        assert rewards.dtype == np.float32 and dones.dtype == bool and len(infos) == 3
        s_obs, s_rew, s_term, s_trunc, _ = single.step(act[2])
        assert rewards[2] == np.float32(s_rew) and dones[2] == (s_term or s_trunc)
        for i in range(3):
            if dones[i]:
                n_done += 1
                term_obs = infos[i]["terminal_observation"]
                assert term_obs.shape == obs[i].shape and not np.array_equal(term_obs, obs[i])
                assert infos[i]["TimeLimit.truncated"] is True  # truncated at 15 steps, not terminated
                assert {"x", "y", "heading", "probe_force", "is_success", "failure", "cost"} <= set(infos[i])
                assert obs[i][TIME] == 0.0  # the returned obs is the next episode's first
                if i == 2:
                    assert term_obs.tobytes() == s_obs.tobytes()
                    s_obs, _ = single.reset()
            else:
                assert "terminal_observation" not in infos[i] and "TimeLimit.truncated" not in infos[i]
                assert set(infos[i]) == {"is_success", "cost", "failure"}
        assert obs[2].tobytes() == s_obs.tobytes(), f"step {t}"
    assert n_done == 9


def test_terminated_envs_are_not_marked_truncated():
    env = make_sb3_vec_env("traverse", 2, seed=0)
    env.set_options({"x": 10.5 - 5.6 + 0.3, "y": 2.0, "heading_deg": 0.0, "castor_deg": 0.0})  # in the hangar face
    env.reset()
    _, rewards, dones, infos = env.step(np.zeros((2, 4), dtype=np.float32))
    assert dones.all()
    for info in infos:
        assert info["TimeLimit.truncated"] is False and info["failure"] == "hangar_collision"
    assert (rewards < -9.0).all()


def test_monitor_normalize_and_nan_check_wrappers_run():
    venv = VecCheckNan(make_sb3_vec_env("traverse", 4, seed=0, max_episode_steps=20), raise_exception=True)
    venv = VecNormalize(VecMonitor(venv), gamma=0.99)
    obs = venv.reset()
    assert obs.shape == (4, 37) and np.isfinite(obs).all()
    episodes = []
    for act in _actions(60, 4, seed=3):
        obs, rewards, dones, infos = venv.step(act)
        assert np.isfinite(obs).all() and np.isfinite(rewards).all()
        for i in np.flatnonzero(dones):
            assert "terminal_observation" in infos[i] and infos[i]["TimeLimit.truncated"]
            episodes.append(infos[i]["episode"])
    assert len(episodes) == 12
    assert all(ep["l"] == 20 for ep in episodes)
    assert venv.obs_rms.count > 60  # the running statistics were updated
    venv.close()


def test_vec_env_render_and_env_method():
    pytest.importorskip("pygame")
    env = make_sb3_vec_env("traverse", 2, seed=0, render_mode="rgb_array")
    env.reset()
    images = env.get_images()
    assert len(images) == 2 and all(im.shape == (600, 800, 3) for im in images)
    frames = env.env_method("render")[0]  # the native vector env's method, called once
    assert len(frames) == 2 and np.array_equal(frames[1], images[1])
    env.close()


def test_tiny_ppo_learns_without_error():
    env = make_sb3_vec_env("traverse", 2, seed=0)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=2, device="cpu", seed=0, verbose=0)
    model.learn(total_timesteps=256)
    assert model.num_timesteps >= 256
    action, _ = model.predict(env.reset(), deterministic=True)
    assert action.shape == (2, 4) and np.isfinite(action).all()
    env.close()
