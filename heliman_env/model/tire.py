"""Aircraft tire model: Smiley and Horne's empirical formulas, paper section II.A.3, Eqs (16)-(31), (42).

All Smiley-Horne constants are dimensionless, so every formula here takes and returns SI units
(m, Pa, N, N/m, rad, s). The kernels are numba-compiled scalar functions that the batched plant calls;
`SmileyHorneTire` wraps the same kernels for use on their own (tests, tables, design studies).

Corrected forms (docs/model.md, "Tire, Eqs (16)-(31), (42)"): Eq 19 is C1-continuous (0.216 x^2 / C_tz),
L_h is the geometric half chord sqrt(2 r d_z - d_z^2), and the transient lateral deflection is the consistent form whose
properties (a) steady slip -> F_ss, (b) no rolling -> deflection follows the hub to the sliding limit,
(c) straight rolling -> exp(-x / L_u) decay are tested in tests/model/test_tire.py. The rolling resistance of
Eq (16) has a pre-rolling regime (Dahl's model, a per-tire deflection z in the integrated state), so that a
tire at rest holds a force up to mu_rr F_z instead of rolling away under any force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ._jit import jit

ATMOSPHERIC_PRESSURE = 101_325.0
"""Pa; converts the gauge inflation pressure P0 to the absolute P0a of Eq 17."""

POLYTROPIC_EXPONENT = 1.0
"""n of Eq 17: isothermal compression, as the paper assumes."""

# Smiley-Horne tire-type constants: (C_tz of Eq 19, tau of Eq 20).
TIRE_TYPES: dict[str, tuple[float, float]] = {"I": (0.02, 3.0), "III": (0.03, 2.0), "VII": (0.03, 2.0)}

MAX_RELATIVE_DEFLECTION = 0.20
"""Upper end of the formulas' range in d_z / 2r: beyond about 0.22 Eqs 21-22 turn negative."""


@jit
def loaded_pressure(vertical_deflection, width, radius, inflation_pressure):
    """Tire pressure P under load, Pa, Eq (17): P = P0 + n (1.5 w / 2r) P0a (d_z / w)^2."""
    absolute = inflation_pressure + ATMOSPHERIC_PRESSURE
    x = vertical_deflection / width
    return inflation_pressure + POLYTROPIC_EXPONENT * (1.5 * width / (2.0 * radius)) * absolute * x * x


@jit
def deflection_function(relative_deflection, c_tz):
    """Dimensionless f1(x), x = d_z / w, Eq (19) as corrected (C1 at the branch point x = 10 C_tz / 3)."""
    x = relative_deflection
    if x <= 10.0 * c_tz / 3.0:
        return 0.96 * x + 0.216 * x * x / c_tz
    return 2.4 * (x - c_tz)


@jit
def deflection_function_slope(relative_deflection, c_tz):
    """d f1 / d x of Eq (19), dimensionless."""
    if relative_deflection <= 10.0 * c_tz / 3.0:
        return 0.96 + 0.432 * relative_deflection / c_tz
    return 2.4


@jit
def vertical_force(vertical_deflection, width, radius, inflation_pressure, rated_pressure, c_tz):
    """Vertical tire force F_z, N, for deflection d_z, m, Eq (18): (P + 0.08 P_r) w sqrt(2 r w) f1."""
    p = loaded_pressure(vertical_deflection, width, radius, inflation_pressure)
    f1 = deflection_function(vertical_deflection / width, c_tz)
    return (p + 0.08 * rated_pressure) * width * math.sqrt(2.0 * radius * width) * f1


@jit
def vertical_force_slope(vertical_deflection, width, radius, inflation_pressure, rated_pressure, c_tz):
    """d F_z / d d_z, N/m, of Eq (18) with Eq (17) (used by the Newton inversion)."""
    x = vertical_deflection / width
    p = loaded_pressure(vertical_deflection, width, radius, inflation_pressure)
    dp = (
        POLYTROPIC_EXPONENT
        * (1.5 * width / (2.0 * radius))
        * (inflation_pressure + ATMOSPHERIC_PRESSURE)
        * 2.0
        * x
        / width
    )
    root = width * math.sqrt(2.0 * radius * width)
    f1 = deflection_function(x, c_tz)
    df1 = deflection_function_slope(x, c_tz) / width
    return root * (dp * f1 + (p + 0.08 * rated_pressure) * df1)


