"""Verification of the Smiley-Horne tire's transient lateral deflection against hand calculations: (a) a
steady slip converges to F_ss, (b) without rolling the deflection follows the hub to the sliding limit, (c)
straight rolling decays over the unyawed relaxation length L_u; the transient is passive; and the slip angle.

Every expected value is computed by hand from the corrected equations of docs/model.md ("Tire, Eqs
(16)-(31), (42)"), here, in tests/model/tire_reference.py or in heliman_env/sim/validation/hand.py (plain
Python and `math`, shared with `heliman validate`), or is an invariant of the equations; nothing the code
under test returns is used as its own reference. The tire kernels are fed hand-computed tire properties where
they need them.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import pytest

from heliman_env.model import tire as T
from heliman_env.sim.validation.hand import HandTire
from tests.model.tire_reference import MAIN_STATIC, MU, hand_fss, hand_main

# ---------------------------------------------------------------------------------------------------
# 7. Transient lateral deflection
# ---------------------------------------------------------------------------------------------------

Rate = Callable[[float], float]


def rk4(rate: Rate, d0: float, dt: float, steps: int) -> list[float]:
    """Classical RK4 of d' = rate(d); returns d at every step including the start."""
    out = [d0]
    d = d0
    for _ in range(steps):
        k1 = rate(d)
        k2 = rate(d + 0.5 * dt * k1)
        k3 = rate(d + 0.5 * dt * k2)
        k4 = rate(d + dt * k3)
        d += dt * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
        out.append(d)
    return out


def kernel_rate(ht: HandTire, u: float, v: float, mu: float = MU) -> Rate:
    """The kernel with hand-computed tire properties, for hub velocity (u, v) in the tire frame."""

    def rate(d: float) -> float:
        return T.lateral_deflection_rate(d, u, v, ht.k, ht.lu, ht.n, ht.load, mu)

    return rate


@pytest.mark.parametrize("frac", [0.05, 0.3, 0.7, 0.95, 0.995])
@pytest.mark.parametrize("u", [1.0, -0.5])
def test_constant_slip_converges_to_fss(frac: float, u: float) -> None:
    ht = hand_main(MAIN_STATIC)
    psi_sat = 1.5 * MU * ht.load / ht.n  # phi = 1.5
    psi = frac * psi_sat
    v = abs(u) * math.tan(psi)
    dx = ht.ly / 100.0  # rolled distance per step
    dt = dx / abs(u)
    d = rk4(kernel_rate(ht, u, v), 0.0, dt, 3000)  # 30 L_y
    f_hand = hand_fss(ht.n, ht.load, MU, psi)
    assert ht.k * d[-1] == pytest.approx(-f_hand, rel=1e-4)
    assert -f_hand < 0.0  # hub moving to +y: force on the hub toward -y
    # Mirror slip gives the mirror force.
    d_neg = rk4(kernel_rate(ht, u, -v), 0.0, dt, 3000)
    assert ht.k * d_neg[-1] == pytest.approx(f_hand, rel=1e-4)


def test_build_up_uses_passive_length_and_relaxation_uses_unyawed_length() -> None:
    # Build-up over the secant length F_ss / (K tan psi) (docs/model.md, tire transient).
    ht = hand_main(MAIN_STATIC)
    u = 1.0
    psi = 0.5 * 1.5 * MU * ht.load / ht.n
    v = u * math.tan(psi)
    d_ss = -hand_fss(ht.n, ht.load, MU, psi) / ht.k
    build = hand_fss(ht.n, ht.load, MU, psi) / (ht.k * math.tan(psi))  # secant length by hand
    dx = build / 200.0
    d = rk4(kernel_rate(ht, u, v), 0.0, dx / u, 1000)  # 5 build-up lengths
    for i in (100, 200, 400, 1000):
        x = i * dx
        assert (d[i] - d_ss) / (0.0 - d_ss) == pytest.approx(math.exp(-x / build), rel=1e-6)
    # From beyond d_ss (still below sliding) the deflection relaxes back toward d_ss over L_u.
    d0 = 1.3 * d_ss  # |F_ss| / (mu F_z) = 0.6875 at phi = 0.75, so 1.3 d_ss is still below sliding
    assert abs(ht.k * d0) < MU * ht.load
    dx = ht.lu / 200.0
    d = rk4(kernel_rate(ht, u, v), d0, dx / u, 1000)
    for i in (100, 200, 400, 1000):
        x = i * dx
        assert (d[i] - d_ss) / (d0 - d_ss) == pytest.approx(math.exp(-x / ht.lu), rel=1e-6)


