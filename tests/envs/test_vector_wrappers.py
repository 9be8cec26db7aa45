"""The native vector env under Gymnasium's vector conventions: next-step and same-step autoreset give the
same episodes bit for bit, and Gymnasium's own vector wrappers (NormalizeObservation, FlattenObservation,
RecordEpisodeStatistics, RecordVideo) apply to it."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers import vector as vw

import heliman_env  # noqa: F401

ENV_ID = "HeliMan/Traverse-v1"
N = 3


def make(mode: AutoresetMode | str, **kw):
    return gym.make_vec(ENV_ID, num_envs=N, vectorization_mode="vector_entry_point", autoreset_mode=mode,
                        max_episode_steps=kw.pop("max_episode_steps", 4), control_period=0.5, **kw)


def action(env: int, episode: int, t: int) -> np.ndarray:
    """A fixed action for (env, episode, step), whatever the mode's call order."""
    return np.random.default_rng([env, episode, t]).uniform(-1, 1, 4)


def episodes(mode: AutoresetMode, calls: int) -> list[list[list[tuple[np.ndarray, np.ndarray, float]]]]:
    """Per env, its episodes as lists of (observation, action, reward); env 0 is reset apart after two
    steps so that its episodes end at other calls than the others'."""
    env = make(mode)
    obs, _ = env.reset(seed=11)
    runs: list[list[list]] = [[[]] for _ in range(N)]
    pending = np.zeros(N, dtype=bool)  # next-step mode: envs whose next call is their reset
    for call in range(calls):
        if call == 2:
            obs, _ = env.reset(options={"reset_mask": np.array([True, False, False])})
            runs[0].append([])
        acts = np.stack([action(i, len(runs[i]) - 1, len(runs[i][-1])) for i in range(N)])
        new_obs, reward, terminated, truncated, info = env.step(acts)
        done = terminated | truncated
        for i in range(N):
            if pending[i]:  # next-step reset: this call only started the new episode
                assert reward[i] == 0.0 and not done[i]
                runs[i].append([])
                continue
            runs[i][-1].append((obs[i].copy(), acts[i], float(reward[i])))
            if done[i] and mode == AutoresetMode.SAME_STEP:
                runs[i][-1].append((info["final_obs"][i].copy(), None, 0.0))
                runs[i].append([])
            elif done[i]:
                runs[i][-1].append((new_obs[i].copy(), None, 0.0))
        pending = done if mode == AutoresetMode.NEXT_STEP else pending
        obs = new_obs
    env.close()
    return runs


def test_next_step_and_same_step_autoreset_give_the_same_episodes_bit_for_bit() -> None:
    same = episodes(AutoresetMode.SAME_STEP, 14)
    nxt = episodes(AutoresetMode.NEXT_STEP, 17)  # next-step spends one call per reset
    for i in range(N):
        complete = min(len(same[i]), len(nxt[i])) - 1  # the last one may be unfinished
        assert complete >= 2
        for a, b in zip(same[i][:complete], nxt[i][:complete]):
            assert len(a) == len(b)
            for (oa, aa, ra), (ob, ab, rb) in zip(a, b):
                assert oa.tobytes() == ob.tobytes() and ra == rb
                assert (aa is None and ab is None) or np.array_equal(aa, ab)


def test_the_mode_is_in_the_metadata_and_bad_modes_are_refused() -> None:
    assert make("next_step").metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert make(AutoresetMode.SAME_STEP).metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    with pytest.raises(ValueError, match=r"autoreset_mode='sometimes': allowed \['SameStep', 'NextStep'\]"):
        make("sometimes")


