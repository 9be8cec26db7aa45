"""The wheel alone: built from a copy of the source, installed into a fresh virtual environment and run from
an empty folder (so nothing of the source tree is importable), it simulates, trains, benches a policy it
trained and one it finds as package data ("ppo:pretrained/NAME"), prints its rl-zoo3 hyperparameter files,
and carries its package data, LICENSE and entry points.

No network: the wheel is built with `pip wheel --no-deps --no-build-isolation` (setuptools from this
interpreter) and installed with `--no-deps --no-index` into a fresh venv that finds the dependencies in this
interpreter's site-packages folders, named as plain paths in a .pth file (`dependency_paths`): not
`--system-site-packages`, which from inside a venv gives the base interpreter's packages, not the venv's
(and with them any editable install of the project there). Plain paths run none of those folders' own .pth
files, so an editable install of the source tree in this interpreter stays out of the wheel's venv: the
venv imports the project from the wheel alone, and no top-level `agents` or `baselines` at all. A few
minutes (the fresh install compiles the plant with numba), so it is marked `wheel` and left out of the
default run (pyproject's addopts); .ci/run runs it after the suite: `python -m pytest -q -m wheel tests/test_wheel.py`.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from tests import ROOT

pytestmark = pytest.mark.wheel

IGNORE = shutil.ignore_patterns(".git", "runs", "build", "dist", "*.egg-info", "__pycache__", ".pytest_cache",
                                ".ruff_cache", "site", "*.nbi", "*.nbc")
SMOKE = """
[env]
control_period = 0.5
[ppo]
n_steps = 64
batch_size = 128
n_epochs = 1
net_arch = [16]
[eval]
freq = 256
episodes = 1
[checkpoint]
freq = 256
"""


def run(cmd: list[str], cwd: Path, env: dict[str, str], timeout: int = 900) -> str:
    done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, f"{cmd}: exit {done.returncode}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path, dict[str, str]]:
    """(venv bin folder, the wheel, the environment for commands): the wheel built and installed."""
    import setuptools

    if int(setuptools.__version__.split(".")[0]) * 100 + int(setuptools.__version__.split(".")[1]) < 7001:
        pytest.fail(f"setuptools {setuptools.__version__} cannot build a wheel without the `wheel` package: "
                    "install the [dev] extra (setuptools>=70.1)")
    base = tmp_path_factory.mktemp("wheel")
    src = base / "src"
    shutil.copytree(ROOT, src, ignore=IGNORE)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env.update(MPLBACKEND="Agg", SDL_VIDEODRIVER="dummy", SDL_AUDIODRIVER="dummy", PIP_NO_INDEX="1")
    run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(base / "dist"),
         str(src)], base, env)
    wheel = next((base / "dist").glob("heliman_gym-*.whl"))
    run([sys.executable, "-m", "venv", str(base / "venv")], base, env)
    bin_dir = base / "venv" / "bin"
    site = run([str(bin_dir / "python"), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], base,
               env).strip()
    (Path(site) / "_wheel_test_dependencies.pth").write_text("".join(f"{p}\n" for p in dependency_paths()))
    run([str(bin_dir / "python"), "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)], base, env)
    work = base / "work"
    work.mkdir()
    return bin_dir, wheel, {**env, "PATH": f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"}


def dependency_paths() -> list[str]:
    """This interpreter's site-packages folders on sys.path (a venv's own, when run from one), where the
    wheel's venv finds the dependencies."""
    return [p for p in sys.path if Path(p).name in ("site-packages", "dist-packages") and Path(p).is_dir()]


