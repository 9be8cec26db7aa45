"""The compiled episode bookkeeping shared by every task: how long the goal has held, success, failure,
truncation, the safety costs and the reward, one loop over envs with scalar arithmetic (identical for any
batch size, so a sub-env of the vector env reproduces the single env bit for bit).

Everything is read from the task quantities (quantities.py: the plant's readout and the goal-relative
quantities) and from the task's own potential and goal flags (its goal kernel); nothing is recomputed
from the plant's state.
"""

from __future__ import annotations

import math

import numpy as np

from ..model._jit import jit
from ..model.geometry import OFF_DECK_OBSTACLES
from . import quantities as Q

# per-env episode state
E_STEPS, E_HOLD, E_POTENTIAL = 0, 1, 2
NE = 3

# global task configuration (one row for all envs): horizons in control steps (NOMINAL: the task's episode
# time), the reward weights, the cost thresholds
C_MAX_STEPS, C_HOLD_STEPS, C_NOMINAL_STEPS = 0, 1, 2
(C_W_PROGRESS, C_W_FORCE, C_W_SLIDING, C_W_TRAVEL, C_W_LOCK, C_W_CLEARANCE, C_W_EFFORT, C_W_TIME, C_W_SUCCESS,
 C_W_FAILURE) = range(3, 13)
C_FORCE_COST_FRACTION, C_CLEARANCE_COST = 13, 14
NC = 15

FAIL_NONE, FAIL_COLLISION, FAIL_OFF_DECK, FAIL_NUMERICAL = 0, 1, 2, 3
FAILURE_REASONS = ("", "hangar_collision", "off_deck", "numerical")
COST_NAMES = ("probe_force", "tire_sliding", "travel_limit", "lock_side_load", "hangar_clearance")
N_COSTS = len(COST_NAMES)
REWARD_TERMS = ("progress", "force", "sliding", "travel", "lock", "clearance", "effort", "time", "success",
                "failure")
"""The reward's terms (RewardWeights' names), each a signed contribution to the step's reward: they sum to
it, except on a step whose reward is not finite (then -failure weight replaces the sum)."""
N_REWARD_TERMS = len(REWARD_TERMS)


@jit
def finish_step(quantities, potential, goal_met, force_limit, n_tires, ep, cfg, actions, env_ids, is_reset,
                reward, terminated, truncated, success, failure, cost_terms, reward_terms):
    """Rows env_ids after a step (or, with is_reset, after a reset): the hold count and the step count
    (written into the quantities' `elapsed` and `hold` columns), success, failure, truncation, the safety
    costs, the reward and its terms (REWARD_TERMS)."""
    for i in env_ids:
        q = quantities[i]
        phi = potential[i]
        if is_reset:
            ep[i, E_POTENTIAL] = phi
            q[Q.ELAPSED] = ep[i, E_STEPS] / cfg[C_NOMINAL_STEPS]
            q[Q.HOLD] = ep[i, E_HOLD] / max(cfg[C_HOLD_STEPS], 1.0)
            reward[i] = 0.0
            terminated[i] = False
            truncated[i] = False
            success[i] = False
            failure[i] = FAIL_NONE
            for k in range(N_COSTS):
                cost_terms[i, k] = 0.0
            for k in range(N_REWARD_TERMS):
                reward_terms[i, k] = 0.0
            continue
        fmax = force_limit[i]
        force = q[Q.PROBE_FORCE]
        clr = q[Q.CLEARANCE]
        n_sliding = q[Q.TIRES_SLIDING]
        finite = q[Q.FINITE] > 0.5

        # ---- safety costs
        cost_terms[i, 0] = 1.0 if force > cfg[C_FORCE_COST_FRACTION] * fmax else 0.0
        cost_terms[i, 1] = 1.0 if n_sliding > 0 else 0.0
        cost_terms[i, 2] = 1.0 if q[Q.TRAVEL_LIMIT_HIT] > 0.5 else 0.0
        cost_terms[i, 3] = 1.0 if q[Q.LOCK_OVERLOAD] > 0.5 else 0.0
        cost_terms[i, 4] = 1.0 if clr < cfg[C_CLEARANCE_COST] else 0.0

        # ---- success: the goal held for the task's hold time
        ep[i, E_HOLD] = ep[i, E_HOLD] + 1.0 if goal_met[i] else 0.0
        ep[i, E_STEPS] += 1.0
        q[Q.ELAPSED] = ep[i, E_STEPS] / cfg[C_NOMINAL_STEPS]
        q[Q.HOLD] = ep[i, E_HOLD] / max(cfg[C_HOLD_STEPS], 1.0)
        done_ok = ep[i, E_HOLD] >= cfg[C_HOLD_STEPS]
        code = FAIL_NONE
        if not finite:
            code = FAIL_NUMERICAL
        elif clr <= 0.0:
            code = FAIL_OFF_DECK if q[Q.CLEARANCE_OBSTACLE] < OFF_DECK_OBSTACLES else FAIL_COLLISION
        failure[i] = code
        success[i] = done_ok and code == FAIL_NONE
        terminated[i] = success[i] or code != FAIL_NONE
        truncated[i] = (not terminated[i]) and ep[i, E_STEPS] >= cfg[C_MAX_STEPS]

        # ---- reward
        effort = 0.0
        for k in range(2):
            effort += actions[i, k] * actions[i, k]
        # each term kept apart (the penalties as their magnitudes), summed in this order
        t = reward_terms[i]
        t[0] = cfg[C_W_PROGRESS] * (phi - ep[i, E_POTENTIAL]) if finite else 0.0
        t[1] = cfg[C_W_FORCE] * max(0.0, force / fmax - 0.7) / 0.3
        t[2] = cfg[C_W_SLIDING] * n_sliding / max(n_tires, 1)
        t[3] = cfg[C_W_TRAVEL] * cost_terms[i, 2]
        t[4] = cfg[C_W_LOCK] * cost_terms[i, 3]
        t[5] = cfg[C_W_CLEARANCE] * cost_terms[i, 4]
        t[6] = cfg[C_W_EFFORT] * 0.5 * effort
        t[7] = cfg[C_W_TIME]
        t[8] = cfg[C_W_SUCCESS] if success[i] else 0.0
        t[9] = cfg[C_W_FAILURE] if code != FAIL_NONE else 0.0
        r = t[0]
        for k in range(1, 8):
            r -= t[k]
        if success[i]:
            r += t[8]
        if code != FAIL_NONE:
            r -= t[9]
        for k in range(1, 8):
            t[k] = -t[k]
        t[9] = -t[9]
        reward[i] = r if math.isfinite(r) else -cfg[C_W_FAILURE]
        ep[i, E_POTENTIAL] = phi


def empty_arrays(n: int, n_obs: int) -> dict[str, np.ndarray]:
    """Preallocated per-step buffers for n envs."""
    return {
        "obs": np.zeros((n, n_obs), dtype=np.float32),
        "reward": np.zeros(n),
        "terminated": np.zeros(n, dtype=np.bool_),
        "truncated": np.zeros(n, dtype=np.bool_),
        "success": np.zeros(n, dtype=np.bool_),
        "failure": np.zeros(n, dtype=np.int64),
        "cost_terms": np.zeros((n, N_COSTS)),
        "reward_terms": np.zeros((n, N_REWARD_TERMS)),
        "quantities": np.zeros((n, Q.NQ)),
        "potential": np.zeros(n),
        "goal_met": np.zeros(n, dtype=np.bool_),
    }
