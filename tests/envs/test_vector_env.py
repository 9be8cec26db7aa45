"""Native vector environments: determinism, sub-env i == single env seeded s + i (bit for bit, across
same-step autoresets), the final_obs/final_info layout of Gymnasium 1.x, reset masks, rendering, and
agreement with Gymnasium's own SyncVectorEnv and AsyncVectorEnv."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import heliman_env  # noqa: F401  (registers the ids)
from heliman_env.envs import (
    StowEnv,
    StowVectorEnv,
    StraightenEnv,
    StraightenVectorEnv,
    TraverseEnv,
    TraverseVectorEnv,
)
from heliman_env.envs.observation import FEATURE_NAMES

TIME = FEATURE_NAMES.index("time")  # observation columns of the default feature table
SIN_HEADING = FEATURE_NAMES.index("sin_heading_error")

PAIRS = {
    "straighten": (StraightenEnv, StraightenVectorEnv),
    "traverse": (TraverseEnv, TraverseVectorEnv),
    "stow": (StowEnv, StowVectorEnv),
}
RANDOM_KW = {"disturbance": "sea_state",
             "randomisation": {"mass_scale": (0.9, 1.1), "cg_offset_x": (-0.2, 0.2), "friction": (0.5, 0.9)}}


def _actions(steps: int, n: int, seed: int) -> np.ndarray:
    """(steps, n, 4): uniform jitter (some out of range) alternating with held saturated commands, so that
    episodes end both by truncation and by failure (off deck, hangar collision)."""
    rng = np.random.default_rng(seed)
    jitter = rng.uniform(-1.3, 1.3, (steps, n, 4))
    held = np.repeat(rng.choice([-1.0, 1.0], (steps // 20 + 1, n, 4)), 20, axis=0)[:steps]
    use_held = (np.arange(steps) // 40 % 2 == 1)[:, None, None]
    return np.where(use_held, np.clip(held + 0.3 * rng.standard_normal((steps, n, 4)), -1, 1), jitter).astype(
        np.float32)


def _sub_info(infos: dict, i: int) -> dict:
    """Env i's entries of a vector info dict (the `_key` masks dropped)."""
    return {k: v[i] for k, v in infos.items() if not k.startswith("_") and k not in ("final_obs", "final_info")}


