"""The task core (envs/core.py) refuses bad input where it enters the environments: the env arguments when
the env is built (randomisation over its whole box, conditions, reward weights, types), the reset options,
the reset mask, the seeds, and stepping before the first reset. Each case of the input campaign that was
accepted or failed late before is here, with the message it must give."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import heliman_env  # noqa: F401 (registers the tasks)
from heliman_env.envs.conditions import Condition, Randomisation
from heliman_env.envs.registry import ENV_CLASSES
from heliman_env.errors import HeliManInputError, ResetNeededError
from heliman_env.model import ParameterError

ID = "HeliMan/Straighten-v1"
SINGLE, VECTOR = ENV_CLASSES[ID]


def error(fn, *args, **kwargs) -> str:
    with pytest.raises(HeliManInputError) as info:
        fn(*args, **kwargs)
    return str(info.value)


# ------------------------------------------------------------------------------------ randomisation box
def test_a_mass_range_beyond_the_tire_range_fails_at_construction_not_after_thousands_of_steps():
    """mass_scale 3.4 puts a static load above the Smiley-Horne range of the tail tires (the aircraft file's
    own check): the env refuses the range when it is built, before any step."""
    msg = error(SINGLE, randomisation={"mass_scale": (0.5, 3.4)})
    assert "mass_scale = (0.5, 3.4)" in msg and "corner mass_scale = 3.4" in msg and "Smiley-Horne range" in msg
    SINGLE(randomisation={"mass_scale": (0.8, 1.2)}).reset(seed=0)  # a sane range is accepted


def test_a_cg_offset_outside_the_gear_fails_at_construction():
    msg = error(VECTOR, num_envs=2, randomisation={"cg_offset_x": (-0.1, 3.0)})  # ahead of the main gear at 1.5 m
    assert "cg offset = (3, 0) m" in msg and "support triangle" in msg


def test_zero_friction_is_refused_where_it_enters():
    msg = error(SINGLE, randomisation={"friction": (0, 0)})
    assert "friction" in msg and "(0, inf]" in msg


def test_the_conditions_own_randomisation_is_checked_against_the_env_aircraft(tmp_path: Path):
    path = tmp_path / "c.toml"
    path.write_text('[heavy]\nrandomisation = { mass_scale = [1.0, 4.0] }\n[light]\n\n[mix]\nmixture = ["light", '
                    '"heavy"]\n')
    msg = error(SINGLE, conditions=str(path), disturbance="mix")
    assert "randomisation of 'mix' (heavy)" in msg and "mass_scale = 4" in msg
    SINGLE(conditions=str(path), disturbance="light")


def test_a_randomisation_made_in_code_is_checked_too():
    assert "need finite numbers low <= high" in error(SINGLE, randomisation=Randomisation(friction=(0.9, 0.7)))
    assert "give a dict of (low, high) ranges" in error(SINGLE, randomisation=[("friction", 1)])


@pytest.mark.parametrize(("text", "expected"), [
    ("[c]\nwind_speed = [5.0, 100.0]\n", "wind_speed = (5.0, 100.0): must lie in [0, 60]"),
    ("[c]\nwind_speed = [5.0, 40.0]\ngust_periods_s = [4.0, 11.0, 29.0]\ngust_amplitude = 0.5\n",
     "reaches 100 m/s"),
    ("[c]\nroll_amplitude_deg = [1.0, 4.0]\nroll_period_s = [0.0, 10.0]\n", "roll_period_s = (0.0, 10.0)"),
    ("[a]\nmixture = [\"b\"]\n[b]\nmixture = [\"a\"]\n", "no cycle"),
    ("[c]\nwind_speed = [\"5\", 6]\n", "finite numbers"),
    ("[c]\ndescription = 3\n", "description = 3"),
    ("[c]\ngust_amplitude = 2.0\n", "in [0, 1]"),
])
def test_condition_files_are_checked_against_physical_limits(tmp_path: Path, text: str, expected: str):
    path = tmp_path / "cond.toml"
    path.write_text(text)
    msg = error(SINGLE, conditions=str(path), disturbance="c")
    assert str(path) in msg and expected in msg


def test_an_unknown_disturbance_is_refused_when_the_env_is_built():
    msg = error(gym.make_vec, ID, num_envs=2, vectorization_mode="vector_entry_point", disturbance="stormy")
    assert "disturbance='stormy'" in msg and "calm" in msg


# ------------------------------------------------------------------------------------ other arguments
@pytest.mark.parametrize(("kwargs", "expected"), [
    ({"reward_weights": {"progress": math.nan}}, "reward_weights['progress'] = nan is invalid: must be a finite"),
    ({"reward_weights": {"time": math.inf}}, "reward_weights['time'] = inf"),
    ({"reward_weights": {"time": "0.1"}}, "reward_weights['time'] = '0.1'"),
    ({"reward_weights": {"speed": 1.0}}, "reward_weights key 'speed'"),
    ({"control_period": math.inf}, "control_period=inf"),
    ({"physics_dt": 1e-9}, "physics_dt=1e-09"),
    ({"control_period": 0.155}, "whole multiple"),
    ({"max_episode_steps": 2.5}, "max_episode_steps=2.5"),
    ({"max_episode_steps": True}, "max_episode_steps=True"),
    ({"actions": ["full"]}, "actions=['full']"),
    ({"aircraft": 3}, "aircraft=3"),
    ({"parallel": "yes"}, "parallel='yes'"),
    ({"castor_policy": "lock"}, "unknown argument 'castor_policy'"),
    ({"render_mode": "video"}, "render_mode='video'"),
])
def test_env_arguments_are_checked(kwargs, expected):
    assert expected in error(SINGLE, **kwargs)


def test_vector_env_arguments_are_checked():
    assert "num_envs=2.0" in error(VECTOR, num_envs=2.0)
    assert "num_envs=True" in error(VECTOR, num_envs=True)


# ------------------------------------------------------------------------------------ reset options
@pytest.mark.parametrize(("options", "expected"), [
    ({"x": math.nan}, "reset option x=nan: must be a finite number"),
    ({"y": math.inf}, "reset option y=inf"),
    ({"heading_deg": "10"}, "reset option heading_deg='10'"),
    ({"heading_deg": 1e9}, "heading_deg=1000000000.0: must lie in [-360, 360]"),
    ({"castor_mode": 1.7}, "castor_mode=1.7: allowed an integer 0 (free) to 1"),
    ({"castor_mode": 2}, "castor_mode=2"),
    ({"castor_mode": True}, "castor_mode=True"),
    ({"x": 100.0, "y": 0.0}, "x=100.0, y=0.0: the c.m. must lie in the free region"),
    ({"y": 6.9}, "y=6.9"),
    ({"wind": (1.0,)}, "reset option wind=(1.0,)"),
    ({"wind": (math.nan, 0.0)}, "reset option wind=(nan, 0.0)"),
    ({"wind": (1e6, 1e6)}, "at most 60 m/s"),
    ({"speed": 1}, "reset option 'speed'"),
])
def test_reset_options_are_checked_before_the_env_changes(options, expected):
    env = SINGLE()
    env.reset(seed=3)
    before = env.unwrapped.core.plant.state.copy()
    assert expected in error(env.reset, seed=4, options=options)
    np.testing.assert_array_equal(env.unwrapped.core.plant.state, before)  # nothing half reset
    env.step(np.zeros(4))  # still usable


def test_reset_options_that_are_fine_pin_the_start():
    env = SINGLE()
    _, info = env.reset(seed=0, options={"x": np.float32(1.5), "y": -0.5, "heading_deg": 12, "castor_mode": 1,
                                         "wind": np.array([3.0, -4.0])})
    assert (info["x"], info["y"]) == (1.5, -0.5) and info["heading"] == pytest.approx(math.radians(12))
    assert info["castor_mode"] == 1 and info["wind_speed"] == pytest.approx(5.0)


def test_castor_mode_with_the_reduced_action_set_must_stay_free():
    assert "actions='rsd' keeps the castor free" in error(SINGLE(actions="rsd").reset, options={"castor_mode": 1})


@pytest.mark.parametrize(("mask", "expected"), [
    ([True], "shape (1,)"),
    (np.ones(4, dtype=bool), "shape (4,)"),
    ([1, 0, 1], "dtype int64"),
    (np.array([0.0, 1.0, 0.0]), "dtype float64"),
])
def test_a_reset_mask_must_be_a_bool_array_of_the_right_length(mask, expected):
    env = VECTOR(num_envs=3)
    env.reset(seed=0)
    msg = error(env.reset, options={"reset_mask": mask})
    assert expected in msg and "bool array of shape (3,)" in msg
    env.reset(options={"reset_mask": np.array([True, False, True])})


# ------------------------------------------------------------------------------------ seeds
@pytest.mark.parametrize("seed", [2.5, 1.0, True, -1, "3", [1, 2]])
def test_a_single_env_seed_must_be_an_integer(seed):
    assert "seed=" in error(SINGLE().reset, seed=seed)


@pytest.mark.parametrize(("seed", "expected"), [(2.5, "seed=2.5"), ([0, 1.5, 2], "seed[1]=1.5"),
                                                ([0, None], "2 seeds given for 3 envs"), (False, "seed=False")])
def test_a_vector_env_seed_must_be_integers(seed, expected):
    assert expected in error(VECTOR(num_envs=3).reset, seed=seed)


def test_numpy_integer_seeds_are_seeds():
    a = SINGLE().reset(seed=np.int64(5))[0]
    b = SINGLE().reset(seed=5)[0]
    np.testing.assert_array_equal(a, b)
    v = VECTOR(num_envs=2)
    np.testing.assert_array_equal(v.reset(seed=np.int64(5))[0], v.reset(seed=[5, 6])[0])


# ------------------------------------------------------------------------------------ step before reset
@pytest.mark.parametrize("env_id", ["HeliMan/Straighten-v1", "HeliMan/Traverse-v1", "HeliMan/Stow-v1"])
def test_stepping_before_reset_is_an_error_not_a_success(env_id):
    single, vector = ENV_CLASSES[env_id]
    with pytest.raises(ResetNeededError, match="call reset"):
        single().step(np.zeros(4))
    venv = vector(num_envs=3)
    with pytest.raises(ResetNeededError, match=r"env\(s\) \[0, 1, 2\]"):
        venv.step(np.zeros((3, 4)))
    venv.reset(seed=0, options={"reset_mask": np.array([True, False, True])})
    with pytest.raises(ResetNeededError, match=r"\[1\]"):  # env 1 was never reset
        venv.step(np.zeros((3, 4)))
    venv.reset(seed=0)
    _, _, terminated, _, info = venv.step(np.zeros((3, 4)))
    assert not terminated.any() and not info["is_success"].any()


@pytest.mark.parametrize(("action", "expected"), [
    (np.zeros(3), "shape (3,)"),
    ("go", "action 'go'"),
    ([0.0, [1.0], 0.0, 0.0], "expected (4,) numbers"),
    (np.array([0.0, np.nan, 0.0, 0.0]), "component 1 (rsd_vy)"),
])
def test_bad_actions_are_input_errors(action, expected):
    env = SINGLE()
    env.reset(seed=0)
    assert expected in error(env.step, action)


def test_a_condition_object_is_checked():
    bad = Condition("gale", wind_speed=(50.0, 80.0))
    with pytest.raises(ParameterError, match=r"condition 'gale': wind_speed = \(50.0, 80.0\)"):
        SINGLE(disturbance=bad)
