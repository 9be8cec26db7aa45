"""The error-controlled integrator of the batched plant ("adaptive"; docs/model.md, "Integration").

The same model as integrator.py: the state derivative is `dynamics.derivatives` (every force of the model is
evaluated there and nowhere else) and the discrete parts between steps are the same functions
(`enforce_discrete_limits`, `capture_lock`, `update_tire_loads`, `travel_limited_command`). What differs is
how a step of the plant, `dt`, is cut into internal steps:

- **Error control.** Each internal step is classical RK4 (the same stages as `integrator.rk4_step`), with an
  embedded third-order solution that needs no extra evaluation: with k5 = f(y_n+1), the derivative at the
  step's end, which is the next step's k1 ("first same as last"),

      y4 = y_n + h/6 (k1 + 2 k2 + 2 k3 + k4)          (RK4, the solution kept)
      y3 = y_n + h/6 (k1 + 2 k2 + 2 k3 + k5)          (order 3: the four order-3 conditions hold, b4 c4^2
                                                      breaks the order-4 one with a5j = bj)

  so the error estimate is y4 - y3 = h/6 (k4 - k5) (for the exponential castor rate below, the same
  replacement of its N(c4) by N(y_n+1)). A step is accepted when every state component's
  estimate is within its tolerance (LOCAL_ERROR_TOLERANCE, SI units, chosen from what a component's error
  does to the forces: 0.1 um of position is 0.2 N on the probe's 2 MN/m branch); the next step is
  h 0.9 (tolerance / error)^(1/4), at most 4 times longer and never beyond the plant's step. A rejected step
  is retried shorter from the same start. The step proposal is part of the state row (S_STEP_PROPOSAL), so a
  snapshot restores the continuation bit for bit.
- **Why the step can grow.** docs/stiffness_table.md: the fast modes of the plant are the castor's swivel on
  its tail tires (about 80 rad/s when rolling, a real 164 /s at rest where the tail tires' pre-rolling
  damper acts) and the pre-rolling relaxation |u| / z_max; with the castor locked nothing is faster than
  15 rad/s (the aircraft on the probe's large stiffness and on its tires). A fixed step must suit the worst
  of them all the time; the error control takes long steps while the aircraft tows steadily and short ones
  through the transients (claw starts and stops, breakaway, a swinging castor). It never asks for less than
  ERROR_CONTROL_FLOOR = 0.01 s, rk4's own step, where RK4 holds every mode of the plant: below it a step is
  accepted at what rk4 would give (only an event, below, ends a step sooner).
- **The castor's damping by its exponential.** At rest the free castor's rate is damped at c = -d(gamma'')/
  d(gamma') of about 210 /s (RK4 needs c h < 2.785, 13 ms). c is measured once per step of the plant on the
  plant's own derivative (one evaluation at gamma' + delta), and where RK4 could not hold it at the longest
  internal step the castor rate is advanced by ETDRK4 (Cox and Matthews 2002) on the linear part -c gamma':
  with N = f - (-c) gamma' for that component and z = -c h,

      a = e^(z/2) y + h/2 phi1(z/2) N(y),   b = e^(z/2) y + h/2 phi1(z/2) N(a),
      c4 = e^(z/2) a + h/2 phi1(z/2) (2 N(b) - N(y)),
      y_n+1 = e^z y + h [(phi1 - 3 phi2 + 4 phi3) N(y) + 2 (phi2 - 2 phi3) (N(a) + N(b)) + (4 phi3 - phi2) N(c4)]

  (phi1..3 of z), which is classical RK4 where the linear part is 0 (every other component, and the castor
  rate when rolling) and exact for a castor damped at the measured rate (tests/model/test_integrators.py).
  Linearised about rest it is stable at every step up to 0.05 s (RK4: 17 ms); rolling, the swivel's 79 rad/s
  oscillation is left to RK4 and the error control (36.6 ms), which remembers its last rejected step
  (S_STEP_LIMIT) and proposes 0.9 of it, relaxing 2 % a step, rather than probing that edge every few steps.
- **Events end a step.** The claw tracks its command at the RSD's acceleration limit (docs/model.md, "RSD
  and probe"); the rk4 path applies it per step (the acceleration that reaches the command at the step's end),
  so the claw's velocity profile depends on the step, and through the probe's 2 MN/m stiffness a claw 10 um off
  is 20 N. Here an internal step ends where the claw reaches its command, so the claw follows the continuous
  law exactly (piecewise constant acceleration, integrated exactly by RK4) whatever the step. Likewise a step
  ends where an armed lock's castor reaches its capture band, so the pin engages there.

The discrete limits act after every accepted internal step, as after every rk4 step. Everything runs in one
compiled call over the envs with preallocated work arrays (layout W_K5, W_TRIAL, W_STATS); each env's steps
depend only on that env, so a batch gives every env the same bits as a batch of one.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import layout as L
from ._jit import borrowed, jit
from .castor import wrap_angle
from .dynamics import derivatives, probe_kinematics
from .integrator import (
    begin_plant_step,
    capture_lock,
    enforce_discrete_limits,
    record_env,
    tire_loads_stale,
    travel_limited_command,
    update_tire_loads,
)
from .probe import float_rate


def _local_error_tolerance() -> np.ndarray:
    """Largest local error estimate accepted per step, per state component (layout Y_*), SI units."""
    tol = np.zeros(L.NY)
    tol[L.Y_X] = tol[L.Y_Y] = 1e-7  # m: 0.2 N on the probe's 2 MN/m branch
    tol[L.Y_PSI] = 1e-7  # rad: 0.1 um at 1 m from the c.m. (probe 0.1 m, main axle 1.5 m)
    tol[L.Y_GAMMA] = 1e-6  # rad: 0.2 um at the tail tires' 0.2 m trail
    tol[L.Y_XD] = tol[L.Y_YD] = 1e-6  # m/s: 0.02 N on the probe's 20 kN s/m damper
    tol[L.Y_PSID] = 1e-6  # rad/s
    tol[L.Y_GAMMAD] = 1e-4  # rad/s: the castor's own fast swivel, felt through its angle
    tol[L.Y_CLAW_X] = tol[L.Y_CLAW_Y] = 1e-7  # m (kinematic unless floating or yielding)
    tol[L.Y_TIRE_D : L.Y_TIRE_D + L.MAX_TIRES] = 2e-7  # m: at most 0.1 N on K_y = 0.29-0.53 MN/m
    tol[L.Y_TIRE_Z : L.Y_TIRE_Z + L.MAX_TIRES] = 2e-7  # m: at most 0.02 N on sigma_0 = 33-77 kN/m
    return tol


LOCAL_ERROR_TOLERANCE = _local_error_tolerance()
"""Per state component (layout Y_*), SI: the local error estimate |h/6 (k4 - k5)| a step may have."""

MAX_INTERNAL_STEP = 0.05
"""s: the longest internal step. With the castor locked the fastest mode is 15 rad/s (docs/stiffness_table.md),
0.75 rad a step here, well inside RK4's region; the error control usually keeps the step shorter."""