@pytest.mark.parametrize("frac", [1e-6, 0.1, 0.5, 0.9, 1.0, 3.0])
def test_build_up_from_rest_follows_the_hub_travel(frac: float) -> None:
    # From d = 0 the deflection grows exactly as fast as the hub moves sideways, at any slip (passivity),
    # and the secant length tends to L_y + L_h at small slip.
    ht = hand_main(MAIN_STATIC)
    u = 0.5
    v = u * math.tan(frac * 1.5 * MU * ht.load / ht.n)
    assert T.lateral_deflection_rate(0.0, u, v, ht.k, ht.lu, ht.n, ht.load, MU) == pytest.approx(-v, rel=1e-12)
    if frac < 1e-3:
        psi = math.atan(v / u)
        assert hand_fss(ht.n, ht.load, MU, psi) / (ht.k * math.tan(psi)) == pytest.approx(ht.ly + ht.lh, rel=1e-5)


@pytest.mark.parametrize("psi_frac", [0.2, 0.8, 1.5])
@pytest.mark.parametrize("d_frac", [-1.2, -0.5, 0.3, 0.9])
def test_transient_is_passive(psi_frac: float, d_frac: float) -> None:
    # d (d' + v) <= 0: the spring energy 1/2 K d^2 never rises faster than the hub's work on the tire.
    ht = hand_main(MAIN_STATIC)
    u = 0.4
    v = u * math.tan(psi_frac * 1.5 * MU * ht.load / ht.n)
    d = d_frac * MU * ht.load / ht.k
    rate = T.lateral_deflection_rate(d, u, v, ht.k, ht.lu, ht.n, ht.load, MU)
    assert d * (rate + v) <= 1e-15


def test_slip_beyond_sliding_holds_at_friction_limit() -> None:
    ht = hand_main(MAIN_STATIC)
    u = 1.0
    psi = 2.0 * 1.5 * MU * ht.load / ht.n
    v = u * math.tan(psi)
    dx = ht.ly / 200.0
    d = rk4(kernel_rate(ht, u, v), 0.0, dx / u, 4000)
    d_lim = MU * ht.load / ht.k
    # Near the limit the unheld rate is about -(v - u tan psi_sat): an RK4 step can carry d past the
    # limit by at most about that times dt before the hold stops it.
    overshoot = (v - u * math.tan(1.5 * MU * ht.load / ht.n)) * dx / u
    assert d_lim * (1.0 - 1e-12) <= abs(d[-1]) <= d_lim + 1.5 * overshoot
    assert d[-1] < 0.0
    assert d[-1] == d[-2]  # held
    assert T.lateral_force(ht.k, d[-1], 0.0, 0.0, ht.load, MU) == -MU * ht.load