def test_the_wheel_carries_its_data_license_and_entry_points(installed) -> None:
    _, wheel, _ = installed
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        entry_points = next(zf.read(n).decode() for n in names if n.endswith("entry_points.txt"))
    for need in ("heliman_env/data/suites/v2.toml", "heliman_env/data/conditions.toml", "heliman_env/data/zoo/ppo.yml",
                 "heliman_env/data/zoo/sac.yml", "heliman_env/data/zoo/tqc.yml",
                 "heliman_gym/agents/configs/traverse.toml", "heliman_gym/agents/configs/sac/traverse.toml",
                 "heliman_gym/agents/configs/tqc/traverse.toml", "heliman_gym/baselines/configs/pid.toml",
                 "heliman_gym/agents/training.py", "heliman_gym/agents/pretrained/traverse-ppo/policy.pt"):
        assert need in names, need
    assert any(n.endswith(".dist-info/licenses/LICENSE") or n.endswith(".dist-info/LICENSE") for n in names)
    assert "train = heliman_gym.agents.training:TrainCommand" in entry_points
    assert "sb3 = heliman_gym.agents.policy:SB3Policy" in entry_points
    assert "pid = heliman_gym.baselines.pid:PIDController" in entry_points
    # the top-level names the wheel installs: its own two packages and its metadata, nothing another
    # distribution could clash with (no agents/, baselines/, tests/, train.py)
    assert {n.split("/")[0] for n in names} == {"heliman_env", "heliman_gym", wheel.name.split("-")[0] + "-"
                                                + wheel.name.split("-")[1] + ".dist-info"}


def test_the_installed_wheel_simulates_trains_and_benches(installed) -> None:
    bin_dir, _, env = installed
    work = bin_dir.parent.parent / "work"
    python = str(bin_dir / "python")
    where = run([python, "-c", "import heliman_env, heliman_gym.agents as a, heliman_gym.baselines as b; "
                 "print(heliman_env.__file__, a.__file__, b.__file__)"], work, env)
    assert all(str(bin_dir.parent) in p for p in where.split()), where  # the wheel's, not the source tree's
    for name in ("agents", "baselines"):  # not installed, and no editable install of the source leaks in
        missing = run([python, "-c", f"import importlib.util; print(importlib.util.find_spec({name!r}))"], work, env)
        assert missing.strip() == "None", (name, missing)
    zoo_file = Path(run([python, "-m", "heliman_env.zoo", "sac"], work, env).strip())
    assert zoo_file.is_file() and str(bin_dir.parent) in str(zoo_file)

    heliman = str(bin_dir / "heliman")
    run([heliman, "simulate", "--out", "sim", "--duration", "4", "--no-plot"], work, env)
    assert (work / "sim" / "history.csv").is_file() and (work / "sim" / "meta.json").is_file()

    (work / "smoke.toml").write_text(SMOKE)
    run([heliman, "train", "--task", "traverse", "--total-timesteps", "512", "--n-envs", "2", "--seed", "1",
         "--out", "run", "--config", "smoke.toml", "--eval-episodes", "1", "--torch-threads", "1"], work, env)
    manifest = json.loads((work / "run" / "manifest.json").read_text())
    assert manifest["algorithm"] == "ppo" and manifest["env"]["control_period"] == 0.5

    run([heliman, "bench", "--task", "traverse", "--controller", "sb3:ppo:run", "--suite", "calm", "--episodes", "2",
         "--out", "bench-run", "--no-plot", "--no-progress"], work, env)
    assert json.loads((work / "bench-run" / "summary.json").read_text())["episodes"] == 2

    # a policy shipped as package data: put the trained one where the installed package keeps its policies
    site_agents = Path(run([python, "-c", "import heliman_gym.agents as a, os; print(os.path.dirname(a.__file__))"],
                           work, env).strip())
    shipped = site_agents / "pretrained" / "wheel-smoke"
    shutil.copytree(work / "run", shipped, ignore=shutil.ignore_patterns("checkpoints", "eval", "evaluation"))
    elsewhere = work / "elsewhere"
    elsewhere.mkdir()
    run([heliman, "bench", "--task", "traverse", "--controller", "ppo:pretrained/wheel-smoke", "--suite", "windy",
         "--episodes", "2", "--out", "bench-shipped", "--no-plot", "--no-progress"], elsewhere, env)
    summary = json.loads((elsewhere / "bench-shipped" / "summary.json").read_text())
    assert summary["controller_settings"]["run"] == str(shipped)
