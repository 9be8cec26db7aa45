"""heliman_env/cli.py: one handler turns the project's input errors into one line and exit status 2, before
anything runs where the error is in the arguments; a genuine bug keeps its traceback; two runs never both
own one output folder (real processes)."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from heliman_env.cli import main
from tests import ROOT


def one_line(capsys: pytest.CaptureFixture[str], command: str) -> str:
    err = capsys.readouterr().err
    assert err.startswith(f"heliman {command}: error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    return err


def test_an_unknown_module_controller_is_one_line(tmp_path: Path, capsys) -> None:
    assert main(["simulate", "--controller", "builtins:object", "--out", str(tmp_path / "o")]) == 2
    assert "unknown controller 'builtins'" in one_line(capsys, "simulate")
    assert main(["bench", "--task", "stow", "--controller", "builtins:object", "--episodes", "1",
                 "--out", str(tmp_path / "b")]) == 2
    assert "unknown controller 'builtins'" in one_line(capsys, "bench")
    assert list(tmp_path.iterdir()) == []


def test_an_unwritable_out_is_one_line_naming_it(tmp_path: Path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["simulate", "steady-tow", "--duration", "1", "--out", str(blocker / "run")]) == 2
    assert f"cannot write {str(blocker)!r}" in one_line(capsys, "simulate")


def test_out_dot_is_refused_before_the_run(tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch) -> None:
    import heliman_env.sim.simulate as sim

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("the run started")

    monkeypatch.setattr(sim, "run_scenario", never)
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "steady-tow", "--out", ".", "--force"]) == 2
    assert "is the current folder" in one_line(capsys, "simulate")
    assert list(tmp_path.iterdir()) == []


def test_speed_json_to_an_unwritable_path_fails_before_the_benchmark(tmp_path: Path, capsys,
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    import heliman_env.speed as speed

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("the benchmark ran")

    monkeypatch.setattr(speed, "run_speed", never)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["speed", "--quick", "--json", str(blocker / "speed.json")]) == 2
    assert "cannot write" in one_line(capsys, "speed")


def test_a_genuine_bug_keeps_its_traceback(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import heliman_env.sim.simulate as sim

    def bug(*args: object, **kwargs: object) -> None:
        raise KeyError("a bug")

    monkeypatch.setattr(sim, "load_scenario", bug)
    with pytest.raises(KeyError, match="a bug"):
        main(["simulate", "steady-tow", "--out", str(tmp_path / "o")])


def test_the_traceback_of_an_input_error_on_request(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from heliman_env.model import ParameterError

    monkeypatch.setenv("HELIMAN_TRACEBACK", "1")
    with pytest.raises(ParameterError, match="not found"):
        main(["simulate", "no-such-scenario", "--out", str(tmp_path / "o")])


def test_a_broken_controller_file_is_one_line(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("def oops(:\n")
    assert main(["simulate", "--controller", f"{bad}:X", "--out", str(tmp_path / "o")]) == 2
    assert "not valid Python" in one_line(capsys, "simulate")


def test_a_controller_that_does_not_fit_the_observations_is_one_line(tmp_path: Path, capsys) -> None:
    """As a policy trained on another observation space: numpy's broadcast error on the first action."""
    f = tmp_path / "mismatch.py"
    f.write_text("import numpy as np\nfrom heliman_env.controllers import Controller\n"
                 "class Mismatch(Controller):\n"
                 "    def act(self, obs, info):\n"
                 "        return np.zeros((obs.shape[0], 4)) + np.ones((obs.shape[0], 7)) @ np.ones((7, 4))[:5]\n")
    assert main(["bench", "--task", "stow", "--controller", f"{f}:Mismatch", "--episodes", "2",
                 "--out", str(tmp_path / "b"), "--no-progress"]) == 2
    assert "fails on its first observations" in one_line(capsys, "bench")
    assert main(["simulate", "--controller", f"{f}:Mismatch", "--out", str(tmp_path / "s"), "--no-plot"]) == 2
    assert "fails on its first observation" in one_line(capsys, "simulate")
    assert list(tmp_path.iterdir()) == [f]


def test_two_concurrent_simulate_runs_to_one_out_never_both_succeed(tmp_path: Path) -> None:
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "heliman_env.cli", "simulate", "steady-tow", "--no-plot", "--out", str(out)]
    first = subprocess.Popen([*cmd, "--duration", "6000"], cwd=ROOT, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    lock = tmp_path / ".run.lock"
    deadline = time.time() + 120
    while not lock.exists() and time.time() < deadline and first.poll() is None:
        time.sleep(0.05)
    second = subprocess.run([*cmd, "--duration", "1"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    _, first_err = first.communicate(timeout=600)
    assert first.returncode == 0, first_err
    assert second.returncode == 2 and "being written by another run" in second.stderr, second.stderr
    meta = (out / "meta.json").read_text()
    assert '"duration": 6000.0' in meta  # the folder is the first run's, whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


HUGE = "9" * 5000  # beyond Python's default limit of 4300 digits for reading an integer


@pytest.mark.parametrize(("command", "files"), [
    (["simulate", "{dir}/s.toml"], {"s.toml": f"duration = {HUGE}\n"}),
    (["simulate", "{dir}/s.toml"], {"s.toml": 'aircraft = "a.toml"\nduration = 1.0\n', "a.toml": f"x = {HUGE}\n"}),
    (["bench", "--task", "stow", "--controller", "lqr", "-o", f"q_y={HUGE}"], {}),
    (["bench", "--task", "stow", "--controller", "pid", "--config", "{dir}/pid.toml"],
     {"pid.toml": f"[stow]\nkp_y = {HUGE}\n"}),
    (["bench", "--campaign", "{dir}/c.toml"], {"c.toml": f'controllers = ["pid"]\nepisodes = {HUGE}\n'}),
], ids=["scenario", "aircraft", "option", "controller-config", "campaign"])  # fmt: skip
def test_an_integer_too_long_to_read_is_one_line_naming_where(tmp_path: Path, capsys, command: list[str],
                                                             files: dict[str, str]) -> None:
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    argv = [a.format(dir=tmp_path) for a in command]
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = one_line(capsys, command[0])
    assert "an integer of more than 4300 digits" in err
    assert ("--option q_y" if "-o" in command else str(tmp_path)) in err
    assert not (tmp_path / "out").exists()
