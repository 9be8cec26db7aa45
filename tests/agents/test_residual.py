"""agents.residual: the residual agent structure (PPO correcting the PID baseline) and the peak-force reward
term, checked against a plain env driven by the PID controller directly; the critic warm-up; the config
errors; a residual run through train.py into the harness."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import heliman_env  # noqa: F401
from agents.callbacks import CriticWarmup
from agents.config import ConfigError, load_config
from agents.residual import AgentStructure, ResidualVectorEnv
from heliman_env.controllers import make_controller
from heliman_env.sb3 import make_sb3_vec_env
from tests import ROOT

sys.path.insert(0, str(ROOT))

import train

N, SEED, STEPS, HORIZON, WEIGHT = 3, 41, 230, 100, 20.0


def test_zero_residual_is_the_pid_controller_and_the_reward_pays_the_peak_force() -> None:
    """With zero corrections the wrapped env must follow the trajectory of PID driving the plain env, bit
    for bit, across autoresets; the reward differs by WEIGHT x (rise of the running peak) / limit, so each
    episode pays WEIGHT x peak / limit, the peak taken here from the plain env's own info."""
    kw = {"disturbance": "windy", "max_episode_steps": HORIZON}
    structure = AgentStructure(make_controller("pid"), residual_scale=0.5, peak_force_weight=WEIGHT)
    wrapped = make_sb3_vec_env("traverse", N, seed=SEED, wrap=lambda v: ResidualVectorEnv(v, structure), **kw)
    plain = gym.make_vec("HeliMan/Traverse-v2", num_envs=N, vectorization_mode="vector_entry_point",
                         autoreset_mode="same_step", **kw)
    pid = make_controller("pid")
    pid.setup(plain)
    limit = float(plain.unwrapped.core.deck.rsd_max_force)
    obs_w = wrapped.reset()
    obs_p, info_p = plain.reset(seed=[SEED + i for i in range(N)])
    pid.reset(np.ones(N, dtype=bool))
    peak = np.asarray(info_p["probe_force_magnitude"], dtype=float).copy()
    start = peak.copy()  # force at the reset (the claw starts under the probe: zero in practice)
    paid = np.zeros(N)  # shaping paid in the running episode
    episodes_checked = 0
    n_obs = obs_p.shape[1]
    for _ in range(STEPS):
        a_pid = pid(obs_p, info_p)
        np.testing.assert_array_equal(obs_w[:, :n_obs], obs_p)
        np.testing.assert_array_equal(obs_w[:, n_obs : n_obs + 2], a_pid[:, :2])
        np.testing.assert_allclose(obs_w[:, -1], (peak / limit).astype(np.float32))
        obs_w, r_w, done_w, infos_w = wrapped.step(np.zeros((N, 2), dtype=np.float32))
        obs_p, r_p, term, trunc, info_p = plain.step(a_pid)
        done = term | trunc
        np.testing.assert_array_equal(done_w, done)
        force = np.asarray(info_p["probe_force_magnitude"], dtype=float).copy()
        if done.any():
            force[done] = info_p["final_info"]["probe_force_magnitude"][done]
        new_peak = np.maximum(peak, force)
        shaping = r_p.astype(np.float32) - r_w
        paid += shaping
        np.testing.assert_allclose(shaping, WEIGHT * (new_peak - peak) / limit, rtol=1e-5, atol=1e-6)
        for i in np.flatnonzero(done):
            np.testing.assert_array_equal(infos_w[i]["terminal_observation"][:n_obs], info_p["final_obs"][i])
            np.testing.assert_allclose(paid[i], WEIGHT * (new_peak[i] - start[i]) / limit, rtol=1e-4)
            episodes_checked += 1
        peak = np.where(done, np.asarray(info_p["probe_force_magnitude"], dtype=float), new_peak)
        start = np.where(done, peak, start)
        paid[done] = 0.0
        pid.reset(done)
    assert episodes_checked == 2 * N  # two truncations per env within STEPS


