"""heliman_env/bench/cli.py, `heliman bench`: its options checked before anything runs or is written (the
output folder as given, controller options read as TOML, the suite before the output folder is claimed),
each bad one a single line and exit status 2; a run gone non-finite keeps what was scored and exits 2."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

import heliman_env  # noqa: F401 (registers the envs)
from heliman_env.bench import load_suite
from heliman_env.bench.cli import parse_options
from heliman_env.bench.report import read_episodes_csv
from heliman_env.cli import main
from tests.bench.test_runner import HORIZON, inject_nan

RUN = ["bench", "--task", "straighten", "--controller", "zero", "--episodes", "1", "--no-progress", "--no-plot"]


def one_line_error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.startswith("heliman bench: error: ") and err.count("\n") == 1, err
    return err


@pytest.mark.parametrize("out", ["", "loop", "n" * 300])
def test_an_output_folder_that_cannot_be_one_is_refused_before_the_run(tmp_path: Path, capsys,
                                                                       monkeypatch: pytest.MonkeyPatch,
                                                                       out: str) -> None:
    """`--out ''` is not the default folder; a loop of links and a name too long are one line."""
    monkeypatch.chdir(tmp_path)
    Path("loop").symlink_to("loop2")
    Path("loop2").symlink_to("loop")
    for extra in ([], ["--controller", "zero,random"]):  # a single run and a campaign
        assert main([*RUN, *extra, "--out", out]) == 2
        assert "--out" in one_line_error(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["loop", "loop2"]  # no runs/bench/... either


def test_the_bench_command_keeps_what_was_scored_and_exits_non_zero(tmp_path: Path, capsys,
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    inject_nan(monkeypatch, HORIZON + 5, env=0)
    out = tmp_path / "bench"
    assert main(["bench", "--task", "straighten", "--controller", "zero", "--episodes", "3", "--batch-size", "2",
                 "--out", str(out), "--no-progress", "--no-plot"]) == 2
    err = capsys.readouterr().err
    assert "episode 2" in err and "non-finite" in err and err.count("\n") == 1
    with open(out / "episodes.csv", newline="") as fh:
        episodes = list(csv.DictReader(fh))
    assert [e["episode"] for e in episodes] == ["0", "1"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["episodes_finished"] == 2
    assert summary["stopped"]["episode"] == 2 and summary["stopped"]["reason"] == "non-finite"
    assert "success_rate" not in summary  # no statistics of a suite that did not run


def test_a_bad_suite_fails_before_the_output_folder_is_claimed(tmp_path: Path, capsys) -> None:
    assert main(["bench", "--task", "straighten", "--suite", "stormy", "--out", str(tmp_path / "b")]) == 2
    assert "suite 'stormy'" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
    assert load_suite("straighten", "calm").episodes == 100


def test_option_strings_are_toml_values():
    assert parse_options(["seed=3", "name=abc", "w=[1, 2]", "flag=true"]) == {"seed": 3, "name": "abc", "w": [1, 2],
                                                                                "flag": True}
    with pytest.raises(ValueError, match="key=value"):
        parse_options(["seed"])


def test_cli_bench_writes_every_output(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["bench", "--task", "traverse", "--controller", "random", "--option", "seed=5", "--episodes", "2",
               "--out", str(out), "--no-progress"])
    assert rc == 0
    for name in ("episodes.csv", "summary.json", "summary.md", "distributions.png", "worst_episode.png"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text())
    for key in ("task", "suite", "controller", "episodes", "success_rate", "mean_time_s", "p95_time_s",
                "peak_probe_force_kN", "peak_side_force_ratio", "cost"):
        assert key in summary
    assert summary["controller"] == "random" and summary["episodes"] == 2 and summary["task"] == "traverse"
    assert summary["controller_settings"] == {"seed": 5, "hold": 10}
    eps = read_episodes_csv(out / "episodes.csv")
    assert len(eps) == 2 and eps[0]["seed"] == load_suite("traverse", "calm").base_seed
    assert "success rate" in capsys.readouterr().out
    # an existing folder is kept without --force
    assert main(["bench", "--task", "traverse", "--controller", "zero", "--episodes", "1", "--out", str(out),
                 "--no-progress", "--no-plot"]) == 2
    assert "--force" in capsys.readouterr().err


@pytest.mark.parametrize(("argv", "message"), [
    (["--controller", "nosuch"], "unknown controller 'nosuch'"),
    (["--controller", "random", "--option", "bogus=1"], "unknown option 'bogus'"),
    (["--controller", "zero", "--suite", "stormy"], "suite 'stormy'"),
    (["--controller", "zero", "--episodes", "0"], "--episodes 0"),
    (["--controller", "zero", "--config", "/no/such/file.toml"], "no such file"),
    (["--controller", "zero", "--resume"], "--resume: finishes a campaign"),
])  # fmt: skip
def test_cli_bench_bad_arguments_give_clear_errors(tmp_path, capsys, argv, message):
    rc = main(["bench", "--task", "traverse", "--out", str(tmp_path / "x"), "--no-progress", *argv])
    assert rc == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