MIN_INTERNAL_STEP = 1e-5
"""s: the shortest step a lock approach asks for (a castor already at its band's edge)."""

ERROR_CONTROL_FLOOR = 0.01
"""s: the error control asks for no step shorter than rk4's default (there RK4 holds every mode of the plant,
docs/stiffness_table.md); a step of this length is accepted whatever its estimate. Only an event (the claw
reaching its command, an armed lock its band, the plant's step its end) cuts a step shorter. Without it a
transient-rich run (random commands every 0.5 s to a free castor at walking pace) took more evaluations than
rk4 at 0.01 s."""
STEP_SAFETY = 0.9
REJECTED_STEP_RELAXATION = 1.02
STEP_GROWTH_MAX = 4.0
STEP_SHRINK_MIN = 0.2

CLAW_SWITCH_MIN_TIME = 1e-6
"""s: a claw that reaches its command within this time is set to it at once (a velocity step of at most
1e-6 a_max: 2.5e-7 m/s on the frigate's RSD) rather than ending an internal step there."""


@jit
def claw_acceleration_until_command(velocity, command, max_acceleration, h):
    """The claw's acceleration toward `command` at the RSD's limit, m/s^2, and the time it reaches it, s
    (h or more: not within the step). The continuous rate limit: v(t) = v + a t until |v(t) - command| = 0."""
    dv = command - velocity
    if dv == 0.0:
        return 0.0, 2.0 * h + 1.0
    return math.copysign(max_acceleration, dv), abs(dv) / max_acceleration


RK4_REAL_AXIS_LIMIT = 2.785
"""|lambda| h at which RK4's stability region ends on the negative real axis."""

