"""Benchmark campaigns (heliman_env/bench/campaign.py): the campaign file, a serial campaign and a run on a
local Ray instance give byte for byte the episodes.csv of single local `heliman bench` runs with the same
batches, resume skips what is done, and bad input is a one-line error."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import heliman_env  # noqa: F401 (registers the envs)
from heliman_env.bench import load_suite
from heliman_env.bench.campaign import BenchJob, load_campaign
from heliman_env.cli import main

# Three episodes in batches of two: a full batch and a padded one. random draws one stream per batch (its
# generator restarts with each batch's fresh controller), zero runs every episode to the horizon.
RUN = ["--task", "straighten", "--suite", "calm", "--episodes", "3", "--batch-size", "2", "--no-progress"]
CONTROLLERS = ("zero", "random")


@pytest.fixture(scope="module")
def local_runs(tmp_path_factory) -> dict[str, bytes]:
    """episodes.csv of single local runs (no plots)."""
    root = tmp_path_factory.mktemp("local")
    out = {}
    for c in CONTROLLERS:
        assert main(["bench", *RUN, "--controller", c, "--out", str(root / c), "--no-plot"]) == 0
        out[c] = (root / c / "episodes.csv").read_bytes()
    return out


def test_campaign_file_gives_the_product_and_the_extra_runs(tmp_path: Path) -> None:
    f = tmp_path / "c.toml"
    f.write_text('episodes = 5\nbatch_size = 3\ncontrollers = ["pid", "random"]\ntasks = ["traverse"]\n'
                 'suites = ["calm", "windy"]\n[options.random]\nseed = 4\n'
                 '[[run]]\ncontroller = "zero"\ntask = "stow"\nsuite = "sea_state"\nepisodes = 2\n')
    jobs, settings = load_campaign(f)
    assert [j.name for j in jobs] == ["pid-traverse-calm", "pid-traverse-windy", "random-traverse-calm",
                                      "random-traverse-windy", "zero-stow-sea_state"]
    assert jobs[2] == BenchJob("random", "traverse", "calm", 5, "v4", 3, {"seed": 4})
    assert jobs[4].episodes == 2 and jobs[0].options == {} and settings["plots"] is True
    # batches of a local run: 5 episodes in batches of 3 -> firsts 0 and 3, the second padded
    assert [(first, len(seeds), n) for first, seeds, n in jobs[0].batches()] == [(0, 3, 3), (3, 2, 3)]


@pytest.mark.parametrize(("text", "message"), [
    ('controllers = ["pid"]\nepisode = 3\n', "unknown key 'episode'; allowed: version, episodes"),
    ('controllers = ["pid"]\nepisodes = 0\n', "episodes = 0: expected a positive integer"),
    ('controllers = "pid"\n', "controllers = 'pid': expected a list of names"),
    ('tasks = ["traverse"]\n', "tasks and suites need a list of controllers"),
    ('[[run]]\ncontroller = "pid"\ntask = "traverse"\n', "[[run]] 1: suite must be given"),
    ('version = "v2"\n', "no runs"),
    ('[[run]]\ncontroller = "pid"\ntask = "traverse"\nsuite = "calm"\noptions = [1]\n',
     "[[run]] 1: options = [1]: expected a table"),
    ('[[run]]\ncontroller = "pid"\ntask = "traverse"\nsuite = "calm"\nepisodes = "3"\n',
     "[[run]] 1: episodes = '3': expected a positive integer"),
    ('controllers = [' + ", ".join(f'"ppo:r{k}"' for k in range(400)) + ']\n', "at most 1000"),
], ids=lambda v: v if len(v) < 60 else v[:57] + "...")  # fmt: skip
def test_bad_campaign_files_are_one_line_errors(tmp_path: Path, capsys, text: str, message: str) -> None:
    f = tmp_path / "c.toml"
    f.write_text(text)
    assert main(["bench", "--campaign", str(f), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert not (tmp_path / "out").exists()


def test_checks_before_any_work(tmp_path: Path, capsys) -> None:
    cases = [
        (["--campaign", str(tmp_path / "nope.toml")], "no such file"),
        (["--controller", "pid,nope", "--task", "traverse"], "unknown controller 'nope'"),
        (["--controller", "pid,pid", "--task", "traverse"], "the run pid-traverse-calm is given twice"),
        (["--controller", "zero", "--task", "traverse", "--episodes", "101", "--ray"], "has only 100 scenarios"),
        (["--controller", "random", "--task", "traverse", "-o", "hold=0", "--ray"], "hold=0"),
        (["--task", "traverse", "--ray-cpus", "2"], "--ray-cpus: only with --ray"),
    ]
    f = tmp_path / "file.toml"
    f.write_text('controllers = ["tests/x.py:Ctrl"]\ntasks = ["traverse"]\nsuites = ["calm"]\n')
    cases.append((["--campaign", str(f)], "a controller file is allowed on the command line only"))
    cases.append((["--campaign", str(f), "--task", "stow"], "--task is set in the campaign file"))
    for argv, message in cases:
        assert main(["bench", *argv, "--out", str(tmp_path / "out"), "--no-progress"]) == 2, argv
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
    assert not (tmp_path / "out").exists()


def test_serial_campaign_matches_local_runs_and_resumes(tmp_path: Path, local_runs: dict[str, bytes],
                                                        capsys) -> None:
    out = tmp_path / "campaign"
    argv = ["bench", *RUN, "--controller", ",".join(CONTROLLERS), "--out", str(out), "--no-plot"]
    assert main(argv) == 0
    for c in CONTROLLERS:
        assert (out / f"{c}-straighten-calm" / "episodes.csv").read_bytes() == local_runs[c], c
    record = json.loads((out / "campaign.json").read_text())
    assert [j["done"] for j in record["jobs"]] == [True, True] and record["executor"].startswith("serial")
    assert "| zero-straighten-calm | 3 | 0% |" in (out / "summary.md").read_text()
    capsys.readouterr()
    assert main(argv) == 2 and "--resume" in capsys.readouterr().err  # an existing campaign is not overwritten
    # resume: a run whose folder is gone is run again; the other one is left as it is
    kept = out / "zero-straighten-calm" / "summary.json"
    stamp = kept.stat().st_mtime_ns
    for p in (out / "random-straighten-calm").iterdir():
        p.unlink()
    (out / "random-straighten-calm").rmdir()
    assert main([*argv, "--resume"]) == 0
    assert "resuming" in capsys.readouterr().out
    assert kept.stat().st_mtime_ns == stamp
    assert (out / "random-straighten-calm" / "episodes.csv").read_bytes() == local_runs["random"]


@pytest.mark.ray
@pytest.mark.xdist_group("ray")
def test_ray_runs_give_the_local_episodes_byte_for_byte(tmp_path: Path, local_runs: dict[str, bytes],
                                                        ray_local) -> None:
    single = tmp_path / "single"
    assert main(["bench", *RUN, "--controller", "random", "--out", str(single), "--ray"]) == 0
    assert (single / "episodes.csv").read_bytes() == local_runs["random"]
    for name in ("summary.json", "summary.md", "distributions.png", "worst_episode.png"):
        assert (single / name).is_file(), name
    out = tmp_path / "campaign"
    assert main(["bench", *RUN, "--controller", ",".join(CONTROLLERS), "--out", str(out), "--no-plot", "--ray"]) == 0
    for c in CONTROLLERS:
        assert (out / f"{c}-straighten-calm" / "episodes.csv").read_bytes() == local_runs[c], c
    assert json.loads((out / "campaign.json").read_text())["executor"] == "Ray (local)"


NAN_CONTROLLER = """
import math

