"""Equations of motion, paper section II.A.1, Eqs (1)-(10), with the errata of docs/model.md ("Equations of
motion").

Two bodies, the helicopter H and the castor assembly C, joined by a revolute joint at B; generalised
coordinates q = (x, y, psi, gamma). Each evaluation assembles and solves the corrected 6x6 system for
(q1'', q2'', q3'', q4'', F_Bx, F_By): F_B acts on the helicopter, -F_B on the castor; M_B acts +M_B on the
helicopter, -M_B on the castor. With the castor locked the joint is rigid: q4'' = 0 and M_B becomes the
fourth unknown (an exact constraint, so no stiff lock spring enters the integrator).

`derivatives` is the single place where every force of the model is evaluated: probe (32)-(36), tail
probe, drag (37)-(39), tires (16)-(31), (42) with the pre-rolling rolling resistance, castor joint (11)-(14),
the ship's motion (its specific force on both bodies, ship_motion.py) or the legacy deck-motion gravity. The
batched
integrator, the outputs the callers read, the energy bookkeeping and the linearisation all go through it.
"""

from __future__ import annotations

import math

from . import layout as L
from ._jit import jit
from .aero import drag_force, hangar_shelter
from .castor import coulomb_friction_gain, friction_moment, kingpin_straightening_force, viscous_torque
from .deck_motion import gravity_in_deck_frame, sinusoid_sum
from .probe import damping_force, float_rate, spring_force, tail_probe_force
from .ship_motion import cached_kinematics, specific_force
from .tire import (
    lateral_deflection_rate,
    lateral_force,
    reported_slip_angle,
    rolling_deflection_rate,
    rolling_resistance,
    rolling_resistance_level,
    side_load_resistance,
)
from .wind import disturbance_envelope, true_wind

YIELD_TOLERANCE = 1e-9
"""Relative margin under the RSD force limit at which the claw counts as yielding (the end-of-step
projection leaves the spring force at the limit to round-off)."""


@jit
def solve_augmented(mat, n, n_rhs):
    """Gaussian elimination with partial pivoting on mat[:n, :n + n_rhs] in place; the solutions are left
    in the right-hand-side columns. Returns False if the matrix is singular."""
    for col in range(n):
        pivot = col
        best = abs(mat[col, col])
        for row in range(col + 1, n):
            if abs(mat[row, col]) > best:
                best = abs(mat[row, col])
                pivot = row
        if best == 0.0:
            return False
        if pivot != col:
            for k in range(col, n + n_rhs):
                tmp = mat[col, k]
                mat[col, k] = mat[pivot, k]
                mat[pivot, k] = tmp
        inv = 1.0 / mat[col, col]
        for row in range(col + 1, n):
            factor = mat[row, col] * inv
            if factor != 0.0:
                for k in range(col, n + n_rhs):
                    mat[row, k] -= factor * mat[col, k]
    for r in range(n_rhs):
        c = n + r
        for row in range(n - 1, -1, -1):
            acc = mat[row, c]
            for k in range(row + 1, n):
                acc -= mat[row, k] * mat[k, c]
            mat[row, c] = acc / mat[row, row]
    return True


@jit
def rotate(c, s, x, y):
    """Vector (x, y) rotated by the angle whose cosine and sine are c, s."""
    return c * x - s * y, s * x + c * y


@jit
def deck_gravity(t, p):
    """Deck attitude (roll, pitch), rad, and gravity in the deck frame (gx, gy, gz), m/s^2, at time t."""
    g = p[L.P_GRAVITY]
    if p[L.P_DECK_MOTION] <= 0.5:
        return 0.0, 0.0, 0.0, 0.0, -g
    roll = sinusoid_sum(t, p[L.P_ROLL_A0 : L.P_ROLL_A0 + 3], p[L.P_ROLL_W0 : L.P_ROLL_W0 + 3],
                        p[L.P_ROLL_P0 : L.P_ROLL_P0 + 3])
    pitch = sinusoid_sum(t, p[L.P_PITCH_A0 : L.P_PITCH_A0 + 3], p[L.P_PITCH_W0 : L.P_PITCH_W0 + 3],
                         p[L.P_PITCH_P0 : L.P_PITCH_P0 + 3])
    gx, gy, gz = gravity_in_deck_frame(roll, pitch, g)
    return roll, pitch, gx, gy, gz