CASTOR_RATE_PROBE = 1e-5
"""rad/s (times max(1, |gamma'|)): the castor-rate step of the difference that measures the castor's damping (its
round-off in c is 1e-11 relative; the curvature of the joint's Coulomb smoothing, beta = 5 s/rad, biases it by 1e-5)."""


@jit
def castor_damping_rate(y, p, tp, u, s, mat, k1, yt, scratch, out):
    """c = -d(gamma'')/d(gamma'), 1/s, of the free castor, measured on the plant's own derivative (one evaluation
    at gamma' + delta, k1 the derivative at y; 0 with the lock engaged, where gamma'' is 0, or if not positive).
    At rest the tail tires' pre-rolling dampers make it about 210 /s (the plant's fastest mode, -164 /s,
    docs/stiffness_table.md); rolling, they are clipped off and it is about 32 /s."""
    if s[L.S_LOCK_ENGAGED] > 0.5:
        return 0.0
    delta = CASTOR_RATE_PROBE * max(1.0, abs(y[L.Y_GAMMAD]))
    for j in range(L.NY):
        yt[j] = y[j]
    yt[L.Y_GAMMAD] += delta
    peak = out[L.O_PEAK_PROBE_FORCE]
    derivatives(yt, 0.0, 0.0, 0.0, p, tp, u, s, mat, scratch, out, False)
    out[L.O_PEAK_PROBE_FORCE] = peak
    damping = -(scratch[L.Y_GAMMAD] - k1[L.Y_GAMMAD]) / delta
    return damping if damping > 0.0 else 0.0


@jit
def phi_functions(z):
    """e^z and phi_1(z) = (e^z - 1)/z, phi_2(z) = (e^z - 1 - z)/z^2, phi_3(z) = (e^z - 1 - z - z^2/2)/z^3 (their
    limits 1, 1/2, 1/6 at z = 0), for real z <= 0; a series where the closed forms cancel."""
    if abs(z) < 0.5:
        t1, t2, t3 = 1.0, 0.5, 1.0 / 6.0  # z^k / (k + 1)!, z^k / (k + 2)!, z^k / (k + 3)! at k = 0
        p1, p2, p3 = t1, t2, t3
        for k in range(1, 16):  # |z| < 0.5: the terms fall below 1e-17 of the sums
            t1 *= z / (k + 1.0)
            t2 *= z / (k + 2.0)
            t3 *= z / (k + 3.0)
            p1 += t1
            p2 += t2
            p3 += t3
        return math.exp(z), p1, p2, p3
    em1 = math.expm1(z)
    return math.exp(z), em1 / z, (em1 - z) / (z * z), (em1 - z - 0.5 * z * z) / (z * z * z)


LOCK_APPROACH_OVERSHOOT = 0.02
"""The step that brings an armed lock's castor to its capture band is this fraction longer than the linear
prediction (a castor slightly slower than predicted then still ends the step inside the band)."""


@jit
def lock_approach_time(error, castor_rate, capture, h):
    """The time, s, at which a castor `error` rad from its armed lock angle and turning toward it at castor_rate
    rad/s reaches the capture band |error| <= capture (at constant rate, plus LOCK_APPROACH_OVERSHOOT), or h if
    not within h. The pin engages at a step's end (integrator.capture_lock): ending the step there instead of
    up to a step later keeps the engagement's timing, and what the snap to the lock angle takes away, as a
    fine fixed step has it."""
    if error * castor_rate >= 0.0:
        return h
    distance = abs(error) - capture
    if distance <= 0.0:
        return h
    reach = distance / abs(castor_rate) * (1.0 + LOCK_APPROACH_OVERSHOOT)
    return max(reach, MIN_INTERNAL_STEP) if reach < h else h


