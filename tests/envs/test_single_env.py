"""Single Gymnasium environments: API checkers, determinism, pickling, actions, observations, info,
rendering and hand-checked task semantics (Straighten hold, Traverse goal, hangar/deck clearance)."""

from __future__ import annotations

import contextlib
import math
import pickle
import warnings

import cloudpickle
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.utils.env_match import check_environments_match

import heliman_env
from heliman_env.envs import StowEnv, StraightenEnv, TraverseEnv, get_task
from heliman_env.envs import kernels as K
from heliman_env.envs.registry import env_classes
from heliman_env.model import load_aircraft, load_deck

ENV_IDS = [f"HeliMan/{name}-v{v}" for v in (1, 2) for name in ("Straighten", "Traverse", "Stow")]
CLASSES = {env_id: env_classes(env_id)[0] for env_id in ENV_IDS}  # each version's own class
LATEST = {"HeliMan/Straighten-v2": StraightenEnv, "HeliMan/Traverse-v2": TraverseEnv, "HeliMan/Stow-v2": StowEnv}
NAMES = ("rsd_vx", "rsd_vy", "float", "steer")
# a config that draws from every random stream: start pose, wind and gusts, deck motion, parameters
RANDOM_KW = {"disturbance": "sea_state",
             "randomisation": {"mass_scale": (0.9, 1.1), "cg_offset_x": (-0.2, 0.2), "cg_offset_y": (-0.05, 0.05),
                               "friction": (0.5, 0.9), "rolling_resistance": (0.01, 0.03)}}
STEP_INFO_KEYS = {
    "time", "x", "y", "heading", "castor_angle", "castor_mode", "castor_locked", "float", "rsd_position",
    "probe_force", "probe_force_helicopter", "probe_force_magnitude", "tire_side_force_ratio", "tire_sliding",
    "lock_side_load", "travel_limit_hit", "lock_overload", "hangar_clearance", "wind_speed", "is_success", "failure",
    "cost", *(f"cost_{c.name}" for c in get_task("traverse").costs),
}
COST_NAMES = tuple(c.name for c in get_task("traverse").costs)  # the v1 tasks share their cost terms


@contextlib.contextmanager
def strict_warnings(allow_wrapped: bool = False):
    """Every Gymnasium/SB3 checker warning becomes an error (except the 'wrapped env' notice)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        if allow_wrapped:
            warnings.filterwarnings("ignore", message=".*is different from the unwrapped version",
                                    category=UserWarning)
        yield


def col(env, name: str) -> int:
    """The observation column of a feature, from the env's observation specification."""
    return env.unwrapped.core.observation.index(name)


def _actions(n: int, seed: int = 0, scale: float = 1.3) -> np.ndarray:
    """Random actions, some out of [-1, 1] (exercises clipping)."""
    return np.random.default_rng(seed).uniform(-scale, scale, (n, 4)).astype(np.float32)


