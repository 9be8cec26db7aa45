"""Soak: 64 envs x 8,000 random steps of the native vector env (512,000 env steps, about 2,000 same-step
autoresets; HELIMAN_SOAK_STEPS=20000 for the original 1.28 million, about 6 min on a 2-core machine, too long
for the suite's 10-minute budget): no NaN or inf, no exception, every termination explained (success or a
failure reason), every truncation at the horizon. Prints the measured throughput."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from heliman_env.envs import StowVectorEnv, StraightenVectorEnv, TraverseVectorEnv
from heliman_env.envs.observation import FEATURE_NAMES, OBS_BOUND

TIME = FEATURE_NAMES.index("time")  # observation columns of the default feature table
SIN_HEADING = FEATURE_NAMES.index("sin_heading_error")

N_ENVS = 64
STEPS = int(os.environ.get("HELIMAN_SOAK_STEPS", "8000"))  # 20,000 by hand: the docstring
HORIZON = 250  # steps (25 s): short enough that every sub-env runs ~80 episodes
FAILURES = {"off_deck", "hangar_collision"}
RANDOM_KW = {"disturbance": "sea_state",
             "randomisation": {"mass_scale": (0.85, 1.15), "cg_offset_x": (-0.3, 0.3), "cg_offset_y": (-0.05, 0.05),
                               "friction": (0.4, 0.9), "rolling_resistance": (0.01, 0.03)}}


def soak(venv, steps: int, seed: int) -> dict:
    """Random actions: per env a random command held for the episode (resampled every 50 steps) plus
    uniform noise, sometimes beyond [-1, 1]; returns counts and the steps per second."""
    n = venv.num_envs
    rng = np.random.default_rng(seed)
    obs, info = venv.reset(seed=seed)
    assert np.isfinite(obs).all()
    bias = rng.uniform(-1.0, 1.0, (n, 4))
    counts = {"steps": 0, "truncated": 0, "success": 0, **{f: 0 for f in FAILURES}}
    episode_len = np.zeros(n, dtype=np.int64)
    bound = OBS_BOUND
    t0 = time.perf_counter()
    for t in range(steps):
        if t % 50 == 0:
            resample = rng.random(n) < 0.5
            bias[resample] = rng.uniform(-1.0, 1.0, (int(resample.sum()), 4))
        actions = (bias + rng.uniform(-0.6, 0.6, (n, 4))).astype(np.float32)
        obs, rewards, terminated, truncated, info = venv.step(actions)
        episode_len += 1
        if not (np.isfinite(obs).all() and np.isfinite(rewards).all()):
            bad = np.flatnonzero(~np.isfinite(obs).all(axis=1) | ~np.isfinite(rewards))
            raise AssertionError(f"non-finite obs/reward at step {t} in envs {bad}")
        assert np.abs(obs).max() <= bound
        assert np.isfinite(info["x"]).all() and np.isfinite(info["y"]).all() and np.isfinite(info["heading"]).all()
        assert np.isfinite(info["probe_force"]).all() and np.isfinite(info["cost"]).all()
        assert not (terminated & truncated).any()
        done = terminated | truncated
        if done.any():
            final = info["final_info"]
            assert np.array_equal(info["_final_obs"], done) and np.array_equal(info["_final_info"], done)
            for i in np.flatnonzero(done):
                fo = info["final_obs"][i]
                assert fo is not None and np.isfinite(fo).all()
                reason, ok = final["failure"][i], bool(final["is_success"][i])
                if terminated[i]:
                    assert ok != (reason != ""), f"step {t} env {i}: termination with success={ok}, failure={reason!r}"
                    assert ok or reason in FAILURES, f"step {t} env {i}: unexpected failure {reason!r}"
                    counts["success" if ok else reason] += 1
                else:
                    assert reason == "" and not ok and episode_len[i] == HORIZON, f"step {t} env {i}"
                    counts["truncated"] += 1
            episode_len[done] = 0
            bias[done] = rng.uniform(-1.0, 1.0, (int(done.sum()), 4))
            assert (obs[done, TIME] == 0.0).all()  # the next episodes' first observations
        counts["steps"] += n
    counts["seconds"] = time.perf_counter() - t0
    counts["steps_per_second"] = counts["steps"] / counts["seconds"]
    return counts


@pytest.mark.slow
def test_soak_64_envs_of_random_steps(record_property):
    # serial plant step: under pytest -n 2 the other core is busy, and numba's threads then lose (measured
    # 64 envs: 17k env-steps/s serial vs 24k with parallel=True on an idle machine, 11k vs 7k on a busy one)
    venv = StowVectorEnv(num_envs=N_ENVS, max_episode_steps=HORIZON, parallel=False, autoreset_mode="same_step",
                         **RANDOM_KW)
    c = soak(venv, STEPS, seed=2024)
    for k, v in c.items():
        record_property(k, v)
    print(f"\nsoak Stow-v1 {N_ENVS} envs x {STEPS} steps: {c['seconds']:.1f} s, "
          f"{c['steps_per_second']:.0f} env-steps/s, {c}")
    assert c["steps"] == N_ENVS * STEPS
    episodes = c["truncated"] + c["success"] + sum(c[f] for f in FAILURES)
    assert episodes >= N_ENVS * STEPS // HORIZON  # at least one episode per horizon per env
    assert c["truncated"] > 0 and c["off_deck"] > 0, c  # both kinds of ending were exercised


@pytest.mark.parametrize("cls", [StraightenVectorEnv, TraverseVectorEnv])
def test_short_soak_other_tasks(cls):
    c = soak(cls(num_envs=N_ENVS, max_episode_steps=HORIZON, autoreset_mode="same_step", **RANDOM_KW), 1_000, seed=7)
    assert c["truncated"] > 0 and c["truncated"] + c["success"] + sum(c[f] for f in FAILURES) >= N_ENVS * 3