@pytest.mark.parametrize("v", [0.05, -0.02])
def test_non_rolling_tire_follows_hub_then_slides(v: float) -> None:
    ht = hand_main(MAIN_STATIC)
    d_lim = MU * ht.load / ht.k
    assert T.sliding_deflection_limit(ht.k, ht.load, MU) == pytest.approx(d_lim, rel=1e-13)
    rate = kernel_rate(ht, 0.0, v)
    t_lim = d_lim / abs(v)
    dt = t_lim / 1000.0
    d, t = 0.0, 0.0
    history: list[tuple[float, float]] = []
    for _ in range(1500):  # fine Euler (the rate is piecewise constant)
        d += dt * rate(d)
        t += dt
        history.append((t, d))
    for t_k, d_k in history:
        if abs(v) * t_k <= d_lim * (1.0 - 1e-9):
            assert d_k == pytest.approx(-v * t_k, rel=1e-9)  # deflection = minus the hub's travel
    # After the limit: |K d| = mu F_z to within one step of travel, and d no longer changes.
    final = history[-1][1]
    assert math.copysign(1.0, final) == -math.copysign(1.0, v)
    assert d_lim * (1.0 - 1e-12) <= abs(final) <= d_lim + abs(v) * dt * (1.0 + 1e-9)
    assert all(d_k == final for t_k, d_k in history if t_k > t_lim + 2 * dt)
    assert abs(T.lateral_force(ht.k, final, 0.0, 0.0, ht.load, MU)) == MU * ht.load
    # Exact rates: -v just inside the limit, zero at it, and the tire unloads at once when pushed back.
    inside = -math.copysign(d_lim * (1.0 - 1e-9), v)
    at = -math.copysign(d_lim, v)
    assert rate(inside) == -v
    assert rate(at) == 0.0
    assert kernel_rate(ht, 0.0, -v)(at) == v


@pytest.mark.parametrize("d0_frac", [0.8, -0.3])
@pytest.mark.parametrize("u", [0.7, -1.2])
def test_straight_rolling_decays_over_unyawed_length(d0_frac: float, u: float) -> None:
    ht = hand_main(MAIN_STATIC)
    d0 = d0_frac * MU * ht.load / ht.k
    dx = ht.lu / 400.0
    d = rk4(kernel_rate(ht, u, 0.0), d0, dx / abs(u), 2000)  # 5 L_u
    for i in (1, 100, 400, 1000, 2000):
        x = i * dx  # rolled distance |u| t
        assert d[i] == pytest.approx(d0 * math.exp(-x / ht.lu), rel=1e-6)


def test_slip_angle_and_zero_velocity() -> None:
    assert T.slip_angle(1.0, math.tan(0.1)) == pytest.approx(0.1, rel=1e-14)
    assert T.slip_angle(-1.0, math.tan(0.1)) == pytest.approx(0.1, rel=1e-14)
    assert T.slip_angle(0.0, 0.3) == pytest.approx(math.pi / 2, rel=1e-15)
    assert T.slip_angle(0.0, -0.3) == pytest.approx(-math.pi / 2, rel=1e-15)
    ht = hand_main(MAIN_STATIC)
    for d in (-0.01, 0.0, 0.004):
        assert kernel_rate(ht, 0.0, 0.0)(d) == 0.0  # at rest nothing changes


def test_reported_slip_angle_is_zero_at_standstill_and_atan2_when_moving() -> None:
    """At rest the slip angle is undefined: micrometre-per-second noise would read up to +-90 deg, so the
    reported angle is 0 below 1 mm/s of hub speed and atan2(v, |u|) above it."""
    assert T.reported_slip_angle(1e-6, 4e-6) == 0.0  # atan2 alone: 76 deg
    assert math.degrees(T.slip_angle(1e-6, 4e-6)) == pytest.approx(75.96, abs=0.01)
    assert T.reported_slip_angle(0.0, 9.9e-4) == 0.0
    assert T.reported_slip_angle(0.0, 1.01e-3) == pytest.approx(math.pi / 2, rel=1e-15)
    assert T.reported_slip_angle(-0.1, 0.01) == pytest.approx(math.atan(0.1), rel=1e-14)  # |u|: either way
    assert T.reported_slip_angle(0.1, -0.01) == pytest.approx(-math.atan(0.1), rel=1e-14)
