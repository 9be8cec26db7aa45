"""PPO-Lagrangian (agents/lagrangian.py) where the answer is known: the multiplier's updates by hand (the
Lagrangian's gradient ascent and the PID form); with a budget every policy meets, the multiplier stays at 0
and a train.py run equals plain PPO's bit for bit; with a budget no policy can meet, the multiplier grows
without bound; its state survives a checkpoint and --resume."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from agents.lagrangian import STATE_FILE, CostPenalty, LagrangeMultiplier, MultiplierUpdate, load_state
from tests import ROOT

sys.path.insert(0, str(ROOT))


def test_the_multiplier_updates_by_hand():
    m = LagrangeMultiplier(budget=1.0, lr=0.1)  # gradient ascent on the dual, lambda >= 0
    assert [round(m.update(c), 12) for c in (3.0, 2.0, 0.0, 0.0, 0.0)] == [0.2, 0.3, 0.2, 0.1, 0.0]
    pid = LagrangeMultiplier(budget=1.0, lr=0.1, kp=0.5, kd=2.0)
    # e = 2: I = 2, lambda = 0.5 * 2 + 0.1 * 2 = 1.2; then e = 1, rise 0: I = 3, 0.5 + 0.3 = 0.8;
    # then e = 3, the cost rising 2: I = 6, 1.5 + 0.6 + 2 x 2 = 6.1
    assert [round(pid.update(c), 12) for c in (3.0, 2.0, 4.0)] == [1.2, 0.8, 6.1]
    with pytest.raises(ValueError, match=r"lagrangian.lr = -1"):
        LagrangeMultiplier(budget=1.0, lr=-1.0)


class FakeVec:
    """Two envs whose episodes end every `length` steps with cost 1 per step (each step costs 0.5 s)."""

    num_envs, observation_space, action_space, render_mode = 2, None, None, None

    def __init__(self, length: int) -> None:
        self.length, self.t = length, 0

    def reset(self):
        return np.zeros((2, 1))

    def step_async(self, actions) -> None:
        pass

    def step_wait(self):
        self.t += 1
        done = self.t % self.length == 0
        infos = [{"cost": 1.0, **({"episode_cost": 0.5 * self.length} if done else {})} for _ in range(2)]
        return np.zeros((2, 1)), np.ones(2, dtype=np.float32), np.full(2, done), infos


def test_an_unmeetable_budget_grows_the_multiplier_without_bound_and_penalises():
    penalty = CostPenalty(FakeVec(length=4), LagrangeMultiplier(budget=0.0, lr=0.05), control_period=0.5)
    update = MultiplierUpdate(penalty)
    update.model = SimpleNamespace(logger=SimpleNamespace(record=lambda *a: None), num_timesteps=0)
    values = []
    for _ in range(20):  # rollouts of 8 steps, two episodes each, each costing 2 s
        for _ in range(8):
            _obs, rewards, _dones, _infos = penalty.step_wait()
        update._on_rollout_end()
        values.append(penalty.multiplier.value)
    assert values == pytest.approx([0.1 * (k + 1) for k in range(20)])  # lr x 2 s per rollout, no end
    lam = values[-2]  # the last rollout ran under the multiplier of the update before it
    assert rewards.tolist() == pytest.approx([(1.0 - lam * 0.5) / (1.0 + lam)] * 2)


SMALL = """[env]
disturbance = "windy"
[{algo}]
n_steps = 64
batch_size = 128
n_epochs = 2
net_arch = [16, 16]
[eval]
freq = 256
episodes = 2
[checkpoint]
freq = 256
{lagrangian}"""


def train(tmp_path: Path, name: str, algo: str, lagrangian: str = "", *extra: str, steps: int = 512) -> Path:
    import train

    config = tmp_path / f"{name}.toml"
    config.write_text(SMALL.format(algo=algo, lagrangian=lagrangian))
    out = tmp_path / name
    assert train.main(["--task", "traverse", "--algo", algo, "--total-timesteps", str(steps), "--n-envs", "2",
                       "--seed", "4", "--out", str(out), "--config", str(config), "--no-final-eval", *extra]) == 0
    return out


def test_a_met_budget_leaves_the_multiplier_at_zero_and_the_run_is_plain_ppo(tmp_path, capsys):
    # 768 steps on each of 2 envs: the 300-step episodes end in the rollouts, so the multiplier is updated
    plain = train(tmp_path, "plain", "ppo", steps=1536)
    lagrangian = train(tmp_path, "lagrangian", "ppo_lagrangian", "[lagrangian]\ncost_budget = 1e9\n", steps=1536)
    assert load_state(lagrangian).value == 0.0 and load_state(lagrangian).updates > 0
    assert (plain / "policy.pt").read_bytes() == (lagrangian / "policy.pt").read_bytes()
    assert (plain / "normalization.npz").read_bytes() == (lagrangian / "normalization.npz").read_bytes()
    episodes = [[line.split(",")[:2] for line in (run / "monitor.csv").read_text().splitlines()[2:]]
                for run in (plain, lagrangian)]  # return and length (the third column is the wall clock)
    assert episodes[0] == episodes[1] and episodes[0]
    capsys.readouterr()


def test_the_multiplier_state_is_checkpointed_and_resumed(tmp_path, capsys):
    lagrangian = "[lagrangian]\ncost_budget = 0.0\nlr = 0.5\n"
    out = train(tmp_path, "run", "ppo_lagrangian", lagrangian, steps=768)
    saved = json.loads((out / STATE_FILE).read_text())
    newest = sorted((out / "checkpoints").glob("step_*"))[-1]
    good = (newest / STATE_FILE).read_text()
    (newest / STATE_FILE).write_text('{"value": "x"}')  # a damaged state is refused, not guessed
    import train as train_module

    args = ["--task", "traverse", "--algo", "ppo_lagrangian", "--total-timesteps", "1536", "--n-envs", "2",
            "--seed", "4", "--out", str(out), "--config", str(tmp_path / "run.toml"), "--no-final-eval", "--resume"]
    assert train_module.main(args) == 2
    assert "a multiplier state with the keys" in capsys.readouterr().err
    (newest / STATE_FILE).write_text(good)
    assert train_module.main(args) == 0
    resumed = load_state(out)
    assert resumed.updates > saved["updates"] and resumed.budget == 0.0
    capsys.readouterr()
