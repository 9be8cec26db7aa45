"""Observation noise and actuation delay (heliman_env/envs/disturbances.py), and the safe-control episode
cost: determinism (same seed, same noisy observations, single env and vector sub-env alike), the noise's
statistics against its configured standard deviation, the delay as a time shift of the undelayed
trajectory, clear errors for bad options, and info["episode_cost"] as the control-period sum of the
per-step costs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import heliman_env  # noqa: F401  (registers the ids)
from heliman_env.envs import TraverseEnv, TraverseVectorEnv
from heliman_env.envs.conditions import load_conditions

NOISE = {"heading_error": 0.002, "probe_lateral": 0.01, "probe_fy_h": 300.0, "side_force_ratio": 0.02}


def _run_single(seed: int, actions: np.ndarray, **kw) -> tuple[np.ndarray, list[dict]]:
    env = TraverseEnv(**kw)
    obs, info = env.reset(seed=seed)
    out, infos = [obs], [info]
    for a in actions:
        obs, _r, term, trunc, info = env.step(a)
        out.append(obs)
        infos.append(info)
        if term or trunc:
            break
    return np.array(out), infos


def test_noisy_observations_are_reproducible_in_single_and_vector_envs():
    actions = np.random.default_rng(3).uniform(-1, 1, (40, 3, 4)).astype(np.float32)
    kw = {"disturbance": "windy", "observation_noise": NOISE}
    venv = TraverseVectorEnv(num_envs=3, **kw)
    vobs, _ = venv.reset(seed=100)
    vec = [vobs]
    for a in actions:
        vobs, *_ = venv.step(a)
        vec.append(vobs)
    vec = np.array(vec)
    for i in range(3):
        single, _ = _run_single(100 + i, actions[:, i], **kw)
        assert single.tobytes() == vec[:, i].tobytes()
    again, _ = _run_single(101, actions[:, 1], **kw)
    assert again.tobytes() == vec[:, 1].tobytes()
    quiet, _ = _run_single(101, actions[:, 1], disturbance="windy")
    assert quiet.tobytes() != again.tobytes()


def test_noise_has_the_configured_spread_and_leaves_the_truth_alone():
    """Held at rest on a calm deck the true heading is constant, so the decoded heading error's spread is the
    noise's; info (the truth) and the trajectory do not see the noise."""
    env = TraverseEnv(observation_noise={"heading_error": 0.002}, max_episode_steps=2100)
    obs, info = env.reset(seed=7, options={"heading_deg": 0.5})
    decode = env.core.decode_observation
    headings, truth = [], []
    for _ in range(2000):
        obs, _r, _t, _tr, info = env.step(np.zeros(4, dtype=np.float32))
        headings.append(decode(obs[None])["heading_error"][0])
        truth.append(info["heading"])
    err = np.array(headings) - np.array(truth)
    assert abs(err.mean()) < 4 * 0.002 / np.sqrt(len(err))
    assert err.std() == pytest.approx(0.002, rel=0.1)
    plain = TraverseEnv(max_episode_steps=2100)
    plain.reset(seed=7, options={"heading_deg": 0.5})
    for _ in range(2000):
        _o, _r, _t, _tr, plain_info = plain.step(np.zeros(4, dtype=np.float32))
    assert plain_info["heading"] == info["heading"] and plain_info["x"] == info["x"]


def test_actuation_delay_shifts_the_trajectory_by_the_delay():
    """At rest on a calm deck nothing moves before the first command arrives, so the delayed env at time t is
    the undelayed one at t - delay, bit for bit: 0.2 s (two control periods) against the same env, and 0.03 s
    (three physics steps, inside a control period) against an env stepped every physics step."""
    rng = np.random.default_rng(5)
    held = np.repeat(rng.uniform(-1, 1, (8, 4)), 5, axis=0).astype(np.float32)
    held[:, 2:] = 0.0  # switches held in their dead band
    _, plain = _run_single(11, held, control_period=0.1)
    _, delayed = _run_single(11, held, actuation_delay=0.2, control_period=0.1)
    for k in range(len(held) - 2):
        assert np.array_equal(delayed[k + 2]["rsd_position"], plain[k]["rsd_position"])
        assert delayed[k + 2]["heading"] == plain[k]["heading"]
    assert np.array_equal(delayed[1]["rsd_position"], delayed[0]["rsd_position"])  # nothing has arrived yet
    fine_actions = np.repeat(held, 10, axis=0)
    _, fine = _run_single(11, fine_actions, control_period=0.01)
    _, split = _run_single(11, held, actuation_delay=0.03, control_period=0.1)
    for k in range(1, len(held)):
        assert np.array_equal(split[k]["rsd_position"], fine[10 * k - 3]["rsd_position"])
        assert split[k]["y"] == fine[10 * k - 3]["y"]


