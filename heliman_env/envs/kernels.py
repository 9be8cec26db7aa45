"""The compiled episode bookkeeping shared by every task: how long the goal has held, success, failure,
truncation, the costs and the reward, composed from the terms the task declares (terms.py), one loop over
envs with scalar arithmetic (identical for any batch size, so a sub-env of the vector env reproduces the
single env bit for bit).

Everything is read from the task quantities (quantities.py: the plant's readout and the goal-relative
quantities) and from the task's own potential and goal flags (its goal kernel); nothing is recomputed
from the plant's state.
"""

from __future__ import annotations

import math

import numpy as np

from ..model._jit import jit
from . import quantities as Q
from . import terms as T

# per-env episode state; then one memory column per reward term (the running maximum of a "rise" term)
E_STEPS, E_HOLD, E_POTENTIAL, E_PEAK_FORCE = 0, 1, 2, 3
NE = 4

# task configuration (one row for all envs): horizons in control steps (NOMINAL: the task's episode time),
# the reward of a step whose sum is not finite
C_MAX_STEPS, C_HOLD_STEPS, C_NOMINAL_STEPS, C_NONFINITE_REWARD = range(4)
NC = 4

FAIL_NONE, FAIL_NUMERICAL = 0, 1
"""Failure codes: 0 none, 1 numerical, 2 + k the task's k-th declared failure."""


@jit
def holds(v, operator, threshold):
    """Whether `v operator threshold` holds (terms.OPERATORS)."""
    if operator == T.GT:
        return v > threshold
    if operator == T.LT:
        return v < threshold
    if operator == T.GE:
        return v >= threshold
    return v <= threshold


@jit
def condition_holds(q, row):
    """Whether the condition of a compiled row (terms.C_*) holds for task quantity row q."""
    return holds(q[int(row[T.C_QUANTITY])], int(row[T.C_OPERATOR]), row[T.C_THRESHOLD])


@jit
def term_magnitude(q, row, progress, success, failed, memory):
    """The magnitude of a compiled reward term (terms.T_*) this step, its weight included; `memory`, the
    term's running maximum (a "rise" term's)."""
    pays = int(row[T.T_PAYS])
    w = row[T.T_WEIGHT]
    if pays == T.PAYS_POTENTIAL:
        return w * progress
    transform = int(row[T.T_TRANSFORM])
    if pays == T.PAYS_ON_SUCCESS or pays == T.PAYS_ON_FAILURE:
        happened = success if pays == T.PAYS_ON_SUCCESS else failed
        if not happened:
            return 0.0
        if transform == T.CONSTANT:
            return w
        # a terminal term on a condition of the episode's end (e.g. success within the force budget)
        v = q[int(row[T.T_QUANTITY])]
        if transform == T.BELOW:
            return w * (1.0 if v < row[T.T_THRESHOLD] else 0.0)
        return w * (1.0 if v > row[T.T_THRESHOLD] else 0.0)
    if transform == T.CONSTANT:
        return w
    v = q[int(row[T.T_QUANTITY])]
    if transform == T.LINEAR:
        return w * v / row[T.T_SCALE]
    if transform == T.MAGNITUDE:
        return w * abs(v) / row[T.T_SCALE]
    if transform == T.EXCESS:
        return w * max(0.0, v - row[T.T_THRESHOLD]) / row[T.T_SCALE]
    if transform == T.ABOVE:
        return w * (1.0 if v > row[T.T_THRESHOLD] else 0.0)
    if transform == T.RISE:
        return w * max(0.0, v - memory) / row[T.T_SCALE]
    return w * (1.0 if v < row[T.T_THRESHOLD] else 0.0)


