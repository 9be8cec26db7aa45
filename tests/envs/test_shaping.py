"""The shaping potential agrees with how the aircraft is actually handled: PID's successful episodes rise
in it from start to goal and hardly fall on the way (v0's Straighten potential fell along PID's own
trajectory, by 2.8 on average, because the aft tow first grows the heading)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import heliman_env  # noqa: F401
from heliman_env.controllers import make_controller

# Only the progress term, with weight 1: the reward of a step is then Phi' - Phi exactly.
PROGRESS_ONLY = dict(progress=1.0, force=0.0, sliding=0.0, travel=0.0, lock=0.0, clearance=0.0, effort=0.0,
                     time=0.0, success=0.0, failure=0.0)
MAX_DRAWDOWN = 0.2  # largest fall of the running sum below its running maximum, in potential units


@pytest.mark.parametrize("task", ["straighten", "traverse", "stow"])
def test_pid_episodes_rise_in_the_shaping_potential(task):
    n = 6
    env = gym.make_vec(f"HeliMan/{task.capitalize()}-v1", num_envs=n, vectorization_mode="vector_entry_point",
                       reward_weights=PROGRESS_ONLY, autoreset_mode="same_step")
    pid = make_controller("pid")
    pid.setup(env)
    pid.reset()
    obs, info = env.reset(seed=7000)
    rise, peak, drawdown = np.zeros(n), np.zeros(n), np.zeros(n)
    done, success = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    while not done.all():
        obs, reward, terminated, truncated, info = env.step(pid(obs, info))
        live = ~done
        rise[live] += reward[live]
        peak = np.maximum(peak, rise)
        drawdown[live] = np.maximum(drawdown[live], (peak - rise)[live])
        ended = (terminated | truncated) & live
        if ended.any():
            success[ended] = info["final_info"]["is_success"][ended]
            pid.reset(terminated | truncated)
        done |= terminated | truncated
    env.close()
    assert success.all(), success
    assert (rise > 0.25).all(), rise  # the goal's potential is well above every start's
    assert (drawdown < MAX_DRAWDOWN).all(), drawdown
    assert (drawdown < 0.25 * rise).all(), (drawdown, rise)
