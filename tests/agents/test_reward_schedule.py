"""The training-side reward schedule ([reward_schedule], agents/callbacks.py RewardSchedule): its factor by
hand, the env's weights replaced in place acting as an env built with them (bit for bit), and a train.py
run that scales the named terms and refuses a term the task's reward has not."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from agents.callbacks import RewardSchedule, schedule_factor
from heliman_env.envs.registry import env_classes
from tests import ROOT

sys.path.insert(0, str(ROOT))


def test_the_factor_by_hand():
    assert schedule_factor(0, 100, 300, 0.2) == 0.2
    assert schedule_factor(100, 100, 300, 0.2) == 0.2
    assert schedule_factor(200, 100, 300, 0.2) == pytest.approx(0.6)  # halfway: 0.2 + 0.8 / 2
    assert schedule_factor(300, 100, 300, 0.2) == 1.0
    assert schedule_factor(10**9, 100, 300, 0.0) == 1.0


def _rollout(env, actions):
    env.reset(seed=[5, 6])
    out = []
    for a in actions:
        _, r, term, trunc, _ = env.step(a)
        out.append((r.copy(), term.copy(), trunc.copy()))
    return out


def test_weights_set_in_place_act_as_an_env_built_with_them():
    """A v2 Traverse vector env whose peak_force and safe_success weights are set after it is built gives the
    rewards of one built with them, bit for bit, and None restores its own; a bad name is refused."""
    _, vector = env_classes("HeliMan/Traverse-v2")
    actions = np.random.default_rng(0).uniform(-1, 1, (60, 2, 4)).astype(np.float32)
    weights = {"peak_force": 7.0, "safe_success": 3.0}
    built = vector(num_envs=2, reward_weights=weights, disturbance="windy", autoreset_mode="same_step")
    later = vector(num_envs=2, disturbance="windy", autoreset_mode="same_step")
    plain = vector(num_envs=2, disturbance="windy", autoreset_mode="same_step")
    later.set_reward_weights(weights)
    a, b = _rollout(built, actions), _rollout(later, actions)
    for (ra, ta, ua), (rb, tb, ub) in zip(a, b, strict=True):
        assert ra.tobytes() == rb.tobytes() and (ta == tb).all() and (ua == ub).all()
    later.set_reward_weights(None)
    c, d = _rollout(plain, actions), _rollout(later, actions)
    assert all(x[0].tobytes() == y[0].tobytes() for x, y in zip(c, d, strict=True))
    assert any(x[0].tobytes() != y[0].tobytes() for x, y in zip(a, c, strict=True))  # the weights do matter
    with pytest.raises(ValueError, match="reward_weights key 'nope'"):
        later.set_reward_weights({"nope": 1.0})


class _Env:
    def __init__(self) -> None:
        self.calls: list[dict] = []

    def env_method(self, name, weights):
        assert name == "set_reward_weights"
        self.calls.append(weights)


class _Logger:
    def record(self, *args) -> None:
        pass


def test_the_callback_scales_the_named_terms_before_each_rollout():
    cb = RewardSchedule({"peak_force": 40.0}, start=0, end=1000, initial=0.0)
    env = _Env()
    cb.model = type("M", (), {"num_timesteps": 0, "logger": _Logger(), "get_env": lambda self: env})()
    cb._on_training_start()
    for steps in (250, 250, 1000, 5000):  # an unchanged factor is not set again
        cb.model.num_timesteps = steps
        cb._on_rollout_start()
    assert env.calls == [{"peak_force": 0.0}, {"peak_force": 10.0}, {"peak_force": 40.0}]


def test_a_run_with_a_schedule_and_one_naming_no_term(tmp_path: Path, capsys):
    import train

    cfg = tmp_path / "cfg.toml"
    base = ('[ppo]\nn_steps = 16\nbatch_size = 32\nn_epochs = 1\nnet_arch = [8, 8]\n[eval]\nfreq = 10000\n'
            'episodes = 1\n[checkpoint]\nfreq = 10000\n')
    cfg.write_text(base + '[reward_schedule]\nenabled = true\nterms = ["peak_force", "nope"]\nend = 64\n')
    args = ["--task", "traverse", "--n-envs", "2", "--total-timesteps", "64", "--seed", "0", "--torch-threads", "1",
            "--no-final-eval", "--config", str(cfg)]
    assert train.main([*args, "--out", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err
    assert "reward_schedule.terms: 'nope' is no reward term of task 'traverse'" in err and "\n" == err[-1]
    assert not (tmp_path / "bad").exists()
    cfg.write_text(base + '[reward_schedule]\nenabled = true\nterms = ["peak_force"]\nend = 64\n')
    assert train.main([*args, "--out", str(tmp_path / "run")]) == 0
    saved = json.loads((tmp_path / "run" / "config.json").read_text())
    assert saved["reward_schedule"] == {"enabled": True, "terms": ["peak_force"], "start": 0, "end": 64,
                                        "initial": 0.0}
