"""The plant's measurement vector: the named quantities that tasks, controllers, recorders and views read.

After every step (and reset) the compiled step fills one row per aircraft of `Plant.readout`, SI units,
from the state, the outputs of the force evaluation and the inputs; `MEASUREMENTS` names each column with
its unit and meaning. This is the model's public reading: nothing outside the model needs the storage
layout of layout.py. Its columns are module constants named after the measurements (`readout.PROBE_Y`),
for compiled readers. Per-tire columns come last, `SIDE_FORCE_RATIO + k` and `SLIDING + k` for k = 0 ..
MAX_TIRES - 1 (the plant's tire order; unused tires read 0).
"""

from __future__ import annotations

import math

from . import layout as L
from ._jit import jit
from .castor import wrap_angle
from .wind import true_wind

MEASUREMENTS = L.MEASUREMENTS
# Column indices by measurement name, upper case (readout.PROBE_Y ...): compile-time constants for the
# kernels of the task layer, which read `plant.readout` rows through them.
for _k, _m in enumerate(MEASUREMENTS):
    globals()[_m[0].upper()] = _k
SIDE_FORCE_RATIO = L.R_SIDE_FORCE_RATIO  # MAX_TIRES columns from here: signed F_y / (mu F_z) per tire
SLIDING = L.R_SLIDING  # MAX_TIRES columns from here: 1 where the tire is at its friction limit
NR = L.NR


def column_names(tire_names: tuple[str, ...] | list[str]) -> list[str]:
    """Names of every readout column for a plant with these tires (unused tire slots as tire<k>)."""
    tires = [*tire_names, *(f"tire{k}" for k in range(len(tire_names), L.MAX_TIRES))]
    return [*(m[0] for m in MEASUREMENTS), *(f"side_force_ratio_{t}" for t in tires), *(f"sliding_{t}" for t in tires)]


def column(name: str) -> int:
    """The readout column index of a scalar measurement (ValueError naming the allowed ones)."""
    for k, m in enumerate(MEASUREMENTS):
        if m[0] == name:
            return k
    raise ValueError(f"unknown measurement {name!r}: allowed {[m[0] for m in MEASUREMENTS]}")


