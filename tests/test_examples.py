"""examples/: every example runs, briefly (the whole file well under a minute): the custom controller stows
calm scenarios, the LQR designed from `linearize` stabilises the forward tow on the plant, the MPC example,
SAC on the native env and the safe-RL (Lagrangian) loop run to the end."""

from __future__ import annotations

import importlib.util
import re

import numpy as np
import pytest

from tests import ROOT


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"heliman_example_{name}", ROOT / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_custom_controller_stows_calm_scenarios(capsys):
    assert _load("custom_controller").main(["2"]) == 0
    assert "success 100%" in capsys.readouterr().out


def test_lqr_designed_from_linearize_stabilises_the_forward_tow():
    pytest.importorskip("control")
    ex = _load("lqr_design")
    point, full, red, K, poles = ex.design()
    assert np.all(np.asarray(poles).real < 0)
    assert np.linalg.eigvals(np.asarray(red.system.A)).real.max() > 0.1  # the open-loop tow is unstable
    headings = ex.fly(point, full, red, K, seconds=30.0)
    assert abs(headings[-1]) < 0.25 and abs(headings[-1]) < abs(headings[4])  # from 2 deg, converging


def test_mpc_example(capsys):
    pytest.importorskip("quadprog")
    assert _load("mpc").main(["1"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"mpc: success \d+%.*QPs, solve time median", out)


def test_sac_example_trains_briefly(capsys):
    pytest.importorskip("stable_baselines3")
    assert _load("sac_sb3").main(["--steps", "200"]) == 0
    assert "SAC after 200 steps" in capsys.readouterr().out


def test_safe_rl_loop_updates_its_multiplier_from_the_episode_cost(capsys):
    pytest.importorskip("stable_baselines3")
    assert _load("safe_rl").main(["--rounds", "2", "--steps", "128", "--max-episode-steps", "20", "--envs",
                                         "4", "--epochs", "2"]) == 0
    rounds = re.findall(r"round \d: (\d+) episodes, mean episode cost ([\d.]+) s \(budget 1 s\), lambda ([\d.]+)",
                        capsys.readouterr().out)
    assert len(rounds) == 2 and all(int(n) > 0 for n, _, _ in rounds)
    # dual ascent: lambda = max(0, lambda + 2 (cost - budget)) round by round
    lam = 0.0
    for _n, cost, reported in rounds:
        lam = max(0.0, lam + 2.0 * (float(cost) - 1.0))
        assert float(reported) == pytest.approx(lam, abs=0.01)