def _same(a, b) -> bool:
    """Equal shape and values; floats compared bit for bit."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False
    if a.dtype.kind == "f" or b.dtype.kind == "f":
        return a.astype(np.float64).tobytes() == b.astype(np.float64).tobytes()
    return bool(np.all(a == b))


def _assert_info_equal(vector_info: dict, single_info: dict, where: str) -> None:
    assert set(vector_info) == set(single_info), where
    for k, v in single_info.items():
        assert _same(vector_info[k], v), f"info[{k!r}] differs {where}: {vector_info[k]!r} vs {v!r}"


def test_metadata_spaces_and_make_vec():
    venv = gym.make_vec("HeliMan/Traverse-v2", num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, TraverseVectorEnv)
    assert venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP  # Gymnasium's default
    assert venv.num_envs == 3
    assert venv.single_observation_space == TraverseEnv().observation_space
    assert venv.single_action_space == TraverseEnv().action_space
    assert venv.observation_space.shape == (3, 37) and venv.action_space.shape == (3, 4)
    assert venv.unwrapped.core.max_episode_steps == 300  # 150 s at the default 0.5 s: the registered horizon
    venv.close()
    short = gym.make_vec("HeliMan/Stow-v2", num_envs=2, max_episode_steps=30)
    assert isinstance(short.unwrapped, StowVectorEnv) and short.unwrapped.core.max_episode_steps == 30
    short.close()
    with pytest.raises(ValueError, match="num_envs"):
        TraverseVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="render_mode"):
        TraverseVectorEnv(num_envs=2, render_mode="human")


@pytest.mark.parametrize("task", sorted(PAIRS))
def test_vector_env_is_deterministic(task):
    _, vcls = PAIRS[task]
    a, b = vcls(num_envs=4, max_episode_steps=30, **RANDOM_KW), vcls(num_envs=4, max_episode_steps=30, **RANDOM_KW)
    ra, rb = a.reset(seed=42), b.reset(seed=42)
    assert ra[0].tobytes() == rb[0].tobytes() and data_equivalence(ra[1], rb[1], exact=True)
    dones = 0
    for t, act in enumerate(_actions(300, 4, seed=1)):
        sa, sb = a.step(act), b.step(act.copy())
        for x, y in zip(sa[:4], sb[:4]):
            assert x.tobytes() == y.tobytes(), f"step {t}"
        assert data_equivalence(sa[4], sb[4], exact=True), f"infos differ at step {t}"
        dones += int((sa[2] | sa[3]).sum())
    assert dones >= 4 * 9
    c = vcls(num_envs=4, **RANDOM_KW)
    assert not np.array_equal(c.reset(seed=43)[0], a.reset(seed=42)[0])


def _run_against_singles(task: str, seed: int, steps: int, n: int = 4, horizon: int = 30, stagger: bool = True):
    """Step a native vector env and n single envs (seeded seed + i) with the same actions and check every
    returned value bit for bit; returns counts of what happened."""
    scls, vcls = PAIRS[task]
    venv = vcls(num_envs=n, max_episode_steps=horizon, autoreset_mode="same_step", **RANDOM_KW)
    singles = [scls(max_episode_steps=horizon, **RANDOM_KW) for _ in range(n)]
    vobs, vinfo = venv.reset(seed=seed)
    for i, env in enumerate(singles):
        obs, info = env.reset(seed=seed + i)
        assert vobs[i].tobytes() == obs.tobytes(), f"reset obs of env {i}"
        _assert_info_equal(_sub_info(vinfo, i), info, f"at reset, env {i}")
    counts = {"truncated": 0, "terminated": 0, "failure": 0}
    for t, act in enumerate(_actions(steps, n, seed=seed)):
        if stagger and t == 7:  # re-start env 1 only: its episodes then end at other steps than the others'
            mask = np.zeros(n, dtype=bool)
            mask[1] = True
            vobs, vinfo = venv.reset(options={"reset_mask": mask})
            obs, info = singles[1].reset()
            assert vobs[1].tobytes() == obs.tobytes()
            _assert_info_equal(_sub_info(vinfo, 1), info, "after a masked reset")
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(act)
        done = vterm | vtrunc
        assert vobs.dtype == np.float32 and np.isfinite(vobs).all() and venv.observation_space.contains(vobs)
        if done.any():
            assert np.array_equal(vinfo["_final_obs"], done) and np.array_equal(vinfo["_final_info"], done)
            assert vinfo["_final_obs"].dtype == bool and vinfo["_final_info"].dtype == bool
            assert vinfo["final_obs"].dtype == object and vinfo["final_obs"].shape == (n,)
        else:
            assert not ({"final_obs", "_final_obs", "final_info", "_final_info"} & set(vinfo)), f"step {t}"
        for i, env in enumerate(singles):
            obs, rew, term, trunc, info = env.step(act[i])
            where = f"at step {t}, env {i}"
            assert vrew[i] == rew and vterm[i] == term and vtrunc[i] == trunc, where
            if term or trunc:
                # same-step autoreset: final_obs/final_info are the finished episode's last step ...
                assert vinfo["final_obs"][i].tobytes() == obs.tobytes(), where
                final_info = {k: v[i] for k, v in vinfo["final_info"].items() if not k.startswith("_")}
                _assert_info_equal(final_info, info, "(final_info) " + where)
                assert all(vinfo["final_info"][f"_{k}"][i] for k in info)
                counts["terminated" if term else "truncated"] += 1
                if term:
                    assert info["is_success"] or info["failure"] in ("off_deck", "hangar_collision"), where
                    counts["failure"] += info["failure"] != ""
                else:
                    assert info["failure"] == "" and not info["is_success"]
                # ... and the returned obs/info are the next episode's first, from the continued generator
                obs, info = env.reset()
                assert not np.array_equal(vobs[i], vinfo["final_obs"][i]), where
                assert info["time"] == 0.0 and vinfo["time"][i] == 0.0
                assert vobs[i][TIME] == 0.0  # episode step 0
            else:
                if done.any():
                    assert vinfo["final_obs"][i] is None and not vinfo["_final_info"][i]
            assert vobs[i].tobytes() == obs.tobytes(), where
            _assert_info_equal(_sub_info(vinfo, i), info, where)
    return counts


@pytest.mark.parametrize("task,seed", [("straighten", 0), ("traverse", 5), ("stow", 100)])
def test_sub_env_i_reproduces_the_single_env_seeded_s_plus_i(task, seed):
    counts = _run_against_singles(task, seed, steps=200)
    assert counts["truncated"] >= 4 * 3, counts  # several autoresets per sub-env, by the time limit
    assert counts["terminated"] + counts["truncated"] >= 4 * 6, counts  # and in all


def test_autoresets_include_failures():
    """Held commands on Stow drive some aircraft off the deck: terminations (not only truncations) are
    compared too, at steps that differ between sub-envs."""
    counts = _run_against_singles("stow", 3, steps=240, n=6, horizon=60)
    assert counts["failure"] >= 2, counts


def test_seed_list_and_masked_reset_seed_env_i_with_seed_plus_i():
    venv = TraverseVectorEnv(num_envs=3, **RANDOM_KW)
    single = TraverseEnv(**RANDOM_KW)
    obs, _ = venv.reset(seed=[7, None, 9])
    assert obs[0].tobytes() == single.reset(seed=7)[0].tobytes()
    assert obs[2].tobytes() == single.reset(seed=9)[0].tobytes()
    before, _ = venv.reset(seed=0)
    # a masked reset with an int seed gives env i seed + i, as SyncVectorEnv does
    obs, _ = venv.reset(seed=100, options={"reset_mask": np.array([False, True, True])})
    assert obs[1].tobytes() == single.reset(seed=101)[0].tobytes()
    assert obs[2].tobytes() == single.reset(seed=102)[0].tobytes()
    assert obs[0].tobytes() == before[0].tobytes()  # env 0 not reset
    with pytest.raises(ValueError, match="seeds"):
        venv.reset(seed=[1, 2])


def test_masked_reset_leaves_other_envs_alone():
    venv = StowVectorEnv(num_envs=3)
    ref = StowVectorEnv(num_envs=3)
    venv.reset(seed=1)
    ref.reset(seed=1)
    act = np.full((3, 4), 0.5, dtype=np.float32)
    for _ in range(5):
        venv.step(act)
        ref.step(act)
    obs, _ = venv.reset(options={"reset_mask": np.array([True, False, False]), "heading_deg": 10.0})
    ro = ref.step(np.zeros((3, 4), dtype=np.float32))[0]
    vo = venv.step(np.zeros((3, 4), dtype=np.float32))[0]
    assert vo[1:].tobytes() == ro[1:].tobytes()
    assert not np.array_equal(vo[0], ro[0])
    assert obs[0][SIN_HEADING] == np.float32(np.sin(np.radians(10.0)))  # the option reached env 0


@pytest.mark.parametrize("bad_shape", [(3, 3), (12,), (4, 3), (3, 4, 1)])
def test_vector_actions_wrong_shape_raise(bad_shape):
    venv = TraverseVectorEnv(num_envs=3)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros(bad_shape, dtype=np.float32))


def test_vector_non_finite_action_names_env_and_component():
    venv = TraverseVectorEnv(num_envs=3)
    venv.reset(seed=0)
    act = np.zeros((3, 4), dtype=np.float32)
    act[2, 3] = np.nan
    with pytest.raises(ValueError, match=r"component 3 \(steer\) of env 2"):
        venv.step(act)
    act[2, 3] = 0.0
    act[1, 0] = -np.inf
    with pytest.raises(ValueError, match=r"component 0 \(rsd_vx\) of env 1"):
        venv.step(act)


def test_vector_render_gives_one_frame_per_sub_env():
    pytest.importorskip("pygame")
    venv = gym.make_vec("HeliMan/Traverse-v2", num_envs=3, render_mode="rgb_array")
    venv.reset(seed=0, options={"y": 0.0})
    frames = venv.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    assert all(f.shape == (600, 800, 3) and f.dtype == np.uint8 for f in frames)
    assert not np.array_equal(frames[0], frames[1])  # each frame is its own sub-env (x differs)
    venv.close()
    with pytest.warns(UserWarning, match="render_mode"):
        assert TraverseVectorEnv(num_envs=2).render() is None


def test_native_matches_sync_vector_env_same_step_across_autoresets():
    """Gymnasium's own SyncVectorEnv in SAME_STEP mode over the single envs gives the same obs, rewards,
    flags, final_obs and final_info as the native env (masks included)."""
    n = 3
    native = StowVectorEnv(num_envs=n, max_episode_steps=25, autoreset_mode="same_step", **RANDOM_KW)
    sync = SyncVectorEnv([lambda: StowEnv(max_episode_steps=25, **RANDOM_KW) for _ in range(n)],
                         autoreset_mode=AutoresetMode.SAME_STEP)
    assert sync.metadata["autoreset_mode"] == native.metadata["autoreset_mode"]
    a, b = native.reset(seed=9), sync.reset(seed=9)
    assert a[0].tobytes() == b[0].tobytes() and data_equivalence(a[1], b[1], exact=True)
    dones = 0
    for t, act in enumerate(_actions(90, n, seed=2)):
        if t == 4:
            mask = np.array([False, True, False])
            assert native.reset(options={"reset_mask": mask})[0].tobytes() == \
                sync.reset(options={"reset_mask": mask})[0].tobytes()
        a, b = native.step(act), sync.step(act)
        for x, y in zip(a[:4], b[:4]):
            assert x.tobytes() == y.tobytes(), f"step {t}"
        ia, ib = a[4], b[4]
        assert set(ia) == set(ib)
        for k in ib:
            if k != "final_info":
                assert data_equivalence(ia[k], ib[k], exact=True), f"infos[{k!r}] at step {t}"
        if "final_info" in ib:
            done = ib["_final_info"]
            dones += int(done.sum())
            assert set(ia["final_info"]) == set(ib["final_info"])
            for k, v in ib["final_info"].items():  # compare the done entries (fill values may differ)
                assert np.array_equal(np.asarray(ia["final_info"][k])[done], np.asarray(v)[done]), k
    assert dones >= 9


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec_sync_and_async_match_native(mode):
    """The 2-core smoke test: Gymnasium's Sync/AsyncVectorEnv (2 workers) over the registered single env."""
    kw = {"disturbance": "windy"}
    native = gym.make_vec("HeliMan/Stow-v2", num_envs=2, vectorization_mode="vector_entry_point", **kw)
    other = gym.make_vec("HeliMan/Stow-v2", num_envs=2, vectorization_mode=mode, **kw)
    try:
        assert other.single_observation_space == native.single_observation_space
        assert other.single_action_space == native.single_action_space
        a, b = native.reset(seed=21), other.reset(seed=21)
        assert a[0].tobytes() == b[0].tobytes()
        for k in ("x", "y", "heading", "castor_angle"):
            assert np.array_equal(a[1][k], b[1][k]), k
        for t, act in enumerate(_actions(12, 2, seed=4)):
            a, b = native.step(act), other.step(act)
            for x, y in zip(a[:4], b[:4]):
                assert np.array_equal(x, y), f"step {t}"
            assert np.array_equal(a[4]["probe_force"], b[4]["probe_force"])
    finally:
        native.close()
        other.close()