def _sticky_actions(n: int, seed: int = 0, hold: int = 25) -> np.ndarray:
    """Saturated commands held for `hold` steps, plus noise: moves the aircraft far enough to load the probe,
    slide tires and reach deck edges (uniform noise alone mostly jitters in place)."""
    rng = np.random.default_rng(seed)
    bias = np.repeat(rng.choice([-1.0, 1.0], (n // hold + 1, 4)), hold, axis=0)[:n]
    return np.clip(bias + 0.3 * rng.standard_normal((n, 4)), -1.0, 1.0).astype(np.float32)


def _assert_step_equal(a, b, where=""):
    oa, ra, ta, tra, ia = a
    ob, rb, tb, trb, ib = b
    assert oa.tobytes() == ob.tobytes(), f"obs differ {where}"
    assert ra == rb and ta == tb and tra == trb, f"reward/terminated/truncated differ {where}"
    assert data_equivalence(ia, ib, exact=True), f"info differs {where}"


# ----------------------------------------------------------------------------- registration and checkers
def test_registered_ids_and_horizons():
    """Every registered task has both entry points and no TimeLimit: the env truncates itself at the task's
    episode time, in steps of whatever control period it runs at (120 s, 150 s, 250 s)."""
    expected = {f"HeliMan/{name}-v{v}": seconds for v in (1, 2)
                for name, seconds in (("Straighten", 120.0), ("Traverse", 150.0), ("Stow", 250.0))}
    assert set(expected) <= set(heliman_env.envs.TASKS)
    for env_id, seconds in expected.items():
        spec = gym.spec(env_id)
        stem = env_id.split("/")[1].replace("-v", "V")  # Traverse-v1 -> TraverseV1
        assert spec.max_episode_steps is None
        assert spec.entry_point == f"heliman_env.envs.registry:{stem}Env"
        assert spec.vector_entry_point == f"heliman_env.envs.registry:{stem}VectorEnv"
        for period in (0.1, 0.5):
            env = gym.make(env_id, control_period=period)
            assert env.unwrapped.core.max_episode_steps == round(seconds / period)
            assert type(env.unwrapped) is CLASSES[env_id]
            env.close()
    for env_id, latest in LATEST.items():  # the unversioned names are the newest version's classes
        assert latest is CLASSES[env_id]


def test_the_episode_lasts_the_task_time_at_a_long_control_period():
    """At 0.5 s per step a Traverse episode is truncated after 300 steps (150 s), not 1500."""
    env = gym.make("HeliMan/Traverse-v2", control_period=0.5)
    env.reset(seed=0)
    for k in range(1, 301):
        obs, _, term, trunc, info = env.step(np.zeros(4, dtype=np.float32))
        assert not term and trunc == (k == 300)
    assert info["time"] == pytest.approx(150.0)
    assert obs[env.unwrapped.core.observation.index("time")] == 1.0


def test_observation_layout_is_the_documented_table():
    """The observation columns are the feature table's, in its order, one side-force column per tire; v2 adds
    the deck's specific force and the episode's peak probe force."""
    sides = tuple(f"side_force_{t}" for t in ("main_left", "main_right", "tail_left", "tail_right"))
    for env_id, extra in (("HeliMan/Traverse-v1", ()),
                          ("HeliMan/Traverse-v2", ("deck_force_x", "deck_force_y", "deck_force_z", "peak_force"))):
        env = CLASSES[env_id]()
        columns = env.core.observation.columns
        assert columns[:5] == ("x_to_goal", "probe_lateral", "axle_lateral", "sin_heading_error",
                               "cos_heading_error")
        assert columns[24:29] == ("clearance", "time", "deck_roll", "deck_pitch", "hold")
        assert columns[29:] == sides + extra
        assert env.observation_space.shape == (len(columns),)


@pytest.mark.parametrize("render_mode", [None, "rgb_array", "human"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_and_sb3_env_checkers(env_id, render_mode, monkeypatch):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    # a fresh env per checker: check_env also makes and closes envs of every render mode from the spec
    env = gym.make(env_id, render_mode=render_mode)
    with strict_warnings():
        check_env(env.unwrapped)
    env.close()
    env = gym.make(env_id, render_mode=render_mode)
    with strict_warnings(allow_wrapped=True):
        check_env(env)
    env.close()
    env = gym.make(env_id, render_mode=render_mode)
    with strict_warnings():
        sb3_check_env(env.unwrapped, warn=True, skip_render_check=render_mode != "rgb_array")
    env.close()


try:
    from pygame import error as _PygameError
except ImportError:  # pragma: no cover
    _PygameError = RuntimeError


def test_human_render_survives_another_window_closing(monkeypatch):
    """Two human-mode envs in one process: closing one must not break the other's window (check_env does
    exactly this: it makes and closes a human-mode env from the spec while the checked one is open)."""
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    a = TraverseEnv(render_mode="human")
    b = TraverseEnv(render_mode="human")
    try:
        import pygame

        a.reset(seed=0)
        b.reset(seed=1)
        assert pygame.display.get_surface() is b._renderer._window  # one display per process: b's now
        b.close()
        obs, *_ = a.step(np.zeros(4, dtype=np.float32))  # renders into a window of a's own
        assert np.isfinite(obs).all() and pygame.display.get_init()
        assert pygame.display.get_surface() is a._renderer._window  # reopened for a, not left closed
    finally:
        a.close()
        b.close()


def test_side_load_rolling_is_an_env_argument_default_off():
    """side_load_rolling selects the plant's side-load rolling resistance (default: the deck file's "none"),
    also for episodes whose parameters are randomised; a wrong name is an error naming the choices."""
    from heliman_env.model import layout as L

    assert gym.make("HeliMan/Traverse-v2").unwrapped.core.plant.params[0, L.P_SIDE_LOAD_MODEL] == 0.0
    env = gym.make("HeliMan/Traverse-v2", side_load_rolling="axle", **RANDOM_KW)
    env.reset(seed=3)
    assert env.unwrapped.core.plant.params[0, L.P_SIDE_LOAD_MODEL] == 1.0
    with pytest.raises(ValueError, match=r"side_load_rolling='Eq42'.*'none', 'axle', 'quadratic'"):
        gym.make("HeliMan/Traverse-v2", side_load_rolling="Eq42")


def test_invalid_render_mode_rejected():
    with pytest.raises(ValueError, match="render_mode"):
        TraverseEnv(render_mode="ansi")


# ----------------------------------------------------------------------------- determinism
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_same_trajectory_bit_for_bit(env_id):
    cls = CLASSES[env_id]
    a, b = cls(max_episode_steps=60, **RANDOM_KW), cls(max_episode_steps=60, **RANDOM_KW)
    ra, rb = a.reset(seed=123), b.reset(seed=123)
    assert ra[0].tobytes() == rb[0].tobytes() and data_equivalence(ra[1], rb[1], exact=True)
    episodes = 0
    acts = np.concatenate([_actions(150, seed=5), 1.2 * _sticky_actions(150, seed=6)])  # jitter, then big moves
    for t, act in enumerate(acts):
        sa, sb = a.step(act), b.step(act.copy())
        _assert_step_equal(sa, sb, f"at step {t}")
        if sa[2] or sa[3]:
            episodes += 1
            ra, rb = a.reset(), b.reset()  # unseeded: both continue their own generator
            assert ra[0].tobytes() == rb[0].tobytes() and data_equivalence(ra[1], rb[1], exact=True)
    assert episodes >= 4
    # and the seed matters: another seed gives another start
    assert not np.array_equal(cls(**RANDOM_KW).reset(seed=124)[0], cls(**RANDOM_KW).reset(seed=123)[0])


def test_gym_make_matches_the_class_with_renders():
    """gymnasium's env_match helper: the made env (all wrappers) and the bare class agree, renders included."""
    pytest.importorskip("pygame")
    a = gym.make("HeliMan/Stow-v2", render_mode="rgb_array", disturbance="windy")
    b = StowEnv(render_mode="rgb_array", disturbance="windy")
    check_environments_match(a, b, num_steps=12, seed=3, info_comparison="equivalence")
    a.close()
    b.close()


def test_reset_options_pin_the_start_and_unknown_options_fail():
    env = StowEnv()
    _, info = env.reset(seed=0, options={"x": 1.5, "y": -0.4, "heading_deg": 12.0, "castor_deg": 90.0})
    assert info["x"] == 1.5 and info["y"] == -0.4
    assert info["heading"] == pytest.approx(math.radians(12.0), abs=1e-12)
    assert info["castor_angle"] == pytest.approx(math.radians(90.0), abs=1e-12)
    with pytest.raises(ValueError, match="reset option 'z'"):
        env.reset(options={"z": 1.0})


# ----------------------------------------------------------------------------- pickling
@pytest.mark.parametrize("dumps,loads", [(pickle.dumps, pickle.loads), (cloudpickle.dumps, cloudpickle.loads)])
def test_pickle_round_trip_mid_episode_continues_identically(dumps, loads):
    env = StowEnv(max_episode_steps=40, **RANDOM_KW)
    env.reset(seed=11)
    acts = _actions(120, seed=2)
    for act in acts[:25]:
        env.step(act)
    clone = loads(dumps(env))
    assert clone is not env and clone.core.plant is not env.core.plant
    for t, act in enumerate(acts[25:]):
        sa, sb = env.step(act), clone.step(act)
        _assert_step_equal(sa, sb, f"at step {25 + t} after unpickling")
        if sa[2] or sa[3]:  # the generator state travelled too: the next episodes match
            ra, rb = env.reset(), clone.reset()
            assert ra[0].tobytes() == rb[0].tobytes()


def test_pickle_after_rendering_and_of_the_made_env():
    pytest.importorskip("pygame")
    env = gym.make("HeliMan/Traverse-v2", render_mode="rgb_array")
    env.reset(seed=4)
    env.step(np.full(4, 0.5, dtype=np.float32))
    frame = env.render()
    clone = pickle.loads(pickle.dumps(env))
    act = np.array([0.8, -0.3, 0.0, 0.0], dtype=np.float32)
    _assert_step_equal(env.step(act), clone.step(act), "after unpickling the wrapped env")
    assert clone.render().shape == frame.shape  # the copy opens its own renderer
    env.close()
    clone.close()


# ----------------------------------------------------------------------------- actions
@pytest.mark.parametrize("component", range(4))
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_raises_naming_the_component(component, bad):
    env, ref = TraverseEnv(), TraverseEnv()
    env.reset(seed=0)
    ref.reset(seed=0)
    act = np.zeros(4, dtype=np.float32)
    act[component] = bad
    with pytest.raises(ValueError, match=rf"component {component} \({NAMES[component]}\)"):
        env.step(act)
    # the rejected action left the env untouched
    good = np.array([0.3, 0.2, 0.0, 0.0], dtype=np.float32)
    _assert_step_equal(env.step(good), ref.step(good), "after a rejected action")


def test_out_of_range_actions_are_clipped():
    a, b = StowEnv(), StowEnv()
    a.reset(seed=9)
    b.reset(seed=9)
    rng = np.random.default_rng(0)
    for t in range(40):
        act = rng.uniform(-5.0, 5.0, 4)
        act[t % 4] = 1e6 * (-1) ** t
        _assert_step_equal(a.step(act), b.step(np.clip(act, -1.0, 1.0)), f"at step {t}")


@pytest.mark.parametrize("shape", [(), (3,), (5,), (1, 4), (2, 2), (4, 1), (2, 4)])
def test_wrong_action_shape_raises(shape):
    env = TraverseEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(shape, dtype=np.float32))


def test_action_types_accepted():
    a, b = TraverseEnv(), TraverseEnv()
    a.reset(seed=1)
    b.reset(seed=1)
    _assert_step_equal(a.step([0.5, -0.5, 1, 0]), b.step(np.array([0.5, -0.5, 1.0, 0.0], dtype=np.float32)))
    _assert_step_equal(a.step(np.array([0.25, 0.125, 0, 1], dtype=np.float64)),  # exact in float32 too
                       b.step(np.array([0.25, 0.125, 0, 1], dtype=np.float32)))


# ----------------------------------------------------------------------------- observations and info
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_observations_finite_and_in_the_box_info_complete(env_id):
    env = CLASSES[env_id](max_episode_steps=80, **RANDOM_KW)
    space = env.observation_space
    assert space.shape == ((29 + 4) if env_id.endswith("-v1") else (29 + 4 + 4),) and space.dtype == np.float32
    obs, info = env.reset(seed=0)
    n_cost_steps = 0
    for t, act in enumerate(_sticky_actions(250, seed=1)):
        assert obs.dtype == np.float32 and space.contains(obs), f"obs outside the box at step {t}"
        assert np.isfinite(obs).all()
        assert STEP_INFO_KEYS <= set(info), f"missing info keys {STEP_INFO_KEYS - set(info)}"
        terms = [info[f"cost_{n}"] for n in COST_NAMES]
        assert info["cost"] == sum(terms)
        assert all(v in (0.0, 1.0) for v in terms)
        n_cost_steps += info["cost"] > 0
        assert info["probe_force"].shape == (2,) and info["rsd_position"].shape == (2,)
        assert info["tire_side_force_ratio"].shape == (4,) and info["tire_sliding"].shape == (4,)
        for k in ("x", "y", "heading", "probe_force_magnitude", "hangar_clearance", "time"):
            assert math.isfinite(info[k]), k
        assert info["probe_force_magnitude"] == pytest.approx(float(np.hypot(*info["probe_force"])))
        assert isinstance(info["is_success"], bool) and isinstance(info["failure"], str)
        # the scaled observation is the documented function of the raw SI values
        assert obs[col(env, "clearance")] == np.float32(info["hangar_clearance"] / 2.0)
        # time: elapsed / the task's episode time, whatever the truncation horizon (here 80 steps)
        nominal = round(env.unwrapped.core.task.episode_time / env.unwrapped.core.control_period)
        assert obs[col(env, "time")] == np.float32(env.unwrapped.core.ep[0, K.E_STEPS] / nominal)
        side = obs[col(env, "side_force_main_left"):col(env, "side_force_main_left") + 4]
        np.testing.assert_allclose(np.abs(side), info["tire_side_force_ratio"], rtol=1e-6, atol=1e-7)  # obs signed
        obs, _, term, trunc, info = env.step(act)
        if term or trunc:
            obs, info = env.reset()
    assert n_cost_steps > 0, "random actions should cause some constraint violations (cost > 0)"


def test_cost_counts_simultaneous_violations():
    """Claw driven aft and to port against its travel limits: probe force and travel-limit costs together."""
    env = TraverseEnv()
    env.reset(seed=0, options={"x": -3.0, "y": 0.0, "heading_deg": 0.0, "castor_deg": 0.0, "castor_mode": 1})
    seen = set()
    for _ in range(60):
        _, reward, _, _, info = env.step(np.array([-1.0, 1.0, 0.0, 0.0], dtype=np.float32))
        terms = {n: info[f"cost_{n}"] for n in COST_NAMES}
        assert info["cost"] == sum(terms.values())
        seen |= {n for n, v in terms.items() if v}
        if info["cost"] >= 2:
            break
    assert info["cost"] >= 2, f"no step with two violations (seen {seen})"
    assert {"probe_force", "travel_limit"} <= seen
    assert reward < -0.5  # the force and travel penalties are in the reward too


def test_time_and_hold_observations_count_this_step():
    """time = elapsed / the task's episode time (120 s = 1200 steps of 0.1 s for Straighten, whatever the
    truncation horizon) and hold = hold steps / required (2 s = 20 steps), after the step's update."""
    env = StraightenEnv(max_episode_steps=50, control_period=0.1)
    t, hold = col(env, "time"), col(env, "hold")
    obs, _ = env.reset(seed=0, options={"x": 0.0, "y": 0.0, "heading_deg": 0.0, "castor_deg": 0.0})
    assert obs[t] == 0.0 and obs[hold] == 0.0
    for k in range(1, 6):
        obs, *_ = env.step(np.zeros(4, dtype=np.float32))
        assert obs[t] == np.float32(k / 1200)
        assert obs[hold] == np.float32(k / 20)


def test_truncation_at_the_horizon_shows_the_full_time():
    env = TraverseEnv(control_period=0.1)  # 150 s = 1500 steps
    env.reset(seed=0)
    zero = np.zeros(4, dtype=np.float32)
    for k in range(1, 1501):
        obs, _, term, trunc, _ = env.step(zero)
        assert not term and trunc == (k == 1500)
    assert obs[col(env, "time")] == 1.0
    short = TraverseEnv(max_episode_steps=7, control_period=0.1)
    short.reset(seed=0)
    for k in range(1, 8):
        obs, _, term, trunc, _ = short.step(zero)
        assert not term and trunc == (k == 7)
    assert obs[col(short, "time")] == np.float32(7 / 1500)


def test_gym_make_truncates_at_the_task_episode_time():
    env = gym.make("HeliMan/Straighten-v2", control_period=0.1)
    env.reset(seed=0, options={"x": 0.0, "y": 0.6, "heading_deg": 20.0, "castor_deg": 0.0})
    zero = np.zeros(4, dtype=np.float32)
    for _ in range(1199):
        _, _, term, trunc, _ = env.step(zero)
        assert not (term or trunc)
    _, _, term, trunc, info = env.step(zero)
    assert trunc and not term and not info["is_success"] and info["failure"] == ""


# ----------------------------------------------------------------------------- rendering
def test_rgb_array_frames():
    pytest.importorskip("pygame")
    env = gym.make("HeliMan/Traverse-v2", render_mode="rgb_array")
    env.reset(seed=0)
    f0 = env.render()
    assert isinstance(f0, np.ndarray) and f0.dtype == np.uint8 and f0.ndim == 3 and f0.shape[2] == 3
    assert f0.shape == (600, 800, 3)
    for _ in range(30):
        env.step(np.array([1.0, 1.0, 0.0, 0.0], dtype=np.float32))
    f1 = env.render()
    assert f1.shape == f0.shape and not np.array_equal(f0, f1), "the frame follows the state"
    env.close()
    env.close()  # closing twice is allowed
    quiet = TraverseEnv()
    quiet.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert quiet.render() is None


# ----------------------------------------------------------------------------- task semantics, by hand
def test_traverse_start_observation_is_the_distance_to_the_stow_pose():
    deck = load_deck("frigate")
    gx, gy, _ = deck.stow_pose
    assert (gx, gy) == (18.0, 0.0)
    env = gym.make("HeliMan/Traverse-v2", control_period=0.1)
    travel = deck.rsd_travel_x[1] - deck.rsd_travel_x[0]  # 24 m: the x_to_goal scale
    assert travel == 24.0
    sin_h, cos_h, goal = col(env, "sin_heading_error"), col(env, "cos_heading_error"), col(env, "x_to_goal")
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        assert -0.5 <= info["x"] <= 0.5 and -0.1 <= info["y"] <= 0.1
        assert abs(info["heading"]) <= math.radians(1.0)
        assert not info["castor_locked"] and info["castor_angle"] == 0.0  # free, trailing
        assert obs[goal] == np.float32((18.0 - info["x"]) / travel)
        assert obs[sin_h] == np.float32(math.sin(info["heading"]))
        assert obs[cos_h] == np.float32(math.cos(info["heading"]))
        assert obs[col(env, "castor_locked")] == 0.0
    # driving the claw forward at full speed closes the distance: x grows, x_to_goal shrinks
    x0 = info["x"]
    for _ in range(50):
        obs, _, term, trunc, info = env.step(np.array([1.0, 0.0, 0.0, 0.0], dtype=np.float32))
        assert not (term or trunc)
    assert info["x"] > x0 + 0.3
    assert obs[goal] == np.float32((18.0 - info["x"]) / travel)


def test_straighten_success_exactly_after_the_two_second_hold():
    env = StraightenEnv(control_period=0.1)
    env.reset(seed=0, options={"x": 0.0, "y": 0.0, "heading_deg": 0.0, "castor_deg": 0.0})
    assert env.core.cfg[K.C_HOLD_STEPS] == 20  # 2 s / 0.1 s
    zero = np.zeros(4, dtype=np.float32)
    for k in range(1, 20):
        _, _, term, trunc, info = env.step(zero)
        assert not term and not trunc and not info["is_success"], f"success too early at step {k}"
        assert abs(info["heading"]) < math.radians(1.0) and abs(info["y"]) < 0.05  # at rest it stays straight
    _, reward, term, trunc, info = env.step(zero)
    assert term and not trunc and info["is_success"] and info["failure"] == ""
    assert reward > 9.0  # the success bonus (10) less the per-step time penalty
    # a small offset outside the tolerance never succeeds
    env.reset(seed=0, options={"x": 0.0, "y": 0.2, "heading_deg": 0.0, "castor_deg": 0.0})
    for _ in range(40):
        _, _, term, _, info = env.step(zero)
        assert not term and not info["is_success"]


def test_straighten_hold_restarts_when_the_condition_breaks():
    env = StraightenEnv()
    env.reset(seed=0, options={"x": 0.0, "y": 0.0, "heading_deg": 0.0, "castor_deg": 0.0})
    zero = np.zeros(4, dtype=np.float32)
    for _ in range(10):
        env.step(zero)
    assert env.core.ep[0, K.E_HOLD] == 10
    for _ in range(60):  # a lateral claw move pulls the probe off the centreline
        _, _, term, _, _ = env.step(np.array([0.0, 1.0, 0.0, 0.0], dtype=np.float32))
        if env.core.ep[0, K.E_HOLD] == 0:
            break
    assert env.core.ep[0, K.E_HOLD] == 0 and not term


def _pose_options(x, y, heading_deg=0.0):
    return {"x": x, "y": y, "heading_deg": heading_deg, "castor_deg": 0.0}


@pytest.mark.parametrize("env_cls", [TraverseEnv, StowEnv, StraightenEnv])
def test_outline_across_the_hangar_face_is_a_collision(env_cls):
    aircraft, deck = load_aircraft("sh60b"), load_deck("frigate")
    nose = aircraft.outline_nose
    # nose 0.3 m into the hangar, c.m. 2 m to port: the port nose corner is inside the hangar face/wall
    x = deck.hangar_door_x - nose + 0.3
    env = env_cls()
    obs, info = env.reset(seed=0, options=_pose_options(x, 2.0))
    assert info["hangar_clearance"] <= 0 and obs[col(env, "clearance")] <= 0  # touching or crossing
    _, reward, term, trunc, info = env.step(np.zeros(4, dtype=np.float32))
    assert term and not trunc and info["failure"] == "hangar_collision" and not info["is_success"]
    assert info["cost_hangar_clearance"] == 1.0 and reward < -9.0


@pytest.mark.parametrize("env_cls", [TraverseEnv, StowEnv, StraightenEnv])
def test_outline_over_the_aft_deck_edge_is_off_deck(env_cls):
    aircraft, deck = load_aircraft("sh60b"), load_deck("frigate")
    tail = aircraft.outline_length - aircraft.outline_nose
    x = deck.deck_x[0] + tail - 0.3  # the tail 0.3 m beyond the aft edge
    env = env_cls(control_period=0.1)  # one short step: a check of the pose, not of where it rolls
    env.reset(seed=0, options=_pose_options(x, 0.0))
    _, _, term, trunc, info = env.step(np.zeros(4, dtype=np.float32))
    assert term and not trunc and info["failure"] == "off_deck"
    # the same pose 0.3 m inside the edge is fine
    env.reset(seed=0, options=_pose_options(deck.deck_x[0] + tail + 0.3, 0.0))
    _, _, term, _, info = env.step(np.zeros(4, dtype=np.float32))
    assert not term and info["failure"] == "" and 0.0 < info["hangar_clearance"] < 0.35


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_outline_over_the_side_deck_edges_is_off_deck(side):
    aircraft, deck = load_aircraft("sh60b"), load_deck("frigate")
    edge = deck.deck_y[1] if side > 0 else deck.deck_y[0]
    y = edge - side * (aircraft.outline_width / 2 - 0.2)  # 0.2 m of the outline beyond the port/starboard edge
    env = StowEnv()
    env.reset(seed=0, options=_pose_options(-2.0, y))
    _, _, term, _, info = env.step(np.zeros(4, dtype=np.float32))
    assert term and info["failure"] == "off_deck"


def test_centred_through_the_door_is_clear():
    """Centred on the track, the folded outline passes the 5 m door with (5 - 3.26)/2 = 0.87 m each side."""
    aircraft, deck = load_aircraft("sh60b"), load_deck("frigate")
    x = deck.hangar_door_x - aircraft.outline_nose + 3.0  # nose 3 m into the hangar, tail on the deck
    env = TraverseEnv()
    _, info = env.reset(seed=0, options=_pose_options(x, 0.0))
    assert info["hangar_clearance"] == pytest.approx((deck.hangar_door_width - aircraft.outline_width) / 2, abs=1e-9)
    _, _, term, _, info = env.step(np.zeros(4, dtype=np.float32))
    assert not term and info["failure"] == ""
    # 1 m to starboard the outline crosses the starboard door frame
    env.reset(seed=0, options=_pose_options(x, -1.0))
    _, _, term, _, info = env.step(np.zeros(4, dtype=np.float32))
    assert term and info["failure"] == "hangar_collision"


def test_stowed_and_stopped_at_the_stow_pose_is_success():
    env = TraverseEnv()
    env.reset(seed=0, options=_pose_options(18.0, 0.0))
    _, reward, term, _, info = env.step(np.zeros(4, dtype=np.float32))
    assert term and info["is_success"] and info["failure"] == "" and reward > 9.0
    env.reset(seed=0, options=_pose_options(18.0 - 0.3, 0.0))  # 0.3 m short: not stowed
    _, _, term, _, info = env.step(np.zeros(4, dtype=np.float32))
    assert not term and not info["is_success"]
