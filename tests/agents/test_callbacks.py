"""Training callbacks: the task's TensorBoard scalars against hand-made episodes, the wall budget, and
--tensorboard checked before a run writes anything (package missing, folder not creatable)."""

from __future__ import annotations

import builtins
import sys
from collections import defaultdict
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from agents import callbacks
from agents.callbacks import TaskScalars, TensorBoardError, WallBudget, check_tensorboard
from heliman_env.envs import TraverseVectorEnv
from tests import ROOT

sys.path.insert(0, str(ROOT))


class MeanLogger:
    """SB3's record_mean, kept as lists."""

    def __init__(self) -> None:
        self.values: dict[str, list[float]] = defaultdict(list)

    def record_mean(self, key: str, value: float) -> None:
        self.values[key].append(float(value))


def step_info(force: float, probe_cost: float = 0.0, **extra) -> dict:
    return {"peak_probe_force": force, "cost_probe_force": probe_cost, "cost_tire_sliding": 0.0,
            "cost_travel_limit": 0.0, "cost_lock_side_load": 0.0, "cost_hangar_clearance": 0.0,
            "reward_time": -1.0, **extra}


def test_task_scalars_per_episode_and_condition() -> None:
    cb = TaskScalars()
    logger = MeanLogger()
    core = TraverseVectorEnv(num_envs=1).core  # the task's term names, as the training env gives them

    def get_attr(name, indices=None):
        return [getattr(core, name)]

    cb.model = SimpleNamespace(logger=logger, get_env=lambda: SimpleNamespace(num_envs=2, get_attr=get_attr))
    cb._on_training_start()
    # env 0: a calm success over 3 steps (peak 9 kN, 2 steps over the force threshold), env 1: a windy
    # collision after 2 steps (peak 4 kN), then env 1 a calm timeout after 1 more step (peak 1 kN)
    steps = [
        ([step_info(3e3), step_info(2e3)], [False, False]),
        ([step_info(9e3, 1.0), step_info(4e3, condition="windy", is_success=False, failure="hangar_collision",
                                         episode_cost=7.5)], [False, True]),
        ([step_info(8e3, 1.0, condition="calm", is_success=True, failure=""),
          step_info(1e3, condition="calm", is_success=False, failure="")], [True, True]),
    ]
    for infos, dones in steps:
        cb.locals = {"infos": infos, "dones": np.array(dones)}
        assert cb._on_step()
    v = logger.values
    assert v["heliman/success_rate"] == [0.0, 1.0, 0.0]
    assert v["heliman/success_rate/windy"] == [0.0] and v["heliman/success_rate/calm"] == [1.0, 0.0]
    assert v["heliman/peak_probe_force_kN"] == [4.0, 9.0, 1.0]
    assert v["heliman/cost/probe_force"] == [0.0, 2.0, 0.0] and v["heliman/cost/total"] == [0.0, 2.0, 0.0]
    assert v["heliman/episode_cost"] == [7.5]  # only where the env reports it
    assert v["heliman/failure/hangar_collision"] == [1.0, 0.0, 0.0]
    assert v["heliman/reward/time"] == [-2.0, -3.0, -1.0]  # -1 per step (step_info's reward_time)
    assert v["heliman/reward/progress"] == [0.0, 0.0, 0.0]  # absent from the infos: 0


def test_wall_budget_boundary(monkeypatch) -> None:
    clock = iter([0.0, 59.0, 70.0])
    monkeypatch.setattr(callbacks.time, "perf_counter", lambda: next(clock))
    cb = WallBudget(60.0, lambda: 5.0)
    cb.model = SimpleNamespace(num_timesteps=7)
    cb._on_training_start()
    assert cb.on_step()  # 59 - 5 = 54 < 60
    assert not cb.on_step()  # 70 - 5 = 65 >= 60
    assert cb.stopped_at == 7


def test_tensorboard_is_checked_before_anything_is_written(tmp_path: Path, monkeypatch, capsys) -> None:
    import train

    args = ["--task", "traverse", "--total-timesteps", "64", "--out", str(tmp_path / "run")]
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert train.main([*args, "--tensorboard", str(blocker / "tb")]) == 2
    assert "--tensorboard" in capsys.readouterr().err and not (tmp_path / "run").exists()
    with pytest.raises(TensorBoardError, match="exists and is not a folder"):
        check_tensorboard(blocker)
    real_import = builtins.__import__

    def no_tensorboard(name, *a, **kw):
        if name == "tensorboard" or name.startswith("tensorboard."):
            raise ImportError("No module named 'tensorboard'")
        return real_import(name, *a, **kw)

    monkeypatch.setattr(builtins, "__import__", no_tensorboard)
    monkeypatch.delitem(sys.modules, "tensorboard", raising=False)
    assert train.main([*args, "--tensorboard"]) == 2
    err = capsys.readouterr().err
    assert "pip install 'heliman-gym[tensorboard]'" in err and not (tmp_path / "run").exists()


def test_a_run_logs_the_task_scalars_to_tensorboard(tmp_path: Path) -> None:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    import train

    cfg = tmp_path / "c.toml"
    cfg.write_text("[env]\ncontrol_period = 0.5\n[ppo]\nn_steps = 64\nbatch_size = 128\nn_epochs = 1\n"
                   "net_arch = [16]\n[eval]\nfreq = 100000\nepisodes = 1\n")
    assert train.main(["--task", "straighten", "--total-timesteps", "1024", "--n-envs", "4", "--out",
                       str(tmp_path / "run"), "--config", str(cfg), "--tensorboard", "--no-final-eval",
                       "--torch-threads", "1"]) == 0
    events = EventAccumulator(str(next((tmp_path / "run" / "tensorboard").iterdir())))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    for tag in ("heliman/success_rate", "heliman/success_rate/calm", "heliman/peak_probe_force_kN",
                "heliman/cost/probe_force", "heliman/failure/off_deck", "rollout/ep_rew_mean",
                "heliman/reward/progress", "heliman/reward/time"):
        assert tag in tags, sorted(tags)
