"""The MPC's shooting filter (baselines/shooting.py) and its planning model (`Plant.held_snapshot`): the
planning model holds the measured wind and deck attitude of now (checked against the wind model and the
deck-motion sinusoids evaluated directly), the env's own plant is left bit for bit untouched, the MPC's
command stands when nothing threatens the probe, and on a windy start the filter lowers the start peak that
the MPC alone has."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("control")
pytest.importorskip("quadprog")

import gymnasium as gym

import heliman_env  # noqa: F401
from baselines.mpc import MPCController, load_mpc_settings
from baselines.shooting import ShootingFilter
from heliman_env.bench.suite import load_suite
from heliman_env.model import layout as L
from heliman_env.model.plant import Plant, aircraft_parameter_row
from heliman_env.model.wind import true_wind


def _env(task: str, condition: str, episode: int = 0):
    spec = load_suite(task, condition, "v2")
    env = gym.make_vec(spec.env_id, num_envs=1, vectorization_mode="vector_entry_point", **spec.env_kwargs())
    obs, info = env.reset(seed=spec.seeds(episode + 1)[episode])
    return env, obs, info


def _filter(plant: Plant, **kw) -> ShootingFilter:
    args = {"start": 3.0, "force": 9e3, "horizon": 4, "levels": 5, "holds": (1, 4), "floor": 8e3,
            "offset_weight": 20.0, "clearance_margin": 0.15, **kw}
    return ShootingFilter(plant, 0.5, **args)


def test_planning_model_holds_the_wind_and_deck_attitude_of_now():
    env, *_ = _env("traverse", "sea_state")
    plant = env.unwrapped.core.plant
    zero = np.zeros((1, 4), np.float32)
    for _ in range(7):  # 3.5 s in: gusts and roll are under way
        env.step(zero)
    snap = plant.snapshot([0])
    t = float(snap.state[0, L.S_TIME])
    wind_now = true_wind(t, snap.inputs[0])  # the wind model itself, not the readout the filter inverts
    p = snap.params[0]
    roll_now = sum(p[L.P_ROLL_A0 + k] * math.sin(p[L.P_ROLL_W0 + k] * t + p[L.P_ROLL_P0 + k]) for k in range(3))
    assert abs(roll_now) > 1e-3 and np.hypot(*wind_now) > 1.0
    params, _tires = aircraft_parameter_row(plant.aircraft, plant.deck)
    held = plant.held_snapshot([0])
    np.testing.assert_array_equal(held.state, snap.state)
    q = Plant(plant.aircraft, plant.deck, num_envs=1)
    q.restore(held.tiled(1), env_ids=[0])
    assert q.inputs[0, L.U_GUSTS] == 0.0
    np.testing.assert_allclose(q.inputs[0, [L.U_WIND_X, L.U_WIND_Y]], wind_now, rtol=0, atol=1e-9)
    for _ in range(3):
        q.step(50)
        assert q.deck_attitude[0, 0] == pytest.approx(roll_now, abs=1e-12)  # a fixed tilt, 1.5 s on
        np.testing.assert_allclose(true_wind(q.time[0], q.inputs[0]), wind_now, atol=1e-12)
    # the nominal deck and aircraft: the episode's randomised friction is not the planner's
    assert q.params[0, L.P_MU] == params[L.P_MU]
    env.close()


def test_filter_leaves_the_plant_untouched_and_the_command_standing_when_calm():
    env, *_ = _env("traverse", "calm")
    plant = env.unwrapped.core.plant
    f = _filter(plant)
    before = plant.snapshot()
    vy = np.array([0.03])
    out = f(np.array([0]), np.array([0.1]), vy)
    after = plant.snapshot()
    for name in ("state", "params", "inputs", "outputs", "readout", "tire_props"):
        np.testing.assert_array_equal(getattr(before, name), getattr(after, name))
    assert out[0] == 0.03  # calm start: no candidate beats the floor, the MPC's command stands
    env.close()


def test_rollouts_continue_the_supervisors_fore_aft_ramp():
    """The candidates' fore-aft command starts at the MPC's and steps towards the supervisor's target speed by
    the ramp each period: 0.05 m/s now, towards 0.25 m/s at 0.05 m/s per period, is 0.05 + 3 x 0.05 = 0.2 m/s
    in the 4th period (the RSD reaches each step within the period: 0.05 m/s at 0.25 m/s^2 takes 0.2 s)."""
    env, *_ = _env("traverse", "calm")
    plant = env.unwrapped.core.plant
    f = _filter(plant)
    f(np.array([0]), np.array([0.05]), np.array([0.0]), np.array([0.25]), 0.05)
    np.testing.assert_allclose(f._planner.claw_velocity[:, 0], 0.2, atol=1e-9)
    f(np.array([0]), np.array([0.05]), np.array([0.0]))  # no target: held
    np.testing.assert_allclose(f._planner.claw_velocity[:, 0], 0.05, atol=1e-9)
    env.close()


def test_rollouts_apply_the_actuation_delay():
    """From rest with nothing in flight, a fore-aft command vx that takes effect d s late moves the claw
    vx * d less by the horizon's end (the RSD then runs the same acceleration and cruise, only later); with a
    delay of a whole period and more, the commands in flight take effect first."""
    env, *_ = _env("traverse", "calm")
    plant = env.unwrapped.core.plant
    vx, x0 = 0.05, float(plant.claw_position[0, 0])
    moved = {}
    for d_steps in (0, 20, 70):  # 0, 0.2 and 0.7 s at the 0.01 s physics step
        f = _filter(plant, delay_steps=d_steps)
        whole = d_steps // 50
        flight = np.zeros((1, whole, 2)) if whole else None
        f(np.array([0]), np.array([vx]), np.array([0.0]), in_flight=flight)
        moved[d_steps] = float(f._planner.claw_position[0, 0]) - x0
    dt = plant.dt
    assert moved[0] - moved[20] == pytest.approx(vx * 20 * dt, abs=1e-6)
    assert moved[0] - moved[70] == pytest.approx(vx * 70 * dt, abs=1e-6)
    env.close()


def test_filter_lowers_the_windy_start_peak():
    """Straighten/windy scenario 68 (suite v2): the MPC alone reaches about 19 kN in the first seconds."""
    peaks = {}
    for on in (False, True):
        env, obs, info = _env("straighten", "windy", 68)
        c = MPCController(settings={"shooting": on})
        c.setup(env)
        c.reset(np.ones(1, dtype=bool))
        peak = 0.0
        for _ in range(6):  # the 3 s of the start
            obs, _r, _te, _tr, info = env.step(c(obs, info))
            peak = max(peak, float(info["peak_probe_force"][0]))
        peaks[on] = peak
        env.close()
    assert peaks[False] > 15e3
    assert peaks[True] < peaks[False] - 3e3


def test_shooting_settings_errors():
    with pytest.raises(ValueError, match=r"shooting_holds=\[0\]"):
        load_mpc_settings(None, {"shooting_holds": [0]})
    with pytest.raises(ValueError, match="shooting_levels=1"):
        load_mpc_settings(None, {"shooting_levels": 1})
    with pytest.raises(ValueError, match="shooting='on'"):
        load_mpc_settings(None, {"shooting": "on"})
    with pytest.raises(ValueError, match="shooting_floor=-1"):
        load_mpc_settings(None, {"shooting_floor": -1})