def test_combine_adds_the_scaled_correction_to_the_base_rsd_actions() -> None:
    s = AgentStructure(make_controller("pid"), residual_scale=0.5)
    s.base_action = np.array([[0.2, -0.9, 1.0, -1.0], [0.9, 0.0, -1.0, 1.0]], dtype=np.float32)
    out = s.combine(np.array([[-1.0, -1.0], [1.5, 0.3]], dtype=np.float32))
    # 0.2 - 0.5 = -0.3; -0.9 - 0.5 -> clipped -1; 0.9 + 0.5 (correction clipped to 1) -> 1; 0 + 0.15
    np.testing.assert_allclose(out, [[-0.3, -1.0, 1.0, -1.0], [1.0, 0.15, -1.0, 1.0]], rtol=1e-6)
    scaled = AgentStructure(make_controller("pid"), residual_scale=0.5, correction="scaled")
    scaled.base_action = s.base_action.copy()
    out = scaled.combine(np.array([[-1.0, 1.0], [1.0, -0.4]], dtype=np.float32))
    # 0.2 x 0.5 = 0.1; -0.9 x 1.5 -> clipped -1; 0.9 x 1.5 -> clipped 1; 0 x 0.8 = 0 (rest stays rest)
    np.testing.assert_allclose(out, [[0.1, -1.0, 1.0, -1.0], [1.0, 0.0, -1.0, 1.0]], rtol=1e-6)
    fore_aft = AgentStructure(make_controller("pid"), residual_scale=0.5, correction="scaled_fore_aft")
    fore_aft.base_action = s.base_action.copy()
    out = fore_aft.combine(np.array([[-1.0, 1.0], [0.4, -0.4]], dtype=np.float32))
    # fore-aft scaled: 0.2 x 0.5 = 0.1, 0.9 x 1.2 -> 1; lateral added: -0.9 + 0.5 = -0.4, 0 - 0.2 = -0.2
    np.testing.assert_allclose(out, [[0.1, -0.4, 1.0, -1.0], [1.0, -0.2, -1.0, 1.0]], rtol=1e-6)
    plain = AgentStructure(None)
    assert not plain.active and plain.policy_action_dim(4) == 4
    np.testing.assert_allclose(plain.combine(np.array([[2.0, 0.1, -3.0, 0.0]])), [[1.0, 0.1, -1.0, 0.0]], rtol=1e-6)


def test_critic_warmup_holds_the_actor_and_trains_the_critic() -> None:
    import torch
    from stable_baselines3 import PPO

    structure = AgentStructure(make_controller("pid"))
    env = make_sb3_vec_env("traverse", 2, seed=3, wrap=lambda v: ResidualVectorEnv(v, structure))
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=2, seed=0, device="cpu",
                policy_kwargs={"net_arch": [16, 16]})
    pol = model.policy
    actor = [p.detach().clone() for p in (*pol.mlp_extractor.policy_net.parameters(),
                                          *pol.action_net.parameters(), pol.log_std)]
    critic = [p.detach().clone() for p in pol.value_net.parameters()]
    model.learn(256, callback=CriticWarmup(10**9))
    after = [*pol.mlp_extractor.policy_net.parameters(), *pol.action_net.parameters(), pol.log_std]
    assert all(torch.equal(a, b) for a, b in zip(actor, after, strict=True))
    assert not all(torch.equal(a, b) for a, b in zip(critic, pol.value_net.parameters(), strict=True))


@pytest.mark.parametrize(("line", "message"), [
    ('base = "nosuch"', "agent.base = 'nosuch'"),
    ("residual_scale = 0", "agent.residual_scale = 0"),
    ("peak_force_weight = -1.0", "agent.peak_force_weight = -1.0"),
    ("critic_warmup_steps = -5", "agent.critic_warmup_steps = -5"),
    ("critic_warmup_steps = 1.5", "agent.critic_warmup_steps = 1.5: expected int"),
    ('correction = "gain"', "agent.correction = 'gain'"),
    ('correction = "scaled"\nresidual_scale = 1.0', "agent.residual_scale = 1.0: a scaled correction needs < 1"),
])  # fmt: skip
def test_agent_config_errors_name_the_key_and_value(tmp_path: Path, line: str, message: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(f"[agent]\n{line}\n")
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(".", r"\.")):
        load_config(path, "traverse")


def test_residual_run_trains_and_runs_in_the_harness(tmp_path: Path) -> None:
    from agents.policy import load_policy
    from heliman_env.bench.runner import run_bench

    cfg = tmp_path / "residual.toml"
    cfg.write_text('[env]\ndisturbance = "mixed"\n[agent]\nbase = "pid"\npeak_force_weight = 20.0\n'
                   "critic_warmup_steps = 512\n[ppo]\nn_steps = 128\nbatch_size = 256\nn_epochs = 2\n"
                   "net_arch = [16, 16]\nlog_std_init = -3.0\n[eval]\nfreq = 512\nepisodes = 2\n"
                   "[checkpoint]\nfreq = 512\n")
    out = tmp_path / "run"
    assert train.main(["--task", "traverse", "--total-timesteps", "1024", "--n-envs", "4", "--out", str(out),
                       "--config", str(cfg), "--no-final-eval"]) == 0
    # --resume without --config keeps the run's own config (the residual structure), not TASK.toml's
    assert train.main(["--task", "traverse", "--total-timesteps", "1536", "--n-envs", "4", "--out", str(out),
                       "--resume", "--no-final-eval"]) == 0
    assert json.loads((out / "config.json").read_text())["agent"]["base"] == "pid"
    assert json.loads((out / "timing.json").read_text())["total_timesteps"] == 1536
    assert train.main(["--task", "straighten", "--total-timesteps", "2048", "--n-envs", "4", "--out", str(out),
                       "--resume", "--no-final-eval"]) == 2
    policy = load_policy(out)
    assert policy.structure.describe() == {"base": "pid", "correction": "additive", "residual_scale": 0.5,
                                           "peak_force_weight": 20.0}
    result = run_bench(policy, "traverse", "calm", episodes=2, record_traces=False)
    assert len(result.episodes) == 2
    assert result.summary["controller_settings"]["base"] == "pid"
