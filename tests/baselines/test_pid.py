"""baselines/pid.py: the cascaded PID baseline on seeded scenarios (within the force limit, stowed within
tolerance) and its configuration errors."""

from __future__ import annotations

import numpy as np
import pytest

import heliman_env  # noqa: F401
from baselines.pid import PIDController, load_pid_gains
from heliman_env.bench import run_bench


@pytest.mark.parametrize("task", ["traverse", "straighten"])
def test_pid_succeeds_on_seeded_calm_scenarios_within_the_force_limit(task):
    r = run_bench("pid", task, "calm", episodes=4, record_traces=False)
    assert [e["success"] for e in r.episodes] == [True] * 4, r.episodes
    assert r.summary["peak_probe_force_kN"] < 25.0
    assert r.summary["force_limit_episodes"] == 0
    assert r.summary["travel_limit_hits"] == 0


def test_pid_traverse_stows_within_tolerance_and_stops():
    r = run_bench("pid", "traverse", "calm", episodes=2, record_traces=True)
    for e in r.episodes:
        assert abs(e["final_x_m"] - 18.0) < 0.15 and abs(e["final_y_m"]) < 0.15 and abs(e["final_heading_deg"]) < 1
        assert e["time_to_complete_s"] < 100.0
    trace = r.traces[0]
    assert np.max(trace["cmd_vx"]) == pytest.approx(1.0)  # tows at the RSD's full fore-aft speed
    assert np.max(trace["locked"]) == 0.0  # the tail wheel stays free: PID steers the forward tow


def test_pid_config_errors_are_clear(tmp_path):
    with pytest.raises(ValueError, match="unknown key 'kp_z'"):
        PIDController(gains={"kp_z": 1.0})
    with pytest.raises(FileNotFoundError, match="not found"):
        PIDController(config=tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[traverse]\nkp_yy = 0.3\n")
    with pytest.raises(ValueError, match=r"bad\.toml: unknown key traverse\.kp_yy; allowed: acceleration"):
        load_pid_gains(bad, "traverse")
    with pytest.raises(ValueError, match="unknown option 'gain'"):
        run_bench("pid", "traverse", "calm", episodes=1, options={"gain": 1})