@jit
def probe_kinematics(y, p):
    """Probe position and velocity in the deck frame, m and m/s, and its arm R_P/H (deck axes), m."""
    c = math.cos(y[L.Y_PSI])
    s = math.sin(y[L.Y_PSI])
    rx, ry = rotate(c, s, p[L.P_PROBE_X], p[L.P_PROBE_Y])
    return (y[L.Y_X] + rx, y[L.Y_Y] + ry, y[L.Y_XD] - y[L.Y_PSID] * ry, y[L.Y_YD] + y[L.Y_PSID] * rx, rx, ry)


@jit
def claw_velocity(y, tau, ax, ay, p, u, s, probe_y, probe_vy):
    """Kinematic claw velocity, deck frame, m/s, at time tau into the step: the rate-limited command
    (or the float law laterally), stopped at the travel limits when moving outward."""
    vx = s[L.S_CLAW_VX] + ax * tau
    if u[L.U_FLOAT] > 0.5:
        vy = float_rate(y[L.Y_CLAW_Y], probe_y, probe_vy, p[L.P_FLOAT_TAU])
    else:
        vy = s[L.S_CLAW_VY] + ay * tau
    cx = y[L.Y_CLAW_X]
    cy = y[L.Y_CLAW_Y]
    if (cx >= p[L.P_RSD_X_MAX] and vx > 0.0) or (cx <= p[L.P_RSD_X_MIN] and vx < 0.0):
        vx = 0.0
    if (cy >= p[L.P_RSD_Y_MAX] and vy > 0.0) or (cy <= p[L.P_RSD_Y_MIN] and vy < 0.0):
        vy = 0.0
    return vx, vy


@jit
def probe_spring(dx, dy, p):
    """Spring part of the probe force (Eqs 32-35) for deflection (dx, dy) = R_RSD - R_P, deck frame."""
    return spring_force(dx, dy, p[L.P_PROBE_SOFT_X], p[L.P_PROBE_SOFT_Y], p[L.P_PROBE_CLEAR_X],
                        p[L.P_PROBE_CLEAR_Y], p[L.P_PROBE_STIFF_X], p[L.P_PROBE_STIFF_Y])


