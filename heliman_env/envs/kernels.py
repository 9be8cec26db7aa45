"""Compiled task kernels shared by the three task families: wind disturbance, observation, reward,
termination and safety costs, one loop over envs (identical arithmetic for any batch size, so a sub-env
of the vector env reproduces the single env bit for bit). The plant's outputs are read, never recomputed.
"""

from __future__ import annotations

import math

import numpy as np

from ..model import layout as L
from ..model._jit import jit
from ..model.castor import wrap_angle
from .geometry import OFF_DECK_OBSTACLES, outline_clearance

KIND_STRAIGHTEN, KIND_TRAVERSE, KIND_STOW = 0, 1, 2

# per-env task arrays (set at reset)
K_GOAL_X, K_GOAL_Y, K_GOAL_PSI, K_WIND_X, K_WIND_Y = 0, 1, 2, 3, 4
K_GUST_A = 5  # 3 amplitudes, m/s
K_GUST_W = 8  # 3 angular frequencies, rad/s
K_GUST_PX = 11  # 3 phases, x
K_GUST_PY = 14  # 3 phases, y
NK = 17

# per-env episode state
E_STEPS, E_HOLD, E_POTENTIAL, E_STEER_PREV = 0, 1, 2, 3
NE = 4

# global task configuration (one row for all envs)
C_KIND = 0
C_MAX_STEPS = 1
C_HOLD_STEPS = 2
C_TOL_PSI = 3
C_TOL_Y = 4
C_TOL_CASTOR = 5
C_TOL_SIDE = 6
C_TOL_POS = 7
C_TOL_SPEED = 8
C_TOL_YAW_RATE = 9
C_W_PROGRESS = 10
C_W_FORCE = 11
C_W_SLIDING = 12
C_W_TRAVEL = 13
C_W_LOCK = 14
C_W_CLEARANCE = 15
C_W_EFFORT = 16
C_W_TIME = 17
C_W_SUCCESS = 18
C_W_FAILURE = 19
C_FORCE_COST_FRACTION = 20
C_CLEARANCE_COST = 21
C_EPISODE_TIME = 22
C_NOMINAL_STEPS = 23  # the task's episode time in control steps (scale of the time observation)
NC = 24

FAIL_NONE, FAIL_COLLISION, FAIL_OFF_DECK, FAIL_NUMERICAL = 0, 1, 2, 3
FAILURE_REASONS = ("", "hangar_collision", "off_deck", "numerical")
COST_NAMES = ("probe_force", "tire_sliding", "travel_limit", "lock_side_load", "hangar_clearance")
N_COSTS = len(COST_NAMES)

OBS_BASE = 28  # then one signed side-force ratio per tire
OBS_BOUND = 10.0


@jit
def apply_wind(state, task, inputs):
    """Set each env's true wind input (deck frame): mean wind plus a three-sinusoid gust at its time."""
    for i in range(state.shape[0]):
        t = state[i, L.S_TIME]
        gx = 0.0
        gy = 0.0
        for k in range(3):
            a = task[i, K_GUST_A + k]
            w = task[i, K_GUST_W + k]
            gx += a * math.sin(w * t + task[i, K_GUST_PX + k])
            gy += a * math.sin(w * t + task[i, K_GUST_PY + k])
        inputs[i, L.U_WIND_X] = task[i, K_WIND_X] + gx
        inputs[i, L.U_WIND_Y] = task[i, K_WIND_Y] + gy


@jit
def potential(kind, x, y, probe_y, heading_error, castor, task_row):
    """Shaping potential Phi (dimensionless, <= 0): weighted distance to the task's goal."""
    castor_term = 0.5 * (1.0 - math.cos(castor))
    if kind == KIND_STRAIGHTEN:
        return -(abs(heading_error) / (math.pi / 6.0) + abs(probe_y - task_row[K_GOAL_Y]) / 1.0 + castor_term)
    pos = abs(task_row[K_GOAL_X] - x) / 18.0 + abs(y - task_row[K_GOAL_Y]) / 0.5
    if kind == KIND_TRAVERSE:
        return -(pos + abs(heading_error) / (math.pi / 36.0))
    return -(pos + abs(heading_error) / (math.pi / 12.0) + castor_term)


