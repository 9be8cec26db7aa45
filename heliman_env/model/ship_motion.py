"""Ship motion (beyond the paper, which holds the deck still): the rigid-body motion of the ship under the
flight deck, and the specific force it puts on a body standing on the deck.

The deck frame g is fixed to the ship. The ship moves about its motion centre O (deck-frame position
`motion_centre`, m: for a frigate near the waterline at midships, well forward of and below the flight
deck) with six degrees of freedom: O's displacement (surge x_s, sway y_s, heave z_s, m, in level axes
that follow the ship's mean heading) and the ship's attitude (roll phi about x, positive port side up;
pitch theta about y, positive bow, the hangar end, down; yaw psi_s about z), deck to world

    R = R_z(psi_s) R_y(theta) R_x(phi).

A body at deck-frame position d from O, moving at v over the deck, sees the specific force (force per unit
mass that the deck and the aircraft's own supports must balance; gravity included)

    f = R^T g - R^T a_O - alpha x d - omega x (omega x d) - 2 omega x v,

g = (0, 0, -g) the world gravity, a_O O's acceleration, omega and alpha the ship's angular velocity and
acceleration in the deck frame (ZYX Euler kinematics from the attitude and its rates). In the plane of
the deck f acts on both bodies at their centres of mass (the castor's too); normal to it, it carries the
tire loads (integrator.update_tire_loads, with the in-plane part at the c.m. height); the ship's yaw
acceleration adds the Euler moment -I alpha_z to each body. A held aircraft on a deck h above the roll
axis under roll phi = A sin(W t) so carries m (g sin phi - h phi'') to the side: (1 + W^2 h / g) times the
static load at the roll extremes, 17 to 38 % more for h = 6 m at 12 to 8 s roll periods.

Every motion is a sum of harmonic components sharing their frequencies across the six degrees of freedom:

    q_k(t) = sum_i a_ki cos(w_i t') + b_ki sin(w_i t'),   t' = t + t_0,

with analytic rates and accelerations. Three sources give the components (Python side, below): sums of
sinusoids per degree of freedom (`from_sinusoids`); a sea spectrum through the ship's response amplitude
operators (`from_spectrum`: JONSWAP waves of a sea state, unidirectional from a heading, at a ship speed,
through the parametric RAOs of `ShipParticulars`, an estimate stated in docs/model.md); or a recorded
time series (`from_record`: its cosine series up to a cut-off frequency). The legacy deck motion of the
v1 tasks (deck_motion.py: attitude only, no inertial loads) is kept beside it for their reproducibility.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import layout as L
from ._jit import jit
from .wind import disturbance_envelope

DOF = ("surge", "sway", "heave", "roll", "pitch", "yaw")
SURGE, SWAY, HEAVE, ROLL, PITCH, YAW = range(6)
MAX_COMPONENTS = L.MAX_SHIP_COMPONENTS
"""Harmonic components a motion may have (the plant's parameter row holds them)."""
COMPONENT_STRIDE = L.SHIP_COMPONENT_STRIDE  # w, then (a, b) for each of the six degrees of freedom


@jit
def ship_kinematics(t, p):
    """The ship's attitude (phi, theta, psi_s), rad, its angular velocity and acceleration (omega, alpha),
    deck frame, rad/s and rad/s^2, the motion centre's acceleration, deck frame, m/s^2, gravity in the deck
    frame (gx, gy, gz) and the heave, m: 16 floats at time t of parameter row p, the motion faded in by the
    disturbance envelope (wind.disturbance_envelope)."""
    tt = t + p[L.P_SHIP_T0]
    # scalar accumulators (no array is allocated in the step): position, rate, acceleration per freedom
    x0 = x1 = x2 = x3 = x4 = x5 = 0.0
    v0 = v1 = v2 = v3 = v4 = v5 = 0.0
    c0 = c1 = c2 = c3 = c4 = c5 = 0.0
    for c in range(int(p[L.P_SHIP_NC])):
        base = L.P_SHIP_C0 + c * COMPONENT_STRIDE
        w = p[base]
        cs = math.cos(w * tt)
        sn = math.sin(w * tt)
        ww = w * w
        a, b = p[base + 1], p[base + 2]
        x0 += a * cs + b * sn
        v0 += w * (b * cs - a * sn)
        c0 -= ww * (a * cs + b * sn)
        a, b = p[base + 3], p[base + 4]
        x1 += a * cs + b * sn
        v1 += w * (b * cs - a * sn)
        c1 -= ww * (a * cs + b * sn)
        a, b = p[base + 5], p[base + 6]
        x2 += a * cs + b * sn
        v2 += w * (b * cs - a * sn)
        c2 -= ww * (a * cs + b * sn)
        a, b = p[base + 7], p[base + 8]
        x3 += a * cs + b * sn
        v3 += w * (b * cs - a * sn)
        c3 -= ww * (a * cs + b * sn)
        a, b = p[base + 9], p[base + 10]
        x4 += a * cs + b * sn
        v4 += w * (b * cs - a * sn)
        c4 -= ww * (a * cs + b * sn)
        a, b = p[base + 11], p[base + 12]
        x5 += a * cs + b * sn
        v5 += w * (b * cs - a * sn)
        c5 -= ww * (a * cs + b * sn)
    e, de, dde = disturbance_envelope(t, p)
    if e != 1.0 or de != 0.0 or dde != 0.0:  # faded in: q e, q' e + q e', q'' e + 2 q' e' + q e''
        c0 = c0 * e + 2.0 * v0 * de + x0 * dde
        c1 = c1 * e + 2.0 * v1 * de + x1 * dde
        c2 = c2 * e + 2.0 * v2 * de + x2 * dde
        c3 = c3 * e + 2.0 * v3 * de + x3 * dde
        c4 = c4 * e + 2.0 * v4 * de + x4 * dde
        c5 = c5 * e + 2.0 * v5 * de + x5 * dde
        v3, v4, v5 = v3 * e + x3 * de, v4 * e + x4 * de, v5 * e + x5 * de
        x2, x3, x4, x5 = x2 * e, x3 * e, x4 * e, x5 * e
    return attitude_kinematics(x3, x4, x5, v3, v4, v5, c3, c4, c5, c0, c1, c2, x2, p[L.P_GRAVITY])


@jit
def cached_kinematics(t, p, s):
    """ship_kinematics(t, p), kept in the state row s (layout S_SHIP_*) and read back when asked again for the
    same time: the plant's RK4 step reads the ship at its start, twice at its middle and at its end, and the
    tire loads at its start (the same values bit for bit: one evaluation per distinct time)."""
    if s[L.S_SHIP_VALID] > 0.5 and s[L.S_SHIP_TIME] == t:
        c = L.S_SHIP_K0
        return (s[c], s[c + 1], s[c + 2], s[c + 3], s[c + 4], s[c + 5], s[c + 6], s[c + 7], s[c + 8], s[c + 9],
                s[c + 10], s[c + 11], s[c + 12], s[c + 13], s[c + 14], s[c + 15])
    k = ship_kinematics(t, p)
    for i in range(L.SHIP_KINEMATICS):
        s[L.S_SHIP_K0 + i] = k[i]
    s[L.S_SHIP_TIME] = t
    s[L.S_SHIP_VALID] = 1.0
    return k


@jit
def attitude_kinematics(phi, theta, psi, dphi, dtheta, dpsi, ddphi, ddtheta, ddpsi, surge_acc, sway_acc,
                        heave_acc, heave, g):
    """ship_kinematics' 16 floats from the attitude, its rates and accelerations, the motion centre's
    acceleration in level axes (surge, sway, heave), m/s^2, and the heave, m."""
    sp, cp = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    # ZYX Euler kinematics in the body (deck) frame, and their time derivatives
    wx = dphi - dpsi * st
    wy = dtheta * cp + dpsi * ct * sp
    wz = -dtheta * sp + dpsi * ct * cp
    ax_ = ddphi - ddpsi * st - dpsi * dtheta * ct
    ay_ = (ddtheta * cp - dtheta * dphi * sp + ddpsi * ct * sp - dpsi * dtheta * st * sp
           + dpsi * dphi * ct * cp)
    az_ = (-ddtheta * sp - dtheta * dphi * cp + ddpsi * ct * cp - dpsi * dtheta * st * cp
           - dpsi * dphi * ct * sp)
    # the motion centre's acceleration, in the level axes of the ship's mean heading, into the deck frame:
    # R^T a = R_x^T R_y^T R_z^T a
    sy, cy = math.sin(psi), math.cos(psi)
    a3 = heave_acc
    b1 = cy * surge_acc + sy * sway_acc  # R_z^T
    b2 = -sy * surge_acc + cy * sway_acc
    c1 = ct * b1 - st * a3  # R_y^T
    c3 = st * b1 + ct * a3
    d2 = cp * b2 + sp * c3  # R_x^T
    d3 = -sp * b2 + cp * c3
    return (phi, theta, psi, wx, wy, wz, ax_, ay_, az_, c1, d2, d3, g * st, -g * ct * sp, -g * ct * cp, heave)


@jit
def specific_force(k, dx, dy, dz, vx, vy):
    """The specific force f = R^T g - R^T a_O - alpha x d - omega x (omega x d) - 2 omega x v, deck frame,
    m/s^2 (module docstring), of ship kinematics k (ship_kinematics) at the deck-frame position d from the
    motion centre, for a body moving at (vx, vy, 0) over the deck."""
    wx, wy, wz = k[3], k[4], k[5]
    ax_, ay_, az_ = k[6], k[7], k[8]
    # alpha x d
    e1 = ay_ * dz - az_ * dy
    e2 = az_ * dx - ax_ * dz
    e3 = ax_ * dy - ay_ * dx
    # omega x (omega x d)
    u1 = wy * dz - wz * dy
    u2 = wz * dx - wx * dz
    u3 = wx * dy - wy * dx
    c1 = wy * u3 - wz * u2
    c2 = wz * u1 - wx * u3
    c3 = wx * u2 - wy * u1
    # 2 omega x v
    r1 = -2.0 * wz * vy
    r2 = 2.0 * wz * vx
    r3 = 2.0 * (wx * vy - wy * vx)
    return (k[12] - k[9] - e1 - c1 - r1, k[13] - k[10] - e2 - c2 - r2, k[14] - k[11] - e3 - c3 - r3)


# ---- the sources of a motion (Python) --------------------------------------------------------------------


@dataclass(frozen=True)
class ShipMotion:
    """Harmonic components (module docstring): frequencies w (K,), rad/s, coefficients (K, 6, 2) of
    cos and sin per degree of freedom (m for surge, sway, heave; rad for roll, pitch, yaw), and the time
    offset t_0, s, at which the plant's t = 0 reads the motion."""

    frequencies: np.ndarray
    coefficients: np.ndarray
    time_offset: float = 0.0
    source: str = "sinusoids"

    def __post_init__(self) -> None:
        w = np.asarray(self.frequencies, dtype=float).reshape(-1)
        c = np.asarray(self.coefficients, dtype=float).reshape(-1, 6, 2)
        if w.shape[0] != c.shape[0]:
            raise ValueError(f"ship motion: {w.shape[0]} frequencies for {c.shape[0]} components")
        if w.shape[0] > MAX_COMPONENTS:
            raise ValueError(f"ship motion: {w.shape[0]} components, at most {MAX_COMPONENTS}")
        if not (np.isfinite(w).all() and np.isfinite(c).all() and math.isfinite(self.time_offset)):
            raise ValueError("ship motion: frequencies, coefficients and time offset must be finite")
        if (w < 0).any():
            raise ValueError("ship motion: frequencies must be >= 0 rad/s")
        object.__setattr__(self, "frequencies", w)
        object.__setattr__(self, "coefficients", c)

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q', q'') of the six degrees of freedom at times t, each (len(t), 6): for plots and checks."""
        tt = np.asarray(t, dtype=float).reshape(-1, 1) + self.time_offset
        wt = tt * self.frequencies.reshape(1, -1)
        cs, sn = np.cos(wt), np.sin(wt)
        a, b = self.coefficients[:, :, 0], self.coefficients[:, :, 1]
        w = self.frequencies.reshape(-1, 1)
        return cs @ a + sn @ b, cs @ (w * b) - sn @ (w * a), -(cs @ (w * w * a) + sn @ (w * w * b))

    def parameter_row(self) -> dict[int, float]:
        """The plant parameter row's entries (layout P_SHIP_*) of this motion."""
        out = {L.P_SHIP_MOTION: 1.0, L.P_SHIP_NC: float(len(self.frequencies)), L.P_SHIP_T0: self.time_offset}
        for c, w in enumerate(self.frequencies):
            base = L.P_SHIP_C0 + c * COMPONENT_STRIDE
            out[base] = float(w)
            for k in range(6):
                out[base + 1 + 2 * k] = float(self.coefficients[c, k, 0])
                out[base + 2 + 2 * k] = float(self.coefficients[c, k, 1])
        return out


def from_sinusoids(**motions: tuple[tuple[float, float, float], ...]) -> ShipMotion:
    """Sums of sinusoids per degree of freedom: `roll=((amplitude, period_s, phase), ...)` (amplitude in rad
    for roll, pitch, yaw, m for surge, sway, heave; phase rad): q = A sin(2 pi t / T + phase)."""
    unknown = sorted(set(motions) - set(DOF))
    if unknown:
        raise ValueError(f"ship motion: unknown degree of freedom {unknown[0]!r}, allowed {list(DOF)}")
    freqs, coefs = [], []
    for name, parts in motions.items():
        k = DOF.index(name)
        for amplitude, period, phase in parts:
            if not (period > 0 and math.isfinite(period)):
                raise ValueError(f"ship motion: {name} period {period!r} must be a positive number of seconds")
            c = np.zeros((6, 2))
            # A sin(w t + p) = A sin p cos(w t) + A cos p sin(w t)
            c[k] = (amplitude * math.sin(phase), amplitude * math.cos(phase))
            freqs.append(2.0 * math.pi / period)
            coefs.append(c)
    return ShipMotion(np.array(freqs), np.array(coefs).reshape(-1, 6, 2), source="sinusoids")


@dataclass(frozen=True)
class ShipParticulars:
    """What the parametric response amplitude operators read (docs/model.md, "Ship motion"): waterline length,
    beam and draught, m; natural periods, s, and damping ratios of heave, pitch and roll; the roll
    excitation's effective wave-slope factor. Every value of the shipped frigate is an estimate."""

    length: float
    beam: float
    draught: float
    heave_period: float
    heave_damping: float
    pitch_period: float
    pitch_damping: float
    roll_period: float
    roll_damping: float
    roll_slope_factor: float = 1.0


def _sinc(x: np.ndarray) -> np.ndarray:
    return np.sinc(np.asarray(x) / np.pi)  # sin(x) / x


def _moment_factor(x: np.ndarray) -> np.ndarray:
    """3 (sin x - x cos x) / x^3 (1 at x = 0): the first moment of a wave's slope over a uniform length,
    relative to a long wave's."""
    x = np.abs(np.asarray(x, dtype=float))
    small = x < 1e-3
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * x / 10.0, 3.0 * (np.sin(safe) - safe * np.cos(safe)) / safe**3)


