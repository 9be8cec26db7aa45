"""The term vocabulary (envs/terms.py) and the episode kernel that composes a task's declared terms
(envs/kernels.py finish_step), on task-quantity rows built by hand: each transform at its transition points
against the formula worked out here, the costs' indicators, the failures' order, the terminal terms paid only
on their step, per-second weights times the control period, and the checks on declarations."""

from __future__ import annotations

import numpy as np
import pytest

from heliman_env.envs import kernels as K
from heliman_env.envs import quantities as Q
from heliman_env.envs.terms import (
    Condition,
    CostTerm,
    Failure,
    RewardTerm,
    compile_terms,
    reward_weights,
)
from heliman_env.model.params import ParameterError

TIRES = ("a", "b", "c", "d")
PERIOD = 0.5


def run(reward, costs=(), failures=(), rows=(), *, potential=(0.0,), previous=0.0, goal=(False,), hold_steps=1,
        max_steps=100):
    """finish_step on hand-made quantity rows (dicts of quantity -> value; finite unless given): rewards,
    terms, costs, failure codes, success."""
    weights = {t.name: t.weight for t in reward}
    tables = compile_terms(reward, costs, failures, weights, PERIOD, TIRES)
    n = len(rows)
    q = np.zeros((n, Q.NQ))
    for i, row in enumerate(rows):
        q[i, Q.FINITE] = 1.0
        for name, v in row.items():
            q[i, Q.index(name, TIRES)] = v
    ep = np.zeros((n, K.NE + len(reward)))  # the episode state and each term's memory
    ep[:, K.E_POTENTIAL] = previous
    cfg = np.array([max_steps, hold_steps, max_steps, tables.nonfinite_reward], dtype=float)
    out = {"reward": np.zeros(n), "terminated": np.zeros(n, bool), "truncated": np.zeros(n, bool),
           "success": np.zeros(n, bool), "failure": np.zeros(n, np.int64), "costs": np.zeros((n, len(costs))),
           "terms": np.zeros((n, len(reward)))}
    K.finish_step(q, np.resize(np.array(potential, float), n), np.resize(np.array(goal, bool), n), ep, cfg,
                  tables.reward, tables.costs, tables.failures, np.arange(n), False, out["reward"],
                  out["terminated"], out["truncated"], out["success"], out["failure"], out["costs"], out["terms"])
    return out


def test_each_transform_at_its_transition_points():
    w = 4.0  # per s: 2.0 per 0.5 s step
    cases = [
        # (term, quantity values, the hand-worked magnitude per step)
        (RewardTerm("t", w, "per_second", "", "probe_force_fraction", "excess", threshold=0.7, scale=0.3),
         [0.69, 0.7, 0.85, 1.0], [0.0, 0.0, 2.0 * 0.15 / 0.3, 2.0 * 0.3 / 0.3]),
        (RewardTerm("t", w, "per_second", "", "tires_sliding", "linear", scale="num_tires"),
         [0.0, 1.0, 4.0], [0.0, 2.0 / 4, 2.0]),
        (RewardTerm("t", w, "per_second", "", "probe_lateral", "magnitude", scale=0.5),
         [-0.25, 0.0, 0.5], [1.0, 0.0, 2.0]),
        (RewardTerm("t", w, "per_second", "", "clearance", "below", threshold=0.1), [0.0999, 0.1, 0.2],
         [2.0, 0.0, 0.0]),
        (RewardTerm("t", w, "per_second", "", "lock_overload", "above", threshold=0.5), [0.0, 0.5, 1.0],
         [0.0, 0.0, 2.0]),
        (RewardTerm("t", w, "per_second", "", transform="constant"), [0.0, 123.0], [2.0, 2.0]),
    ]
    for term, values, expected in cases:
        quantity = term.quantity or "x"
        out = run((term,), rows=[{quantity: v} for v in values])
        np.testing.assert_allclose(-out["terms"][:, 0], expected, rtol=1e-12, atol=0, err_msg=term.transform)
        np.testing.assert_array_equal(out["reward"], out["terms"][:, 0])  # a penalty: subtracted, reported < 0


def test_the_shaping_and_the_terminal_terms_are_paid_on_their_step_only():
    reward = (RewardTerm("progress", 10.0, "potential", "", sign=1.0),
              RewardTerm("success", 50.0, "on_success", "", sign=1.0),
              RewardTerm("failure", 30.0, "on_failure", ""))
    failures = (Failure("off_deck", Condition("deck_edge_contact", ">", 0.5), ""),)
    rows = [{}, {}, {"deck_edge_contact": 1.0}]
    out = run(reward, failures=failures, rows=rows, potential=(-0.2, -0.2, -0.2), previous=-0.5,
              goal=(False, True, True))
    progress = 10.0 * (-0.2 + 0.5)
    np.testing.assert_allclose(out["terms"][:, 0], progress, rtol=1e-12)
    assert out["terms"][:, 1].tolist() == [0.0, 50.0, 0.0]  # success on row 1 only (a failure is no success)
    assert out["terms"][:, 2].tolist() == [-0.0, -0.0, -30.0]
    np.testing.assert_allclose(out["reward"], [progress, progress + 50.0, progress - 30.0], rtol=1e-12)
    assert out["success"].tolist() == [False, True, False] and out["failure"].tolist() == [0, 0, 2]
    assert out["terminated"].tolist() == [False, True, True]


