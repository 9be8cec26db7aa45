"""Fixed-step fourth-order Runge-Kutta integration of the batched plant (paper section II.C).

Everything continuous is integrated together in one RK4 state: the rigid bodies, the RSD claw position,
the tire lateral deflections (their rate is the consistent transient of tire.py) and the tires'
pre-rolling deflections (the rolling resistance of tire.py). Between steps come the discrete parts of the
model: the claw's rate-limited acceleration for the next step, its travel limits, the force-limit yield
(the claw is moved back until |F_s| equals the RSD's maximum), the sliding limit on each tire deflection
and the level of each pre-rolling deflection, the castor lock capture, and with deck motion the
quasi-static tire loads.

`step_batch` advances N aircraft in one compiled call (a loop over envs, no Python, no allocation);
`step_batch_parallel` is the same loop under numba's prange for several threads.
"""

from __future__ import annotations

import math

from numba import njit, prange

from . import layout as L
from ._jit import borrowed, jit
from .castor import wrap_angle
from .dynamics import deck_gravity, derivatives, probe_kinematics, probe_spring
from .geometry import record_clearance
from .probe import bilinear_spring_deflection, ellipse_radius_along, float_rate, rate_limited_acceleration
from .readout import fill_readout
from .ship_motion import cached_kinematics, specific_force
from .tire import rolling_resistance_level, side_load_resistance, sliding_deflection_limit, tire_properties

TRAVEL_CONTACT = 0.005
"""m: a claw this close to a travel end, commanded outward, counts as a travel-limit hit."""


LOADS_CASTOR_TOLERANCE = 1e-3
"""rad: the tire loads are solved again once the castor has turned this far from where they were last solved
(every step with deck motion). The station loads change as 1 - cos of the castor angle near trailing, so the
step this leaves in a load is below 1e-6 of it there and about 1 N at 90 deg."""


@jit
def station_loads(p, castor_angle, gxh, gyh, gn, gn_castor, legacy):
    """The three gear station loads, N (main left, main right, tail), of parameter row p with the castor at
    `castor_angle`, rad: statically determinate (docs/model.md, "Static loads"): vertical balance and the two
    moment balances about the helicopter c.m. under the normal specific force gn at the helicopter (gn_castor
    at the castor's c.m., which lies at deck level) and the in-plane (gxh, gyh, helicopter frame) at the
    c.m. height; the tail station at the mean of its tires, turning with the castor. `legacy`: the v1 deck
    motion's form, the whole mass under one gravity at the c.m. height."""
    cg = math.cos(castor_angle)
    sg = math.sin(castor_angle)
    # castor frame -> helicopter frame at the castor angle; the castor c.m. is the pivot less R_B/C
    xc = p[L.P_R_BH_X] - (cg * p[L.P_R_BC_X] - sg * p[L.P_R_BC_Y])
    yc = p[L.P_R_BH_Y] - (sg * p[L.P_R_BC_X] + cg * p[L.P_R_BC_Y])
    sx0 = sx1 = sx2 = 0.0
    sy0 = sy1 = sy2 = 0.0
    n0 = n1 = n2 = 0.0
    for i in range(int(p[L.P_N_TIRES])):
        b = L.P_TIRE0 + i * L.TIRE_STRIDE
        tx = p[b + L.TIRE_X]
        ty = p[b + L.TIRE_Y]
        if p[b + L.TIRE_BODY] > 0.5:
            tx, ty = xc + cg * tx - sg * ty, yc + sg * tx + cg * ty
        k = int(p[b + L.TIRE_STATION])
        if k == 0:
            sx0 += tx
            sy0 += ty
            n0 += 1.0
        elif k == 1:
            sx1 += tx
            sy1 += ty
            n1 += 1.0
        else:
            sx2 += tx
            sy2 += ty
            n2 += 1.0
    x0, y0, x1, y1, x2, y2 = sx0 / n0, sy0 / n0, sx1 / n1, sy1 / n1, sx2 / n2, sy2 / n2
    h = p[L.P_CM_HEIGHT]
    if legacy:
        m = p[L.P_MASS_H] + p[L.P_MASS_C]
        r0 = m * gn
        r1 = p[L.P_MASS_C] * gn * xc + h * m * gxh
        r2 = p[L.P_MASS_C] * gn * yc + h * m * gyh
    else:
        r0 = p[L.P_MASS_H] * gn + p[L.P_MASS_C] * gn_castor
        r1 = p[L.P_MASS_C] * gn_castor * xc + h * p[L.P_MASS_H] * gxh
        r2 = p[L.P_MASS_C] * gn_castor * yc + h * p[L.P_MASS_H] * gyh
    # Cramer's rule on [1 1 1; x0 x1 x2; y0 y1 y2] N = r
    det = (x1 * y2 - x2 * y1) - (x0 * y2 - x2 * y0) + (x0 * y1 - x1 * y0)
    load0 = (r0 * (x1 * y2 - x2 * y1) - (r1 * y2 - x2 * r2) + (r1 * y1 - x1 * r2)) / det
    load1 = ((r1 * y2 - x2 * r2) - r0 * (x0 * y2 - x2 * y0) + (x0 * r2 - r1 * y0)) / det
    return load0, load1, r0 - load0 - load1