@jit
def snap_claw_to_command(s, y, p, cmd_x, cmd_y, floating, h):
    """Set a claw velocity that is within CLAW_SWITCH_MIN_TIME of its command (for a step h) to the command;
    True if nothing changed (the derivative at the step's start still holds)."""
    unchanged = True
    vx_cmd = travel_limited_command(cmd_x, y[L.Y_CLAW_X], p[L.P_RSD_X_MIN], p[L.P_RSD_X_MAX], p[L.P_RSD_AMAX_X], h)
    if vx_cmd != s[L.S_CLAW_VX] and abs(vx_cmd - s[L.S_CLAW_VX]) <= CLAW_SWITCH_MIN_TIME * p[L.P_RSD_AMAX_X]:
        s[L.S_CLAW_VX] = vx_cmd
        unchanged = False
    if not floating:
        vy_cmd = travel_limited_command(cmd_y, y[L.Y_CLAW_Y], p[L.P_RSD_Y_MIN], p[L.P_RSD_Y_MAX], p[L.P_RSD_AMAX_Y],
                                        h)
        if vy_cmd != s[L.S_CLAW_VY] and abs(vy_cmd - s[L.S_CLAW_VY]) <= CLAW_SWITCH_MIN_TIME * p[L.P_RSD_AMAX_Y]:
            s[L.S_CLAW_VY] = vy_cmd
            unchanged = False
    return unchanged


