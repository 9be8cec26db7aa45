"""heliman_env/bench/runner.py: a run whose plant goes non-finite is never scored (it stops with a named error
carrying the episodes finished before it), its arguments are checked, and what it would hold in memory is
bounded before it runs (the traces a controller's own control period sets)."""

from __future__ import annotations

import math
import time

import gymnasium as gym
import pytest

import heliman_env  # noqa: F401 (registers the envs)
from heliman_env.bench import load_suite, run_bench
from heliman_env.envs.core import DEFAULT_CONTROL_PERIOD
from heliman_env.envs.registry import get_task
from heliman_env.errors import NonFiniteError
from heliman_env.model import ParameterError, Plant


def test_traces_beyond_their_bound_are_refused_before_the_run() -> None:
    """A controller (a policy's env record) at a control period of 1 ms: 250,000 steps of 100 envs' traces, 2.8
    GiB; refused at once, with the two ways out."""
    t0 = time.perf_counter()
    with pytest.raises(ParameterError, match=r"would take 2\.8 GiB, at most 1: use a smaller --batch-size"):
        run_bench("zero", "stow", "calm", env_kwargs={"control_period": 0.001, "physics_dt": 0.001})
    assert time.perf_counter() - t0 < 30


PERIOD = DEFAULT_CONTROL_PERIOD  # s, the suites' control period


HORIZON = round(get_task("straighten").episode_time / PERIOD)  # Straighten-v1: 120 s (docs/environments.md)


def inject_nan(monkeypatch: pytest.MonkeyPatch, call: int, env: int) -> None:
    """Plant.step, on its call number `call`, steps env `env` with a NaN probe force (its state goes NaN)."""
    original = Plant.step
    count = [0]

    def step(self: Plant, n_substeps: int = 1) -> None:
        count[0] += 1
        if count[0] == call:
            self.set_probe_force(math.nan, math.nan, env_ids=[env])
        original(self, n_substeps)

    monkeypatch.setattr(Plant, "step", step)


def test_a_non_finite_episode_stops_the_bench_instead_of_being_scored(monkeypatch: pytest.MonkeyPatch) -> None:
    """Batches of 2: the zero controller times out both episodes of the first batch at the horizon; in the
    second, episode 2 goes NaN at its 5th step: the error names it, the two finished episodes are kept."""
    inject_nan(monkeypatch, HORIZON + 5, env=0)
    at = f"{5 * PERIOD:g}".replace(".", r"\.")
    with pytest.raises(NonFiniteError, match=rf"episode 2 \(seed \d+\) went non-finite at t = {at} s") as info:
        run_bench("zero", "straighten", "calm", episodes=3, batch_size=2, record_traces=False)
    assert [e["episode"] for e in info.value.episodes] == [0, 1]
    assert all(e["failure"] == "timeout" for e in info.value.episodes)


@pytest.mark.parametrize(("kwargs", "expected"), [
    ({"seed_offset": 1.5}, "seed_offset=1.5"),
    ({"seed_offset": True}, "seed_offset=True"),
    ({"seed_offset": -10**9}, "must stay >= 0"),
    ({"batch_size": 2.0}, "batch_size=2.0"),
    ({"episodes": 2.5}, "episodes=2.5"),
    ({"episodes": 101}, "has only 100 scenarios"),
])
def test_bench_arguments_are_checked(kwargs: dict, expected: str) -> None:
    with pytest.raises(ParameterError) as info:
        run_bench("zero", "straighten", "calm", **{"episodes": 1, **kwargs})
    assert expected in str(info.value)


def test_bench_scenario_k_is_the_single_env_seeded_base_plus_k():
    r = run_bench("zero", "straighten", "windy", episodes=3, record_traces=False, env_kwargs={"max_episode_steps": 2})
    spec = load_suite("straighten", "windy")
    env = gym.make("HeliMan/Straighten-v2", disturbance="windy")
    for k, e in enumerate(r.episodes):
        _, info = env.reset(seed=spec.base_seed + k)
        assert e["seed"] == spec.base_seed + k
        assert e["start_x_m"] == pytest.approx(info["x"])
        assert e["start_heading_deg"] == pytest.approx(math.degrees(info["heading"]))
    env.close()


def test_zero_controller_runs_every_episode_to_its_end_in_batches():
    r = run_bench("zero", "traverse", "calm", episodes=5, batch_size=2, env_kwargs={"max_episode_steps": 30})
    assert [e["episode"] for e in r.episodes] == [0, 1, 2, 3, 4]
    assert all(e["failure"] == "timeout" and e["steps"] == 30 for e in r.episodes)
    assert r.summary["success_rate"] == 0.0 and r.summary["episodes"] == 5
    assert r.summary["mean_time_s"] is None
    assert set(r.traces) == {0, 1, 2, 3, 4} and len(r.traces[4]["t"]) == 31
    # deterministic: the same run gives the same episodes
    again = run_bench("zero", "traverse", "calm", episodes=5, batch_size=5, env_kwargs={"max_episode_steps": 30})
    assert [e["start_y_m"] for e in again.episodes] == [e["start_y_m"] for e in r.episodes]