@jit
def update_tire_loads(y, s, p, tp, t):
    """Quasi-static tire loads at time t: the station loads (`station_loads`) for the castor's current angle
    under gravity, or the ship motion's specific force at the helicopter's c.m. (its height above the deck)
    and at the castor's, shared equally within a station, then each tire's derived properties (Eqs 17-23)."""
    c = math.cos(y[L.Y_PSI])
    sn = math.sin(y[L.Y_PSI])
    ship = p[L.P_SHIP_MOTION] > 0.5
    if ship:
        kin = cached_kinematics(t, p, s)
        ox, oy, oz = p[L.P_MOTION_CENTRE_X], p[L.P_MOTION_CENTRE_Y], p[L.P_MOTION_CENTRE_Z]
        gx, gy, gz = specific_force(kin, y[L.Y_X] - ox, y[L.Y_Y] - oy, p[L.P_CM_HEIGHT] - oz, y[L.Y_XD], y[L.Y_YD])
        cg = math.cos(y[L.Y_GAMMA])
        sg = math.sin(y[L.Y_GAMMA])
        xc = p[L.P_R_BH_X] - (cg * p[L.P_R_BC_X] - sg * p[L.P_R_BC_Y])
        yc = p[L.P_R_BH_Y] - (sg * p[L.P_R_BC_X] + cg * p[L.P_R_BC_Y])
        _gcx, _gcy, gcz = specific_force(kin, y[L.Y_X] + c * xc - sn * yc - ox, y[L.Y_Y] + sn * xc + c * yc - oy, -oz,
                                         y[L.Y_XD], y[L.Y_YD])
        gn_castor = -gcz
    else:
        _roll, _pitch, gx, gy, gz = deck_gravity(t, p)
        gn_castor = -gz
    load0, load1, load2 = station_loads(p, y[L.Y_GAMMA], c * gx + sn * gy, -sn * gx + c * gy, -gz, gn_castor,
                                        not ship)
    for i in range(int(p[L.P_N_TIRES])):
        b = L.P_TIRE0 + i * L.TIRE_STRIDE
        k = int(p[b + L.TIRE_STATION])
        station = load0 if k == 0 else (load1 if k == 1 else load2)
        load = max(station * p[b + L.TIRE_SHARE], 1.0)
        tire_properties(load, p[b + L.TIRE_WIDTH], p[b + L.TIRE_RADIUS], p[b + L.TIRE_P0], p[b + L.TIRE_PR],
                        p[b + L.TIRE_CTZ], p[b + L.TIRE_TAU], tp[i, L.T_DZ], tp[i])
    s[L.S_LOADS_CASTOR] = y[L.Y_GAMMA]


