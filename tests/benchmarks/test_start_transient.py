"""benchmarks/start_transient.py: the grid's 'claw held still' sequence is the zero controller's start (the
same peak as a separate env stepped with zero commands), and its least peak is the least of the grid."""

from __future__ import annotations

import importlib.util

import gymnasium as gym
import numpy as np

from heliman_env.bench.suite import load_suite
from tests import ROOT

_spec = importlib.util.spec_from_file_location("start_transient", ROOT / "benchmarks" / "start_transient.py")
start_transient = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(start_transient)


def test_still_sequence_is_the_zero_controller_and_least_is_no_higher():
    (row,) = start_transient.least_peaks("traverse", "windy", [3], levels=3, periods=1, stop=1)
    spec = load_suite("traverse", "windy")
    env = gym.make_vec(spec.env_id, num_envs=1, vectorization_mode="vector_entry_point", **spec.env_kwargs())
    env.reset(seed=spec.seeds(4)[3])
    peak = 0.0
    for _ in range(2):
        _o, _r, _te, _tr, info = env.step(np.zeros((1, 4), dtype=np.float32))
        peak = max(peak, float(info["peak_probe_force"][0]))
    env.close()
    assert row["still_peak_kN"] == peak / 1e3
    assert row["least_peak_kN"] <= row["still_peak_kN"]
    assert row["seconds"] == 1.0 and len(row["commands"]) == 2