@jit
def vertical_deflection(load, width, radius, inflation_pressure, rated_pressure, c_tz, guess):
    """Vertical deflection d_z, m, that carries `load`, N: Eq (18)-(19) inverted.

    F_z(d_z) is increasing, so a Newton iteration safeguarded by a bracket [0, 2r] converges from any
    guess (pass the previous deflection when tracking a slowly changing load, or 0)."""
    if load <= 0.0:
        return 0.0
    lo = 0.0
    hi = 2.0 * radius
    d = guess if (guess > lo and guess < hi) else 0.02 * radius
    for _ in range(60):
        f = vertical_force(d, width, radius, inflation_pressure, rated_pressure, c_tz) - load
        if f > 0.0:
            hi = d
        else:
            lo = d
        if abs(f) <= 1e-12 * load:
            break
        slope = vertical_force_slope(d, width, radius, inflation_pressure, rated_pressure, c_tz)
        step = d - f / slope if slope > 0.0 else -1.0
        d = step if (step > lo and step < hi) else 0.5 * (lo + hi)
    return d


@jit
def lateral_stiffness(vertical_deflection, width, pressure, rated_pressure, tau):
    """Lateral tire stiffness K_y, N/m, Eq (20): tau w (P + 0.24 P_r)(1 - 0.7 d_z / w)."""
    return tau * width * (pressure + 0.24 * rated_pressure) * (1.0 - 0.7 * vertical_deflection / width)


@jit
def unyawed_relaxation_length(vertical_deflection, width, radius, pressure, rated_pressure):
    """Unyawed relaxation length L_u, m, Eq (21): (2.8 - 0.8 P/P_r)(1 - 4.5 d_z / 2r) w."""
    return (2.8 - 0.8 * pressure / rated_pressure) * (1.0 - 4.5 * vertical_deflection / (2.0 * radius)) * width


@jit
def yawed_relaxation_length(vertical_deflection, width, radius, pressure, rated_pressure):
    """Yawed relaxation length L_y, m, Eq (22), three branches in s = d_z / 2r (continuous and C1)."""
    s = vertical_deflection / (2.0 * radius)
    if s <= 0.053:
        shape = 11.0 * s
    elif s < 0.068:
        shape = 64.0 * s - 500.0 * s * s - 1.4045
    else:
        shape = 0.9075 - 4.0 * s
    return shape * (2.8 - 0.8 * pressure / rated_pressure) * width


@jit
def half_footprint_length(vertical_deflection, radius):
    """Half footprint length L_h, m: the geometric half chord sqrt(2 r d_z - d_z^2) (Eq 23, corrected)."""
    return math.sqrt(max(2.0 * radius * vertical_deflection - vertical_deflection**2, 0.0))


@jit
def cornering_power(lateral_stiffness_value, yawed_relaxation_length_value, half_footprint_length_value):
    """Cornering power N, N/rad, Eq (23): K_y (L_y + L_h)."""
    return lateral_stiffness_value * (yawed_relaxation_length_value + half_footprint_length_value)


@jit
def steady_state_lateral_force(cornering_power_value, load, mu, slip_angle):
    """Steady-state lateral force magnitude-with-sign F_ss, N, Eqs (24)-(25).

    phi = N |psi| / (mu F_z); F_ss = sgn(psi) mu F_z (phi - 4 phi^3 / 27) for phi <= 1.5, else
    sgn(psi) mu F_z. The force on the hub is -F_ss (it opposes the lateral slip)."""
    limit = mu * load
    if limit <= 0.0:
        return 0.0
    phi = cornering_power_value * abs(slip_angle) / limit
    magnitude = limit if phi > 1.5 else limit * (phi - 4.0 * phi**3 / 27.0)
    return math.copysign(magnitude, slip_angle) if slip_angle != 0.0 else 0.0


@jit
def sliding_slip_angle(cornering_power_value, load, mu):
    """Slip angle psi_sat, rad, at which Eq (24) saturates (phi = 1.5): 1.5 mu F_z / N."""
    return 1.5 * mu * load / cornering_power_value


@jit
def slip_angle(longitudinal_velocity, lateral_velocity):
    """Tire slip angle psi, rad, in [-pi/2, pi/2]: atan2(v, |u|), positive when the hub moves to its +y."""
    return math.atan2(lateral_velocity, abs(longitudinal_velocity))


