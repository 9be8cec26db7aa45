"""heliman_env/bench/metrics.py: the episode metrics on constructed episodes with hand-computed answers, the
summary statistics and the worst episode, and the constraint-violation report of a run."""

from __future__ import annotations

import math

import numpy as np
import pytest

import heliman_env  # noqa: F401  (registers the envs)
from heliman_env.bench import EpisodeAccumulator, run_bench, summarise, worst_episode
from heliman_env.bench.report import summary_markdown

F_MAX = 25e3


DT = 0.1


def step_info(n: int, **values) -> dict:
    """An info dict like the vector env's for n envs, quiet unless values are given (arrays over envs)."""
    info = {
        "time": np.zeros(n), "x": np.zeros(n), "y": np.zeros(n), "heading": np.zeros(n),
        "castor_angle": np.zeros(n), "castor_locked": np.zeros(n, dtype=bool), "float": np.zeros(n, dtype=bool),
        "rsd_position": np.zeros((n, 2)), "probe_force_magnitude": np.zeros(n), "peak_probe_force": np.zeros(n),
        "probe_force_helicopter": np.zeros((n, 2)), "tire_side_force_ratio": np.zeros((n, 4)),
        "tire_sliding": np.zeros((n, 4), dtype=bool), "lock_side_load": np.zeros(n), "hangar_clearance": np.ones(n),
        "is_success": np.zeros(n, dtype=bool), "failure": np.array([""] * n, dtype=object), "cost": np.zeros(n),
        "travel_limit_hit": np.zeros(n, dtype=bool), "lock_overload": np.zeros(n, dtype=bool),
    }  # fmt: skip
    for k, v in values.items():
        info[k] = np.asarray(v)
    return info


def constructed_episode():
    """Two envs, five steps, every metric with a hand-computed answer. Env 0 succeeds at step 5; env 1 is
    truncated at step 4 (its step-5 data must be ignored)."""
    acc = EpisodeAccumulator(2, DT, F_MAX, record_traces=True, max_steps=10)
    acc.start(step_info(2, hangar_clearance=[2.0, 3.0], x=[0.5, -0.5], heading=[0.1, -0.2]))
    force = [[1e3, 2e3], [5e3, 30e3], [25e3, 1e3], [2e3, 4e3], [3e3, 99e3]]  # peaks over each step's physics
    side = [[0.1, 0.2], [0.5, 0.3], [0.2, 0.9], [1.0, 0.1], [0.3, 5.0]]
    sliding = [[0, 0], [1, 0], [1, 1], [0, 1], [1, 1]]
    travel = [[0, 1], [1, 1], [1, 0], [0, 1], [1, 1]]
    lock = [[1, 0], [0, 0], [1, 0], [1, 0], [0, 1]]
    clearance = [[1.5, 2.5], [0.8, 2.0], [1.2, 0.4], [0.9, 0.6], [1.0, -5.0]]
    cost = [[1, 2], [0, 3], [2, 0], [1, 1], [0, 9]]
    lock_load = [[3e3, 0], [16e3, 0], [1e3, 0], [2e3, 0], [0, 99e3]]
    actions = np.array([[0.5, 0.5, 0, 0], [1.0, 0.0, 0, 0]])
    for k in range(5):
        ratios = np.zeros((2, 4))
        ratios[:, 2] = side[k]
        slide = np.zeros((2, 4), dtype=bool)
        slide[:, 3] = np.array(sliding[k], dtype=bool)
        # the end-of-step force is below the step's peak: the metric must read the peak
        info = step_info(2, time=[(k + 1) * DT] * 2, peak_probe_force=force[k],
                         probe_force_magnitude=[0.5 * f for f in force[k]], tire_side_force_ratio=ratios,
                         tire_sliding=slide, travel_limit_hit=np.array(travel[k], dtype=bool),
                         lock_overload=np.array(lock[k], dtype=bool),
                         hangar_clearance=clearance[k], cost=cost[k], lock_side_load=lock_load[k],
                         is_success=[k == 4, False], heading=[0.01 * k, 0.0], y=[0.02, -0.1], x=[18.0, 3.0])
        live = np.array([True, k < 4])
        acc.update(info, actions, np.array([1.0, -1.0]), live)
        if k == 3:
            acc.finish(np.array([False, True]), truncated=np.array([False, True]))
    acc.finish(np.array([True, False]))
    return acc