def response_operators(ship: ShipParticulars, omega: np.ndarray, heading: float, speed: float,
                       gravity: float = 9.81) -> tuple[np.ndarray, np.ndarray]:
    """(encounter frequencies, rad/s, and complex RAOs (len(omega), 6) per unit wave amplitude at the motion
    centre) of deep-water waves of frequencies omega travelling at `heading` rad from the ship's x axis
    (0: following seas, pi: head seas, pi/2: from starboard) with the ship at `speed` m/s. Each response is
    the quasi-static following of the wave (surface elevation, orbital displacement, slope), attenuated by
    depth (Smith factor exp(-k T)) and averaging over the length and beam, through a damped oscillator at
    the natural period for heave, pitch and roll; surge and sway follow the orbital displacement; yaw is
    not modelled (0). An estimate (docs/model.md)."""
    w = np.asarray(omega, dtype=float)
    k = w * w / gravity
    cb, sb = math.cos(heading), math.sin(heading)
    we = w - k * speed * cb
    smith = np.exp(-k * ship.draught)
    x = k * ship.length * cb / 2.0
    y = k * ship.beam * sb / 2.0
    along, across = _sinc(x), _sinc(y)

    def oscillator(period: float, damping: float) -> np.ndarray:
        r = np.abs(we) * period / (2.0 * math.pi)
        return 1.0 / (1.0 - r * r + 2j * damping * r)

    rao = np.zeros((w.size, 6), dtype=complex)
    rao[:, SURGE] = -1j * cb * smith * along * across  # orbital displacement -i a along the wave
    rao[:, SWAY] = -1j * sb * smith * along * across
    rao[:, HEAVE] = smith * along * across * oscillator(ship.heave_period, ship.heave_damping)
    # slopes: pitch (bow down) follows -d eta / dx, roll (port up) follows d eta / dy
    rao[:, PITCH] = 1j * k * cb * smith * _moment_factor(x) * across * oscillator(ship.pitch_period,
                                                                                    ship.pitch_damping)
    rao[:, ROLL] = (-1j * k * sb * ship.roll_slope_factor * smith * along * _moment_factor(y)
                    * oscillator(ship.roll_period, ship.roll_damping))
    return we, rao