@jit
def derivatives(y, tau, ax, ay, p, tp, u, s, mat, dy, out, record):
    """State derivative dy = f(y) of the whole plant for one aircraft at time s[S_TIME] + tau.

    y: integrated state (layout Y_*); ax, ay: claw acceleration over the step, m/s^2; p: parameters;
    tp: per-tire properties; u: inputs; s: discrete state; mat: 6x8 workspace. With record true, every
    force and output quantity is written to `out` (layout O_*)."""
    psi = y[L.Y_PSI]
    gam = y[L.Y_GAMMA]
    xd = y[L.Y_XD]
    yd = y[L.Y_YD]
    psid = y[L.Y_PSID]
    gamd = y[L.Y_GAMMAD]
    wc = psid + gamd
    ch = math.cos(psi)
    sh = math.sin(psi)
    cc = math.cos(psi + gam)
    sc = math.sin(psi + gam)
    mh = p[L.P_MASS_H]
    mc = p[L.P_MASS_C]

    # Kinematics (B43, B44, B53, B54, C4, C5), pivot arms in the deck frame.
    rbh_x, rbh_y = rotate(ch, sh, p[L.P_R_BH_X], p[L.P_R_BH_Y])
    rbc_x, rbc_y = rotate(cc, sc, p[L.P_R_BC_X], p[L.P_R_BC_Y])
    b43 = -rbh_y + rbc_y
    b44 = rbc_y
    b53 = rbh_x - rbc_x
    b54 = -rbc_x
    c4 = -rbh_x * psid * psid + rbc_x * wc * wc
    c5 = -rbh_y * psid * psid + rbc_y * wc * wc
    vcx = xd - psid * rbh_y + wc * rbc_y  # castor c.m. velocity
    vcy = yd + psid * rbh_x - wc * rbc_x

    e1 = 0.0
    e2 = 0.0
    e3 = 0.0
    e4 = 0.0
    e5 = 0.0
    e6 = 0.0

    # Ship motion (ship_motion.py): the specific force at each body's c.m. (gravity rotated into the deck
    # frame less the deck point's acceleration), and the Euler moment of the ship's yaw acceleration; or the
    # legacy deck motion: the in-plane gravity of the deck's attitude alone, on both bodies.
    t = s[L.S_TIME] + tau
    heave = 0.0
    if p[L.P_SHIP_MOTION] > 0.5:
        kin = cached_kinematics(t, p, s)
        roll, pitch, heave = kin[0], kin[1], kin[15]
        ox, oy, oz = p[L.P_MOTION_CENTRE_X], p[L.P_MOTION_CENTRE_Y], p[L.P_MOTION_CENTRE_Z]
        gx, gy, gz = specific_force(kin, y[L.Y_X] - ox, y[L.Y_Y] - oy, p[L.P_CM_HEIGHT] - oz, xd, yd)
        cx = y[L.Y_X] + rbh_x - rbc_x  # the castor's c.m. (the pivot less R_B/C), at deck level
        cy = y[L.Y_Y] + rbh_y - rbc_y
        gcx, gcy, _gcz = specific_force(kin, cx - ox, cy - oy, -oz, vcx, vcy)
        e1 += mh * gx
        e2 += mh * gy
        e3 -= p[L.P_INERTIA_H] * kin[8]
        e4 += mc * gcx
        e5 += mc * gcy
        e6 -= p[L.P_INERTIA_C] * kin[8]
    else:
        roll, pitch, gx, gy, gz = deck_gravity(t, p)
        e1 += mh * gx
        e2 += mh * gy
        e4 += mc * gx
        e5 += mc * gy

    # Probe (32)-(36) and the RSD claw.
    px, py, pvx, pvy, rpx, rpy = probe_kinematics(y, p)
    fpx = 0.0
    fpy = 0.0
    force = -1.0  # |F_P| once known (the unclipped magnitude is reused bit for bit: it is the same hypot)
    limited = 0.0
    if u[L.U_PROBE_FORCE_MODE] > 0.5:
        fpx = u[L.U_PROBE_FX]
        fpy = u[L.U_PROBE_FY]
        dy[L.Y_CLAW_X] = 0.0
        dy[L.Y_CLAW_Y] = 0.0
    else:
        vclx, vcly = claw_velocity(y, tau, ax, ay, p, u, s, py, pvy)
        if p[L.P_ENABLE_PROBE] > 0.5:
            dx = y[L.Y_CLAW_X] - px
            dyy = y[L.Y_CLAW_Y] - py
            fsx, fsy, fs = probe_spring(dx, dyy, p)
            fmax = p[L.P_RSD_FORCE_MAX]
            if fs >= fmax * (1.0 - YIELD_TOLERANCE):
                # The claw yields: it cannot push the deflection, hence the force, further.
                nrm = math.hypot(dx, dyy)
                nx = dx / nrm
                ny = dyy / nrm
                radial = (vclx - pvx) * nx + (vcly - pvy) * ny
                if radial > 0.0:
                    vclx -= radial * nx
                    vcly -= radial * ny
                limited = 1.0
            fcx, fcy = damping_force(vclx - pvx, vcly - pvy, p[L.P_PROBE_DAMP_X], p[L.P_PROBE_DAMP_Y])
            fpx = fsx + fcx
            fpy = fsy + fcy
            mag = math.hypot(fpx, fpy)
            if mag > fmax:
                fpx *= fmax / mag
                fpy *= fmax / mag
                limited = 1.0
            else:
                force = mag
        dy[L.Y_CLAW_X] = vclx
        dy[L.Y_CLAW_Y] = vcly
    if tau == 0.0:
        # at a physics step's start state (RK4's first stage) and at the recorded end state: the running
        # peak over a control step's physics steps, which its end value alone would miss
        if force < 0.0:
            force = math.hypot(fpx, fpy)
        out[L.O_PEAK_PROBE_FORCE] = max(out[L.O_PEAK_PROBE_FORCE], force)
    e1 += fpx
    e2 += fpy
    e3 += rpx * fpy - rpy * fpx

    # Tail probe engaged in the deck track: lateral spring-damper to the track line.
    ftp = 0.0
    if u[L.U_TAIL_PROBE] > 0.5:
        rtx, rty = rotate(ch, sh, p[L.P_TAIL_PROBE_X], p[L.P_TAIL_PROBE_Y])
        ftp = tail_probe_force(y[L.Y_Y] + rty, yd + psid * rtx, p[L.P_TAIL_PROBE_K], p[L.P_TAIL_PROBE_C])
        e2 += ftp
        e3 += rtx * ftp

    # Drag (37)-(39): air velocity relative to the aircraft, helicopter frame.
    fdx = 0.0
    fdy = 0.0
    if p[L.P_ENABLE_DRAG] > 0.5:
        wind_x, wind_y = true_wind(t, u)
        fade = disturbance_envelope(t, p)[0]
        shelter = 1.0
        if p[L.P_HANGAR_SHELTER] > 0.5:
            shelter = hangar_shelter(y[L.Y_X], psi, p[L.P_OUTLINE_NOSE], p[L.P_OUTLINE_TAIL], p[L.P_HANGAR_DOOR_X])
        wax = shelter * (fade * wind_x - p[L.P_SHIP_VX]) - xd
        way = shelter * (fade * wind_y - p[L.P_SHIP_VY]) - yd
        fdx = drag_force(ch * wax + sh * way, p[L.P_AIR_DENSITY], p[L.P_DRAG_AREA_X])
        fdy = drag_force(-sh * wax + ch * way, p[L.P_AIR_DENSITY], p[L.P_DRAG_AREA_Y])
        gfx, gfy = rotate(ch, sh, fdx, fdy)
        e1 += gfx
        e2 += gfy
        e3 += -p[L.P_CPX_Y] * fdx + p[L.P_CPY_X] * fdy

    # Tires (16)-(31), (42), kingpin force (14).
    mu = p[L.P_MU]
    tires_on = p[L.P_ENABLE_TIRES] > 0.5
    for i in range(int(p[L.P_N_TIRES])):
        base = L.P_TIRE0 + i * L.TIRE_STRIDE
        on_castor = p[base + L.TIRE_BODY] > 0.5
        if on_castor:
            hc = cc
            hs = sc
            rx, ry = rotate(cc, sc, p[base + L.TIRE_X], p[base + L.TIRE_Y])
            vx = vcx - wc * ry
            vy = vcy + wc * rx
        else:
            hc = ch
            hs = sh
            rx, ry = rotate(ch, sh, p[base + L.TIRE_X], p[base + L.TIRE_Y])
            vx = xd - psid * ry
            vy = yd + psid * rx
        ut = hc * vx + hs * vy
        vt = -hs * vx + hc * vy
        load = tp[i, L.T_LOAD]
        k = tp[i, L.T_STIFFNESS]
        d = y[L.Y_TIRE_D + i]
        z = y[L.Y_TIRE_Z + i]
        ddot = 0.0
        zdot = 0.0
        ftx = 0.0
        fty = 0.0
        if tires_on:
            ddot = lateral_deflection_rate(d, ut, vt, k, tp[i, L.T_LU], tp[i, L.T_CORNERING],
                                           load, mu)
            fty = lateral_force(k, d, p[base + L.TIRE_DAMPING], ddot, load, mu)
            extra = side_load_resistance(int(p[L.P_SIDE_LOAD_MODEL]), k * d, p[L.P_AXLE_FRICTION], p[L.P_AXLE_RADIUS],
                                         p[base + L.TIRE_WIDTH], p[L.P_SIDE_LOAD_COEFFICIENT],
                                         tp[i, L.T_CORNERING])
            level = rolling_resistance_level(load, p[L.P_MU_RR], extra)
            stiffness = p[base + L.TIRE_RR_STIFFNESS]
            zdot = rolling_deflection_rate(z, ut, level, stiffness)
            ftx = rolling_resistance(z, ut, level, stiffness, p[base + L.TIRE_RR_DAMPING])
            if on_castor and p[L.P_KINGPIN_INCLINATION] != 0.0:
                fty += kingpin_straightening_force(load, p[L.P_KINGPIN_INCLINATION], gam)
        dy[L.Y_TIRE_D + i] = ddot
        dy[L.Y_TIRE_Z + i] = zdot
        gfx, gfy = rotate(hc, hs, ftx, fty)
        if on_castor:
            e4 += gfx
            e5 += gfy
            e6 += rx * gfy - ry * gfx
        else:
            e1 += gfx
            e2 += gfy
            e3 += rx * gfy - ry * gfx
        if record:
            o = L.O_TIRE0 + i * L.TO_STRIDE
            out[o + L.TO_FZ] = load
            out[o + L.TO_FX] = ftx
            out[o + L.TO_FY] = fty
            out[o + L.TO_D] = d
            out[o + L.TO_DRATE] = ddot
            out[o + L.TO_SLIP] = reported_slip_angle(ut, vt)
            out[o + L.TO_SLIDING] = 1.0 if (tires_on and abs(k * d) >= mu * load * (1.0 - 1e-9)) else 0.0
            out[o + L.TO_Z] = z

    # The corrected 6x6 system (10), right-hand side E, and the M_B column (unit moment) for the friction.
    locked = s[L.S_LOCK_ENGAGED] > 0.5
    ih = p[L.P_INERTIA_H]
    ic = p[L.P_INERTIA_C]
    for r in range(6):
        for col in range(8):
            mat[r, col] = 0.0
    mat[0, 0] = mh
    mat[0, 4] = -1.0
    mat[1, 1] = mh
    mat[1, 5] = -1.0
    mat[2, 2] = ih
    mat[2, 4] = rbh_y
    mat[2, 5] = -rbh_x
    mat[3, 0] = mc
    mat[3, 2] = mc * b43
    mat[3, 4] = 1.0
    mat[4, 1] = mc
    mat[4, 2] = mc * b53
    mat[4, 5] = 1.0
    mat[5, 2] = ic
    mat[5, 4] = -rbc_y
    mat[5, 5] = rbc_x
    mat[0, 6] = e1
    mat[1, 6] = e2
    mat[2, 6] = e3
    mat[3, 6] = e4 - mc * c4
    mat[4, 6] = e5 - mc * c5
    mat[5, 6] = e6
    if locked:
        # q4'' = 0; column 4 carries the unknown joint moment M_B (+M_B on H in row 3, -M_B on C in row 6).
        mat[2, 3] = -1.0
        mat[5, 3] = 1.0
        solve_augmented(mat, 6, 1)
        qdd_x = mat[0, 6]
        qdd_y = mat[1, 6]
        qdd_psi = mat[2, 6]
        qdd_gam = 0.0
        moment = mat[3, 6]
        fbx = mat[4, 6]
        fby = mat[5, 6]
    else:
        mat[3, 3] = mc * b44
        mat[4, 3] = mc * b54
        mat[5, 3] = ic
        mat[2, 7] = 1.0
        mat[5, 7] = -1.0
        solve_augmented(mat, 6, 2)
        gain = 0.0
        if p[L.P_ENABLE_JOINT_FRICTION] > 0.5:
            gain = coulomb_friction_gain(gamd, p[L.P_JOINT_FRICTION], p[L.P_KINGPIN_RADIUS], p[L.P_JOINT_SMOOTHING])
        viscous = viscous_torque(gamd, p[L.P_JOINT_DAMPING], p[L.P_KINGPIN_RADIUS])
        moment = friction_moment(gain, viscous, mat[4, 6], mat[5, 6], mat[4, 7], mat[5, 7])
        qdd_x = mat[0, 6] + moment * mat[0, 7]
        qdd_y = mat[1, 6] + moment * mat[1, 7]
        qdd_psi = mat[2, 6] + moment * mat[2, 7]
        qdd_gam = mat[3, 6] + moment * mat[3, 7]
        fbx = mat[4, 6] + moment * mat[4, 7]
        fby = mat[5, 6] + moment * mat[5, 7]

    dy[L.Y_X] = xd
    dy[L.Y_Y] = yd
    dy[L.Y_PSI] = psid
    dy[L.Y_GAMMA] = 0.0 if locked else gamd
    dy[L.Y_XD] = qdd_x
    dy[L.Y_YD] = qdd_y
    dy[L.Y_PSID] = qdd_psi
    dy[L.Y_GAMMAD] = qdd_gam

    if record:
        out[L.O_PROBE_FX] = fpx
        out[L.O_PROBE_FY] = fpy
        out[L.O_PROBE_FX_H] = ch * fpx + sh * fpy
        out[L.O_PROBE_FY_H] = -sh * fpx + ch * fpy
        out[L.O_PROBE_DX] = y[L.Y_CLAW_X] - px
        out[L.O_PROBE_DY] = y[L.Y_CLAW_Y] - py
        out[L.O_PROBE_X] = px
        out[L.O_PROBE_Y] = py
        out[L.O_PROBE_FORCE] = force if force >= 0.0 else math.hypot(fpx, fpy)
        out[L.O_JOINT_FX] = fbx
        out[L.O_JOINT_FY] = fby
        out[L.O_JOINT_MOMENT] = moment
        side = abs(moment) / p[L.P_CASTOR_TRAIL] if (locked and p[L.P_CASTOR_TRAIL] > 0.0) else 0.0
        out[L.O_LOCK_SIDE_LOAD] = side
        out[L.O_DRAG_X_H] = fdx
        out[L.O_DRAG_Y_H] = fdy
        out[L.O_TAIL_PROBE_FY] = ftp
        out[L.O_QDD_X] = qdd_x
        out[L.O_QDD_Y] = qdd_y
        out[L.O_QDD_PSI] = qdd_psi
        out[L.O_QDD_GAMMA] = qdd_gam
        out[L.O_CLAW_VX] = dy[L.Y_CLAW_X]
        out[L.O_CLAW_VY] = dy[L.Y_CLAW_Y]
        out[L.O_FORCE_LIMITED] = max(out[L.O_FORCE_LIMITED], limited)
        if side > p[L.P_LOCK_SIDE_LOAD_LIMIT]:
            out[L.O_LOCK_OVERLOAD] = 1.0
        out[L.O_ROLL] = roll
        out[L.O_PITCH] = pitch
        out[L.O_HEAVE] = heave
        out[L.O_SPECIFIC_FX_H] = ch * gx + sh * gy
        out[L.O_SPECIFIC_FY_H] = -sh * gx + ch * gy
        out[L.O_SPECIFIC_FZ] = gz
