"""Worker processes know the ids: SB3's SubprocVecEnv over `make_vec_env` with the plain id
"HeliMan/Traverse-v1" in forked and forkserver workers (the package imported inside a function, after which
the forkserver preloads it), in spawned workers of a script that imports heliman_env at its top, and the
module-prefixed id "heliman_env:HeliMan/Traverse-v1" in spawned workers where nothing else would import the
package (README, docs/algorithms.md)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

from tests import ROOT

pytest.importorskip("stable_baselines3", reason="stable-baselines3 is not installed (extra [rl])")

RUN = """
def run(env_id, method, n=2):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = make_vec_env(env_id, n_envs=n, seed=0, vec_env_cls=SubprocVecEnv,
                        vec_env_kwargs={"start_method": method})
    obs = venv.reset()
    venv.step(np_zeros((n, 4)))
    venv.close()
    print(method, env_id, obs.shape, flush=True)


def np_zeros(shape):
    import numpy as np

    return np.zeros(shape, dtype=np.float32)
"""

NESTED = RUN + """
def main():
    import heliman_env  # noqa: F401  (inside a function: a spawned worker does not re-run it)

    run("HeliMan/Traverse-v1", "fork")
    run("HeliMan/Traverse-v1", "forkserver")
    run("heliman_env:HeliMan/Traverse-v1", "spawn", 1)  # one worker: a spawned one imports torch anew


if __name__ == "__main__":
    main()
"""

TOP = "import heliman_env  # noqa: F401\n" + RUN + """
if __name__ == "__main__":
    run("HeliMan/Traverse-v1", "spawn", 1)
"""


def _script(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, str(path)], cwd=tmp_path, capture_output=True, text=True, env=env,
                          timeout=600)


@pytest.mark.slow
def test_subproc_workers_know_the_plain_id(tmp_path):
    out = _script(tmp_path, "nested.py", NESTED)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.split("\n")[:3] == ["fork HeliMan/Traverse-v1 (2, 33)",
                                          "forkserver HeliMan/Traverse-v1 (2, 33)",
                                          "spawn heliman_env:HeliMan/Traverse-v1 (1, 33)"]


@pytest.mark.slow
def test_spawned_workers_of_a_script_that_imports_the_package(tmp_path):
    out = _script(tmp_path, "top.py", TOP)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "spawn HeliMan/Traverse-v1 (1, 33)" in out.stdout