def jonswap(omega: np.ndarray, significant_height: float, peak_period: float,
            peak_enhancement: float = 3.3) -> np.ndarray:
    """JONSWAP wave spectrum S(omega), m^2 s/rad, scaled so that 4 sqrt(m0) = the significant wave height
    (peak_enhancement 1: Pierson-Moskowitz). omega rad/s."""
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * math.pi / peak_period

    def shape(x: np.ndarray) -> np.ndarray:
        sigma = np.where(x <= wp, 0.07, 0.09)
        peak = peak_enhancement ** np.exp(-((x - wp) ** 2) / (2 * sigma**2 * wp**2))
        return x**-5.0 * np.exp(-1.25 * (wp / x) ** 4) * peak

    fine = np.linspace(0.2 * wp, 6.0 * wp, 4000)
    m0 = float(np.sum(0.5 * (shape(fine[1:]) + shape(fine[:-1])) * np.diff(fine)))  # trapezoidal rule
    return shape(w) * (significant_height / 4.0) ** 2 / m0


SEA_STATES = {  # NATO sea state: (significant wave height m, most probable modal period s), open ocean
    3: (0.88, 7.5), 4: (1.88, 8.8), 5: (3.25, 9.7), 6: (5.0, 12.4), 7: (7.5, 15.0),
}
"""The sea-state table of Bales (1983) as adopted by NATO (STANAG 4194) for the North Atlantic: the mean
significant wave height and the most probable modal (peak) period of each sea state."""