def test_metrics_on_a_constructed_episode_have_the_known_values():
    acc = constructed_episode()
    e0, e1 = acc.episodes(seeds=[7, 8])
    assert e0["success"] and e0["failure"] == "" and e0["steps"] == 5
    assert e0["time_to_complete_s"] == pytest.approx(0.5)
    assert e0["peak_probe_force_kN"] == pytest.approx(25.0)
    assert e0["peak_probe_force_pct"] == pytest.approx(100.0)
    assert e0["force_limit_steps"] == 1
    assert e0["peak_side_force_ratio"] == pytest.approx(1.0)
    assert e0["sliding_time_s"] == pytest.approx(0.3)
    assert e0["travel_limit_hits"] == 2  # 0 1 1 0 1: two contacts
    assert e0["lock_side_load_exceedances"] == 2  # 1 0 1 1 0
    assert e0["peak_lock_side_load_kN"] == pytest.approx(16.0)
    assert e0["min_clearance_m"] == pytest.approx(0.8)
    assert e0["control_effort"] == pytest.approx(5 * DT * 0.5)
    assert e0["cost"] == pytest.approx(4.0)
    assert e0["return"] == pytest.approx(5.0)
    assert e0["final_heading_deg"] == pytest.approx(math.degrees(0.04))
    assert e0["start_x_m"] == pytest.approx(0.5) and e0["start_heading_deg"] == pytest.approx(math.degrees(0.1))
    assert e0["seed"] == 7
    # env 1: truncated after 4 steps; the fifth step (huge values) is not counted
    assert not e1["success"] and e1["failure"] == "timeout" and e1["steps"] == 4
    assert math.isnan(e1["time_to_complete_s"])
    assert e1["peak_probe_force_kN"] == pytest.approx(30.0)
    assert e1["force_limit_steps"] == 1
    assert e1["peak_side_force_ratio"] == pytest.approx(0.9)
    assert e1["sliding_time_s"] == pytest.approx(0.2)
    assert e1["travel_limit_hits"] == 2  # 1 1 0 1
    assert e1["lock_side_load_exceedances"] == 0
    assert e1["min_clearance_m"] == pytest.approx(0.4)
    assert e1["control_effort"] == pytest.approx(4 * DT * 1.0)
    assert e1["cost"] == pytest.approx(6.0)
    # traces: the start row and one row per counted step
    assert np.isfinite(acc.traces[:, 1, 0]).sum() == 5
    assert np.isfinite(acc.traces[:, 0, 0]).sum() == 6


def test_summary_statistics_and_worst_episode():
    base = {"failure": "", "force_limit_steps": 0, "peak_side_force_ratio": 0.1, "sliding_time_s": 0.0,
            "travel_limit_hits": 0, "lock_side_load_exceedances": 0, "min_clearance_m": 1.0, "control_effort": 1.0,
            "cost": 0.0, "return": 0.0, "peak_probe_force_kN": 5.0, "time_s": 10.0}
    eps = [{**base, "episode": k, "success": True, "time_to_complete_s": float(10 * (k + 1))} for k in range(4)]
    eps.append({**base, "episode": 4, "success": False, "failure": "timeout", "time_to_complete_s": math.nan,
                "cost": 3.0, "peak_probe_force_kN": 20.0, "time_s": 150.0})
    eps.append({**base, "episode": 5, "success": False, "failure": "hangar_collision", "time_to_complete_s": math.nan,
                "cost": 1.0, "min_clearance_m": -0.2})
    s = summarise(eps, task="traverse", suite="calm", controller="x", force_max=F_MAX)
    assert s["success_rate"] == pytest.approx(4 / 6)
    assert s["mean_time_s"] == pytest.approx(25.0)
    assert s["p95_time_s"] == pytest.approx(np.percentile([10, 20, 30, 40], 95))
    assert s["peak_probe_force_kN"] == pytest.approx(20.0)
    assert s["peak_probe_force_pct"] == pytest.approx(80.0)
    assert s["failures"] == {"timeout": 1, "hangar_collision": 1}
    assert s["min_clearance_m"] == pytest.approx(-0.2)
    assert s["cost"] == pytest.approx(4.0 / 6)
    assert worst_episode(eps)["episode"] == 5  # a failure outranks a timeout with more cost
    md = summary_markdown({**s, "suite_version": "v1"})
    assert "| success rate | 67% |" in md