def test_a_terminal_term_on_a_condition_pays_only_when_it_holds():
    """The v2 tasks' safe-success bonus: paid on success only with the episode's peak force under the budget;
    and the rise of a quantity pays its running maximum's increase, so an episode pays its whole peak."""
    reward = (RewardTerm("safe", 25.0, "on_success", "", "episode_peak_force_fraction", "below", threshold=0.6,
                         sign=1.0),)
    # the episode's peak is the running maximum of the steps' peaks (kernels.finish_step keeps it)
    out = run(reward, rows=[{"peak_probe_force_fraction": 0.59}, {"peak_probe_force_fraction": 0.61},
                            {"peak_probe_force_fraction": 0.1}], goal=(True, True, False))
    assert out["terms"][:, 0].tolist() == [25.0, 0.0, 0.0]
    rise = (RewardTerm("peak", 40.0, "per_step", "", "peak_probe_force_fraction", "rise"),)
    out = run(rise, rows=[{"peak_probe_force_fraction": 0.3}])
    # the kernel's memory of the running maximum starts at the reset's value (0 here): all 0.3 of it paid
    assert out["terms"][0, 0] == pytest.approx(-40.0 * 0.3)


def test_failures_numerical_first_then_in_declared_order():
    both = {"deck_edge_contact": 1.0, "hangar_contact": 1.0}
    failures = (Failure("hangar_collision", Condition("hangar_contact", ">", 0.5), ""),
                Failure("off_deck", Condition("deck_edge_contact", ">", 0.5), ""))
    reward = (RewardTerm("failure", 7.0, "on_failure", ""),)
    out = run(reward, failures=failures, rows=[both, {"deck_edge_contact": 1.0}, {**both, "finite": 0.0}])
    assert out["failure"].tolist() == [2, 3, 1]  # declared order; numerical (1) before any declared one
    out = run(reward, failures=failures[::-1], rows=[both])
    assert out["failure"].tolist() == [2]  # off_deck now first


def test_costs_are_indicators_and_a_nonfinite_sum_pays_the_failure_weight():
    costs = (CostTerm("force", Condition("probe_force_fraction", ">", 0.9), ""),
             CostTerm("near", Condition("clearance", "<=", 0.1), ""))
    out = run((RewardTerm("failure", 50.0, "on_failure", ""),), costs,
              rows=[{"probe_force_fraction": 0.9, "clearance": 0.1}, {"probe_force_fraction": 0.91, "clearance": 1.0}])
    assert out["costs"].tolist() == [[0.0, 1.0], [1.0, 0.0]]
    reward = (RewardTerm("force", 1.0, "per_second", "", "probe_force_fraction", "linear"),
              RewardTerm("failure", 50.0, "on_failure", ""))
    out = run(reward, rows=[{"probe_force_fraction": np.inf}])
    assert out["reward"].tolist() == [-50.0]  # inf - inf would be nan: the failure weight instead


def test_weights_override_by_name_and_per_second_weights_scale_with_the_period():
    reward = (RewardTerm("time", 0.05, "per_second", "", transform="constant"),
              RewardTerm("success", 50.0, "on_success", "", sign=1.0))
    weights = reward_weights(reward, {"time": 1.0})
    assert weights == {"time": 1.0, "success": 50.0}
    tables = compile_terms(reward, (), (), weights, 0.25, TIRES)
    assert tables.reward[:, -1].tolist() == [0.25, 50.0]  # per-second x period; terminal weight as it is
    with pytest.raises(ParameterError, match=r"reward_weights key 'speed': allowed \['time', 'success'\]"):
        reward_weights(reward, {"speed": 1.0})
    with pytest.raises(ParameterError, match=r"reward_weights\['time'\] = nan is invalid"):
        reward_weights(reward, {"time": float("nan")})


def test_declarations_are_checked():
    with pytest.raises(ValueError, match="unknown task quantity 'nope'"):
        RewardTerm("t", 1.0, "per_second", "", "nope", "linear")
    with pytest.raises(ValueError, match="pays='often'"):
        RewardTerm("t", 1.0, "often", "")
    with pytest.raises(ValueError, match="operator '=='"):
        Condition("clearance", "==", 0.0)
    with pytest.raises(ValueError, match="other than 'numerical'"):
        Failure("numerical", Condition("finite", "<", 0.5), "")
    with pytest.raises(ValueError, match="scale=0"):
        RewardTerm("t", 1.0, "per_second", "", "clearance", scale=0)


def test_the_quantities_the_terms_read():
    """quantities.compute: the force fraction of each env's own RSD limit, the squared RSD command, and the
    outline's contacts split by the nearest obstacle (deck edges are segments 0-2)."""
    from heliman_env.model import readout as R

    readout = np.zeros((3, R.NR + 2 * 8))
    readout[:, R.PROBE_FORCE] = [5e3, 10e3, 0.0]
    readout[:, R.CLEARANCE] = [0.0, -0.1, 0.3]
    readout[:, R.CLEARANCE_OBSTACLE] = [2, 3, 0]
    goal = np.zeros((3, Q.NG))
    goal[:, Q.GOAL_START_DISTANCE] = 1.0
    quantities = np.zeros((3, Q.NQ))
    actions = np.array([[0.6, -0.8, 1.0, 1.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    Q.compute(readout, goal, np.array([25e3, 20e3, 25e3]), actions, np.arange(3), quantities)
    np.testing.assert_allclose(quantities[:, Q.PROBE_FORCE_FRACTION], [0.2, 0.5, 0.0], rtol=1e-15)
    np.testing.assert_allclose(quantities[:, Q.RSD_COMMAND_SQUARED], [1.0, 1.0, 0.0], rtol=1e-15)  # switches not
    assert quantities[:, Q.DECK_EDGE_CONTACT].tolist() == [1.0, 0.0, 0.0]
    assert quantities[:, Q.HANGAR_CONTACT].tolist() == [0.0, 1.0, 0.0]