def test_normalize_observation_keeps_the_running_moments_of_the_raw_observations() -> None:
    env = make(AutoresetMode.NEXT_STEP)
    seen = []
    inner_step, inner_reset = env.step, env.reset

    def step(a):
        out = inner_step(a)
        seen.append(out[0].copy())
        return out

    def reset(**kw):
        out = inner_reset(**kw)
        seen.append(out[0].copy())
        return out

    env.step, env.reset = step, reset
    wrapped = vw.NormalizeObservation(env)
    wrapped.reset(seed=3)
    for t in range(9):
        obs, *_ = wrapped.step(np.stack([action(i, 0, t) for i in range(N)]))
    raw = np.concatenate(seen).astype(np.float64)
    np.testing.assert_allclose(wrapped.obs_rms.mean, raw.mean(axis=0), rtol=1e-4, atol=1e-4)
    expected = (seen[-1] - wrapped.obs_rms.mean) / np.sqrt(wrapped.obs_rms.var + 1e-8)
    np.testing.assert_allclose(obs, expected, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_flatten_observation_and_episode_statistics(mode: AutoresetMode) -> None:
    """FlattenObservation (as every VectorObservationWrapper) takes next-step autoreset only: Gymnasium's own
    check; RecordEpisodeStatistics takes either mode."""
    if mode == AutoresetMode.SAME_STEP:
        with pytest.raises(ValueError, match="Expected autoreset_mode to be NEXT_STEP or DISABLED"):
            vw.FlattenObservation(make(mode))
        env = vw.RecordEpisodeStatistics(make(mode))
    else:
        env = vw.RecordEpisodeStatistics(vw.FlattenObservation(make(mode)))
    base = make(mode)
    obs, _ = env.reset(seed=5)
    base_obs, _ = base.reset(seed=5)
    assert np.array_equal(obs, base_obs)  # the observation is a flat Box already
    returns = np.zeros(N)
    lengths = np.zeros(N, dtype=int)
    pending = np.zeros(N, dtype=bool)
    finished = 0
    for t in range(11):
        acts = np.stack([action(i, 0, t) for i in range(N)])
        obs, reward, terminated, truncated, info = env.step(acts)
        base_obs, *_ = base.step(acts)
        assert np.array_equal(obs, base_obs)
        done = terminated | truncated
        live = ~pending
        returns[live] += reward[live]
        lengths[live] += 1
        if done.any():
            assert np.allclose(info["episode"]["r"][done], returns[done], rtol=1e-6)
            assert np.array_equal(info["episode"]["l"][done], lengths[done])
            finished += int(done.sum())
            returns[done] = 0.0
            lengths[done] = 0
        pending = done if mode == AutoresetMode.NEXT_STEP else pending
    assert finished >= N


def test_record_video_writes_an_mp4(tmp_path: Path) -> None:
    pytest.importorskip("moviepy", reason="RecordVideo needs moviepy: pip install 'heliman-gym[render]'")
    env = vw.RecordVideo(make(AutoresetMode.NEXT_STEP, render_mode="rgb_array", max_episode_steps=2),
                         str(tmp_path), episode_trigger=lambda e: e == 0, video_length=3, fps=4)
    env.reset(seed=0)
    for t in range(4):
        env.step(np.stack([action(i, 0, t) for i in range(N)]))
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000


def test_every_vector_wrapper_applies_to_the_default_native_env() -> None:
    """Out of the box (Gymnasium's default, next-step autoreset) the native env takes Gymnasium's vector
    wrappers, the stateful ones that refuse same-step autoreset included."""
    venv = gym.make_vec(ENV_ID, num_envs=N, vectorization_mode="vector_entry_point", max_episode_steps=3)
    assert venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    env = vw.RecordEpisodeStatistics(vw.NormalizeReward(vw.ClipAction(vw.NormalizeObservation(venv))))
    env.reset(seed=0)
    for t in range(7):  # two episodes ended and reset by the next step
        obs, reward, *_ = env.step(np.full((N, 4), 2.0 * (-1) ** t, dtype=np.float32))
        assert np.isfinite(obs).all() and np.isfinite(reward).all()
    assert len(env.return_queue) == 2 * N and list(env.length_queue) == [3] * (2 * N)  # steps 0-2 and 4-6
    env.close()
    same = make(AutoresetMode.SAME_STEP)  # the other mode is refused by them, as Gymnasium's own vector envs
    with pytest.raises(ValueError, match="autoreset_mode"):
        vw.NormalizeObservation(same)
    same.close()
