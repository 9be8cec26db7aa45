"""The static equilibrium of a held aircraft in its conditions: where an episode of the v2 tasks starts.

At rest on its tires, held by the still claw, the aircraft's support is statically indeterminate: the
tires' stuck contact patches, their pre-rolling resistance (tire.py, Dahl) and the castor's resistance to
swivel could share the loads in many ways, and which way depends on the history (under a gusting wind an
aircraft held for minutes moves its load onto the probe as those frictional holds creep). The start is the
one equilibrium without that history, the one the probe and the main tires' lateral springs carry alone:
the pre-rolling deflections are zero; a free castor carries only its own side load (its tires at the trail
balance the moment of its c.m. about the pivot, no swivel resistance); the main tires share the side force
equally; the claw stands where the probe spring's force balances the rest. For the loads of the moment
(gravity turned by the deck's attitude, the ship's acceleration, the wind and its gusts at the env's time)
that is the moment balance about the main axle of bench/floor.py at rest, which the tests check by hand.

`settle_env` finds it with the plant's own forces: Newton's method on the accelerations of
dynamics.derivatives (x, y, heading and, with the castor free, its angle) in the probe force (x, y) and the
main and tail tires' lateral forces, which set the claw's position through the probe spring's inverse and
each tire's deflection through its stiffness (so that the residual is nearly linear in the unknowns), its
Jacobian by finite differences; the aircraft stays at its pose, at rest. A probe force beyond the RSD's
limit cannot be held: it is capped there, and a tire's deflection at its sliding limit.
"""

from __future__ import annotations

import math

from . import layout as L
from ._jit import borrowed, jit
from .dynamics import derivatives, probe_kinematics, solve_augmented
from .integrator import record_env, update_tire_loads
from .probe import bilinear_spring_deflection, ellipse_radius_along
from .tire import sliding_deflection_limit

MAX_ITERATIONS = 20
TOLERANCE = 1e-10  # of the accelerations, m/s^2 and rad/s^2
FORCE_STEP = 1.0  # N: the finite-difference step of every unknown force


@jit
def _set_unknowns(state, p, tp, v):
    """The state of unknowns v = (probe force x, y, deck frame; a main tire's and a tail tire's lateral force,
    N): the claw where the probe spring gives that force, the tires deflected to theirs."""
    px, py, _pvx, _pvy, _rpx, _rpy = probe_kinematics(state, p)
    force = math.hypot(v[0], v[1])
    dx = 0.0
    dy = 0.0
    if force > 0.0:
        c = v[0] / force
        sn = v[1] / force
        r = bilinear_spring_deflection(force, ellipse_radius_along(p[L.P_PROBE_SOFT_X], p[L.P_PROBE_SOFT_Y], c, sn),
                                       ellipse_radius_along(p[L.P_PROBE_CLEAR_X], p[L.P_PROBE_CLEAR_Y], c, sn),
                                       ellipse_radius_along(p[L.P_PROBE_STIFF_X], p[L.P_PROBE_STIFF_Y], c, sn))
        dx = r * c
        dy = r * sn
    state[L.Y_CLAW_X] = px + dx
    state[L.Y_CLAW_Y] = py + dy
    for i in range(int(p[L.P_N_TIRES])):
        on_castor = p[L.P_TIRE0 + i * L.TIRE_STRIDE + L.TIRE_BODY] > 0.5
        state[L.Y_TIRE_D + i] = (v[3] if on_castor else v[2]) / tp[i, L.T_STIFFNESS]


@jit
def _residual(state, p, tp, u, mat, dy, out, n, r):
    """The accelerations that must vanish (r[:n]): x'', y'', psi'' and, with the castor free, gamma''."""
    derivatives(state[: L.NY], 0.0, 0.0, 0.0, p, tp, u, state, mat, dy, out, False)
    r[0] = dy[L.Y_XD]
    r[1] = dy[L.Y_YD]
    r[2] = dy[L.Y_PSID]
    if n > 3:
        r[3] = dy[L.Y_GAMMAD]


@jit
def settle_env(state, p, tp, u, work, mat, out, readout, jac):
    """Put one aircraft, at rest at its pose, into the held static equilibrium of the module docstring at
    the env's time, and record its outputs (jac: a 4 x 5 workspace). Returns the largest residual
    acceleration."""
    y = state[: L.NY]
    update_tire_loads(y, state, p, tp, state[L.S_TIME])
    for i in range(int(p[L.P_N_TIRES])):
        state[L.Y_TIRE_Z + i] = 0.0
    locked = state[L.S_LOCK_ENGAGED] > 0.5
    n = 3 if locked else 4  # a locked castor is part of the rigid aircraft: its tires stay undeflected
    v = work[L.W_K1 : L.W_K1 + 4]
    base = work[L.W_K2 : L.W_K2 + 4]
    trial = work[L.W_K3 : L.W_K3 + 4]
    dy = work[L.W_K4 : L.W_K4 + L.NY]
    v[0] = 0.0
    v[1] = 0.0
    v[2] = 0.0
    v[3] = 0.0
    worst = 0.0
    fmax = p[L.P_RSD_FORCE_MAX] * (1.0 - 1e-9)
    for _ in range(MAX_ITERATIONS):
        _set_unknowns(state, p, tp, v)
        _residual(state, p, tp, u, mat, dy, out, n, base)
        worst = 0.0
        for k in range(n):
            worst = max(worst, abs(base[k]))
        if worst < TOLERANCE:
            break
        for col in range(n):
            h = FORCE_STEP
            old = v[col]
            v[col] = old + h
            _set_unknowns(state, p, tp, v)
            _residual(state, p, tp, u, mat, dy, out, n, trial)
            v[col] = old
            for row in range(n):
                jac[row, col] = (trial[row] - base[row]) / h
        for row in range(n):
            jac[row, n] = -base[row]
        if not solve_augmented(jac, n, 1):
            break
        for k in range(n):
            v[k] += jac[k, n]
        force = math.hypot(v[0], v[1])
        if force > fmax:  # beyond what the RSD holds: capped (the step's yield takes over)
            v[0] *= fmax / force
            v[1] *= fmax / force
    _set_unknowns(state, p, tp, v)
    # a tire cannot hold more than its friction: the deflection stays within the sliding limit
    for i in range(int(p[L.P_N_TIRES])):
        limit = sliding_deflection_limit(tp[i, L.T_STIFFNESS], tp[i, L.T_LOAD], p[L.P_MU])
        state[L.Y_TIRE_D + i] = min(max(state[L.Y_TIRE_D + i], -limit), limit)
    for k in range(L.Y_XD, L.Y_GAMMAD + 1):
        state[k] = 0.0
    out[L.O_PEAK_PROBE_FORCE] = 0.0
    record_env(state, p, tp, u, work, mat, out, readout)
    return worst if math.isfinite(worst) else math.inf


@jit
def settle_rows(state, params, tire_props, inputs, work, mats, outputs, readout, jacobians, env_ids, residuals):
    """`settle_env` for the aircraft env_ids; residuals[k] gets env_ids[k]'s largest residual acceleration."""
    state, params, tire_props, inputs = borrowed(state), borrowed(params), borrowed(tire_props), borrowed(inputs)
    work, mats, outputs, readout = borrowed(work), borrowed(mats), borrowed(outputs), borrowed(readout)
    jacobians = borrowed(jacobians)
    for k in range(env_ids.shape[0]):
        i = env_ids[k]
        residuals[k] = settle_env(state[i], params[i], tire_props[i], inputs[i], work[i], mats[i], outputs[i],
                                  readout[i], jacobians[i])