def test_bad_disturbance_options_are_refused_with_the_allowed_values():
    with pytest.raises(ValueError, match=r"actuation_delay=0.015 s: must be a whole number of physics steps"):
        TraverseEnv(actuation_delay=0.015)
    with pytest.raises(ValueError, match=r"actuation_delay=-0\.1"):
        TraverseEnv(actuation_delay=-0.1)
    with pytest.raises(ValueError, match=r"'bogus' is not an observed quantity.*heading_error"):
        TraverseEnv(observation_noise={"bogus": 0.1})
    with pytest.raises(ValueError, match="castor_locked"):  # a flag takes no noise
        TraverseEnv(observation_noise={"castor_locked": 0.1})
    with pytest.raises(ValueError, match="heading_error = -1"):
        TraverseEnv(observation_noise={"heading_error": -1})
    with pytest.raises(ValueError, match="a table"):
        TraverseEnv(observation_noise=0.1)


def test_noise_on_a_quantity_only_another_task_version_observes_is_skipped():
    """One conditions file serves both task versions: the v2 observation's deck forces take noise there, and
    a v1 env (which does not observe them) skips them, its observations those of the same noise without
    them; a v2 env noises them."""
    from heliman_env.envs.registry import env_classes

    v1, _ = env_classes("HeliMan/Traverse-v1")
    v2, _ = env_classes("HeliMan/Traverse-v2")
    base = {"heading_error": 0.002}
    extra = {**base, "specific_force_y_h": 0.5}
    a, b = v1(observation_noise=base), v1(observation_noise=extra)
    assert a.reset(seed=3)[0].tobytes() == b.reset(seed=3)[0].tobytes()
    clean, noisy = v2(observation_noise=base), v2(observation_noise=extra)
    column = clean.core.observation.index("deck_force_y")
    oc, on = clean.reset(seed=3)[0], noisy.reset(seed=3)[0]
    assert oc[column] != on[column]
    with pytest.raises(ValueError, match="'time' is not an observed quantity"):  # read by no observation
        v1(observation_noise={"time": 0.1})


def test_conditions_with_disturbances_and_their_suite_version():
    conditions = load_conditions()
    assert conditions["delayed"].actuation_delay == 0.2 and conditions["delayed"].wind_speed == (5.0, 15.0)
    assert conditions["degraded"].observation_noise["heading_error"] > 0
    assert conditions["degraded"].roll_amplitude_deg == (1.0, 4.0)
    assert conditions["windy"].observation_noise == {} and conditions["windy"].actuation_delay == 0.0
    env = TraverseEnv(disturbance="degraded")
    assert env.core.actuation_delay == pytest.approx(0.2) and env.core.noise is not None
    from heliman_env.bench.suite import conditions as suite_conditions

    assert suite_conditions("v2") == ["calm", "windy", "sea_state"]
    assert suite_conditions("v3") == ["calm", "windy", "sea_state", "mixed", "noisy", "delayed", "degraded"]


def test_episode_cost_is_the_control_period_sum_of_the_step_costs():
    """Held full aft from the start the claw reaches its travel end: travel-limit costs accumulate."""
    venv = gym.make_vec("HeliMan/Traverse-v1", num_envs=2, vectorization_mode="vector_entry_point",
                        max_episode_steps=200, control_period=0.1, autoreset_mode="same_step")
    _obs, info = venv.reset(seed=0)
    assert np.all(info["episode_cost"] == 0.0)
    total = np.zeros(2)
    a = np.zeros((2, 4), dtype=np.float32)
    a[:, 0] = -1.0
    for _ in range(200):
        _obs, _r, term, trunc, info = venv.step(a)
        done = term | trunc
        step_info = info["final_info"] if done.any() else info
        total += step_info["cost"] * 0.1
        if done.any():
            break
    assert done.all() and total.min() > 1.0
    np.testing.assert_allclose(info["final_info"]["episode_cost"], total, rtol=1e-12)
    assert np.all(info["episode_cost"] == 0.0)  # the new episodes start at zero


def test_pending_actions_are_the_ones_the_next_periods_apply():
    """With a 1.2 s delay at 0.5 s (2 whole periods and 20 steps), the action given 2 periods before a period
    takes effect in it; the two given since are pending, the older first, and are applied next in that order."""
    from heliman_env.envs.disturbances import ActuationDelay

    class Core:  # records what the delay applies
        def __init__(self):
            self.applied = []
            self.plant = type("P", (), {"step": lambda _self, n: None, "readout": np.zeros((1, 64))})()

        def apply_actions(self, a):
            self.applied.append(float(a[0, 0]))

    delay, core = ActuationDelay(120, 50, 1, 4), Core()
    for v in (0.1, 0.2, 0.3):
        delay.step(core, np.full((1, 4), v))
    assert core.applied == [0.0, 0.0, 0.1]  # nothing pending at the start: the RSD holds still
    pending = delay.pending(np.array([0]))
    assert pending.shape == (1, 2, 4)
    np.testing.assert_array_equal(pending[0, :, 0], [0.2, 0.3])
    for v in (0.4, 0.5):
        delay.step(core, np.full((1, 4), v))
    assert core.applied[-2:] == [0.2, 0.3]
    assert ActuationDelay(20, 50, 1, 4).pending(np.array([0])).shape == (1, 0, 4)
