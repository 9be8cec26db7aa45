"""Independent hand calculations of the HeliMan sub-models (Linn and Langlois 2006), shared by
`heliman validate`'s verification table and the test suite.

Each function re-implements a formula of the paper, as corrected in docs/model.md, in plain Python from
parameter values (numbers, or the fields of an Aircraft / Deck); none calls the model function it is used
to check, so a hand value and a model value agree only if both follow the documented equations.
Everything is SI: m, s, kg, N, Pa, rad.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ...model.params import Aircraft, Deck, TireMount

# ------------------------------------------------------------------------------------------------ statics
# docs/model.md, "Static loads".


def hand_station_loads(weight: float, castor_weight: float, x_main: float, x_tail: float,
                       x_castor: float) -> tuple[float, float]:
    """Main-station and tail-station loads, N, by the lever rule about the helicopter c.m. (x forward of
    it, m): vertical balance N_m + N_t = W and pitch N_m x_main + N_t x_tail = W_c x_castor, with the
    helicopter's weight at the c.m. and the castor's weight W_c at its own c.m. x_castor."""
    main = (castor_weight * x_castor - weight * x_tail) / (x_main - x_tail)
    return main, weight - main


def _tire_x(a: Aircraft, t: TireMount) -> float:
    """A tire's contact point x from the helicopter c.m., m, castor trailing (tail tire positions are given
    in the castor frame from the castor c.m., which then is parallel to the helicopter frame)."""
    return t.position[0] if not t.on_castor else a.castor_pivot[0] + a.castor_cm_from_pivot[0] + t.position[0]


def hand_static_loads(a: Aircraft, g: float) -> dict[str, float]:
    """Per-tire static loads, N, of an aircraft symmetric about its centreline with the castor trailing:
    the station loads of `hand_station_loads`, shared equally within each station."""
    mains = [t for t in a.tires if not t.on_castor]
    tails = [t for t in a.tires if t.on_castor]
    x_m = sum(_tire_x(a, t) for t in mains) / len(mains)
    x_t = sum(_tire_x(a, t) for t in tails) / len(tails)
    x_c = a.castor_pivot[0] + a.castor_cm_from_pivot[0]
    w = (a.helicopter_mass + a.castor_mass) * g
    n_main, n_tail = hand_station_loads(w, a.castor_mass * g, x_m, x_t, x_c)
    loads = {t.name: n_main / len(mains) for t in mains}
    loads.update({t.name: n_tail / len(tails) for t in tails})
    return loads


def hand_static_loads_at(a: Aircraft, g: float, castor_angle: float) -> dict[str, float]:
    """Per-tire static loads, N, on a level deck with the castor turned to `castor_angle` (rad, 0 trailing):
    the three station loads N_k from vertical balance and the pitch and roll moment balances about the
    helicopter c.m. (sum N_k = W, sum N_k x_k = W_c x_c, sum N_k y_k = W_c y_c; the castor's weight W_c at its
    c.m. and the tail station at the mean of its tires, both turned with the castor), solved as a 3x3 linear
    system, then shared equally within each station."""
    c, s = math.cos(castor_angle), math.sin(castor_angle)
    pivot = np.array(a.castor_pivot)
    cm_from_pivot = np.array(a.castor_cm_from_pivot)

    def turned(v: np.ndarray) -> np.ndarray:
        return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])

    castor_cm = pivot + turned(cm_from_pivot)
    stations = ("main_left", "main_right", "tail")
    points = {k: [] for k in stations}
    for t in a.tires:
        points[t.station].append(castor_cm + turned(np.array(t.position)) if t.on_castor else np.array(t.position))
    xy = np.array([np.mean(points[k], axis=0) for k in stations])
    weight = a.total_mass * g
    w_c = a.castor_mass * g
    matrix = np.vstack([np.ones(3), xy[:, 0], xy[:, 1]])
    station_loads = np.linalg.solve(matrix, np.array([weight, w_c * castor_cm[0], w_c * castor_cm[1]]))
    return {t.name: float(station_loads[stations.index(t.station)]) / len(points[t.station]) for t in a.tires}


# ------------------------------------------------------------------------------------------------ tire
# docs/model.md, "Tire, Eqs (16)-(31), (42)": Smiley-Horne with the corrected Eq 19 and the geometric L_h.

P_ATM = 101_325.0
"""Pa: gauge -> absolute inflation pressure in Eq 17 (P0a = P0 + 1 atm)."""

SMILEY_HORNE_TYPES = {"I": (0.02, 3.0), "III": (0.03, 2.0), "VII": (0.03, 2.0)}
"""(C_tz, tau) per tire type as the paper states them (Eqs 19-20)."""


def hand_f1(x: float, c_tz: float) -> float:
    """Eq 19 corrected, x = d_z / w: 0.96 x + 0.216 x^2 / C_tz up to x = 10 C_tz / 3, then 2.4 (x - C_tz)."""
    if x <= 10 * c_tz / 3:
        return 0.96 * x + 0.216 * x * x / c_tz
    return 2.4 * (x - c_tz)


def hand_pressure(dz: float, width: float, radius: float, p0: float) -> float:
    """Eq 17, Pa: loaded pressure at deflection dz with n = 1 and P0a = P0 + 1 atm (p0 gauge)."""
    return p0 + (1.5 * width / (2 * radius)) * (p0 + P_ATM) * (dz / width) ** 2


def hand_fz(dz: float, width: float, radius: float, p0: float, pr: float, c_tz: float) -> float:
    """Eq 18, N: F_z = (P + 0.08 P_r) w sqrt(2 r w) f1(d_z / w)."""
    return ((hand_pressure(dz, width, radius, p0) + 0.08 * pr) * width * math.sqrt(2 * radius * width)
            * hand_f1(dz / width, c_tz))


def hand_deflection(load: float, width: float, radius: float, p0: float, pr: float, c_tz: float) -> float:
    """Static vertical deflection d_z, m, at `load` N: bisection of the monotonic Eq 18 until the bracket
    stops shrinking. The bracket [0, r / 2] holds the whole Smiley-Horne range (d_z / 2r <= 0.2)."""
    lo, hi = 0.0, 0.5 * radius
    if hand_fz(hi, width, radius, p0, pr, c_tz) < load:
        raise ValueError(f"load {load} N is beyond d_z = r / 2 of this tire")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (mid, hi) if hand_fz(mid, width, radius, p0, pr, c_tz) < load else (lo, mid)
    return 0.5 * (lo + hi)


def hand_ly_shape(s: float) -> float:
    """Eq 22's bracket as a function of s = d_z / 2r (three branches, continuous and C1 at the joins)."""
    if s <= 0.053:
        return 11 * s
    if s < 0.068:
        return 64 * s - 500 * s * s - 1.4045
    return 0.9075 - 4 * s


