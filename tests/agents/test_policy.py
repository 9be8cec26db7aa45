"""agents/policy.py: a policy folder's config.json and env record are read as checked data before any weights
are built (a base controller naming a policy, itself included, a control period the task cannot hold), and
a policy's actions do not depend on the batch size it is evaluated in."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from agents.checkpoint import MANIFEST_FILE, PolicyFileError
from agents.policy import PRETRAINED, load_policy
from heliman_env.cli import main


@pytest.fixture
def shared(tmp_path: Path) -> Path:
    folder = tmp_path / "shared"
    shutil.copytree(PRETRAINED / "traverse-ppo", folder)
    return folder


def edit_json(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def test_a_config_naming_its_own_folder_as_base_controller_is_refused_at_once(shared: Path) -> None:
    """`agent.base = "ppo:FOLDER"`: loading the policy would load itself without end (a RecursionError after
    13 s before); a base controller is a registered name without an argument."""
    edit_json(shared / "config.json", lambda c: c["agent"].update(base=f"ppo:{shared}"))
    t0 = time.perf_counter()
    with pytest.raises(PolicyFileError, match=r"config.json: agent.base = 'ppo:.*': allowed 'none' or a registered"):
        load_policy(shared)
    assert time.perf_counter() - t0 < 5
    edit_json(shared / "config.json", lambda c: c.update(agent=["pid"]))
    with pytest.raises(PolicyFileError, match=r"agent = \['pid'\]: expected an object"):
        load_policy(shared)
    (shared / "config.json").write_text("[1, 2]")
    with pytest.raises(PolicyFileError, match="not a run config"):
        load_policy(shared)


def test_a_control_period_the_task_cannot_hold_names_the_policy_folder(shared: Path, tmp_path: Path,
                                                                       capsys) -> None:
    """`env.control_period = 3600` in the manifest: one line naming the folder and control_period, not a
    ValueError about max_episode_steps."""
    edit_json(shared / MANIFEST_FILE, lambda m: m.update(env={"control_period": 3600.0}))
    assert main(["bench", "--task", "traverse", "--controller", f"ppo:{shared}", "--episodes", "1",
                 "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{shared}: env.control_period = 3600.0: must be shorter than the traverse" in err
    assert not (tmp_path / "out").exists()


def test_a_policys_actions_do_not_depend_on_the_batch_size() -> None:
    """torch picks its matrix kernels by the number of rows (a batch of 1 or 3 rounds differently from one of
    100): the policy is evaluated in fixed blocks, so each row's action is the same bit for bit."""
    policy = load_policy("pretrained/traverse-ppo")
    obs = np.random.default_rng(0).normal(0.0, 1.0, (140, *policy.manifest["observation_shape"])).astype(np.float32)
    full = policy(obs, {})  # two blocks
    for rows in (slice(0, 1), slice(5, 8), slice(130, 137), slice(20, 120), slice(0, 129)):
        assert np.array_equal(policy(obs[rows], {}), full[rows]), rows


def test_a_bench_episode_is_the_same_alone_and_in_a_batch() -> None:
    """Episode 0 of the windy suite played alone (1 env) and in a batch of 16 envs (15 padded): the same
    episode row, bit for bit (it differed at the 6th significant digit before)."""
    from heliman_env.bench.runner import bench_suite, run_batch

    spec = bench_suite("traverse", "windy")
    seeds = spec.seeds(1)
    alone, batched = (run_batch("ppo:pretrained/traverse-ppo", spec, seeds, 0, n, record_traces=False).episodes
                      for n in (1, 16))
    assert alone == batched
