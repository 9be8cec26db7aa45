"""agents.checkpoint and agents.convert: a policy saved as data reloads to the same actions as the SB3
model it came from; every file is hash-checked; pickles are refused unopened (live payloads that would
run if opened) except by the explicit trusted conversion, whose result acts like the SB3 original; every
manifest entry the hashes do not cover is checked and bounded, so a shared folder is safe to open."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from agents.checkpoint import MANIFEST_FILE, POLICY_FILE, Normalization, PolicyFileError, read_manifest, save_model
from agents.convert import convert
from agents.convert import main as convert_main
from agents.policy import load_policy
from tests.payloads import pickled_payload, sb3_zip_payload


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
    """A garbage config.json or normalisation file of a policy is an error naming it, no traceback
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


# ---- a shared policy folder is safe to open: every manifest entry the hashes do not cover is checked ----


@pytest.fixture
def shared(tmp_path):
    """A copy of a shipped policy (traverse-ppo) and a function editing its manifest."""
    import shutil

    from agents.policy import PRETRAINED

    folder = tmp_path / "shared"
    shutil.copytree(PRETRAINED / "traverse-ppo", folder)

    def edit(change) -> None:
        manifest = json.loads((folder / MANIFEST_FILE).read_text())
        change(manifest)
        (folder / MANIFEST_FILE).write_text(json.dumps(manifest))

    return folder, edit


@pytest.mark.parametrize(("change", "message"), [
    (lambda m: m.update(observation_shape=[10**5]), r"observation_shape\[0\] = 100000: expected an integer from 1 to"),
    (lambda m: m["policy_kwargs"].update(net_arch={"pi": [10**5, 10**5], "vf": [64]}),
     r"net_arch.pi\[0\] = 100000: expected an integer from 1 to 4096"),
    (lambda m: m["policy_kwargs"].update(net_arch={"pi": [4096] * 8, "vf": [4096] * 8}),
     r"at least \d+ weights, the file holds \d+"),
    (lambda m: m["policy_kwargs"].update(optimizer_class="torch.optim.Adam"), "policy_kwargs optimizer_class"),
    (lambda m: m.pop("num_timesteps"), "num_timesteps = None"),
    (lambda m: m.update(num_timesteps="abc"), "num_timesteps = 'abc'"),
    (lambda m: m.update(algorithm=["ppo"]), r"algorithm = \['ppo'\]"),
    (lambda m: m.update(env={"control_period": "fast"}), "env.control_period = 'fast'"),
    (lambda m: m.update(files={**m["files"], "../outside.txt": "0" * 64}), "files lists '../outside.txt'"),
    (lambda m: m.update(files={"policy.pt": "not a hash"}), "files.policy.pt = 'not a hash'"),
], ids=["observation", "width", "weights", "kwargs", "no-steps", "steps", "algorithm", "env", "outside", "hash"])
def test_a_manifest_entry_outside_its_bounds_is_refused_before_anything_is_built(shared, change, message):
    """Sizes a crafted manifest could set (about 400 GB before), files outside the folder, values of the wrong
    kind: each a PolicyFileError naming the manifest and the entry, before any weights are built."""
    import time

    folder, edit = shared
    edit(change)
    t0 = time.perf_counter()
    with pytest.raises(PolicyFileError, match=message) as err:
        load_policy(folder)
    assert str(folder) in str(err.value) and len(str(err.value)) < 400
    assert time.perf_counter() - t0 < 10


def test_a_listed_file_must_be_the_folders_own(shared, tmp_path):
    """A file named in the manifest with a matching hash is still refused if it lies outside the folder: a
    link, or a path out of it."""
    import hashlib

    folder, edit = shared
    outside = tmp_path / "outside.txt"
    outside.write_text("someone else's file")
    digest = hashlib.sha256(outside.read_bytes()).hexdigest()
    edit(lambda m: m["files"].update({"../outside.txt": digest}))
    with pytest.raises(PolicyFileError, match="a policy folder holds only"):
        read_manifest(folder)
    edit(lambda m: m["files"].pop("../outside.txt"))
    weights = folder / POLICY_FILE
    moved = tmp_path / "weights.pt"
    weights.rename(moved)
    weights.symlink_to(moved)
    with pytest.raises(PolicyFileError, match="not links to them"):
        read_manifest(folder)


def test_a_normalization_file_is_read_only_within_its_bound(tmp_path):
    """An .npz that inflates far beyond any normalisation is refused unread; a field of the wrong shape or
    kind names itself."""

    bomb = tmp_path / "bomb.npz"
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("obs_mean.npy", b"\0" * (64 * 2**20))
    assert bomb.stat().st_size < 2**20
    with pytest.raises(PolicyFileError, match=r"bytes of arrays: a normalization file holds at most"):
        Normalization.load(bomb)
    fields = {"obs_count": 1.0, "ret_mean": 0.0, "ret_var": 1.0, "ret_count": 1.0, "clip_obs": 10.0,
              "clip_reward": 10.0, "epsilon": 1e-8, "gamma": 0.99, "norm_obs": True, "norm_reward": True}
    bad = tmp_path / "bad.npz"
    np.savez(bad, **{**fields, "ret_mean": np.zeros(3)})
    with pytest.raises(PolicyFileError, match=r"ret_mean is float64 of shape \(3,\): expected one number"):
        Normalization.load(bad)
    np.savez(bad, **{**fields, "gamma": np.array("abc")})
    with pytest.raises(PolicyFileError, match="gamma is <U3"):
        Normalization.load(bad)


def test_the_sb3_zip_payload_is_live(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.save_util import load_from_zip_file

    marker = tmp_path / "ran"
    zip_path = tmp_path / "model.zip"
    zip_path.write_bytes(sb3_zip_payload(marker))
    load_from_zip_file(zip_path)  # SB3's own loader: unpickles the data entry
    assert marker.exists()


@pytest.mark.parametrize("pickled", ["vecnormalize.pkl", "model.zip"])
def test_a_pickled_policy_folder_is_refused_unopened(tmp_path: Path, pickled: str) -> None:
    """vecnormalize.pkl (read with pickle.load before) and model.zip's cloudpickled data entry, each carrying a
    live payload: the folder is refused with the conversion hint and the payload never runs."""
    pytest.importorskip("torch")
    from agents.checkpoint import PolicyFileError
    from agents.policy import load_policy

    marker = tmp_path / "ran"
    folder = tmp_path / "shared"
    folder.mkdir()
    (folder / pickled).write_bytes(pickled_payload(marker) if pickled.endswith(".pkl") else sb3_zip_payload(marker))
    with pytest.raises(PolicyFileError, match=rf"holds {pickled}, pickles .* --trust-pickle {folder}"):
        load_policy(folder)
    assert not marker.exists()
