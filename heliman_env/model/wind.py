"""Wind over the deck (beyond the paper, which gives the drag of Eqs 37-39 for a steady wind): a mean true
wind plus gusts, each deck axis a sum of up to GUST_COMPONENTS sinusoids with its own phases.

The true wind is an input of the plant (deck frame, m/s), held until changed, like the RSD commands; the
gusts are evaluated inside the integration at every stage time, as the deck motion is, so the drag sees a
continuous wind whatever the control period. Drag (aero.py) uses the apparent wind: this true wind minus
the ship's velocity. The statistics of the mean wind and of the gusts (speed ranges, periods) belong to
the benchmark conditions (heliman_env/data/conditions.toml), not to the plant.
"""

from __future__ import annotations

import math

from . import layout as L
from ._jit import jit


@jit
def true_wind(t, u):
    """True wind (x, y), deck frame, m/s, at time t, s, for input row u: the mean wind U_WIND_* plus, with
    U_GUSTS set, sum_k A_k sin(omega_k t + phase_k) on each axis (amplitudes and frequencies shared by the
    two axes, phases their own)."""
    wx = u[L.U_WIND_X]
    wy = u[L.U_WIND_Y]
    if u[L.U_GUSTS] <= 0.5:
        return wx, wy
    gx = 0.0
    gy = 0.0
    for k in range(L.GUST_COMPONENTS):
        a = u[L.U_GUST_A + k]
        w = u[L.U_GUST_W + k]
        gx += a * math.sin(w * t + u[L.U_GUST_PX + k])
        gy += a * math.sin(w * t + u[L.U_GUST_PY + k])
    return wx + gx, wy + gy


@jit
def disturbance_envelope(t, p):
    """(e, e', e'') of the envelope that fades the wind, its gusts and the ship's motion in over the env
    times [P_FADE_T0, P_FADE_T1], s (the episode's pre-roll, envs/core.py): the quintic smootherstep
    e = x^3 (10 - 15 x + 6 x^2), x = (t - t0) / (t1 - t0), whose first two derivatives vanish at both ends,
    so the faded motion has a continuous acceleration. (1, 0, 0) when no fade is set."""
    if p[L.P_FADE] <= 0.5:
        return 1.0, 0.0, 0.0
    t0 = p[L.P_FADE_T0]
    span = p[L.P_FADE_T1] - t0
    if t <= t0:
        return 0.0, 0.0, 0.0
    if t >= t0 + span:
        return 1.0, 0.0, 0.0
    x = (t - t0) / span
    e = x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
    de = 30.0 * x * x * (1.0 - x) * (1.0 - x) / span
    dde = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (span * span)
    return e, de, dde