def test_short_horizon_sync_matches_native():
    """Both in their default autoreset mode: the native env's is Gymnasium's (next-step)."""
    native = gym.make_vec("HeliMan/Traverse-v2", num_envs=2, max_episode_steps=30)
    sync = gym.make_vec("HeliMan/Traverse-v2", num_envs=2, max_episode_steps=30, vectorization_mode="sync")
    assert native.metadata["autoreset_mode"] is sync.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    native.reset(seed=0)
    sync.reset(seed=0)
    for act in _actions(35, 2, seed=0):
        a, b = native.step(act), sync.step(act)
        assert a[0].tobytes() == b[0].tobytes()
        assert np.array_equal(a[3], b[3])


def test_parallel_plant_step_gives_the_same_results_bit_for_bit():
    serial = StowVectorEnv(num_envs=64, max_episode_steps=30, parallel=False, **RANDOM_KW)
    threaded = StowVectorEnv(num_envs=64, max_episode_steps=30, parallel=True, **RANDOM_KW)
    a, b = serial.reset(seed=3), threaded.reset(seed=3)
    assert a[0].tobytes() == b[0].tobytes()
    for t, act in enumerate(_actions(60, 64, seed=8)):
        a, b = serial.step(act), threaded.step(act)
        for x, y in zip(a[:4], b[:4]):
            assert x.tobytes() == y.tobytes(), f"step {t}"
        if "final_obs" in a[4]:
            assert all(u.tobytes() == v.tobytes() for u, v in zip(a[4]["final_obs"][a[4]["_final_obs"]],
                                                                b[4]["final_obs"][b[4]["_final_obs"]]))