def from_spectrum(ship: ShipParticulars, rng: np.random.Generator, *, significant_height: float,
                  peak_period: float, heading: float, speed: float, components: int = 24,
                  peak_enhancement: float = 3.3, gravity: float = 9.81) -> ShipMotion:
    """A ship motion drawn from a sea: `components` wave frequencies, one drawn uniformly in each of equal bins
    over [0.5, 3] x the peak frequency, each of amplitude sqrt(2 S(w) dw) and a phase drawn uniformly, through
    the RAOs at the encounter frequency (response_operators). Unidirectional (long-crested) waves."""
    if not 1 <= components <= MAX_COMPONENTS:
        raise ValueError(f"ship motion: components={components!r}, allowed 1 to {MAX_COMPONENTS}")
    wp = 2.0 * math.pi / peak_period
    edges = np.linspace(0.5 * wp, 3.0 * wp, components + 1)
    dw = edges[1] - edges[0]
    omega = edges[:-1] + dw * rng.random(components)
    phase = rng.uniform(0.0, 2.0 * math.pi, components)
    amplitude = np.sqrt(2.0 * jonswap(omega, significant_height, peak_period, peak_enhancement) * dw)
    we, rao = response_operators(ship, omega, heading, speed, gravity)
    # q_k = Re[rao_k a e^{i (we t + phase)}]: a cos term Re(z) and a sin term -Im(z), z = rao a e^{i phase}
    z = rao * (amplitude * np.exp(1j * phase)).reshape(-1, 1)
    negative = we < 0  # following seas faster than the waves: the same wave seen running backwards
    z[negative] = np.conj(z[negative])
    coefs = np.stack([z.real, -z.imag], axis=2)
    return ShipMotion(np.abs(we), coefs, source="spectrum")


