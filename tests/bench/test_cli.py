"""heliman_env/bench/cli.py, `heliman bench`: its options checked before anything runs or is written (the
output folder as given, controller options read as TOML), each bad one a single line and exit status 2."""

from __future__ import annotations

from pathlib import Path

import pytest

from heliman_env.cli import main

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
