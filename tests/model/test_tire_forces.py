"""Verification of the Smiley-Horne tire's forces on the hub against hand calculations: the rolling
resistance (Eq 16) with its pre-rolling regime, the side-load resistance (axle friction, Eq 42), and the
lateral force clipped at friction (Eq 31).

Every expected value is computed by hand from the corrected equations of docs/model.md ("Tire, Eqs
(16)-(31), (42)"), here, in tests/model/tire_reference.py or in heliman_env/sim/validation/hand.py (plain
Python and `math`, shared with `heliman validate`), or is an invariant of the equations; nothing the code
under test returns is used as its own reference. The tire kernels are fed hand-computed tire properties where
they need them.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from heliman_env.model import tire as T
from tests.model.tire_reference import MAIN_STATIC, MU

# ---------------------------------------------------------------------------------------------------
# 8. Rolling resistance (16) with its pre-rolling regime, axle friction (42), lateral force (31)
# ---------------------------------------------------------------------------------------------------


# Pre-rolling rolling resistance (Dahl's model with LuGre-type damping), docs/model.md "Tire": the main tire
# at its static load on the frigate deck, mu_rr = 0.025, breakaway distance x_b = 1 cm, tau_b = 0.2 s.
RR_LEVEL = 0.025 * MAIN_STATIC  # mu_rr F_z = 769.5 N
RR_STIFFNESS = RR_LEVEL / 0.01  # sigma_0 = 76.95 kN/m: z_max = 1 cm
RR_DAMPING = 0.2 * RR_STIFFNESS  # sigma_1 = tau_b sigma_0, N s/m, on the rolling speed


def integrate_pre_rolling(u_of_t: Callable[[float], float], duration: float, z: float = 0.0, dt: float = 1e-5,
                          level: float = RR_LEVEL) -> tuple[float, float, float]:
    """Integrate z' = rolling_deflection_rate (midpoint rule, fine step) under a hub speed history u(t);
    returns the final z, the work the hub did on the tire, int -F_x u dt (J), and the distance rolled (m)."""
    work = 0.0
    distance = 0.0
    t = 0.0
    for _ in range(round(duration / dt)):
        u = u_of_t(t + 0.5 * dt)
        r1 = T.rolling_deflection_rate(z, u, level, RR_STIFFNESS)
        mid = z + 0.5 * dt * r1
        r2 = T.rolling_deflection_rate(mid, u, level, RR_STIFFNESS)
        work += -T.rolling_resistance(mid, u, level, RR_STIFFNESS, RR_DAMPING) * u * dt
        z += dt * r2
        distance += abs(u) * dt
        t += dt
    return z, work, distance


def test_pre_rolling_resistance_builds_over_the_breakaway_distance() -> None:
    """Rolling from rest at constant speed, Dahl's law gives z = z_max (1 - exp(-s / z_max)) after a distance
    s: 63.2 % of the level after 1 cm, 95.0 % after 3 cm (z_max = 1 cm), whatever the speed below 2 m/s."""
    z_max = RR_LEVEL / RR_STIFFNESS
    assert z_max == pytest.approx(0.01, rel=1e-15)
    for u in (0.002, 0.25, -0.5):
        for s in (0.5 * z_max, z_max, 3.0 * z_max):
            z, _, rolled = integrate_pre_rolling(lambda t, u=u: u, s / abs(u), dt=s / abs(u) / 4000)
            assert rolled == pytest.approx(s, rel=1e-9)
            assert z == pytest.approx(math.copysign(z_max * (1.0 - math.exp(-s / z_max)), u), rel=1e-6)
    # In steady rolling the force is the level, opposing the motion at any speed (Eq 16 without its
    # smoothing factor, which at the creep speed of 5.8 mm/s left 11 % of it)
    for u in (0.0058, 0.25, -1.0):
        z_ss = math.copysign(z_max, u)
        rate = T.rolling_deflection_rate(z_ss, u, RR_LEVEL, RR_STIFFNESS)
        assert rate == 0.0
        assert T.rolling_resistance(z_ss, u, RR_LEVEL, RR_STIFFNESS, RR_DAMPING) == -math.copysign(RR_LEVEL, u)


def test_pre_rolling_transition_points_by_hand() -> None:
    """The law at its transition points: at rest nothing changes and the tire holds sigma_0 z; loading,
    z' = u (1 - z / z_max); unloading after a reversal, z' = u (1 + |z| / z_max), twice the hub speed from
    the opposite limit; the damper term is clipped at the level."""
    z_max = 0.01
    for z in (-z_max, -0.004, 0.0, 0.007, z_max):
        assert T.rolling_deflection_rate(z, 0.0, RR_LEVEL, RR_STIFFNESS) == 0.0
        assert T.rolling_resistance(z, 0.0, RR_LEVEL, RR_STIFFNESS, RR_DAMPING) == pytest.approx(
            -RR_STIFFNESS * z, rel=1e-15, abs=1e-12)  # held: 0.007 m -> 538.7 N, below the 769.5 N level
    assert T.rolling_deflection_rate(0.005, 0.1, RR_LEVEL, RR_STIFFNESS) == pytest.approx(0.05, rel=1e-12)
    assert T.rolling_deflection_rate(-z_max, 0.1, RR_LEVEL, RR_STIFFNESS) == pytest.approx(0.2, rel=1e-12)
    # Damper on the rolling speed: z = 2 mm, u = 0.02 m/s: 76.95e3 * 0.002 + 15390 * 0.02 = 153.9 + 307.8 =
    # 461.7 N; at u = 0.1 m/s 1692.9 N, clipped at the level
    assert T.rolling_resistance(0.002, 0.02, RR_LEVEL, RR_STIFFNESS, RR_DAMPING) == pytest.approx(-461.7,
                                                                                                rel=1e-12)
    assert T.rolling_resistance(0.002, 0.1, RR_LEVEL, RR_STIFFNESS, RR_DAMPING) == -RR_LEVEL
    # from z = z_max, rolling back at 1 m/s: the damper takes the force at once to the opposite level (it
    # opposes the motion; F - sigma_0 z = -2 level is a tenth of sigma_1 u, inside [sigma_1 u, 0])
    assert T.rolling_resistance(0.01, -1.0, RR_LEVEL, RR_STIFFNESS, RR_DAMPING) == RR_LEVEL
    # A stage past z_max counts as z_max (no resistance of the wrong sign while rolling fast)
    assert T.rolling_deflection_rate(0.03, 0.1, RR_LEVEL, RR_STIFFNESS) == 0.0
    assert T.rolling_resistance(0.03, 0.0, RR_LEVEL, RR_STIFFNESS, RR_DAMPING) == -RR_LEVEL
    # Above z_max / PRE_ROLLING_MIN_TIME = 2 m/s the relaxation rate is capped at 1 / 5 ms: at u = 4 m/s,
    # z = 5 mm: 4 - 4 * 0.005 / max(0.01, 4 * 0.005) = 3 m/s
    assert T.PRE_ROLLING_MIN_TIME == 0.005
    assert T.rolling_deflection_rate(0.005, 4.0, RR_LEVEL, RR_STIFFNESS) == pytest.approx(3.0, rel=1e-12)
    # No level (mu_rr = 0) or no stiffness: nothing moves, no force
    assert T.rolling_deflection_rate(0.005, 0.3, 0.0, RR_STIFFNESS) == 0.0
    assert T.rolling_resistance(0.0, 0.0, 0.0, RR_STIFFNESS, RR_DAMPING) == 0.0
    # The level: mu_rr F_z plus the side-load term
    assert T.rolling_resistance_level(MAIN_STATIC, 0.025, 100.0) == pytest.approx(869.5, rel=1e-13)


def test_pre_rolling_is_passive_over_random_speed_histories() -> None:
    """Invariant: the hub can never get back more work than it put in, int -F_x u dt >= 1/2 sigma_0 z^2 at
    the end (starting from z = 0), for back-and-forth rolling of any amplitude, through reversals."""
    rng = np.random.default_rng(5)
    for _ in range(25):
        amp, w, phase, bias = rng.uniform(0.001, 0.5), rng.uniform(0.5, 20.0), rng.uniform(0, 6.3), rng.uniform(-1, 1)
        def speed(t: float, amp: float = amp, w: float = w, phase: float = phase, bias: float = bias) -> float:
            return amp * (math.sin(w * t + phase) + 0.3 * bias)

        z, work, _ = integrate_pre_rolling(speed, 2.0, dt=2e-5)
        stored = 0.5 * RR_STIFFNESS * z * z
        assert work >= stored - 1e-9 * max(stored, 1e-6)
        assert abs(z) <= 0.01 * (1.0 + 1e-9)


def test_side_load_resistance_by_hand() -> None:
    """The side-load terms added to the rolling-resistance level: none; Eq 42, 2 mu_a (r_a / w) |F_y|; the
    quadratic form c_q F_y^2 / N."""
    mu_a, r_a, w, fy, c_q, n = 0.1, 0.03, 0.254, -8_000.0, 0.25, 2.5e5
    # Eq 42: 2 * 0.1 * (0.03 / 0.254) * 8000 = 188.976 N
    full = 2.0 * 0.1 * (0.03 / 0.254) * 8_000.0
    assert full == pytest.approx(188.976, abs=1e-3)
    assert T.axle_friction(fy, mu_a, r_a, w) == pytest.approx(full, rel=1e-13)
    assert T.axle_friction(-fy, mu_a, r_a, w) == pytest.approx(full, rel=1e-13)
    assert T.axle_friction(0.0, mu_a, r_a, w) == 0.0
    assert T.side_load_resistance(0, fy, mu_a, r_a, w, c_q, n) == 0.0
    assert T.side_load_resistance(1, fy, mu_a, r_a, w, c_q, n) == pytest.approx(full, rel=1e-13)
    # quadratic: 0.25 * 8000^2 / 2.5e5 = 64 N, even in F_y
    assert T.side_load_resistance(2, fy, mu_a, r_a, w, c_q, n) == pytest.approx(64.0, rel=1e-13)
    assert T.side_load_resistance(2, -fy, mu_a, r_a, w, c_q, n) == pytest.approx(64.0, rel=1e-13)
    assert T.side_load_resistance(2, fy, mu_a, r_a, w, c_q, 0.0) == 0.0


def test_lateral_force_clipped_at_friction() -> None:
    k, c, load, mu = 5.3e5, 5000.0, MAIN_STATIC, MU
    # K d + C d' = 5.3e5 * 0.01 + 5000 * 0.2 = 6300 N, below mu F_z = 15390 N
    assert T.lateral_force(k, 0.01, c, 0.2, load, mu) == pytest.approx(6300.0, rel=1e-13)
    assert T.lateral_force(k, -0.01, c, -0.2, load, mu) == pytest.approx(-6300.0, rel=1e-13)
    assert T.lateral_force(k, 0.05, c, 0.0, load, mu) == mu * load  # 26500 N clipped
    assert T.lateral_force(k, -0.05, c, -1.0, load, mu) == -mu * load
    assert T.lateral_force(k, 0.02, c, 2.0, load, mu) == mu * load  # 10600 + 10000 clipped