RECORD_CUTOFF = 2.0 * math.pi * 0.25
"""rad/s: a record's motion is kept up to 0.25 Hz (periods down to 4 s: ship motions lie below)."""


def from_record(times: np.ndarray, values: np.ndarray, *, cutoff: float = RECORD_CUTOFF) -> ShipMotion:
    """A recorded time series (times (n,), s, uniformly sampled; values (n, 6) in the units of DOF) as its
    cosine series up to `cutoff` rad/s: the record mirrored at its ends (so the series is continuous, with
    no jump where it repeats), its mean kept as a constant. ValueError if that takes more than
    MAX_COMPONENTS components (shorten the record or lower the cut-off)."""
    t = np.asarray(times, dtype=float)
    v = np.asarray(values, dtype=float).reshape(len(t), 6)
    if t.size < 4:
        raise ValueError("ship motion record: at least 4 samples")
    dt = np.diff(t)
    if not (dt > 0).all() or np.ptp(dt) > 1e-6 * max(dt.mean(), 1e-12):
        raise ValueError("ship motion record: times must be uniformly spaced and increasing")
    n = t.size
    span = dt.mean() * n  # the cosine series of n samples on the cell-centred grid
    count = math.floor(cutoff * span / math.pi) + 1  # w_m = m pi / span, m = 0 .. count-1
    if count > MAX_COMPONENTS:
        raise ValueError(f"ship motion record: {span:.0f} s up to {cutoff / (2 * math.pi):.2f} Hz needs {count} "
                         f"components, at most {MAX_COMPONENTS}: give a shorter record or a lower cut-off")
    m = np.arange(count)
    cell = (np.arange(n) + 0.5) / n  # DCT-II grid: sample j at t_j = t_0 + (j + 0.5) dt - dt / 2
    basis = np.cos(np.pi * np.outer(cell, m))  # (n, count)
    coef = (2.0 / n) * basis.T @ v
    coef[0] *= 0.5
    freqs = m * math.pi / span
    coefs = np.zeros((count, 6, 2))
    coefs[:, :, 0] = coef
    # the series reads cos(w (t - t_0 + dt / 2)); fold the shift into sin/cos coefficients at t' = t
    shift = -(t[0] - 0.5 * dt.mean())
    c0 = coefs[:, :, 0].copy()
    coefs[:, :, 0] = c0 * np.cos(freqs * shift).reshape(-1, 1)
    coefs[:, :, 1] = -c0 * np.sin(freqs * shift).reshape(-1, 1)
    return ShipMotion(freqs, coefs, source="record")