@jit
def adaptive_step_env(state, p, tp, u, work, mat, out, readout, dt, n_substeps):
    """Advance one aircraft by n_substeps steps of dt, s, with inputs u held, each cut into error-controlled
    RK4 steps (module docstring); write its outputs and readout row as integrator.step_env does."""
    n = L.NY
    y = state[: L.NY]
    s = state
    k1 = work[L.W_K1 : L.W_K1 + n]
    k2 = work[L.W_K2 : L.W_K2 + n]
    k3 = work[L.W_K3 : L.W_K3 + n]
    k4 = work[L.W_K4 : L.W_K4 + n]
    k5 = work[L.W_K5 : L.W_K5 + n]
    yt = work[L.W_YTMP : L.W_YTMP + n]
    trial = work[L.W_TRIAL : L.W_TRIAL + L.NS]
    stats = work[L.W_STATS : L.W_STATS + L.NSTATS]
    force_mode, cmd_x, cmd_y, floating = begin_plant_step(s, y, p, u, out)
    longest = min(dt, MAX_INTERNAL_STEP)
    proposal = s[L.S_STEP_PROPOSAL]
    rejected_step = s[L.S_STEP_LIMIT]
    if not proposal > 0.0:
        proposal = longest
    k1_current = False  # k1 holds f(y) at the current state and inputs (the last step's k5, when unchanged)
    lam = 0.0  # the castor rate's linear part, -c, 1/s (castor_damping_rate)
    for _ in range(n_substeps):
        t_end = s[L.S_TIME] + dt  # the plant's step ends exactly here, as rk4's s[S_TIME] += dt
        castor_rate_due = True  # the castor's damping is measured once per step of the plant
        while s[L.S_TIME] < t_end:
            if tire_loads_stale(y, s, p):
                update_tire_loads(y, s, p, tp, s[L.S_TIME])
                k1_current = False
            remaining = t_end - s[L.S_TIME]
            h = min(proposal, longest, remaining)
            if remaining - h < 0.05 * h:  # no sliver of a step left for later
                h = remaining
            if not force_mode:
                k1_current = snap_claw_to_command(s, y, p, cmd_x, cmd_y, floating, h) and k1_current
            if not k1_current:
                derivatives(y, 0.0, 0.0, 0.0, p, tp, u, s, mat, k1, out, False)
                stats[L.STAT_EVALUATIONS] += 1.0
                k1_current = True
            if castor_rate_due:
                damping = castor_damping_rate(y, p, tp, u, s, mat, k1, yt, k5, out)
                if s[L.S_LOCK_ENGAGED] <= 0.5:
                    stats[L.STAT_EVALUATIONS] += 1.0
                # the exponential update only where RK4 could not hold the damping at the longest step (at rest);
                # rolling (about 32 /s) plain RK4 integrates the castor's swivel more accurately
                lam = -damping if damping * longest > RK4_REAL_AXIS_LIMIT else 0.0
                castor_rate_due = False
            mode = int(s[L.S_MODE])
            previous_error = wrap_angle(y[L.Y_GAMMA] - p[L.P_LOCK_0 + mode - 1]) if mode > 0 else 0.0
            if mode > 0 and s[L.S_LOCK_ENGAGED] <= 0.5:
                h = min(h, lock_approach_time(previous_error, y[L.Y_GAMMAD], p[L.P_LOCK_CAPTURE], h))
            tried = h
            rejected = False
            while True:
                ax = 0.0
                ay = 0.0
                vx_cmd = 0.0
                vy_cmd = 0.0
                reach_x = False
                reach_y = False
                if not force_mode:
                    # the claw's command and the time it reaches it at the acceleration limit; the step ends
                    # at the earlier of the two axes' switches if it falls inside
                    vx_cmd = travel_limited_command(cmd_x, y[L.Y_CLAW_X], p[L.P_RSD_X_MIN], p[L.P_RSD_X_MAX],
                                                    p[L.P_RSD_AMAX_X], h)
                    ax, tx = claw_acceleration_until_command(s[L.S_CLAW_VX], vx_cmd, p[L.P_RSD_AMAX_X], h)
                    ty = 2.0 * h + 1.0
                    if not floating:
                        vy_cmd = travel_limited_command(cmd_y, y[L.Y_CLAW_Y], p[L.P_RSD_Y_MIN], p[L.P_RSD_Y_MAX],
                                                        p[L.P_RSD_AMAX_Y], h)
                        ay, ty = claw_acceleration_until_command(s[L.S_CLAW_VY], vy_cmd, p[L.P_RSD_AMAX_Y], h)
                    if tx <= CLAW_SWITCH_MIN_TIME:  # only after a shorter retry moved the travel slowdown
                        ax = 0.0
                        tx = 2.0 * h + 1.0
                    if ty <= CLAW_SWITCH_MIN_TIME:
                        ay = 0.0
                        ty = 2.0 * h + 1.0
                    switch = min(tx, ty)
                    if switch <= h:
                        h = switch
                        reach_x = tx == switch
                        reach_y = ty == switch
                # RK4 stages; the castor rate by ETDRK4 (Cox and Matthews) on its damping lam = -c, N = f - lam y:
                # exact for the damping, RK4 itself where lam = 0 (every other component)
                g = L.Y_GAMMAD
                e_half, p1_half, _p2_half, _p3_half = phi_functions(0.5 * lam * h)
                e_full, p1, p2, p3 = phi_functions(lam * h)
                w1 = p1 - 3.0 * p2 + 4.0 * p3
                w2 = p2 - 2.0 * p3
                w4 = 4.0 * p3 - p2
                n1 = k1[g] - lam * y[g]
                for j in range(n):
                    yt[j] = y[j] + 0.5 * h * k1[j]
                yt[g] = e_half * y[g] + 0.5 * h * p1_half * n1
                stage2_castor_rate = yt[g]
                derivatives(yt, 0.5 * h, ax, ay, p, tp, u, s, mat, k2, out, False)
                n2 = k2[g] - lam * stage2_castor_rate
                for j in range(n):
                    yt[j] = y[j] + 0.5 * h * k2[j]
                yt[g] = e_half * y[g] + 0.5 * h * p1_half * n2
                stage3_castor_rate = yt[g]
                derivatives(yt, 0.5 * h, ax, ay, p, tp, u, s, mat, k3, out, False)
                n3 = k3[g] - lam * stage3_castor_rate
                for j in range(n):
                    yt[j] = y[j] + h * k3[j]
                yt[g] = e_half * stage2_castor_rate + 0.5 * h * p1_half * (2.0 * n3 - n1)
                stage4_castor_rate = yt[g]
                derivatives(yt, h, ax, ay, p, tp, u, s, mat, k4, out, False)
                n4 = k4[g] - lam * stage4_castor_rate
                for j in range(n):
                    trial[j] = y[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
                trial[g] = e_full * y[g] + h * (w1 * n1 + 2.0 * w2 * (n2 + n3) + w4 * n4)
                for j in range(n, L.NS):
                    trial[j] = s[j]
                last = h >= remaining
                trial[L.S_TIME] = t_end if last else s[L.S_TIME] + h
                if not force_mode:
                    trial[L.S_CLAW_VX] = vx_cmd if reach_x else s[L.S_CLAW_VX] + ax * h
                    if floating:
                        _px, py, _pvx, pvy, _rpx, _rpy = probe_kinematics(trial, p)
                        trial[L.S_CLAW_VY] = float_rate(trial[L.Y_CLAW_Y], py, pvy, p[L.P_FLOAT_TAU])
                    else:
                        trial[L.S_CLAW_VY] = vy_cmd if reach_y else s[L.S_CLAW_VY] + ay * h
                # k5 = f(y_n+1) at the end state as the next step starts it (tau = 0 there, so it also
                # records the running peak probe force, as rk4's first stage does)
                peak = out[L.O_PEAK_PROBE_FORCE]
                derivatives(trial[: L.NY], 0.0, 0.0, 0.0, p, tp, u, trial, mat, k5, out, False)
                stats[L.STAT_EVALUATIONS] += 4.0
                error = 0.0
                limiting = 0
                for j in range(n):
                    if j == g:  # its third-order estimate: N(y_n+1) in place of N4, weighted as N4 is
                        e = abs(h * w4 * (n4 - (k5[g] - lam * trial[g]))) / LOCAL_ERROR_TOLERANCE[j]
                    else:
                        e = abs(h / 6.0 * (k4[j] - k5[j])) / LOCAL_ERROR_TOLERANCE[j]
                    if e > error:
                        error = e
                        limiting = j
                if not math.isfinite(error):
                    error = 0.0  # a non-finite state: nothing to control any more (the readout flags it)
                stats[L.STAT_LIMITING + limiting] += 1.0
                if error <= 1.0 or h <= ERROR_CONTROL_FLOOR:
                    break
                out[L.O_PEAK_PROBE_FORCE] = peak
                stats[L.STAT_REJECTED] += 1.0
                rejected = True
                rejected_step = h if not rejected_step > 0.0 else min(rejected_step, h)
                h = max(h * max(STEP_SHRINK_MIN, STEP_SAFETY * error**-0.25), ERROR_CONTROL_FLOOR)
                tried = h
            stats[L.STAT_ACCEPTED] += 1.0
            grown = h * min(STEP_GROWTH_MAX, STEP_SAFETY * max(error, 1e-12) ** -0.25)
            # a step cut short by the claw's switch or the plant's step end says nothing against the proposal
            proposal = max(grown, proposal) if (h < tried or h < proposal) and not rejected else grown
            proposal = min(proposal, longest)
            if rejected_step > 0.0:
                # where a step was rejected (mostly RK4's stability edge for the castor's swivel, 36.6 ms rolling)
                # the next ones stay below it, the memory relaxing over about 35 steps per doubling
                proposal = min(proposal, STEP_SAFETY * rejected_step)
                rejected_step *= REJECTED_STEP_RELAXATION
            proposal = max(proposal, ERROR_CONTROL_FLOOR)
            for j in range(L.NS):
                state[j] = trial[j]
            for j in range(n):
                yt[j] = y[j]
            enforce_discrete_limits(y, h, p, tp, u, s, out)
            capture_lock(s, y, p, previous_error, True)
            if s[L.S_LOCK_ENGAGED] > 0.5:
                y[L.Y_GAMMAD] = 0.0
            unchanged = True
            for j in range(n):
                if yt[j] != y[j]:
                    unchanged = False
            if unchanged:
                for j in range(n):
                    k1[j] = k5[j]
            else:
                k1_current = False
    s[L.S_STEP_PROPOSAL] = proposal
    s[L.S_STEP_LIMIT] = rejected_step
    # Outputs at the end state (claw acceleration zero: the velocity at the start of the next step).
    record_env(state, p, tp, u, work, mat, out, readout)


@jit
def adaptive_step_batch(state, params, tire_props, inputs, work, mats, outputs, readout, dt, n_substeps):
    """Advance all N aircraft (rows) by n_substeps steps of dt, serially, in one compiled call."""
    state, params, tire_props, inputs = borrowed(state), borrowed(params), borrowed(tire_props), borrowed(inputs)
    work, mats, outputs, readout = borrowed(work), borrowed(mats), borrowed(outputs), borrowed(readout)
    for i in range(state.shape[0]):
        adaptive_step_env(state[i], params[i], tire_props[i], inputs[i], work[i], mats[i], outputs[i], readout[i],
                          dt, n_substeps)


@njit(cache=True, parallel=True)
def adaptive_step_batch_parallel(state, params, tire_props, inputs, work, mats, outputs, readout, dt, n_substeps):
    """As adaptive_step_batch, with the envs shared among numba's threads (numba.set_num_threads)."""
    state, params, tire_props, inputs = borrowed(state), borrowed(params), borrowed(tire_props), borrowed(inputs)
    work, mats, outputs, readout = borrowed(work), borrowed(mats), borrowed(outputs), borrowed(readout)
    for i in prange(state.shape[0]):
        adaptive_step_env(state[i], params[i], tire_props[i], inputs[i], work[i], mats[i], outputs[i], readout[i],
                          dt, n_substeps)