@jit
def finish_step(quantities, potential, goal_met, ep, cfg, reward_table, cost_table, failure_table, env_ids,
                is_reset, reward, terminated, truncated, success, failure, cost_terms, reward_terms):
    """Rows env_ids after a step (or, with is_reset, after a reset): the hold count and the step count
    (written into the quantities' `elapsed` and `hold` columns), success, failure (numerical first, then
    the declared failures in order), truncation, the costs, the reward and its terms (each reported signed;
    they sum to the reward, except on a step whose sum is not finite, which pays cfg[C_NONFINITE_REWARD])."""
    for i in env_ids:
        q = quantities[i]
        phi = potential[i]
        if is_reset:
            ep[i, E_POTENTIAL] = phi
            ep[i, E_PEAK_FORCE] = q[Q.PEAK_PROBE_FORCE_FRACTION]
            q[Q.EPISODE_PEAK_FORCE_FRACTION] = ep[i, E_PEAK_FORCE]
            q[Q.ELAPSED] = ep[i, E_STEPS] / cfg[C_NOMINAL_STEPS]
            q[Q.HOLD] = ep[i, E_HOLD] / max(cfg[C_HOLD_STEPS], 1.0)
            reward[i] = 0.0
            terminated[i] = False
            truncated[i] = False
            success[i] = False
            failure[i] = FAIL_NONE
            for k in range(cost_table.shape[0]):
                cost_terms[i, k] = 0.0
            for k in range(reward_table.shape[0]):
                reward_terms[i, k] = 0.0
                ep[i, NE + k] = q[int(reward_table[k, T.T_QUANTITY])]  # a rise term's running maximum
            continue
        finite = q[Q.FINITE] > 0.5
        ep[i, E_PEAK_FORCE] = max(ep[i, E_PEAK_FORCE], q[Q.PEAK_PROBE_FORCE_FRACTION])
        q[Q.EPISODE_PEAK_FORCE_FRACTION] = ep[i, E_PEAK_FORCE]
        for k in range(cost_table.shape[0]):
            cost_terms[i, k] = 1.0 if condition_holds(q, cost_table[k]) else 0.0

        # ---- success: the goal held for the task's hold time; failure: the first condition that holds
        ep[i, E_HOLD] = ep[i, E_HOLD] + 1.0 if goal_met[i] else 0.0
        ep[i, E_STEPS] += 1.0
        q[Q.ELAPSED] = ep[i, E_STEPS] / cfg[C_NOMINAL_STEPS]
        q[Q.HOLD] = ep[i, E_HOLD] / max(cfg[C_HOLD_STEPS], 1.0)
        done_ok = ep[i, E_HOLD] >= cfg[C_HOLD_STEPS]
        code = FAIL_NONE
        if not finite:
            code = FAIL_NUMERICAL
        else:
            for k in range(failure_table.shape[0]):
                if condition_holds(q, failure_table[k]):
                    code = FAIL_NUMERICAL + 1 + k
                    break
        failure[i] = code
        success[i] = done_ok and code == FAIL_NONE
        terminated[i] = success[i] or code != FAIL_NONE
        truncated[i] = (not terminated[i]) and ep[i, E_STEPS] >= cfg[C_MAX_STEPS]

        # ---- reward: the declared terms in order, each kept apart (signed), summed in that order; a
        # terminal term enters the sum only on its step
        progress = phi - ep[i, E_POTENTIAL] if finite else 0.0
        failed = code != FAIL_NONE
        r = 0.0
        first = True
        for k in range(reward_table.shape[0]):
            row = reward_table[k]
            c = row[T.T_SIGN] * term_magnitude(q, row, progress, success[i], failed, ep[i, NE + k])
            if row[T.T_PAYS] == T.PAYS_POTENTIAL and not finite:
                c = 0.0
            if int(row[T.T_TRANSFORM]) == T.RISE:
                ep[i, NE + k] = max(ep[i, NE + k], q[int(row[T.T_QUANTITY])])
            reward_terms[i, k] = c
            pays = int(row[T.T_PAYS])
            if (pays == T.PAYS_ON_SUCCESS and not success[i]) or (pays == T.PAYS_ON_FAILURE and not failed):
                continue
            if first:
                r = c
                first = False
            else:
                r += c
        reward[i] = r if math.isfinite(r) else cfg[C_NONFINITE_REWARD]
        ep[i, E_POTENTIAL] = phi


@jit
def advance_switches(position, state, count, switch_steps, on, off):
    """Advance switches (envs/core.py's module docstring: a position above `on` asks for on, below `off` for
    off, and the state flips once it has asked for `switch_steps` steps); True if any state flipped."""
    flipped = False
    for i in range(state.shape[0]):
        asks = position[i] < off if state[i] else position[i] > on
        count[i] = count[i] + 1 if asks else 0
        if count[i] >= switch_steps:
            state[i] = not state[i]
            count[i] = 0
            flipped = True
    return flipped


def empty_arrays(n: int, n_obs: int, n_reward_terms: int, n_costs: int) -> dict[str, np.ndarray]:
    """Preallocated per-step buffers for n envs."""
    return {
        "obs": np.zeros((n, n_obs), dtype=np.float32),
        "reward": np.zeros(n),
        "terminated": np.zeros(n, dtype=np.bool_),
        "truncated": np.zeros(n, dtype=np.bool_),
        "success": np.zeros(n, dtype=np.bool_),
        "failure": np.zeros(n, dtype=np.int64),
        "cost_terms": np.zeros((n, n_costs)),
        "reward_terms": np.zeros((n, n_reward_terms)),
        "quantities": np.zeros((n, Q.NQ)),
        "potential": np.zeros(n),
        "goal_met": np.zeros(n, dtype=np.bool_),
    }