SLIP_REPORT_MIN_SPEED = 1e-3
"""m/s: below this hub speed the reported slip angle is 0. At standstill atan2(v, |u|) of micrometre-per-second
noise reads anything up to +-90 deg; the transient itself needs no threshold (every slip term of
`lateral_deflection_rate` is multiplied by |u|, so it goes to d' = -v continuously as the tire stops)."""


@jit
def reported_slip_angle(longitudinal_velocity, lateral_velocity):
    """The slip angle the plant reports (outputs, history `*_slip`), rad: `slip_angle` while the hub moves at
    SLIP_REPORT_MIN_SPEED or more, else 0 (undefined at rest)."""
    if math.hypot(longitudinal_velocity, lateral_velocity) < SLIP_REPORT_MIN_SPEED:
        return 0.0
    return slip_angle(longitudinal_velocity, lateral_velocity)


@jit
def lateral_deflection_rate(
    deflection,
    longitudinal_velocity,
    lateral_velocity,
    stiffness,
    unyawed_length,
    cornering_power_value,
    load,
    mu,
):
    """Rate of the lateral deflection d, m/s: the consistent transient replacing Eqs (26)-(30).

    d' = -(|u|/L)(d - d_ss(psi)) - (v - |u| tan psi_c), d_ss = -F_ss/K_y (26), psi_c = clip(psi, +-psi_sat),
    held at the sliding limit |K_y d| = mu F_z (30) when it would grow past it. L = L_u while d relaxes
    toward d_ss (Eq 27) and, while it builds (force generation, Eq 28), the secant length
    L_b = F_ss(psi) / (K_y tan psi_c), which is N/K_y = L_y + L_h at small slip.

    Why L_b: with F = K_y d the tire is passive (never returns more work to the hub than it took) only if
    d (d' + v) <= 0; with the build-up length L_b the build-up law reduces to d' = -(|u|/L_b) d - v, which
    satisfies it exactly and still settles at d_ss (property a). Eq 28's L_y would charge the tire
    1 + L_h/L_y times faster than the hub moves (docs/model.md, tire transient)."""
    u = abs(longitudinal_velocity)
    v = lateral_velocity
    psi = slip_angle(longitudinal_velocity, lateral_velocity)
    psi_sat = sliding_slip_angle(cornering_power_value, load, mu)
    psi_c = min(max(psi, -psi_sat), psi_sat)
    d_ss = -steady_state_lateral_force(cornering_power_value, load, mu, psi) / stiffness
    tan_c = math.tan(psi_c)
    if d_ss * (d_ss - deflection) > 0.0:  # building toward d_ss: the secant length
        length = -d_ss / tan_c if tan_c != 0.0 else cornering_power_value / stiffness
    else:
        length = unyawed_length
    rate = -(u / length) * (deflection - d_ss) - (v - u * tan_c)
    if abs(stiffness * deflection) >= mu * load and rate * deflection > 0.0:
        rate = 0.0
    return rate


@jit
def sliding_deflection_limit(stiffness, load, mu):
    """Largest lateral deflection the deck friction supports, m, Eq (30): mu F_z / K_y."""
    return mu * load / stiffness


@jit
def lateral_force(stiffness, deflection, damping, deflection_rate, load, mu):
    """Lateral tire force on the hub F_y, N, Eq (31): K_y d + C_y d', bounded by the friction mu F_z."""
    force = stiffness * deflection + damping * deflection_rate
    limit = mu * load
    return min(max(force, -limit), limit)


@jit
def rolling_resistance_level(load, mu_rr, extra):
    """Largest rolling resistance the tire develops, N: mu_rr F_z of Eq (16) plus `extra`, the side-load term
    when one is selected (Eq 42's axle friction), N. Reached in steady rolling; at rest any force up to it is
    held (`rolling_resistance`)."""
    return mu_rr * load + extra


PRE_ROLLING_MIN_TIME = 0.005
"""s: the shortest time over which the pre-rolling deflection relaxes (`rolling_deflection_rate`). Dahl's
relaxation rate |u| / z_max grows with the rolling speed; explicit RK4 loses it beyond |u| dt / z_max = 2.79
(at dt = 0.01 s and z_max = 1 cm: 2.8 m/s), where a resistance of the wrong sign can lock in. Capping the
rate at 1 / PRE_ROLLING_MIN_TIME keeps 2 or less at dt <= 0.01 s; below |u| = z_max / PRE_ROLLING_MIN_TIME
(2 m/s for z_max = 1 cm) the law is Dahl's exactly, above it the tire is at its level within a step."""


