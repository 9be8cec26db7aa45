"""The bench's side of issue 12: a run whose plant goes non-finite is never scored; it stops with a named
error and a non-zero exit, keeping the episodes finished before it; seeds and suite files are checked
before anything runs."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

import heliman_env  # noqa: F401 (registers the envs)
from heliman_env.bench import load_suite, run_bench
from heliman_env.bench.suite import read_suite_file
from heliman_env.cli import main
from heliman_env.envs.core import DEFAULT_CONTROL_PERIOD
from heliman_env.envs.registry import get_task
from heliman_env.errors import NonFiniteError
from heliman_env.model import ParameterError, Plant

PERIOD = DEFAULT_CONTROL_PERIOD  # s, the suites' control period
HORIZON = round(get_task("straighten").episode_time / PERIOD)  # Straighten-v1: 120 s (docs/environments.md)


def inject_nan(monkeypatch: pytest.MonkeyPatch, call: int, env: int) -> None:
    """Plant.step, on its call number `call`, steps env `env` with a NaN probe force (its state goes NaN)."""
    original = Plant.step
    count = [0]

    def step(self: Plant, n_substeps: int = 1) -> None:
        count[0] += 1
        if count[0] == call:
            self.set_probe_force(math.nan, math.nan, env_ids=[env])
        original(self, n_substeps)

    monkeypatch.setattr(Plant, "step", step)


def test_a_non_finite_episode_stops_the_bench_instead_of_being_scored(monkeypatch: pytest.MonkeyPatch) -> None:
    """Batches of 2: the zero controller times out both episodes of the first batch at the horizon; in the
    second, episode 2 goes NaN at its 5th step: the error names it, the two finished episodes are kept."""
    inject_nan(monkeypatch, HORIZON + 5, env=0)
    at = f"{5 * PERIOD:g}".replace(".", r"\.")
    with pytest.raises(NonFiniteError, match=rf"episode 2 \(seed \d+\) went non-finite at t = {at} s") as info:
        run_bench("zero", "straighten", "calm", episodes=3, batch_size=2, record_traces=False)
    assert [e["episode"] for e in info.value.episodes] == [0, 1]
    assert all(e["failure"] == "timeout" for e in info.value.episodes)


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


@pytest.mark.parametrize(("kwargs", "expected"), [
    ({"seed_offset": 1.5}, "seed_offset=1.5"),
    ({"seed_offset": True}, "seed_offset=True"),
    ({"seed_offset": -10**9}, "must stay >= 0"),
    ({"batch_size": 2.0}, "batch_size=2.0"),
    ({"episodes": 2.5}, "episodes=2.5"),
    ({"episodes": 101}, "has only 100 scenarios"),
])
def test_bench_arguments_are_checked(kwargs: dict, expected: str) -> None:
    with pytest.raises(ParameterError) as info:
        run_bench("zero", "straighten", "calm", **{"episodes": 1, **kwargs})
    assert expected in str(info.value)


@pytest.mark.parametrize(("text", "expected"), [
    ('version = "x"\nepisodes = 2.5\ntask_version = 1\n[conditions.calm]\nseed_offset = 0\n', "episodes = 2.5"),
    ('version = "x"\ntask_version = 1\n[conditions.calm]\nseed_offset = 1.5\n', "seed_offset, an integer"),
    ('version = "x"\ntask_version = 1\nseeds = 3\n[conditions.calm]\nseed_offset = 0\n', "unknown key 'seeds'"),
    ('version = "x"\ntask_version = 1\n', "[conditions] must hold"),
    ('version = 2\n[conditions.calm]\nseed_offset = 0\n', "version = 2 is invalid"),
])
def test_suite_files_are_checked(tmp_path: Path, text: str, expected: str) -> None:
    path = tmp_path / "suite.toml"
    path.write_text(text)
    with pytest.raises(ParameterError) as info:
        read_suite_file(path)
    assert str(path) in str(info.value) and expected in str(info.value)


def test_a_bad_suite_fails_before_the_output_folder_is_claimed(tmp_path: Path, capsys) -> None:
    assert main(["bench", "--task", "straighten", "--suite", "stormy", "--out", str(tmp_path / "b")]) == 2
    assert "suite 'stormy'" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
    assert load_suite("straighten", "calm").episodes == 100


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
