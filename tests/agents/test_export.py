"""The trusted direction of the SB3 round trip (agents/export.py): a train.py run exported to SB3's
model.zip and vecnormalize.pkl opens with plain `PPO.load` and `VecNormalize.load` on `gym.make` and acts
as the run's policy does, action for action; converting the export back gives the same weights; a residual
run is refused."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
import torch

import heliman_env  # noqa: F401
from agents.checkpoint import PolicyFileError
from agents.export import export_run, main
from agents.policy import load_policy


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("export") / "traverse-ppo-sb3"
    data = export_run("pretrained/traverse-ppo", out)
    return out, data


def test_ppo_load_on_an_exported_run_acts_as_the_run(exported):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    out, data = exported
    assert sorted(data["files"]) == ["model.zip", "vecnormalize.pkl"]
    trained_on = load_policy("pretrained/traverse-ppo").trained_env_id
    assert json.loads((out / "export.json").read_text())["env_id"] == trained_on
    venv = VecNormalize.load(str(out / "vecnormalize.pkl"),
                             DummyVecEnv([lambda: gym.make(data["env_id"], **data["gym_make_kwargs"])]))
    venv.training, venv.norm_reward = False, False
    model = PPO.load(out / "model.zip", env=venv, device="cpu")  # SB3 checks the spaces against the env
    assert model.num_timesteps == data["num_timesteps"] > 0
    ours = load_policy("pretrained/traverse-ppo")
    venv.seed(3)
    obs = venv.reset()
    for _ in range(15):
        action, _ = model.predict(obs, deterministic=True)
        raw = venv.get_original_obs()
        with torch.no_grad():
            expected, _ = ours.policy.predict(ours.normalize.normalize_obs(raw), deterministic=True)
        np.testing.assert_allclose(action, expected, rtol=0, atol=1e-6)
        obs, *_ = venv.step(action)
    venv.close()


def test_the_export_converts_back_to_the_same_weights(exported, tmp_path):
    from agents.checkpoint import load_policy_module, read_manifest
    from agents.convert import convert

    out, _ = exported
    back = tmp_path / "back"
    convert(out, back, "ppo", trust_pickle=True)
    a = load_policy_module(back, read_manifest(back)).state_dict()
    b = load_policy("pretrained/traverse-ppo").policy.state_dict()
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_a_residual_run_and_an_existing_folder_are_refused(exported, tmp_path, capsys):
    with pytest.raises(PolicyFileError, match="residual agent"):
        export_run("pretrained/traverse-residual", tmp_path / "r")
    out, _ = exported
    assert main(["pretrained/traverse-ppo", str(out)]) == 2  # not overwritten without --force
    assert "error" in capsys.readouterr().err