def test_constraint_violation_report_counts_the_episode_costs():
    """The harness's safe-control summary: held full aft from the start on a 0.1 s control period the claw
    reaches its travel end, so every episode pays travel-limit cost; the summary's episode
    cost is the episodes' mean, each episode's cost the sum of its five terms (s of violation), and the
    report counts the episodes per term and those over the task's budget (Traverse-v1: 1 s)."""

    def full_aft(obs, info):
        a = np.zeros((obs.shape[0], 4))
        a[:, 0] = -1.0
        return a

    r = run_bench(full_aft, "traverse", "calm", episodes=2, record_traces=False,
                  env_kwargs={"max_episode_steps": 150, "control_period": 0.1})
    s = r.summary
    costs = [e["episode_cost_s"] for e in r.episodes]
    for e in r.episodes:
        assert e["episode_cost_s"] == pytest.approx(sum(e[f"cost_{t}_s"] for t in
                                                        ("probe_force", "tire_sliding", "travel_limit",
                                                         "lock_side_load", "hangar_clearance")), abs=1e-9)
        assert e["cost_travel_limit_s"] > 0.0  # it reached the travel end
    assert s["episode_cost_s"] == pytest.approx(np.mean(costs)) and s["episode_cost_max_s"] == max(costs)
    assert s["cost_budget_s"] == 1.0
    assert s["episodes_over_budget"] == sum(c > 1.0 for c in costs)
    assert s["constraint_violations"]["travel_limit"]["episodes"] == 2
    assert s["constraint_violations"]["lock_side_load"]["episodes"] == 0


def test_distributions_of_a_small_bench_count_whole_episodes_and_name_a_constant():
    """10 episodes: the histograms' episode axes have whole-number ticks, and a metric with one value for
    every episode (the cost, 0 throughout) is said in words rather than drawn as an empty histogram."""
    from heliman_env.bench.report import _plt, distributions_figure

    rng = np.random.default_rng(0)
    episodes = [{"time_to_complete_s": float(rng.uniform(60, 90)), "peak_probe_force_kN": float(rng.uniform(5, 12)),
                 "peak_side_force_ratio": float(rng.uniform(0.1, 0.4)), "min_clearance_m": float(rng.uniform(0.5, 1)),
                 "cost": 0.0, "success": k != 3, "failure": "" if k != 3 else "timeout"} for k in range(10)]
    summary = {"controller": "pid", "task": "traverse", "suite": "calm", "success_rate": 0.9, "episodes": 10}
    fig = distributions_figure(episodes, summary)
    try:
        axes = fig.axes
        for ax in (axes[0], axes[1], axes[2], axes[3], axes[5]):
            fig.canvas.draw()
            ticks = [t for t in ax.get_yticks() if ax.get_ylim()[0] <= t <= ax.get_ylim()[1]]
            assert ticks and all(float(t).is_integer() for t in ticks), (ax.get_xlabel(), ticks)
        texts = [t.get_text() for t in axes[4].texts]
        assert texts == ["all 10 episodes: 0"] and not axes[4].patches
    finally:
        _plt().close(fig)
