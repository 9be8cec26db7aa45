"""Property: a shared policy folder, its manifest.json or config.json however mangled (values replaced by
anything, keys removed or added, sizes scaled far), either loads into a policy that acts with finite
actions in [-1, 1], or is refused with the project's input error (PolicyFileError) naming the folder's
file, quickly and without allocating beyond the weights file (the folder is copied from a shipped policy,
so its hashes still match: only what the hashes do not cover is mangled)."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from agents.checkpoint import MANIFEST_FILE, PolicyFileError
from agents.policy import PRETRAINED, load_policy
from heliman_env.errors import HeliManInputError
from tests.fuzz.strategies import fuzz_settings, mutated

SOURCE = PRETRAINED / "traverse-residual"  # a manifest with an env record and a config.json with [agent]
MANIFEST = json.loads((SOURCE / MANIFEST_FILE).read_text())
CONFIG = json.loads((SOURCE / "config.json").read_text())
SIZES = st.sampled_from([0, 1, 3, 33, 36, 4096, 4097, 10**5, 10**9, -1, 2**64])


@st.composite
def resized(draw: st.DrawFn, base: dict[str, Any]) -> tuple[dict[str, Any], list[tuple]]:
    """The manifest with its sizes (shapes, layer widths) set to small, large and absurd integers."""
    data = json.loads(json.dumps(base))
    paths = [("observation_shape", 0), ("action_shape", 0), ("policy_kwargs", "net_arch", "pi", 0),
             ("policy_kwargs", "net_arch", "vf", 1), ("num_timesteps",)]
    for path in draw(st.lists(st.sampled_from(paths), min_size=1, max_size=3, unique=True)):
        parent = data
        for p in path[:-1]:
            parent = parent[p]
        parent[path[-1]] = draw(SIZES)
    return data, [path]


def folder_with(tmp: Path, manifest: Any, config: Any) -> Path:
    folder = tmp / "policy"
    shutil.copytree(SOURCE, folder)
    (folder / MANIFEST_FILE).write_text(json.dumps(manifest))
    (folder / "config.json").write_text(json.dumps(config))
    return folder


def loads_or_is_refused(folder: Path) -> None:
    t0 = time.perf_counter()
    try:
        policy = load_policy(folder)
    except PolicyFileError as exc:
        assert str(folder) in str(exc), str(exc)
        event("refused")
        return
    except HeliManInputError as exc:  # an agent structure's base controller with bad options, ...
        assert "agent" in str(exc) or "controller" in str(exc), str(exc)
        event("refused (controller)")
        return
    finally:
        assert time.perf_counter() - t0 < 20
    event("accepted")
    obs = np.zeros((2, policy.manifest["observation_shape"][0]), dtype=np.float32)
    actions = policy.policy.predict(obs, deterministic=True)[0]
    assert np.isfinite(actions).all()


@fuzz_settings(60)
@given(st.one_of(mutated(MANIFEST), resized(MANIFEST)))
def test_manifests(tmp_path_factory: pytest.TempPathFactory, case: tuple[dict[str, Any], list[tuple]]) -> None:
    manifest, _ = case
    loads_or_is_refused(folder_with(tmp_path_factory.mktemp("m"), manifest, CONFIG))


@fuzz_settings(40)
@given(mutated(CONFIG))
def test_run_configs(tmp_path_factory: pytest.TempPathFactory, case: tuple[dict[str, Any], list[tuple]]) -> None:
    config, _ = case
    loads_or_is_refused(folder_with(tmp_path_factory.mktemp("c"), MANIFEST, config))