@jit
def tire_loads_stale(y, s, p):
    """Whether the tire loads must be solved again: with deck or ship motion always, else once the castor has
    turned LOADS_CASTOR_TOLERANCE from where they were solved."""
    moving = p[L.P_DECK_MOTION] > 0.5 or p[L.P_SHIP_MOTION] > 0.5
    return moving or abs(wrap_angle(y[L.Y_GAMMA] - s[L.S_LOADS_CASTOR])) > LOADS_CASTOR_TOLERANCE


@jit
def travel_limited_command(command, position, low, high, max_acceleration, dt):
    """The claw command with the RSD's end-of-travel slowdown: toward a travel end the speed is capped at
    what the RSD can still brake to rest in the remaining distance, sqrt(2 a d) (less one step's lag)."""
    if command > 0.0:
        room = max(high - position, 0.0)
        return min(command, max(math.sqrt(2.0 * max_acceleration * room) - max_acceleration * dt, 0.0))
    if command < 0.0:
        room = max(position - low, 0.0)
        return max(command, -max(math.sqrt(2.0 * max_acceleration * room) - max_acceleration * dt, 0.0))
    return command


@jit
def rk4_step(y, dt, ax, ay, p, tp, u, s, work, mat, out):
    """One classical RK4 step of the integrated state y (in place), inputs held over the step."""
    n = L.NY
    k1 = work[L.W_K1 : L.W_K1 + n]
    k2 = work[L.W_K2 : L.W_K2 + n]
    k3 = work[L.W_K3 : L.W_K3 + n]
    k4 = work[L.W_K4 : L.W_K4 + n]
    yt = work[L.W_YTMP : L.W_YTMP + n]
    derivatives(y, 0.0, ax, ay, p, tp, u, s, mat, k1, out, False)
    for j in range(n):
        yt[j] = y[j] + 0.5 * dt * k1[j]
    derivatives(yt, 0.5 * dt, ax, ay, p, tp, u, s, mat, k2, out, False)
    for j in range(n):
        yt[j] = y[j] + 0.5 * dt * k2[j]
    derivatives(yt, 0.5 * dt, ax, ay, p, tp, u, s, mat, k3, out, False)
    for j in range(n):
        yt[j] = y[j] + dt * k3[j]
    derivatives(yt, dt, ax, ay, p, tp, u, s, mat, k4, out, False)
    for j in range(n):
        y[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@jit
def apply_castor_mode(s, y, p, mode):
    """Select castor mode `mode` (0 free, k: lock angle k-1); a new lock is armed, not yet engaged."""
    if mode != s[L.S_MODE]:
        s[L.S_MODE] = mode
        s[L.S_LOCK_ENGAGED] = 0.0
        capture_lock(s, y, p, 0.0, False)


@jit
def capture_lock(s, y, p, previous_error, crossed_check):
    """Engage an armed lock when the castor reaches the lock angle (within the capture tolerance, or
    crossing it during the last step): the pin snaps in, the castor is set to the angle, q4' = 0."""
    mode = int(s[L.S_MODE])
    if mode <= 0 or s[L.S_LOCK_ENGAGED] > 0.5:
        return
    target = p[L.P_LOCK_0 + mode - 1]
    error = wrap_angle(y[L.Y_GAMMA] - target)
    crossed = crossed_check and previous_error * error <= 0.0 and abs(previous_error - error) < math.pi
    if abs(error) <= p[L.P_LOCK_CAPTURE] or crossed:
        y[L.Y_GAMMA] = target + 2.0 * math.pi * round((y[L.Y_GAMMA] - target) / (2.0 * math.pi))
        y[L.Y_GAMMAD] = 0.0
        s[L.S_LOCK_ENGAGED] = 1.0


@jit
def enforce_discrete_limits(y, dt, p, tp, u, s, out):
    """After a step: claw travel limits, force-limit yield, tire sliding limit (see module docstring)."""
    if u[L.U_PROBE_FORCE_MODE] <= 0.5:
        cx = y[L.Y_CLAW_X]
        cy = y[L.Y_CLAW_Y]
        if cx > p[L.P_RSD_X_MAX] or cx < p[L.P_RSD_X_MIN]:
            y[L.Y_CLAW_X] = min(max(cx, p[L.P_RSD_X_MIN]), p[L.P_RSD_X_MAX])
        if cy > p[L.P_RSD_Y_MAX] or cy < p[L.P_RSD_Y_MIN]:
            y[L.Y_CLAW_Y] = min(max(cy, p[L.P_RSD_Y_MIN]), p[L.P_RSD_Y_MAX])
        ux = u[L.U_RSD_VX]
        uy = u[L.U_RSD_VY]
        if (y[L.Y_CLAW_X] >= p[L.P_RSD_X_MAX] and s[L.S_CLAW_VX] > 0.0) or (
            y[L.Y_CLAW_X] <= p[L.P_RSD_X_MIN] and s[L.S_CLAW_VX] < 0.0
        ):
            s[L.S_CLAW_VX] = 0.0
        if (y[L.Y_CLAW_Y] >= p[L.P_RSD_Y_MAX] and s[L.S_CLAW_VY] > 0.0) or (
            y[L.Y_CLAW_Y] <= p[L.P_RSD_Y_MIN] and s[L.S_CLAW_VY] < 0.0
        ):
            s[L.S_CLAW_VY] = 0.0
        if (y[L.Y_CLAW_X] >= p[L.P_RSD_X_MAX] - TRAVEL_CONTACT and ux > 0.0) or (
            y[L.Y_CLAW_X] <= p[L.P_RSD_X_MIN] + TRAVEL_CONTACT and ux < 0.0
        ):
            out[L.O_TRAVEL_HIT_X] = 1.0
        if (y[L.Y_CLAW_Y] >= p[L.P_RSD_Y_MAX] - TRAVEL_CONTACT and uy > 0.0) or (
            y[L.Y_CLAW_Y] <= p[L.P_RSD_Y_MIN] + TRAVEL_CONTACT and uy < 0.0
        ):
            out[L.O_TRAVEL_HIT_Y] = 1.0
        if p[L.P_ENABLE_PROBE] > 0.5:
            px, py, _pvx, _pvy, _rpx, _rpy = probe_kinematics(y, p)
            dx = y[L.Y_CLAW_X] - px
            dyy = y[L.Y_CLAW_Y] - py
            _fsx, _fsy, fs = probe_spring(dx, dyy, p)
            fmax = p[L.P_RSD_FORCE_MAX]
            if fs >= fmax * (1.0 - 1e-6):
                out[L.O_FORCE_LIMITED] = 1.0
            if fs > fmax:
                mag = math.hypot(dx, dyy)
                c = dx / mag
                sn = dyy / mag
                allowed = bilinear_spring_deflection(
                    fmax,
                    ellipse_radius_along(p[L.P_PROBE_SOFT_X], p[L.P_PROBE_SOFT_Y], c, sn),
                    ellipse_radius_along(p[L.P_PROBE_CLEAR_X], p[L.P_PROBE_CLEAR_Y], c, sn),
                    ellipse_radius_along(p[L.P_PROBE_STIFF_X], p[L.P_PROBE_STIFF_Y], c, sn),
                )
                scale = allowed / mag
                y[L.Y_CLAW_X] = px + dx * scale
                y[L.Y_CLAW_Y] = py + dyy * scale
                out[L.O_FORCE_LIMITED] = 1.0
    if p[L.P_ENABLE_TIRES] > 0.5:
        for i in range(int(p[L.P_N_TIRES])):
            limit = sliding_deflection_limit(tp[i, L.T_STIFFNESS], tp[i, L.T_LOAD], p[L.P_MU])
            d = y[L.Y_TIRE_D + i]
            if d > limit:
                y[L.Y_TIRE_D + i] = limit
            elif d < -limit:
                y[L.Y_TIRE_D + i] = -limit
            # The pre-rolling deflection stays within z_max = level / sigma_0 (its invariant, which the RK4
            # stages can overstep by round-off, and which a falling load or side force lowers): clipping
            # only lowers the stored 1/2 sigma_0 z^2.
            b = L.P_TIRE0 + i * L.TIRE_STRIDE
            stiffness = p[b + L.TIRE_RR_STIFFNESS]
            extra = side_load_resistance(int(p[L.P_SIDE_LOAD_MODEL]), tp[i, L.T_STIFFNESS] * y[L.Y_TIRE_D + i],
                                         p[L.P_AXLE_FRICTION], p[L.P_AXLE_RADIUS], p[b + L.TIRE_WIDTH],
                                         p[L.P_SIDE_LOAD_COEFFICIENT], tp[i, L.T_CORNERING])
            z_max = rolling_resistance_level(tp[i, L.T_LOAD], p[L.P_MU_RR], extra) / stiffness if stiffness > 0.0 \
                else 0.0
            z = y[L.Y_TIRE_Z + i]
            if z > z_max:
                y[L.Y_TIRE_Z + i] = z_max
            elif z < -z_max:
                y[L.Y_TIRE_Z + i] = -z_max


@jit
def record_env(state, p, tp, u, work, mat, out, readout):
    """Every output (forces, layout O_*) of one aircraft at its current state, its outline clearance, and
    its readout row: what a step ends with, and what a reset or restore starts from."""
    derivatives(state[: L.NY], 0.0, 0.0, 0.0, p, tp, u, state, mat, work[L.W_K1 : L.W_K1 + L.NY], out, True)
    record_clearance(state, p, out)
    fill_readout(state, p, u, out, readout)


@jit
def begin_plant_step(s, y, p, u, out):
    """The start of one plant step, for either integrator: the step's flags cleared, the castor mode asked
    for applied, and the held inputs read: (probe-force mode, claw velocity commands clipped to the RSD's
    speed limits, m/s, float engaged)."""
    out[L.O_FORCE_LIMITED] = 0.0
    out[L.O_TRAVEL_HIT_X] = 0.0
    out[L.O_TRAVEL_HIT_Y] = 0.0
    out[L.O_LOCK_OVERLOAD] = 0.0
    out[L.O_PEAK_PROBE_FORCE] = 0.0
    apply_castor_mode(s, y, p, float(int(u[L.U_CASTOR_MODE])))
    vmax_x = p[L.P_RSD_VMAX_X]
    vmax_y = p[L.P_RSD_VMAX_Y]
    cmd_x = min(max(u[L.U_RSD_VX], -vmax_x), vmax_x)
    cmd_y = min(max(u[L.U_RSD_VY], -vmax_y), vmax_y)
    return u[L.U_PROBE_FORCE_MODE] > 0.5, cmd_x, cmd_y, u[L.U_FLOAT] > 0.5


@jit
def step_env(state, p, tp, u, work, mat, out, readout, dt, n_substeps):
    """Advance one aircraft by n_substeps RK4 steps of dt, s, with inputs u held; write its outputs and its
    readout row."""
    y = state[: L.NY]
    s = state
    force_mode, cmd_x, cmd_y, floating = begin_plant_step(s, y, p, u, out)
    for _ in range(n_substeps):
        if tire_loads_stale(y, s, p):
            update_tire_loads(y, s, p, tp, s[L.S_TIME])
        ax = 0.0
        ay = 0.0
        if not force_mode:
            vx_cmd = travel_limited_command(cmd_x, y[L.Y_CLAW_X], p[L.P_RSD_X_MIN], p[L.P_RSD_X_MAX],
                                            p[L.P_RSD_AMAX_X], dt)
            ax = rate_limited_acceleration(s[L.S_CLAW_VX], vx_cmd, p[L.P_RSD_AMAX_X], dt)
            if not floating:
                vy_cmd = travel_limited_command(cmd_y, y[L.Y_CLAW_Y], p[L.P_RSD_Y_MIN], p[L.P_RSD_Y_MAX],
                                                p[L.P_RSD_AMAX_Y], dt)
                ay = rate_limited_acceleration(s[L.S_CLAW_VY], vy_cmd, p[L.P_RSD_AMAX_Y], dt)
        mode = int(s[L.S_MODE])
        previous_error = wrap_angle(y[L.Y_GAMMA] - p[L.P_LOCK_0 + mode - 1]) if mode > 0 else 0.0
        rk4_step(y, dt, ax, ay, p, tp, u, s, work, mat, out)
        s[L.S_TIME] += dt
        if not force_mode:
            s[L.S_CLAW_VX] += ax * dt
            if floating:
                _px, py, _pvx, pvy, _rpx, _rpy = probe_kinematics(y, p)
                s[L.S_CLAW_VY] = float_rate(y[L.Y_CLAW_Y], py, pvy, p[L.P_FLOAT_TAU])
            else:
                s[L.S_CLAW_VY] += ay * dt
        enforce_discrete_limits(y, dt, p, tp, u, s, out)
        capture_lock(s, y, p, previous_error, True)
        if s[L.S_LOCK_ENGAGED] > 0.5:
            y[L.Y_GAMMAD] = 0.0
    # Outputs at the end state (claw acceleration zero: the velocity at the start of the next step).
    record_env(state, p, tp, u, work, mat, out, readout)


@jit
def step_batch(state, params, tire_props, inputs, work, mats, outputs, readout, dt, n_substeps):
    """Advance all N aircraft (rows) by n_substeps RK4 steps, serially, in one compiled call."""
    state, params, tire_props, inputs = borrowed(state), borrowed(params), borrowed(tire_props), borrowed(inputs)
    work, mats, outputs, readout = borrowed(work), borrowed(mats), borrowed(outputs), borrowed(readout)
    for i in range(state.shape[0]):
        step_env(state[i], params[i], tire_props[i], inputs[i], work[i], mats[i], outputs[i], readout[i], dt,
                 n_substeps)


@njit(cache=True, parallel=True)
def step_batch_parallel(state, params, tire_props, inputs, work, mats, outputs, readout, dt, n_substeps):
    """As step_batch, with the envs shared among numba's threads (numba.set_num_threads)."""
    state, params, tire_props, inputs = borrowed(state), borrowed(params), borrowed(tire_props), borrowed(inputs)
    work, mats, outputs, readout = borrowed(work), borrowed(mats), borrowed(outputs), borrowed(readout)
    for i in prange(state.shape[0]):
        step_env(state[i], params[i], tire_props[i], inputs[i], work[i], mats[i], outputs[i], readout[i], dt,
                 n_substeps)


@jit
def place_claws(state, params, env_ids, offsets):
    """Put the claw of envs env_ids at the probe plus offsets[k] (deck frame, m), at their current pose."""
    for k in range(env_ids.shape[0]):
        i = env_ids[k]
        px, py, _pvx, _pvy, _rpx, _rpy = probe_kinematics(state[i], params[i])
        state[i, L.Y_CLAW_X] = px + offsets[k, 0]
        state[i, L.Y_CLAW_Y] = py + offsets[k, 1]


@jit
def record_batch(state, params, tire_props, inputs, work, mats, outputs, readout, env_ids):
    """Recompute the outputs and readout of envs env_ids at their current state without stepping (after a
    reset or restore), applying each one's selected castor mode first as a step would."""
    for i in env_ids:
        apply_castor_mode(state[i], state[i, : L.NY], params[i], float(int(inputs[i, L.U_CASTOR_MODE])))
        if tire_loads_stale(state[i], state[i], params[i]):
            update_tire_loads(state[i], state[i], params[i], tire_props[i], state[i, L.S_TIME])
        outputs[i, L.O_PEAK_PROBE_FORCE] = 0.0  # no step: the peak is the present force
        record_env(state[i], params[i], tire_props[i], inputs[i], work[i], mats[i], outputs[i], readout[i])