@dataclass(frozen=True)
class HandTire:
    """Derived Smiley-Horne properties of a tire at a vertical load (SI)."""

    load: float  # F_z, N
    dz: float  # vertical deflection, m
    p: float  # loaded pressure (17), Pa
    k: float  # lateral stiffness K_y (20), N/m
    lu: float  # unyawed relaxation length L_u (21), m
    ly: float  # yawed relaxation length L_y (22), m
    lh: float  # half footprint length L_h, m
    n: float  # cornering power N (23), N/rad


def hand_tire(load: float, width: float, radius: float, inflation: float, rated: float, c_tz: float,
              tau: float) -> HandTire:
    """All derived properties at `load` N from Eqs (17)-(23) as corrected: the static deflection by
    bisection on (18)-(19), then P (17), K_y (20), L_u (21), L_y (22), L_h and N (23).
    `inflation` is the gauge inflation pressure P0 and `rated` the rated pressure P_r, Pa."""
    dz = hand_deflection(load, width, radius, inflation, rated, c_tz)
    p = hand_pressure(dz, width, radius, inflation)
    k = tau * width * (p + 0.24 * rated) * (1 - 0.7 * dz / width)
    shape = 2.8 - 0.8 * p / rated
    lu = shape * (1 - 4.5 * dz / (2 * radius)) * width
    ly = hand_ly_shape(dz / (2 * radius)) * shape * width
    lh = math.sqrt(2 * radius * dz - dz * dz)  # geometric half chord of the undeflected circle
    return HandTire(load, dz, p, k, lu, ly, lh, k * (ly + lh))