import numpy as np

from heliman_env.controllers import Controller


class NaNAt(Controller):
    \"\"\"Zero actions; the aircraft of the env playing scenario seed {seed} goes NaN at its 5th step (in any
    process: the seed is read from the env's own generator).\"\"\"

    def setup(self, env):
        super().setup(env)
        self.env, self.steps = env, 0

    def act(self, obs, info):
        self.steps += 1
        core = self.env.unwrapped.core
        if self.steps == 5:
            for i, rng in enumerate(core.rngs):
                if rng.bit_generator.seed_seq.entropy == {seed}:
                    core.plant.q[i, 0] = math.nan
        return np.zeros((self.num_envs, 4))
"""


@pytest.mark.ray
@pytest.mark.xdist_group("ray")
def test_a_ray_run_gone_non_finite_keeps_what_a_local_run_keeps(tmp_path: Path, capsys, ray_local) -> None:
    """Episode 2 goes NaN (batches of 2): on Ray as locally, episodes.csv holds episodes 0 and 1, summary.json
    says why it stopped, exit 2, and the error is the project's one line (no worker traceback, no colour
    codes)."""

    seed = load_suite("straighten", "calm").seeds(3)[2]
    code = tmp_path / "nan_controller.py"
    code.write_text(NAN_CONTROLLER.format(seed=seed))
    outs = {}
    for where, extra in (("local", []), ("ray", ["--ray"])):
        outs[where] = tmp_path / where
        assert main(["bench", *RUN, "--controller", f"{code}:NaNAt", "--no-plot", "--out", str(outs[where]),
                     *extra]) == 2
        err = capsys.readouterr().err
        assert err.startswith("heliman bench: error: bench v4/straighten/calm: episode 2 (seed ") and err.count(
            "\n") == 1 and "\x1b[" not in err, err
    assert (outs["ray"] / "episodes.csv").read_bytes() == (outs["local"] / "episodes.csv").read_bytes()
    summary = json.loads((outs["ray"] / "summary.json").read_text())
    assert summary["complete"] is False and summary["episodes_finished"] == 2 and summary["stopped"]["episode"] == 2


def test_a_ray_address_where_nothing_answers_is_one_line_at_once(tmp_path: Path, capsys, monkeypatch) -> None:
    """`--ray 127.0.0.1:1`: Ray would retry for minutes; nothing answering there is one line within seconds
    (a stand-in for Ray: its init must never be called)."""
    import time
    import types

    import heliman_env.bench.distributed as distributed

    def never(**kwargs: object) -> None:
        raise AssertionError("ray.init was called")

    fake = types.SimpleNamespace(is_initialized=lambda: False, init=never)
    monkeypatch.setattr(distributed, "require_ray", lambda: fake)
    t0 = time.perf_counter()
    for address in ("127.0.0.1:1", "ray://127.0.0.1:1"):
        assert main(["bench", *RUN, "--controller", "zero", "--out", str(tmp_path / "out"), "--ray", address]) == 2
        err = capsys.readouterr().err
        assert f"--ray {address!r}: cannot reach a Ray cluster there" in err and err.count("\n") == 1, err
    assert time.perf_counter() - t0 < 15 and not (tmp_path / "out").exists()


def test_without_ray_the_ray_option_is_a_one_line_error_naming_the_extra(tmp_path: Path, capsys,
                                                                         monkeypatch) -> None:
    monkeypatch.setitem(__import__("sys").modules, "ray", None)  # `import ray` fails as if not installed
    for controllers in ("zero", "zero,random"):  # a single run and a campaign
        out = tmp_path / controllers
        assert main(["bench", *RUN, "--controller", controllers, "--out", str(out), "--ray"]) == 2
        err = capsys.readouterr().err
        assert "Ray is not installed" in err and "heliman-gym[ray]" in err and err.count("\n") == 1, err
        assert not out.exists()


@pytest.mark.parametrize("record", [
    b"{garbage", b"[1, 2]", b'{"jobs": 3}', b'{"jobs": [1]}', b'{"jobs": [{"name": "../x", "done": true}]}',
    b'{"jobs": [{"name": "zero-straighten-calm", "done": "yes"}]}',
    b'{"jobs": [{"name": "zero-straighten-calm", "done": true, "result": {"success_rate": "abc"}}]}',
    b'{"jobs": [], "wall_s": "long"}', b'{"jobs": [{"name": 9' + b"9" * 5000 + b"}]}",
], ids=["json", "list", "jobs", "job", "name", "done", "result", "wall", "huge"])  # fmt: skip
def test_resume_over_a_garbage_campaign_record_is_one_line(tmp_path: Path, capsys, record: bytes) -> None:
    out = tmp_path / "campaign"
    out.mkdir()
    (out / "campaign.json").write_bytes(record)
    assert main(["bench", *RUN, "--controller", "zero,random", "--out", str(out), "--no-plot", "--resume"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("heliman bench: error: ") and err.count("\n") == 1 and "campaign.json" in err, err
    assert sorted(p.name for p in out.iterdir()) == ["campaign.json"]


@pytest.mark.parametrize(("raw", "expected"), [
    (b"controllers = [\"pid\"]\xff\n", "not UTF-8 text"),
    (b"x = " + b"[" * 50_000 + b"]" * 50_000 + b"\n", "nested too deeply"),
    (b"controllers = \"pid\"\n", "controllers = 'pid': expected a list of names"),
])  # fmt: skip
def test_a_bad_campaign_file_is_one_line_naming_it(tmp_path: Path, capsys, raw: bytes, expected: str) -> None:
    path = tmp_path / "c.toml"
    path.write_bytes(raw)
    assert main(["bench", "--campaign", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("heliman bench: error: ") and err.count("\n") == 1 and str(path) in err and expected in err
    assert not (tmp_path / "out").exists()


def test_a_campaign_with_plots_draws_its_comparison(tmp_path: Path) -> None:
    """comparison.png: per task, grouped bars of success and peak probe force, one bar per controller in
    each condition's group (campaign_figure on a record of 2 controllers x 2 tasks x 2 conditions, one run
    not done), and a real campaign with plots writes it."""
    from heliman_env.bench.report import _plt, campaign_figure

    jobs = [{"controller": c, "task": t, "suite": s, "done": not (c == "lqr" and s == "windy" and t == "stow"),
             "result": {"success_rate": 0.5 + 0.1 * k, "peak_probe_force_kN": 10.0 + k}}
            for k, (c, t, s) in enumerate((c, t, s) for t in ("traverse", "stow") for s in ("calm", "windy")
                                          for c in ("pid", "lqr"))]
    fig = campaign_figure(jobs)
    try:
        axes = fig.axes
        assert len(axes) == 4 and axes[0].get_title() == "traverse: success"
        assert axes[3].get_title() == "stow: peak probe force"
        assert [len(ax.patches) for ax in axes] == [4, 4, 3, 3]  # the run not done has no bar
        assert [t.get_text() for t in axes[0].get_xticklabels()] == ["calm", "windy"]
        assert [t.get_text() for t in axes[1].get_legend().get_texts()] == ["pid", "lqr"]
    finally:
        _plt().close(fig)
    out = tmp_path / "campaign"
    assert main(["bench", *RUN, "--controller", ",".join(CONTROLLERS), "--out", str(out)]) == 0
    assert (out / "comparison.png").stat().st_size > 5_000
