"""Packaging (pyproject.toml, heliman_gym/__init__.py): the wheel's package list is the source's folders, the
repository's agents/ and baselines/ installed as heliman_gym.agents and heliman_gym.baselines (no top-level
package another distribution could clash with; tests/test_wheel.py checks the built wheel); in a source
checkout the old names `agents` and `baselines` are the same modules, one copy each, and `python -m agents.X`
still runs."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

from tests import ROOT

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib


def _python(code: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=300)


def test_the_package_list_is_the_source_folders():
    from setuptools import find_packages

    tool = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    mapped = tool["package-dir"]
    assert mapped == {"heliman_gym.agents": "agents", "heliman_gym.baselines": "baselines"}
    expected = set(find_packages(str(ROOT), include=["heliman_env", "heliman_env.*", "heliman_gym"])) | set(mapped)
    for name, folder in mapped.items():  # sub-packages of a mapped folder
        expected |= {f"{name}.{p}" for p in find_packages(str(ROOT / folder))}
    assert set(tool["packages"]) == expected
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["entry-points"]
    targets = [v.split(":")[0] for group in scripts.values() for v in group.values()]
    assert all(t.startswith(("heliman_env.", "heliman_gym.")) for t in targets), targets


def test_old_and_new_names_are_one_copy_of_each_module():
    out = _python("""
        import sys
        import agents, baselines
        from agents.policy import PPOPolicy
        import agents.training, baselines.pid
        import heliman_gym.agents.policy as new_policy
        from heliman_env.controllers import make_controller
        assert agents.__name__ == "heliman_gym.agents" and new_policy.PPOPolicy is PPOPolicy
        assert isinstance(make_controller("pid"), baselines.pid.PIDController)
        assert isinstance(make_controller("ppo:pretrained/traverse-ppo"), PPOPolicy)
        by_file = {}
        for name, m in list(sys.modules.items()):
            f = getattr(m, "__file__", None)
            if f and ("/agents/" in f or "/baselines/" in f):
                by_file.setdefault(f, set()).add(id(m))
        assert by_file and all(len(ids) == 1 for ids in by_file.values()), by_file
        assert agents.training.__spec__.name == "heliman_gym.agents.training"
        print("ok", len(by_file))
    """)
    assert out.returncode == 0 and out.stdout.startswith("ok"), out.stderr[-3000:]


def test_python_m_with_the_old_name_runs_the_module():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-m", "agents.sweep", "--help"], cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0 and "summarize" in out.stdout, out.stderr[-3000:]