def hand_tire_of_type(load: float, width: float, radius: float, inflation: float, rated: float,
                      tire_type: str) -> HandTire:
    """`hand_tire` with C_tz and tau of a Smiley-Horne tire type ("I", "III", "VII")."""
    return hand_tire(load, width, radius, inflation, rated, *SMILEY_HORNE_TYPES[tire_type])


# ------------------------------------------------------------------------------------------------ towing
def hand_tow_force(speed: float, tire_loads: Iterable[float], mu_rr: float, rho: float, drag_area_x: float,
                   wind_x: float = 0.0) -> float:
    """Fore-aft probe force, N, of a steady straight tow at `speed` m/s (not 0) in a deck-x wind (m/s): the
    rolling resistance of Eq (16) in steady rolling, mu_rr F_z summed over the tire loads F_z (N; their sum,
    the weight, will do), minus the drag of Eq (38) along +x, 0.5 rho V |V| A_x on the air velocity
    relative to the aircraft V = wind - speed (a resistance for V < 0). The pre-rolling law has reached its
    level once the tires have rolled a few breakaway distances, at any speed (no smoothing factor)."""
    rolling = math.copysign(sum(mu_rr * f for f in tire_loads), speed)
    v_air = wind_x - speed
    return rolling - 0.5 * rho * v_air * abs(v_air) * drag_area_x


def hand_aircraft_tow_force(a: Aircraft, d: Deck, speed: float) -> float:
    """`hand_tow_force` of an aircraft on a deck in still air, N, with its hand static tire loads."""
    loads = hand_static_loads(a, d.gravity).values()
    return hand_tow_force(speed, loads, d.rolling_resistance, d.air_density, a.drag_area[0])


# ------------------------------------------------------------------------------------------------ probe
# docs/model.md, "RSD and probe, Eqs (32)-(36), (40)-(41)".


def hand_probe_force(deflection: float, soft: float, clearance: float, stiff: float) -> float:
    """Eq (32): the bilinear spring force |F_s|, N, at a deflection magnitude (m): K_s |d| up to the
    clearance D, then D K_s + (|d| - D) K."""
    if deflection <= clearance:
        return soft * deflection
    return clearance * soft + (deflection - clearance) * stiff


def hand_ellipse(vx: float, vy: float, xi: float) -> float:
    """Eq (35) corrected: the radius in direction xi (rad) of the ellipse with semi-axes vx, vy."""
    return 1.0 / math.sqrt((math.cos(xi) / vx) ** 2 + (math.sin(xi) / vy) ** 2)


# ------------------------------------------------------------------------------------------------ system
def hand_lateral_compliance(a: Aircraft, d: Deck) -> float:
    """Lateral compliance of the aircraft on its tires at the probe, m/N (castor locked, not rolling): each
    tire a lateral spring K_y (20) at its contact point; a lateral force F at the probe gives the
    translation y0 and rotation th of [sum k, sum k x; sum k x, sum k x^2] (y0, th) = (F, F x_p)."""
    loads = hand_static_loads(a, d.gravity)
    k = np.zeros(2)
    kxx = 0.0
    for t in a.tires:
        x = _tire_x(a, t)
        ky = hand_tire_of_type(loads[t.name], t.tire.width, t.tire.radius, t.tire.inflation_pressure,
                               t.tire.rated_pressure, t.tire.tire_type).k
        k += (ky, ky * x)
        kxx += ky * x * x
    xp = a.probe_position[0]
    y0, th = np.linalg.solve(np.array([[k[0], k[1]], [k[1], kxx]]), np.array([1.0, xp]))
    return float(y0 + th * xp)


