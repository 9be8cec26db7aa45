"""baselines/tune_pid.py: the PID tuning script's objective and its config writer."""

from __future__ import annotations

import pytest

import heliman_env  # noqa: F401
from baselines.pid import load_pid_gains
from baselines.tune_pid import objective, write_config


def test_tuning_objective_and_config_writer(tmp_path):
    class R:
        def __init__(self, eps):
            self.episodes = eps
            self.summary = {"rsd_force_limit_kN": 25.0}

    e = {"success": True, "time_to_complete_s": 60.0, "peak_probe_force_kN": 20.0, "force_limit_steps": 0,
         "peak_side_force_ratio": 0.5, "cost": 10.0}
    fail = {**e, "success": False, "force_limit_steps": 3}
    j, info = objective([R([e, fail])], episode_time=120.0)
    expected = 100 * 0.5 + 10 * 90 / 120 + 20 * 0.2 + 5 * 0.5 + 2 * 0.5 + 1.0
    assert j == pytest.approx(expected) and info["success_rate"] == 0.5
    path = tmp_path / "pid.toml"
    path.write_text("[default]\nfloat_on = 11000.0\n\n[straighten]\nkp_y = 0.2\n")
    gains = {**vars(load_pid_gains(path, "traverse")), "kp_psi": 0.9}
    write_config(path, "traverse", gains, "a note")
    assert load_pid_gains(path, "traverse").kp_psi == 0.9
    assert load_pid_gains(path, "traverse").float_on == 11000.0
    assert load_pid_gains(path, "straighten").kp_y == 0.2  # other tables kept
    assert "# a note" in path.read_text()
