"""baselines/operator.py: the operator model flies the joystick bang-bang."""

from __future__ import annotations

import numpy as np

import heliman_env  # noqa: F401
from heliman_env.bench import run_bench


def test_operator_flies_the_joystick_bang_bang():
    r = run_bench("operator", "traverse", "calm", episodes=2)
    assert r.summary["action_mode"] == "joystick"
    assert all(e["success"] for e in r.episodes)
    lateral = np.concatenate([r.traces[i]["cmd_vy"] for i in (0, 1)])
    assert set(np.unique(lateral)) <= {-1.0, 0.0, 1.0} and np.any(lateral != 0)
