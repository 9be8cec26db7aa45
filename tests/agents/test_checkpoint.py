"""agents.checkpoint and agents.convert: a policy saved as data reloads to the same actions as the SB3
model it came from; every file is hash-checked; pickles are refused except by the explicit trusted
conversion, whose result acts like the SB3 original."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents.checkpoint import MANIFEST_FILE, POLICY_FILE, Normalization, PolicyFileError, read_manifest, save_model
from agents.convert import convert
from agents.convert import main as convert_main
from agents.policy import load_policy


@pytest.fixture(scope="module")
def sb3_model(tmp_path_factory):
    """A small PPO on the native Traverse env with VecNormalize statistics from a few steps, and the folder
    SB3 itself saves it to (model.zip, vecnormalize.pkl: pickles)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from heliman_env.sb3 import make_sb3_vec_env

    venv = VecNormalize(make_sb3_vec_env("traverse", 2, seed=1))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu",
                policy_kwargs={"net_arch": [16, 16]})
    model.learn(128)
    folder = tmp_path_factory.mktemp("sb3") / "run"
    folder.mkdir()
    model.save(folder / "model.zip")
    venv.save(folder / "vecnormalize.pkl")
    (folder / "config.json").write_text(json.dumps({"env": {"actions": "full"}}))
    return model, venv, folder


def _obs(n: int = 5) -> np.ndarray:
    return np.random.default_rng(3).normal(0.0, 1.0, (n, 37)).astype(np.float32)


def test_saved_as_data_the_policy_acts_as_the_sb3_model(sb3_model, tmp_path):
    model, venv, _ = sb3_model
    out = tmp_path / "data"
    save_model(model, out, algorithm="ppo", policy_kwargs={"net_arch": [16, 16], "activation": "tanh"},
               normalization=Normalization.of(venv))
    policy = load_policy(out)
    obs = _obs()
    expected, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    np.testing.assert_allclose(policy(obs, {}), np.clip(expected, -1, 1), rtol=1e-6, atol=1e-7)


def test_every_file_is_hash_checked(sb3_model, tmp_path):
    model, venv, _ = sb3_model
    out = tmp_path / "data"
    save_model(model, out, algorithm="ppo", policy_kwargs={"net_arch": [16, 16], "activation": "tanh"},
               normalization=Normalization.of(venv))
    read_manifest(out)
    raw = bytearray((out / POLICY_FILE).read_bytes())
    raw[-10] ^= 0xFF
    (out / POLICY_FILE).write_bytes(bytes(raw))
    with pytest.raises(PolicyFileError, match="damaged"):
        read_manifest(out)
    (out / MANIFEST_FILE).write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(PolicyFileError, match="format"):
        load_policy(out)


def test_pickles_are_refused_and_the_trusted_conversion_acts_the_same(sb3_model, tmp_path, capsys):
    model, venv, folder = sb3_model
    with pytest.raises(PolicyFileError, match="--trust-pickle"):
        load_policy(folder)
    dst = tmp_path / "converted"
    assert convert_main([str(folder), str(dst)]) == 2  # refused without the flag
    assert "execute code" in capsys.readouterr().err and not dst.exists()
    with pytest.raises(PolicyFileError, match="execute code"):  # and from Python without trust_pickle
        convert(folder, dst)
    assert not dst.exists()
    assert convert_main([str(folder), str(dst), "--trust-pickle"]) == 0
    policy = load_policy(dst)
    obs = _obs()
    expected, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    np.testing.assert_allclose(policy(obs, {}), np.clip(expected, -1, 1), rtol=1e-6, atol=1e-7)
    assert (dst / "config.json").is_file() and not list(dst.glob("*.pkl")) and not list(dst.glob("*.zip"))


def test_a_garbage_config_or_normalization_names_the_file(sb3_model, tmp_path):
    """Issue 12: a garbage config.json or normalisation file of a policy is an error naming it, no traceback
    from json or numpy; the normalisation is read without pickles."""
    model, venv, _ = sb3_model
    out = tmp_path / "data"
    save_model(model, out, algorithm="ppo", policy_kwargs={"net_arch": [16, 16], "activation": "tanh"},
               normalization=Normalization.of(venv))
    (out / "config.json").write_bytes(b"{garbage\xff")
    with pytest.raises(PolicyFileError, match=r"config.json: not valid JSON"):
        load_policy(out)
    (out / "config.json").unlink()
    pickled = tmp_path / "normalization.npz"
    np.savez(pickled, obs_mean=np.array([{"a": 1}], dtype=object))  # an object array: stored as a pickle
    with pytest.raises(PolicyFileError, match=r"normalization.npz: not a readable normalization file"):
        Normalization.load(pickled)