@jit
def rolling_deflection_rate(deflection, longitudinal_velocity, level, stiffness):
    """Rate of the pre-rolling deflection z, m/s: Dahl's model (first order), which replaces the smoothing
    factor 1 - exp(-beta_t |V_x|) of Eq (16):

        z' = u - |u| z / z_max,   z_max = level / sigma_0,

    u the hub's rolling speed (tire-frame x), sigma_0 the pre-rolling stiffness (N/m). Rolling from z = 0,
    z = z_max (1 - exp(-s / z_max)) after a distance s: the resistance builds over about z_max (the breakaway
    distance at the static load) and then holds mu_rr F_z at any speed; at rest z' = 0, so the tire holds
    the force it had. |z| <= z_max is invariant. The relaxation rate |u| / z_max is capped at
    1 / PRE_ROLLING_MIN_TIME (the form z' = u - lambda z stays passive for any lambda >= 0; the end-of-step
    clip keeps |z| <= z_max). With no level (or no stiffness) z does not move."""
    if level <= 0.0 or stiffness <= 0.0:
        return 0.0
    u = longitudinal_velocity
    z_max = level / stiffness
    z = min(max(deflection, -z_max), z_max)  # an RK4 stage may overstep z_max; the law holds it there
    return u - abs(u) * z / max(z_max, abs(u) * PRE_ROLLING_MIN_TIME)


@jit
def rolling_resistance(deflection, longitudinal_velocity, level, stiffness, damping):
    """Rolling resistance on the hub, tire-frame x, N: Eq (16) with a pre-rolling regime,

        F_x = -clip(sigma_0 z + sigma_1 u, -level, level),

    Dahl's deflection z (`rolling_deflection_rate`, taken within +-z_max as the rate takes it) on the
    pre-rolling stiffness sigma_0 (N/m), in parallel with a damper sigma_1 (N s/m) on the hub's rolling speed
    u, the whole clipped at the level (a Kelvin-Voigt pre-rolling element). The damper settles an aircraft
    held at rest (LuGre's damper on z' instead vanishes as z nears z_max, and near breakaway the aircraft
    then ratchets downhill); the clip keeps it out of steady rolling, where F_x = -sgn(u) level (Eq 16 with
    beta_t -> infinity). At rest F_x = -sigma_0 z: the tire holds whatever force it carries, up to the level.

    Passive: with V = 1/2 sigma_0 z^2 and z' = u - lambda z (lambda = |u| / z_max, or less at speed), the
    power the hub gives the tire, -F_x u, exceeds V' by sigma_0 lambda z^2 + theta sigma_1 u^2 >= 0, theta in
    [0, 1] the part of the damper the clip leaves (|sigma_0 z| <= level, so the clip never reverses it)."""
    spring = min(max(stiffness * deflection, -level), level)
    force = spring + damping * longitudinal_velocity
    return -min(max(force, -level), level)


@jit
def axle_friction(lateral_force_value, mu_axle, axle_radius, width):
    """Axle-friction resistance F_a, N, Eq (42): 2 mu_a (r_a / w) |F_y|, as a magnitude (one of the side-load
    terms of `side_load_resistance`)."""
    return 2.0 * mu_axle * (axle_radius / width) * abs(lateral_force_value)


@jit
def side_load_resistance(model, lateral_force_value, mu_axle, axle_radius, width, coefficient, cornering_power_value):
    """The rolling resistance a side load adds, N, a magnitude added to the level of the pre-rolling law
    (`rolling_resistance_level`), so that it holds at rest and opposes the rolling direction when rolling (the
    paper's "modified smoothing function", which kept Eq 42 from acting at rest, is not needed). `model`
    (layout.SIDE_LOAD_MODELS): 0 none; 1 axle, Eq (42), 2 mu_a (r_a / w) |F_y| (bearing friction from the axle
    couple); 2 quadratic, c_q F_y^2 / N: the hysteresis of the lateral deformation, the energy 1/2 K_y d^2 cycled
    over the tire's lateral length N / K_y = L_y + L_h per unit distance rolled, with c_q the fraction lost;
    of the form of the loss F_y tan(psi) ~ F_y^2 / N of a tire in steady slip (which the model already
    dissipates through the lateral force, so c_q counts only the extra hysteresis). F_y is the lateral
    force's elastic part K_y d, so the level is a function of the state (the end-of-step clip uses it too)."""
    if model == 1:
        return axle_friction(lateral_force_value, mu_axle, axle_radius, width)
    if model == 2 and cornering_power_value > 0.0:
        return coefficient * lateral_force_value * lateral_force_value / cornering_power_value
    return 0.0