@jit
def fill_readout(s, p, u, out, r):
    """Fill readout row r from state row s (integrated and discrete parts), parameters p, inputs u and the
    outputs `out` of the last force evaluation (all layout rows of one aircraft)."""
    psi = s[L.Y_PSI]
    c = math.cos(psi)
    sn = math.sin(psi)
    xd = s[L.Y_XD]
    yd = s[L.Y_YD]
    r[L.R_TIME] = s[L.S_TIME]
    r[L.R_X] = s[L.Y_X]
    r[L.R_Y] = s[L.Y_Y]
    r[L.R_HEADING] = psi
    r[L.R_CASTOR_ANGLE] = wrap_angle(s[L.Y_GAMMA])
    r[L.R_VX] = xd
    r[L.R_VY] = yd
    r[L.R_FORWARD_SPEED] = c * xd + sn * yd
    r[L.R_SIDE_SPEED] = -sn * xd + c * yd
    r[L.R_SPEED] = math.hypot(xd, yd)
    r[L.R_YAW_RATE] = s[L.Y_PSID]
    r[L.R_CASTOR_RATE] = s[L.Y_GAMMAD]
    r[L.R_PROBE_X] = out[L.O_PROBE_X]
    r[L.R_PROBE_Y] = out[L.O_PROBE_Y]
    # main axle: the mean of the main (helicopter-body) tires' positions, rotated into the deck frame
    mx = 0.0
    my = 0.0
    n_main = 0
    for k in range(int(p[L.P_N_TIRES])):
        b = L.P_TIRE0 + k * L.TIRE_STRIDE
        if p[b + L.TIRE_BODY] < 0.5:
            mx += p[b + L.TIRE_X]
            my += p[b + L.TIRE_Y]
            n_main += 1
    if n_main > 0:
        mx /= n_main
        my /= n_main
    r[L.R_MAIN_AXLE_X] = s[L.Y_X] + c * mx - sn * my
    r[L.R_MAIN_AXLE_Y] = s[L.Y_Y] + sn * mx + c * my
    r[L.R_PROBE_DX] = out[L.O_PROBE_DX]
    r[L.R_PROBE_DY] = out[L.O_PROBE_DY]
    r[L.R_PROBE_FX] = out[L.O_PROBE_FX]
    r[L.R_PROBE_FY] = out[L.O_PROBE_FY]
    r[L.R_PROBE_FX_H] = out[L.O_PROBE_FX_H]
    r[L.R_PROBE_FY_H] = out[L.O_PROBE_FY_H]
    r[L.R_PROBE_FORCE] = out[L.O_PROBE_FORCE]
    r[L.R_PEAK_PROBE_FORCE] = out[L.O_PEAK_PROBE_FORCE]
    r[L.R_CLAW_X] = s[L.Y_CLAW_X]
    r[L.R_CLAW_Y] = s[L.Y_CLAW_Y]
    r[L.R_CLAW_VX] = out[L.O_CLAW_VX]
    r[L.R_CLAW_VY] = out[L.O_CLAW_VY]
    mode = int(s[L.S_MODE])
    locked = s[L.S_LOCK_ENGAGED] > 0.5
    r[L.R_CASTOR_MODE] = mode
    r[L.R_CASTOR_LOCKED] = 1.0 if locked else 0.0
    r[L.R_LOCK_ARMED] = 1.0 if (mode > 0 and not locked) else 0.0
    r[L.R_FLOAT] = 1.0 if u[L.U_FLOAT] > 0.5 else 0.0
    wx, wy = true_wind(s[L.S_TIME], u)
    wax = wx - p[L.P_SHIP_VX]
    way = wy - p[L.P_SHIP_VY]
    r[L.R_WIND_X_H] = c * wax + sn * way
    r[L.R_WIND_Y_H] = -sn * wax + c * way
    r[L.R_ROLL] = out[L.O_ROLL]
    r[L.R_PITCH] = out[L.O_PITCH]
    r[L.R_HEAVE] = out[L.O_HEAVE]
    r[L.R_SPECIFIC_FORCE_X_H] = out[L.O_SPECIFIC_FX_H]
    r[L.R_SPECIFIC_FORCE_Y_H] = out[L.O_SPECIFIC_FY_H]
    r[L.R_SPECIFIC_FORCE_Z] = out[L.O_SPECIFIC_FZ]
    r[L.R_CLEARANCE] = out[L.O_CLEARANCE]
    r[L.R_CLEARANCE_OBSTACLE] = out[L.O_CLEARANCE_OBSTACLE]
    r[L.R_FORCE_LIMITED] = out[L.O_FORCE_LIMITED]
    r[L.R_TRAVEL_LIMIT_HIT] = 1.0 if (out[L.O_TRAVEL_HIT_X] > 0.5 or out[L.O_TRAVEL_HIT_Y] > 0.5) else 0.0
    r[L.R_LOCK_OVERLOAD] = out[L.O_LOCK_OVERLOAD]
    r[L.R_LOCK_SIDE_LOAD] = out[L.O_LOCK_SIDE_LOAD]
    mu = p[L.P_MU]
    max_ratio = 0.0
    n_sliding = 0
    n_tires = int(p[L.P_N_TIRES])
    for k in range(L.MAX_TIRES):
        ratio = 0.0
        sliding = 0.0
        if k < n_tires:
            b = L.O_TIRE0 + k * L.TO_STRIDE
            ratio = out[b + L.TO_FY] / (mu * out[b + L.TO_FZ])
            max_ratio = max(max_ratio, abs(ratio))
            if out[b + L.TO_SLIDING] > 0.5:
                sliding = 1.0
                n_sliding += 1
        r[L.R_SIDE_FORCE_RATIO + k] = ratio
        r[L.R_SLIDING + k] = sliding
    r[L.R_MAX_SIDE_FORCE_RATIO] = max_ratio
    r[L.R_TIRES_SLIDING] = n_sliding
    finite = 1.0
    for j in range(L.NY):
        if not math.isfinite(s[j]):
            finite = 0.0
    r[L.R_FINITE] = finite
