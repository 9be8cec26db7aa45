"""Property: any env argument, reset option, seed or action either works, and the env's observations, rewards
and info stay finite, or raises the project's input error naming the argument or option. Never another
exception type, never a NaN out."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

import heliman_env  # noqa: F401 (registers the tasks)
from heliman_env.envs.core import RESET_OPTIONS
from heliman_env.envs.registry import ENV_CLASSES
from heliman_env.errors import HeliManInputError
from tests.fuzz.strategies import NUMBERS, VALUES, fuzz_settings, number_like

SINGLE, VECTOR = ENV_CLASSES["HeliMan/Traverse-v1"]

RANGE = st.one_of(st.tuples(number_like(0.8), number_like(1.2)), st.lists(NUMBERS, max_size=3), VALUES)
ARGUMENTS: dict[str, st.SearchStrategy[Any]] = {
    "control_period": st.one_of(st.sampled_from([0.05, 0.1, 0.2, 0.5, 0.15]), number_like(0.1)),
    "physics_dt": st.one_of(st.sampled_from([0.005, 0.01, 0.02]), number_like(0.01)),
    "switch_time": number_like(1.0),
    "max_episode_steps": st.one_of(st.integers(-3, 3000), NUMBERS, st.none()),
    "actions": st.one_of(st.sampled_from(["full", "rsd", "joystick"]), VALUES),
    "disturbance": st.one_of(st.sampled_from(["calm", "windy", "sea_state", "mixed", "stormy"]), VALUES),
    "parallel": st.one_of(st.booleans(), VALUES),
    "aircraft": st.one_of(st.sampled_from(["sh60b", "nope", "x.toml"]), VALUES),
    "deck": st.one_of(st.sampled_from(["frigate", "../x"]), VALUES),
    "randomisation": st.one_of(
        st.dictionaries(st.sampled_from(["mass_scale", "cg_offset_x", "cg_offset_y", "friction",
                                         "rolling_resistance", "colour"]), RANGE, max_size=3),
        VALUES),
    "reward_weights": st.one_of(
        st.dictionaries(st.sampled_from(["progress", "force", "time", "success", "speed"]), number_like(1.0),
                        max_size=3),
        VALUES),
    "castor_policy": VALUES,
}


def finite_info(info: dict[str, Any]) -> bool:
    for v in info.values():
        a = np.asarray(v)
        if a.dtype.kind in "fc" and not np.isfinite(a).all():
            return False
    return True


def check_step(env: Any, action: np.ndarray) -> None:
    obs, reward, _, _, info = env.step(action)
    assert np.isfinite(obs).all() and math.isfinite(reward) and finite_info(info)


@fuzz_settings(150)
@given(st.dictionaries(st.sampled_from(sorted(ARGUMENTS)), st.just(None), min_size=1, max_size=3).flatmap(
    lambda keys: st.fixed_dictionaries({k: ARGUMENTS[k] for k in keys})))
def test_env_arguments(kwargs: dict[str, Any]) -> None:
    try:
        env = SINGLE(**kwargs)
    except HeliManInputError as exc:
        assert any(k in str(exc) for k in kwargs), (str(exc), kwargs)
        event("refused")
        return
    event("accepted")
    obs, info = env.reset(seed=0)
    assert np.isfinite(obs).all() and finite_info(info)
    for _ in range(3):
        check_step(env, np.ones(env.action_space.shape))


OPTION_VALUES: dict[str, st.SearchStrategy[Any]] = {
    "x": st.one_of(st.floats(-15.0, 30.0), number_like(0.0)),
    "y": st.one_of(st.floats(-8.0, 8.0), number_like(0.0)),
    "heading_deg": st.one_of(st.floats(-400.0, 400.0), number_like(10.0)),
    "castor_deg": st.one_of(st.floats(-400.0, 400.0), number_like(10.0)),
    "castor_mode": st.one_of(st.integers(-2, 3), number_like(1.0)),
    "wind": st.one_of(st.tuples(st.floats(-70.0, 70.0), st.floats(-70.0, 70.0)), st.lists(NUMBERS, max_size=3),
                      VALUES),
    "reset_mask": VALUES,
    "seed": VALUES,
}


@fuzz_settings(200)
@given(st.dictionaries(st.sampled_from([*RESET_OPTIONS, "reset_mask", "seed"]), st.just(None), min_size=1,
                       max_size=4).flatmap(lambda keys: st.fixed_dictionaries({k: OPTION_VALUES[k] for k in keys})),
       st.integers(0, 2**32))
def test_reset_options(options: dict[str, Any], seed: int) -> None:
    env = SINGLE()
    env.reset(seed=seed)
    try:
        obs, info = env.reset(seed=seed, options=options)
    except HeliManInputError as exc:
        assert "reset option" in str(exc) and any(k in str(exc) for k in options), (str(exc), options)
        event("refused")
        return
    event("accepted")
    assert np.isfinite(obs).all() and finite_info(info)
    check_step(env, np.array([0.5, -0.5, 0.0, 1.0]))


@fuzz_settings(150)
@given(st.one_of(VALUES, st.lists(st.one_of(st.integers(-3, 2**40), st.none(), NUMBERS), min_size=3, max_size=3),
                 st.integers(-5, 2**64)),
       st.one_of(st.none(), st.lists(st.booleans(), min_size=3, max_size=3).map(np.array), VALUES))
def test_vector_seeds_and_reset_masks(seed: Any, mask: Any) -> None:
    env = VECTOR(num_envs=3)
    env.reset(seed=1)
    options = None if mask is None else {"reset_mask": mask}
    try:
        obs, info = env.reset(seed=seed, options=options)
    except HeliManInputError as exc:
        assert "seed" in str(exc) or "reset_mask" in str(exc) or "reset option" in str(exc), str(exc)
        event("refused")
        return
    event("accepted")
    assert np.isfinite(obs).all() and finite_info(info)
    obs, reward, *_ = env.step(np.zeros((3, 4)))
    assert np.isfinite(obs).all() and np.isfinite(reward).all()


ACTIONS = st.one_of(
    st.lists(st.one_of(NUMBERS, st.floats(-3.0, 3.0)), min_size=4, max_size=4),
    st.lists(NUMBERS, max_size=6),
    VALUES,
    st.lists(st.lists(NUMBERS, min_size=4, max_size=4), min_size=1, max_size=2),
)


@fuzz_settings(200)
@given(st.lists(ACTIONS, min_size=1, max_size=5))
def test_actions(actions: list[Any]) -> None:
    env = SINGLE()
    env.reset(seed=7)
    for action in actions:
        try:
            check_step(env, action)
            event("stepped")
        except HeliManInputError as exc:
            assert "action" in str(exc), str(exc)
            event("refused")


# ---- cases an outside campaign found, each once: refused where the fuzz search may not reach ----


@pytest.mark.parametrize("action", [
    ["1", "0", "0", "0"], [1 + 2j, 0, 0, 0], np.array([1, 0, 0, 0], dtype=np.complex64), [True, False, False, False],
    [10**400, 0, 0, 0],
], ids=["text", "complex", "complex64", "bool", "huge"])
def test_actions_are_real_numbers(action: Any) -> None:
    """numpy reads "1" as 1.0 and drops a complex number's imaginary part; an int beyond 64 bits overflows:
    each is the project's input error, in the single and the vector env."""
    single, vector = SINGLE(), VECTOR(num_envs=1)
    single.reset(seed=0)
    vector.reset(seed=0)
    for env, a in ((single, action), (vector, [action])):
        with pytest.raises(HeliManInputError, match=r"\): expected real (\(4,\) )?numbers"):
            env.step(a)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"control_period": 3600.0}, "control_period=3600.0: must be shorter than the traverse episode"),
    ({"control_period": 150.0}, "control_period=150.0: must be shorter"),
    ({"actuation_delay": 1e9}, "actuation_delay=1000000000.0: a delay from 0 to 10 s"),
    ({"actuation_delay": 10**400}, "actuation_delay=1000"),
    ({"num_envs": 10**12}, "num_envs=1000000000000: must be an integer from 1 to 65536"),
], ids=["period", "period-equal", "delay", "delay-huge", "num-envs"])
def test_sizes_an_argument_sets_are_bounded(kwargs: dict[str, Any], message: str) -> None:
    """An argument that would allocate without limit (a delay queue, the plant of 10**12 envs) or leave no
    step in an episode is refused naming it."""
    import gymnasium as gym

    with pytest.raises(HeliManInputError, match=message):
        gym.make_vec("HeliMan/Traverse-v1", vectorization_mode="vector_entry_point", **{"num_envs": 2, **kwargs})


def test_a_conditions_file_delay_is_bounded(tmp_path: Any) -> None:
    path = tmp_path / "c.toml"
    path.write_text("[slow]\nactuation_delay_s = 1e9\n")
    with pytest.raises(HeliManInputError, match=r"c.toml.*actuation_delay_s = 1000000000.0: a delay from 0 to 10 s"):
        SINGLE(conditions=str(path), disturbance="slow")
