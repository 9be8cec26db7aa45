"""The shipped policies (agents/pretrained/NAME): data only (weights, normalisation, manifest with hashes),
found as "ppo:pretrained/NAME" from any working directory, and each runs its task's benchmark episodes."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from agents.policy import PRETRAINED
from heliman_env.bench import run_bench
from heliman_env.bench.suite import available_versions, read_suite_file

SHIPPED = {"traverse-ppo": "traverse", "straighten-ppo": "straighten", "stow-ppo": "stow",
           "traverse-residual": "traverse", "straighten-residual": "straighten"}


def test_every_shipped_policy_is_data_only():
    assert sorted(p.name for p in PRETRAINED.iterdir() if p.is_dir()) == sorted(SHIPPED)
    for name in SHIPPED:
        files = {p.name for p in (PRETRAINED / name).iterdir()}
        assert {"policy.pt", "normalization.npz", "manifest.json"} <= files, name
        assert not any(f.endswith((".pkl", ".zip")) for f in files), name
        assert json.loads((PRETRAINED / name / "manifest.json").read_text())["task"] == SHIPPED[name]


def newest_suite_for(env_id: str) -> str:
    """The newest packaged suite version that scores the task version a policy was trained on."""
    task_version = int(env_id.rsplit("-v", 1)[1])
    return max((v for v in available_versions() if read_suite_file(v).get("task_version") == task_version),
               key=lambda v: int(v[1:]))


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_a_shipped_policy_loads_from_any_folder_and_runs_its_suite(name, tmp_path):
    env_id = json.loads((PRETRAINED / name / "manifest.json").read_text())["env_id"]
    cwd = os.getcwd()
    os.chdir(tmp_path)  # not the repository: the name resolves from the package
    try:
        r = run_bench(f"ppo:pretrained/{name}", SHIPPED[name], "calm", episodes=2, record_traces=False,
                      version=newest_suite_for(env_id))
    finally:
        os.chdir(cwd)
    assert len(r.episodes) == 2 and r.summary["env_id"] == env_id
    assert np.isfinite([e["peak_probe_force_kN"] for e in r.episodes]).all()
    assert Path(tmp_path).is_dir() and not any(Path(tmp_path).iterdir())  # nothing written where it ran