def test_reward_terms_sum_to_the_reward_and_match_their_weights():
    """info["reward_TERM"]: added in the task's declared order they give the step's reward exactly; the time
    and effort terms are the weights (per s) times the control period, the effort from the action given; the
    failure term is -failure weight on a failing step, the success term 0 without a success."""
    from types import SimpleNamespace

    from heliman_env.envs import get_task

    REWARD_TERMS = tuple(t.name for t in get_task("traverse").reward)
    w = SimpleNamespace(**{t.name: t.weight for t in get_task("traverse").reward})
    env = TraverseVectorEnv(num_envs=4, max_episode_steps=60, autoreset_mode="same_step", **RANDOM_KW)
    env.reset(seed=5)
    period = env.core.control_period
    failures = 0
    for act in np.clip(_actions(200, 4, seed=2), -1.0, 1.0).astype(np.float32):  # the action space's dtype
        _, reward, terminated, truncated, info = env.step(act)
        ended = terminated | truncated

        def at_step(key: str, info=info, ended=ended) -> np.ndarray:  # an ended env's from final_info
            return np.where(ended, info["final_info"][key], info[key]) if ended.any() else info[key]

        terms = {name: at_step(f"reward_{name}") for name in REWARD_TERMS}
        total = np.zeros(4)
        for name in REWARD_TERMS:
            total = total + terms[name]
        assert total.tobytes() == reward.tobytes()
        np.testing.assert_allclose(terms["time"], -w.time * period, rtol=1e-12)
        np.testing.assert_allclose(terms["effort"], -w.effort * period * 0.5 * (act[:, :2].astype(float) ** 2).sum(1),
                                   rtol=1e-12)
        failed = at_step("failure") != ""
        np.testing.assert_array_equal(terms["failure"], np.where(failed, -w.failure, 0.0))
        assert (terms["success"] == 0.0).all() and (terms["force"] <= 0).all() and (terms["sliding"] <= 0).all()
        failures += int(failed.sum())
    assert failures > 0  # the failure term was exercised
