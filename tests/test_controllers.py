"""heliman_env.controllers: the protocol's built-ins, the registry (entry points), file controllers on the
command line only, arguments and options, and the errors that name what is allowed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import heliman_env  # noqa: F401  (registers the envs)
from heliman_env.bench import run_bench
from heliman_env.cli import main
from heliman_env.cli import main as heliman
from heliman_env.controllers import (
    ENTRY_POINT_GROUP,
    Controller,
    RandomController,
    ZeroController,
    controller_names,
    make_controller,
)
from tests.test_cli import one_line


def test_builtins_and_entry_points_are_registered():
    from importlib import metadata

    names = controller_names()
    assert {"zero", "random", "pid", "lqr", "mpc", "operator", "ppo"} <= set(names)
    assert {ep.name for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)} >= {"zero", "random", "pid", "lqr",
                                                                                  "mpc", "operator", "ppo"}
    assert isinstance(make_controller("zero"), ZeroController)
    pid = make_controller("pid")
    from baselines.pid import PIDController  # the source checkout's name: the same class as the installed one

    assert isinstance(pid, Controller) and type(pid) is PIDController
    assert type(pid).__module__ == "heliman_gym.baselines.pid"


def test_options_arguments_and_their_errors():
    r = make_controller("random", {"seed": 3, "hold": 2})
    assert isinstance(r, RandomController) and r.seed == 3 and r.hold == 2
    with pytest.raises(ValueError, match=r"unknown controller 'pidd'.*pid"):
        make_controller("pidd")
    with pytest.raises(ValueError, match=r"unknown option 'gain'.*seed"):
        make_controller("random", {"gain": 2})
    with pytest.raises(ValueError, match="hold"):
        make_controller("random", {"hold": 0})
    with pytest.raises(ValueError, match="takes no argument"):
        make_controller("pid:something")
    with pytest.raises(ValueError, match="needs an argument"):
        make_controller("ppo")
    with pytest.raises(ValueError, match="options cannot be applied"):
        make_controller(ZeroController(), {"seed": 1})


def test_module_paths_are_not_imported():
    """A module:attribute string names nothing: only registered names (and, on the command line, files)."""
    for spec in ("os:system", "builtins:object", "heliman_env.controllers:ZeroController"):
        with pytest.raises(ValueError, match="unknown controller"):
            make_controller(spec)


def test_a_controller_file_on_the_command_line(tmp_path):
    f = tmp_path / "mine.py"
    f.write_text("import numpy as np\nfrom heliman_env.controllers import Controller\n\n"
                 "class Push(Controller):\n    name = 'push'\n    def __init__(self, speed=0.5):\n"
                 "        self.speed = speed\n    def act(self, obs, info):\n"
                 "        a = np.zeros((obs.shape[0], 4), dtype=np.float32)\n        a[:, 0] = self.speed\n"
                 "        return a\n\nclass NotOne:\n    pass\n")
    c = make_controller(f"{f}:Push", {"speed": 0.25}, allow_files=True)
    assert isinstance(c, Controller) and c.act(np.zeros((2, 5)), {})[:, 0].tolist() == [0.25, 0.25]
    with pytest.raises(ValueError, match="command line only"):
        make_controller(f"{f}:Push")
    with pytest.raises(ValueError, match="not a subclass"):
        make_controller(f"{f}:NotOne", allow_files=True)
    with pytest.raises(ValueError, match="does not exist"):
        make_controller(f"{tmp_path / 'nope.py'}:Push", allow_files=True)


def test_random_controller_holds_and_reseeds():
    c = RandomController(seed=7, hold=3)
    obs = np.zeros((2, 5))
    a = [c.act(obs, {}) for _ in range(4)]
    assert np.array_equal(a[0], a[1]) and np.array_equal(a[1], a[2]) and not np.array_equal(a[2], a[3])
    c.reset()
    assert np.array_equal(c.act(obs, {}), a[0])


def test_a_controller_file_relative_to_the_working_directory_imports_its_neighbours(tmp_path, monkeypatch, capsys):
    """`--controller sub/mine.py:Hold` from another folder: the path is the working directory's, the file
    may import the modules beside it, a missing file is a one-line error naming where it was looked for."""

    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / "mine_helpers.py").write_text("SPEED = 0.0\n")
    (sub / "mine.py").write_text("import numpy as np\nfrom mine_helpers import SPEED\n"
                                 "from heliman_env.controllers import Controller\n\n"
                                 "class Hold(Controller):\n    def act(self, obs, info):\n"
                                 "        return np.full((obs.shape[0], 4), SPEED, dtype=np.float32)\n")
    elsewhere = tmp_path / "work"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    c = make_controller("../sub/mine.py:Hold", allow_files=True)
    assert c.act(np.zeros((3, 5)), {}).shape == (3, 4)
    assert "mine_helpers" in __import__("sys").modules and str(sub) not in __import__("sys").path
    rc = main(["bench", "--task", "traverse", "--controller", "../sub/mine.py:Hold", "--episodes", "1",
               "--out", str(tmp_path / "out"), "--no-plot", "--no-progress"])
    assert rc == 0 and (tmp_path / "out" / "costs.csv").is_file()
    capsys.readouterr()
    rc = main(["bench", "--task", "traverse", "--controller", "sub/mine.py:Hold", "--episodes", "1",
               "--out", str(tmp_path / "out2"), "--no-plot", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "'sub/mine.py' does not exist" in err and str(elsewhere / "sub" / "mine.py") in err
    with pytest.raises(ValueError, match=r"'Nope' in .* is not a subclass.*\['Hold'\]"):
        make_controller("../sub/mine.py:Nope", allow_files=True)


def test_a_module_callable_as_controller_is_refused(tmp_path: Path, capsys) -> None:
    """`--controller os:system -o 'command="..."'`: a name, not a module path; os.system is never called."""
    marker = tmp_path / "ran"
    assert heliman(["bench", "--task", "stow", "--controller", "os:system", "-o", f'command="touch {marker}"',
                    "--episodes", "1", "--out", str(tmp_path / "b")]) == 2
    assert "unknown controller 'os'" in one_line(capsys, "bench")
    assert not marker.exists() and not (tmp_path / "b").exists()


def test_a_plain_function_is_a_controller():
    calls = []

    def policy(obs, info):
        calls.append(obs.shape)
        return np.zeros((obs.shape[0], 4))

    r = run_bench(policy, "traverse", "calm", episodes=2, env_kwargs={"max_episode_steps": 3}, record_traces=False)
    assert r.controller == "policy" and calls == [(2, 37)] * 3