# ------------------------------------------------------------------------------------------------ stability
# docs/model.md, "Stability of the towed aircraft".


def hand_probe_lateral_stiffness(a: Aircraft, tow_force: float) -> float:
    """Lateral stiffness of the isotropic bilinear probe spring (Eq 32) pulled fore-aft by `tow_force` N, N/m:
    a radial force F(r) turned by a small lateral offset gives F(r) / r."""
    soft, clearance, stiff = a.probe_soft_stiffness[0], a.probe_clearance[0], a.probe_stiffness[0]
    force = abs(tow_force)
    r = force / soft if force <= soft * clearance else clearance + (force - soft * clearance) / stiff
    return force / r


def hand_towed_heading_rate(a: Aircraft, d: Deck, speed: float, castor_locked: bool, floated: bool) -> float:
    """Quasi-static rate of the heading mode of the aircraft towed straight at `speed` m/s (> 0 forward), 1/s
    (> 0 diverges): each tire a steady cornering spring F_i = -N_i v_i / |V| (N_i from Eqs 17-23 at its
    static load), no inertia; a free castor trails and takes no side force. N, x_n: the total cornering power
    and its centre; a = x_n - x_P (probe ahead of the c.m. at x_P); J, J_n: second moments of the cornering
    powers about the probe and about x_n.

    Probe held: a lateral spring k_p (`hand_probe_lateral_stiffness` at the tow force mu_rr W) and damper c_p
    at the probe; the moment balance about the probe and the side-force balance give
    (N J_n + |V| c_p J) s^2 + |V| (k_p J - V c_p N a) s - |V| V k_p N a = 0 (the largest root; a rigid
    probe gives s = V N a / J). Floated, castor locked: the claw pulls only along the deck with
    F_T = sgn(V) mu_rr W, which turns with the heading: s = |V| F_T a / J_n. (Floated with a free castor the
    single axle has no quasi-static heading mode: ValueError.)"""
    loads = hand_static_loads(a, d.gravity)
    n, x = [], []
    for t in a.tires:
        if t.on_castor and not castor_locked:
            continue
        tire = t.tire
        n.append(hand_tire_of_type(loads[t.name], tire.width, tire.radius, tire.inflation_pressure,
                                   tire.rated_pressure, tire.tire_type).n)
        x.append(_tire_x(a, t))
    if floated and not castor_locked:
        raise ValueError("a floated tow with the castor free has no quasi-static heading mode")
    n_arr, x_arr = np.array(n), np.array(x)
    xp = a.probe_position[0]
    n_tot = float(n_arr.sum())
    xn = float(np.sum(n_arr * x_arr)) / n_tot
    arm = xn - xp
    j = float(np.sum(n_arr * (x_arr - xp) ** 2))
    jn = float(np.sum(n_arr * (x_arr - xn) ** 2))
    tow = d.rolling_resistance * a.total_mass * d.gravity
    v = speed
    if floated:
        return abs(v) * math.copysign(tow, v) * arm / jn
    kp, cp = hand_probe_lateral_stiffness(a, tow), a.probe_damping[1]
    a2 = n_tot * jn + abs(v) * cp * j
    a1 = abs(v) * (kp * j - v * cp * n_tot * arm)
    a0 = -abs(v) * v * kp * n_tot * arm
    if a2 == 0.0:  # a single axle (free castor): jn = 0 and no probe damping
        return -a0 / a1
    disc = math.sqrt(a1 * a1 - 4.0 * a2 * a0) if a1 * a1 >= 4.0 * a2 * a0 else 0.0
    return (-a1 + disc) / (2.0 * a2)