@dataclass(frozen=True)
class TireState:
    """Derived tire properties at one vertical load (all SI)."""

    load: float
    vertical_deflection: float
    pressure: float
    lateral_stiffness: float
    unyawed_relaxation_length: float
    yawed_relaxation_length: float
    half_footprint_length: float
    cornering_power: float


@dataclass(frozen=True)
class SmileyHorneTire:
    """One aircraft tire: dimensions, pressures (gauge, Pa) and Smiley-Horne type ("I", "III", "VII")."""

    width: float
    radius: float
    rated_pressure: float
    inflation_pressure: float
    tire_type: str = "VII"

    def __post_init__(self) -> None:
        if self.tire_type not in TIRE_TYPES:
            raise ValueError(f"tire_type={self.tire_type!r} is not one of {sorted(TIRE_TYPES)}")
        for name in ("width", "radius", "rated_pressure", "inflation_pressure"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name}={value!r}: must be a positive finite number")

    @property
    def c_tz(self) -> float:
        return TIRE_TYPES[self.tire_type][0]

    @property
    def tau(self) -> float:
        return TIRE_TYPES[self.tire_type][1]

    def vertical_force(self, vertical_deflection: float) -> float:
        """F_z, N, at deflection d_z, m (Eq 18-19)."""
        return vertical_force(
            vertical_deflection, self.width, self.radius, self.inflation_pressure, self.rated_pressure, self.c_tz
        )

    def max_load(self) -> float:
        """Largest load, N, inside the formulas' range (d_z / 2r <= MAX_RELATIVE_DEFLECTION)."""
        return self.vertical_force(MAX_RELATIVE_DEFLECTION * 2.0 * self.radius)

    def at_load(self, load: float) -> TireState:
        """All derived properties at vertical load `load`, N. Raises ValueError outside the formulas' range."""
        if not (math.isfinite(load) and load > 0.0):
            raise ValueError(f"tire load={load!r} N: must be positive")
        if load > self.max_load():
            raise ValueError(
                f"tire load={load:.6g} N exceeds {self.max_load():.6g} N, the end of the Smiley-Horne range "
                f"(d_z/2r <= {MAX_RELATIVE_DEFLECTION}) for this {self.width} m x {self.radius} m tire"
            )
        dz = vertical_deflection(
            load, self.width, self.radius, self.inflation_pressure, self.rated_pressure, self.c_tz, 0.0
        )
        p = loaded_pressure(dz, self.width, self.radius, self.inflation_pressure)
        k = lateral_stiffness(dz, self.width, p, self.rated_pressure, self.tau)
        lu = unyawed_relaxation_length(dz, self.width, self.radius, p, self.rated_pressure)
        ly = yawed_relaxation_length(dz, self.width, self.radius, p, self.rated_pressure)
        lh = half_footprint_length(dz, self.radius)
        return TireState(load, dz, p, k, lu, ly, lh, cornering_power(k, ly, lh))

    def steady_state_lateral_force(self, load: float, slip_angle: float, mu: float) -> float:
        """F_ss, N, odd in the slip angle (rad), Eqs (24)-(25); the force on the hub is its negative."""
        s = self.at_load(load)
        return steady_state_lateral_force(s.cornering_power, load, mu, slip_angle)


@jit
def tire_properties(load, width, radius, inflation_pressure, rated_pressure, c_tz, tau, guess, props):
    """Fill `props` (layout T_* order) with the derived properties at vertical load `load`, N:
    load, d_z (Eq 18-19 inverted), K_y (20), L_u (21), L_y (22), N (23)."""
    dz = vertical_deflection(load, width, radius, inflation_pressure, rated_pressure, c_tz, guess)
    p = loaded_pressure(dz, width, radius, inflation_pressure)
    k = lateral_stiffness(dz, width, p, rated_pressure, tau)
    ly = yawed_relaxation_length(dz, width, radius, p, rated_pressure)
    props[0] = load
    props[1] = dz
    props[2] = k
    props[3] = unyawed_relaxation_length(dz, width, radius, p, rated_pressure)
    props[4] = ly
    props[5] = cornering_power(k, ly, half_footprint_length(dz, radius))