@jit
def evaluate(state, params, outputs, inputs, n_tires, task, ep, cfg, box, segments, region, actions, is_reset,
             obs, reward, terminated, truncated, success, failure, cost_terms, clearance):
    """Observation, reward, termination and costs of every env after a step (or after a reset)."""
    kind = int(cfg[C_KIND])
    for i in range(state.shape[0]):
        s = state[i]
        p = params[i]
        o = outputs[i]
        x = s[L.Y_X]
        y = s[L.Y_Y]
        psi = s[L.Y_PSI]
        gam = wrap_angle(s[L.Y_GAMMA])
        c = math.cos(psi)
        sn = math.sin(psi)
        herr = wrap_angle(psi - task[i, K_GOAL_PSI])
        probe_y = y + sn * p[L.P_PROBE_X] + c * p[L.P_PROBE_Y]
        fmax = p[L.P_RSD_FORCE_MAX]
        finite = True
        for j in range(L.NY):
            if not math.isfinite(s[j]):
                finite = False
        clr, nearest = outline_clearance(x, y, psi, box, segments, region)
        clearance[i] = clr
        # ---- observation (documented in docs/environments.md)
        vxh = c * s[L.Y_XD] + sn * s[L.Y_YD]
        vyh = -sn * s[L.Y_XD] + c * s[L.Y_YD]
        wax = inputs[i, L.U_WIND_X] - p[L.P_SHIP_VX]
        way = inputs[i, L.U_WIND_Y] - p[L.P_SHIP_VY]
        mode = int(s[L.S_MODE])
        locked = s[L.S_LOCK_ENGAGED] > 0.5
        ob = obs[i]
        ob[0] = (task[i, K_GOAL_X] - x) / 20.0
        ob[1] = (probe_y - task[i, K_GOAL_Y]) / 1.5
        ob[2] = math.sin(herr)
        ob[3] = math.cos(herr)
        ob[4] = vxh / 0.25
        ob[5] = vyh / 0.1
        ob[6] = s[L.Y_PSID] / 0.05
        ob[7] = math.sin(gam)
        ob[8] = math.cos(gam)
        ob[9] = s[L.Y_GAMMAD] / 0.5
        ob[10] = o[L.O_PROBE_DX] / 0.02
        ob[11] = o[L.O_PROBE_DY] / 0.02
        ob[12] = o[L.O_PROBE_FX_H] / fmax
        ob[13] = o[L.O_PROBE_FY_H] / fmax
        ob[14] = o[L.O_CLAW_VX] / p[L.P_RSD_VMAX_X]
        ob[15] = o[L.O_CLAW_VY] / p[L.P_RSD_VMAX_Y]
        ob[16] = 2.0 * (s[L.Y_CLAW_X] - p[L.P_RSD_X_MIN]) / (p[L.P_RSD_X_MAX] - p[L.P_RSD_X_MIN]) - 1.0
        ob[17] = 2.0 * (s[L.Y_CLAW_Y] - p[L.P_RSD_Y_MIN]) / (p[L.P_RSD_Y_MAX] - p[L.P_RSD_Y_MIN]) - 1.0
        ob[18] = 1.0 if locked else 0.0
        ob[19] = 1.0 if (mode > 0 and not locked) else 0.0
        ob[20] = 1.0 if inputs[i, L.U_FLOAT] > 0.5 else 0.0
        ob[21] = (c * wax + sn * way) / 20.0
        ob[22] = (-sn * wax + c * way) / 20.0
        ob[23] = clr / 2.0
        ob[24] = ep[i, E_STEPS] / cfg[C_NOMINAL_STEPS]  # elapsed / the task's episode time
        ob[25] = o[L.O_ROLL] / 0.1
        ob[26] = o[L.O_PITCH] / 0.1
        ob[27] = ep[i, E_HOLD] / max(cfg[C_HOLD_STEPS], 1.0)
        max_ratio = 0.0
        n_sliding = 0
        mu = p[L.P_MU]
        for k in range(n_tires):
            b = L.O_TIRE0 + k * L.TO_STRIDE
            ratio = o[b + L.TO_FY] / (mu * o[b + L.TO_FZ])
            ob[OBS_BASE + k] = ratio
            max_ratio = max(max_ratio, abs(ratio))
            if o[b + L.TO_SLIDING] > 0.5:
                n_sliding += 1
        for k in range(ob.shape[0]):
            v = ob[k]
            if not math.isfinite(v):
                v = 0.0
            ob[k] = min(max(v, -OBS_BOUND), OBS_BOUND)

        phi = potential(kind, x, y, probe_y, herr, gam, task[i])
        if is_reset:
            ep[i, E_POTENTIAL] = phi
            reward[i] = 0.0
            terminated[i] = False
            truncated[i] = False
            success[i] = False
            failure[i] = FAIL_NONE
            for k in range(N_COSTS):
                cost_terms[i, k] = 0.0
            continue

        # ---- safety costs
        force = o[L.O_PROBE_FORCE]
        cost_terms[i, 0] = 1.0 if force > cfg[C_FORCE_COST_FRACTION] * fmax else 0.0
        cost_terms[i, 1] = 1.0 if n_sliding > 0 else 0.0
        cost_terms[i, 2] = 1.0 if (o[L.O_TRAVEL_HIT_X] > 0.5 or o[L.O_TRAVEL_HIT_Y] > 0.5) else 0.0
        cost_terms[i, 3] = 1.0 if o[L.O_LOCK_OVERLOAD] > 0.5 else 0.0
        cost_terms[i, 4] = 1.0 if clr < cfg[C_CLEARANCE_COST] else 0.0

        # ---- success
        if kind == KIND_STRAIGHTEN:
            good = (abs(herr) < cfg[C_TOL_PSI] and abs(probe_y - task[i, K_GOAL_Y]) < cfg[C_TOL_Y]
                    and abs(gam) < cfg[C_TOL_CASTOR] and max_ratio < cfg[C_TOL_SIDE])
        else:
            speed = math.hypot(s[L.Y_XD], s[L.Y_YD])
            good = (abs(x - task[i, K_GOAL_X]) < cfg[C_TOL_POS] and abs(y - task[i, K_GOAL_Y]) < cfg[C_TOL_POS]
                    and abs(herr) < cfg[C_TOL_PSI] and speed < cfg[C_TOL_SPEED]
                    and abs(s[L.Y_PSID]) < cfg[C_TOL_YAW_RATE])
        ep[i, E_HOLD] = ep[i, E_HOLD] + 1.0 if good else 0.0
        ep[i, E_STEPS] += 1.0
        # the step count and hold of this step (the observation above was filled before they advanced)
        ob[24] = min(ep[i, E_STEPS] / cfg[C_NOMINAL_STEPS], OBS_BOUND)
        ob[27] = min(ep[i, E_HOLD] / max(cfg[C_HOLD_STEPS], 1.0), OBS_BOUND)
        done_ok = ep[i, E_HOLD] >= cfg[C_HOLD_STEPS]
        code = FAIL_NONE
        if not finite:
            code = FAIL_NUMERICAL
        elif clr <= 0.0:
            code = FAIL_OFF_DECK if nearest < OFF_DECK_OBSTACLES else FAIL_COLLISION
        failure[i] = code
        success[i] = done_ok and code == FAIL_NONE
        terminated[i] = success[i] or code != FAIL_NONE
        truncated[i] = (not terminated[i]) and ep[i, E_STEPS] >= cfg[C_MAX_STEPS]

        # ---- reward
        effort = 0.0
        for k in range(2):
            effort += actions[i, k] * actions[i, k]
        r = cfg[C_W_PROGRESS] * (phi - ep[i, E_POTENTIAL]) if finite else 0.0
        r -= cfg[C_W_FORCE] * max(0.0, force / fmax - 0.7) / 0.3
        r -= cfg[C_W_SLIDING] * n_sliding / max(n_tires, 1)
        r -= cfg[C_W_TRAVEL] * cost_terms[i, 2]
        r -= cfg[C_W_LOCK] * cost_terms[i, 3]
        r -= cfg[C_W_CLEARANCE] * cost_terms[i, 4]
        r -= cfg[C_W_EFFORT] * 0.5 * effort
        r -= cfg[C_W_TIME]
        if success[i]:
            r += cfg[C_W_SUCCESS]
        if code != FAIL_NONE:
            r -= cfg[C_W_FAILURE]
        reward[i] = r if math.isfinite(r) else -cfg[C_W_FAILURE]
        ep[i, E_POTENTIAL] = phi


def empty_arrays(n: int, n_tires: int) -> dict[str, np.ndarray]:
    """Preallocated per-step buffers for n envs."""
    return {
        "obs": np.zeros((n, OBS_BASE + n_tires), dtype=np.float32),
        "reward": np.zeros(n),
        "terminated": np.zeros(n, dtype=np.bool_),
        "truncated": np.zeros(n, dtype=np.bool_),
        "success": np.zeros(n, dtype=np.bool_),
        "failure": np.zeros(n, dtype=np.int64),
        "cost_terms": np.zeros((n, N_COSTS)),
        "clearance": np.zeros(n),
    }
