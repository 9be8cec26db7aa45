"""Verification of the Smiley-Horne tire sub-model, Eqs (16)-(31) and (42), against hand calculations.

Every expected value is computed by hand from the corrected equations of docs/model.md ("Tire, Eqs
(16)-(31), (42)"), here or in heliman_env/sim/validation/hand.py (plain Python and `math`, shared with
`heliman validate`), or is an invariant of the equations; nothing the code under test returns is used as
its own reference. The tire kernels are fed hand-computed tire properties where they need them.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from heliman_env.model import tire as T
from heliman_env.model.tire import SmileyHorneTire
from heliman_env.sim.validation.hand import HandTire, hand_deflection, hand_fz, hand_pressure, hand_tire

# Default tires (data/aircraft/sh60b.toml): width, radius, rated, inflation (gauge), C_tz, tau (type VII).
MAIN = dict(width=0.254, radius=0.33, rated=0.93e6, inflation=0.93e6, c_tz=0.03, tau=2.0)
TAIL = dict(width=0.152, radius=0.19, rated=0.86e6, inflation=0.86e6, c_tz=0.03, tau=2.0)
MAIN_STATIC = 30_780.0  # N per main tire
TAIL_STATIC = 13_365.0  # N per tail tire
MU = 0.5  # deck friction used in the transient checks


def rel(a: float, b: float) -> float:
    """Relative difference |a - b| / |b|."""
    return abs(a - b) / abs(b)


# ---------------------------------------------------------------------------------------------------
# Independent hand implementation of the corrected formulas: heliman_env/sim/validation/hand.py (hand_f1,
# hand_pressure, hand_fz, hand_deflection, hand_ly_shape, hand_tire), plus the few used only here
# ---------------------------------------------------------------------------------------------------


def hand_main(load: float) -> HandTire:
    """The hand properties of the default main tire at `load` N."""
    m = MAIN
    return hand_tire(load, m["width"], m["radius"], m["inflation"], m["rated"], m["c_tz"], m["tau"])


def hand_fss(n: float, load: float, mu: float, psi: float) -> float:
    """Eqs 24-25: sgn(psi) mu F_z (phi - 4 phi^3 / 27), saturated at phi = 1.5."""
    phi = n * abs(psi) / (mu * load)
    g = 1.0 if phi > 1.5 else phi - 4.0 * phi**3 / 27.0
    return math.copysign(mu * load * g, psi) if psi != 0.0 else 0.0


def main_tire() -> SmileyHorneTire:
    return SmileyHorneTire(
        width=0.254, radius=0.33, rated_pressure=0.93e6, inflation_pressure=0.93e6, tire_type="VII"
    )


def tail_tire() -> SmileyHorneTire:
    return SmileyHorneTire(
        width=0.152, radius=0.19, rated_pressure=0.86e6, inflation_pressure=0.86e6, tire_type="VII"
    )


# ---------------------------------------------------------------------------------------------------
# 1. Eq 19, corrected f1
# ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("c_tz", [0.02, 0.03])
def test_f1_continuous_at_branch_point(c_tz: float) -> None:
    xb = 10.0 * c_tz / 3.0
    # Hand values at the branch point: 0.96 (10C/3) + 0.216 (10C/3)^2 / C = 3.2C + 2.4C = 5.6C = 2.4 (7C/3).
    assert T.deflection_function(xb, c_tz) == pytest.approx(5.6 * c_tz, rel=1e-12)
    eps = 1e-12
    assert T.deflection_function(xb - eps, c_tz) == pytest.approx(5.6 * c_tz, rel=1e-9)
    assert T.deflection_function(xb + eps, c_tz) == pytest.approx(5.6 * c_tz, rel=1e-9)
    # Slope 0.96 + 0.432 (10C/3)/C = 2.4 on the left, 2.4 on the right.
    assert T.deflection_function_slope(xb, c_tz) == pytest.approx(2.4, rel=1e-12)
    assert T.deflection_function_slope(xb + 1e-9, c_tz) == pytest.approx(2.4, rel=1e-12)
    h = 1e-7
    left = (T.deflection_function(xb, c_tz) - T.deflection_function(xb - h, c_tz)) / h
    right = (T.deflection_function(xb + h, c_tz) - T.deflection_function(xb, c_tz)) / h
    assert left == pytest.approx(2.4, abs=1e-5)  # FD error 0.216 h / C <= 1.1e-6
    assert right == pytest.approx(2.4, abs=1e-5)


@pytest.mark.parametrize("c_tz", [0.02, 0.03])
def test_f1_value_on_each_side(c_tz: float) -> None:
    xb = 10.0 * c_tz / 3.0
    x_lo, x_hi = 0.5 * xb, 2.0 * xb
    assert T.deflection_function(x_lo, c_tz) == pytest.approx(0.96 * x_lo + 0.216 * x_lo**2 / c_tz, rel=1e-13)
    assert T.deflection_function(x_hi, c_tz) == pytest.approx(2.4 * (x_hi - c_tz), rel=1e-13)
    assert T.deflection_function_slope(x_lo, c_tz) == pytest.approx(0.96 + 0.432 * x_lo / c_tz, rel=1e-13)


def test_f1_literal_values() -> None:
    # C = 0.03: x = 0.05 -> 0.048 + 0.216 * 0.0025 / 0.03 = 0.066; x = 0.2 -> 2.4 * 0.17 = 0.408.
    assert T.deflection_function(0.05, 0.03) == pytest.approx(0.066, rel=1e-12)
    assert T.deflection_function(0.2, 0.03) == pytest.approx(0.408, rel=1e-12)
    # C = 0.02: x = 0.03 -> 0.0288 + 0.216 * 0.0009 / 0.02 = 0.0288 + 0.00972 = 0.03852.
    assert T.deflection_function(0.03, 0.02) == pytest.approx(0.03852, rel=1e-12)


# ---------------------------------------------------------------------------------------------------
# 2. Eqs 17, 18 at a given deflection
# ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("dz", "p_hand", "fz_hand"),
    [
        # main tire; x = d_z / w: 0.0394 (quadratic branch of Eq 19) and 0.1575 (linear branch)
        (0.01, 930_922.8033285612, 5_118.323999105852),
        (0.04, 944_764.8532569793, 32_428.088564830898),
    ],
)
def test_pressure_and_vertical_force_main(dz: float, p_hand: float, fz_hand: float) -> None:
    w, r, p0, pr, c = 0.254, 0.33, 0.93e6, 0.93e6, 0.03
    # Hand: P = P0 + (1.5 w / 2r)(P0 + 101325)(d_z/w)^2; F_z = (P + 0.08 P_r) w sqrt(2 r w) f1.
    p = p0 + (1.5 * 0.254 / 0.66) * (0.93e6 + 101_325.0) * (dz / 0.254) ** 2
    assert p == pytest.approx(p_hand, rel=1e-12)  # the literal is the same hand number
    assert T.loaded_pressure(dz, w, r, p0) == pytest.approx(p_hand, rel=1e-12)
    assert T.vertical_force(dz, w, r, p0, pr, c) == pytest.approx(fz_hand, rel=1e-12)
    assert main_tire().vertical_force(dz) == pytest.approx(fz_hand, rel=1e-12)


def test_pressure_and_vertical_force_tail_and_slope() -> None:
    t = TAIL
    w, r, p0, pr, c = t["width"], t["radius"], t["inflation"], t["rated"], t["c_tz"]
    for dz in (0.005, 0.0152, 0.03):
        assert T.loaded_pressure(dz, w, r, p0) == pytest.approx(hand_pressure(dz, w, r, p0), rel=1e-13)
        assert T.vertical_force(dz, w, r, p0, pr, c) == pytest.approx(hand_fz(dz, w, r, p0, pr, c), rel=1e-12)
        # Newton slope against a central difference of the hand F_z (away from the branch point).
        if abs(dz / w - 10 * c / 3) > 1e-3:
            h = 1e-7
            fd = (hand_fz(dz + h, w, r, p0, pr, c) - hand_fz(dz - h, w, r, p0, pr, c)) / (2 * h)
            assert T.vertical_force_slope(dz, w, r, p0, pr, c) == pytest.approx(fd, rel=1e-6)
    assert T.loaded_pressure(0.0, w, r, p0) == p0  # unloaded: gauge inflation pressure


# ---------------------------------------------------------------------------------------------------
# 3. Inversion of Eq 18
# ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "load", [500.0, 5_000.0, 15_000.0, 17_000.0, 20_000.0, MAIN_STATIC, 40_000.0, 120_000.0]
)
def test_main_deflection_inverts_vertical_force(load: float) -> None:
    m = MAIN
    args = (m["width"], m["radius"], m["inflation"], m["rated"], m["c_tz"])
    xb_dz = m["width"] * 10.0 * m["c_tz"] / 3.0  # 0.0254 m, about 17.65 kN
    for guess in (0.0, 0.03, 0.5, 5.0, -1.0):  # inside and outside the bracket [0, 2r]
        dz = T.vertical_deflection(load, *args, guess)
        assert 0.0 < dz < 2.0 * m["radius"]
        assert hand_fz(dz, *args) == pytest.approx(load, rel=1e-10)
    dz = main_tire().at_load(load).vertical_deflection
    assert hand_fz(dz, *args) == pytest.approx(load, rel=1e-10)
    # The chosen loads land on the Eq 19 branch that a hand check of F_z at the branch point predicts.
    assert (dz <= xb_dz) == (load <= hand_fz(xb_dz, *args))


def test_deflection_covers_both_branches_and_tail() -> None:
    m, t = MAIN, TAIL
    main_args = (m["width"], m["radius"], m["inflation"], m["rated"], m["c_tz"])
    fb = hand_fz(m["width"] * 0.1, *main_args)  # F_z at x = 10 C/3 = 0.1
    assert 17_000.0 < fb < 18_000.0  # so 15 kN is on the quadratic branch and 20 kN on the linear one
    tail_args = (t["width"], t["radius"], t["inflation"], t["rated"], t["c_tz"])
    for load in (2_000.0, TAIL_STATIC, 30_000.0):
        dz = tail_tire().at_load(load).vertical_deflection
        assert hand_fz(dz, *tail_args) == pytest.approx(load, rel=1e-10)
        assert dz == pytest.approx(hand_deflection(load, *tail_args), rel=1e-9)
    assert T.vertical_deflection(0.0, *main_args, 0.0) == 0.0
    assert T.vertical_deflection(-10.0, *main_args, 0.0) == 0.0


# ---------------------------------------------------------------------------------------------------
# 4. Eqs 20-23
# ---------------------------------------------------------------------------------------------------

W, R, PR = 0.254, 0.33, 0.93e6
P_FIXED = 0.94e6  # pressure held fixed so only s = d_z / 2r varies in Eq 22
A_FIXED = (2.8 - 0.8 * P_FIXED / PR) * W  # the (2.8 - 0.8 P/P_r) w factor


def ly_of_s(s: float) -> float:
    return T.yawed_relaxation_length(s * 2.0 * R, W, R, P_FIXED, PR)


@pytest.mark.parametrize(
    ("s", "shape"),
    [
        (0.03, 11.0 * 0.03),  # 0.33
        (0.06, 64.0 * 0.06 - 500.0 * 0.0036 - 1.4045),  # 3.84 - 1.8 - 1.4045 = 0.6355
        (0.10, 0.9075 - 0.4),  # 0.5075
    ],
)
def test_yawed_relaxation_length_branches(s: float, shape: float) -> None:
    assert ly_of_s(s) == pytest.approx(shape * A_FIXED, rel=1e-12)


@pytest.mark.parametrize(("s0", "value", "slope"), [(0.053, 0.583, 11.0), (0.068, 0.6355, -4.0)])
def test_yawed_relaxation_length_c1_at_joins(s0: float, value: float, slope: float) -> None:
    # Hand: at 0.053, 11 s = 0.583 and 64 s - 500 s^2 - 1.4045 = 0.583, slopes 11 and 64 - 1000 s = 11;
    # at 0.068, 0.6355 from both sides, slopes 64 - 68 = -4 and -4.
    for s in (s0 - 1e-12, s0, s0 + 1e-12):
        assert ly_of_s(s) == pytest.approx(value * A_FIXED, rel=1e-9)
    h = 1e-6
    left = (ly_of_s(s0) - ly_of_s(s0 - h)) / h / A_FIXED
    right = (ly_of_s(s0 + h) - ly_of_s(s0)) / h / A_FIXED
    assert left == pytest.approx(slope, abs=2e-3)  # FD error 500 h = 5e-4
    assert right == pytest.approx(slope, abs=2e-3)


def test_unyawed_relaxation_length_and_stiffness() -> None:
    dz, p = 0.04, 0.945e6
    # Eq 21: (2.8 - 0.8 * 0.945/0.93)(1 - 4.5 * 0.04/0.66) * 0.254
    lu = (2.8 - 0.8 * 0.945e6 / 0.93e6) * (1.0 - 4.5 * 0.04 / 0.66) * 0.254
    assert T.unyawed_relaxation_length(dz, W, R, p, PR) == pytest.approx(lu, rel=1e-13)
    # 1.987097 * 0.727273 * 0.254
    assert lu == pytest.approx(0.367071, abs=1e-6)
    # Eq 20: tau w (P + 0.24 P_r)(1 - 0.7 d_z / w), tau = 2 (type VII) and 3 (type I)
    for tau in (2.0, 3.0):
        k = tau * 0.254 * (0.945e6 + 0.24 * 0.93e6) * (1.0 - 0.7 * 0.04 / 0.254)
        assert T.lateral_stiffness(dz, W, p, PR, tau) == pytest.approx(k, rel=1e-13)
    # 0.508 * 1.1682e6 * 0.889764
    assert T.lateral_stiffness(dz, W, p, PR, 2.0) == pytest.approx(528_026.4, rel=1e-7)


@pytest.mark.parametrize("dz", [0.0, 0.001, 0.02, 0.04, 0.1])
def test_half_footprint_and_cornering_power(dz: float) -> None:
    lh = T.half_footprint_length(dz, R)
    assert lh == pytest.approx(math.sqrt(2.0 * R * dz - dz**2), rel=1e-13, abs=0.0)
    assert lh**2 + (R - dz) ** 2 == pytest.approx(R**2, rel=1e-12)  # chord of the undeflected circle
    k, ly = 5.3e5, 0.3
    assert T.cornering_power(k, ly, lh) == pytest.approx(
        k * (ly + math.sqrt(2 * R * dz - dz * dz)), rel=1e-13
    )


def test_half_footprint_literal() -> None:
    # d_z = 0.04, r = 0.33: sqrt(0.0264 - 0.0016) = sqrt(0.0248) = 0.157480...
    assert T.half_footprint_length(0.04, 0.33) == pytest.approx(math.sqrt(0.0248), rel=1e-13)
    assert T.half_footprint_length(0.04, 0.33) == pytest.approx(0.1574802, rel=1e-6)


# ---------------------------------------------------------------------------------------------------
# 5. Eqs 24-25
# ---------------------------------------------------------------------------------------------------

# N psi / (mu F_z) = 1.2e5 * 0.125 / (0.5 * 2e4) = 1.5 exactly in binary floating point.
N_EX, LOAD_EX, MU_EX, PSI_EX = 1.2e5, 2.0e4, 0.5, 0.125


def test_fss_equals_friction_at_phi_1p5() -> None:
    # phi - 4 phi^3 / 27 = 1.5 - 13.5 / 27 = 1.0 exactly
    assert T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, PSI_EX) == MU_EX * LOAD_EX
    assert T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, -PSI_EX) == -MU_EX * LOAD_EX
    assert T.sliding_slip_angle(N_EX, LOAD_EX, MU_EX) == pytest.approx(PSI_EX, rel=1e-15)


def test_fss_slope_zero_at_saturation() -> None:
    h = 1e-6  # rad
    f0 = T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, PSI_EX)
    left = (f0 - T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, PSI_EX - h)) / h
    right = (T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, PSI_EX + h) - f0) / h
    # Initial slope is N; dF/dpsi = N (1 - 4 phi^2 / 9) = 0 at phi = 1.5 (left FD ~ N * 4/3 * dphi).
    assert abs(left) < 1e-3 * N_EX
    assert right == 0.0
    small = 1e-7
    assert T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, small) / small == pytest.approx(N_EX, rel=1e-9)


@pytest.mark.parametrize("psi", [1e-4, 0.01, 0.05, 0.1, 0.124])
def test_fss_below_saturation_by_hand_and_odd(psi: float) -> None:
    phi = 1.2e5 * psi / 1.0e4
    expected = 1.0e4 * (phi - 4.0 * phi**3 / 27.0)
    f = T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, psi)
    assert f == pytest.approx(expected, rel=1e-13)
    assert f < MU_EX * LOAD_EX
    assert T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, -psi) == -f


def test_fss_literal_and_saturation() -> None:
    # psi = 0.05: phi = 0.6, 0.6 - 4 * 0.216 / 27 = 0.6 - 0.032 = 0.568 -> 5680 N
    assert T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, 0.05) == pytest.approx(5680.0, rel=1e-12)
    for psi in (0.1251, 0.2, 0.5, math.pi / 2):
        assert T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, psi) == MU_EX * LOAD_EX
        assert T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, -psi) == -MU_EX * LOAD_EX
    assert T.steady_state_lateral_force(N_EX, LOAD_EX, MU_EX, 0.0) == 0.0
    assert T.steady_state_lateral_force(N_EX, 0.0, MU_EX, 0.1) == 0.0  # unloaded tire: no force


def test_fss_class_method_matches_hand() -> None:
    ht = hand_main(MAIN_STATIC)
    for psi in (-0.2, -0.03, 0.01, 0.05, 0.2):
        f = main_tire().steady_state_lateral_force(MAIN_STATIC, psi, MU)
        assert f == pytest.approx(hand_fss(ht.n, MAIN_STATIC, MU, psi), rel=1e-9)


# ---------------------------------------------------------------------------------------------------
# 6. Worked table for the default main tire (and the tail tire at its static load)
# ---------------------------------------------------------------------------------------------------

TABLE_FIELDS = [
    ("vertical_deflection", "dz"),
    ("pressure", "p"),
    ("lateral_stiffness", "k"),
    ("unyawed_relaxation_length", "lu"),
    ("yawed_relaxation_length", "ly"),
    ("half_footprint_length", "lh"),
    ("cornering_power", "n"),
]


@pytest.mark.parametrize("load", [20_000.0, MAIN_STATIC, 40_000.0])
def test_main_tire_worked_table(load: float, capsys: pytest.CaptureFixture[str]) -> None:
    ht = hand_main(load)
    state = main_tire().at_load(load)
    assert state.load == load
    for attr, field in TABLE_FIELDS:
        assert getattr(state, attr) == pytest.approx(getattr(ht, field), rel=1e-9), attr
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_worked_table_spans_the_three_ly_branches() -> None:
    # s = d_z / 2r from the hand bisection: 20 kN below 0.053, static in the middle, 40 kN above 0.068.
    s = [hand_main(load).dz / 0.66 for load in (20_000.0, MAIN_STATIC, 40_000.0)]
    assert s[0] < 0.053 < s[1] < 0.068 < s[2]
    # Sanity against rounded hand numbers for the static main tire.
    ht = hand_main(MAIN_STATIC)
    assert ht.dz == pytest.approx(0.03839, abs=1e-5)
    assert ht.n == pytest.approx(2.4957e5, rel=1e-4)


def test_tail_tire_table_and_props_kernel() -> None:
    t = TAIL
    ht = hand_tire(TAIL_STATIC, t["width"], t["radius"], t["inflation"], t["rated"], t["c_tz"], t["tau"])
    state = tail_tire().at_load(TAIL_STATIC)
    for attr, field in TABLE_FIELDS:
        assert getattr(state, attr) == pytest.approx(getattr(ht, field), rel=1e-9), attr
    # The batched-plant kernel: props = (load, d_z, K_y, L_u, L_y, N).
    props = np.zeros(6)
    T.tire_properties(
        TAIL_STATIC, t["width"], t["radius"], t["inflation"], t["rated"], t["c_tz"], t["tau"], 0.0, props
    )
    expected = [ht.load, ht.dz, ht.k, ht.lu, ht.ly, ht.n]
    np.testing.assert_allclose(props, expected, rtol=1e-9)


def test_max_load_by_hand() -> None:
    m = MAIN
    fmax = hand_fz(0.2 * 0.66, m["width"], m["radius"], m["inflation"], m["rated"], m["c_tz"])
    assert main_tire().max_load() == pytest.approx(fmax, rel=1e-12)
    state = main_tire().at_load(0.999 * fmax)
    assert state.unyawed_relaxation_length > 0.0 and state.yawed_relaxation_length > 0.0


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


# ---------------------------------------------------------------------------------------------------
# 9. Input validation
# ---------------------------------------------------------------------------------------------------


def test_bad_tire_type() -> None:
    with pytest.raises(ValueError, match=r"tire_type.*'II'"):
        SmileyHorneTire(
            width=0.254, radius=0.33, rated_pressure=0.93e6, inflation_pressure=0.93e6, tire_type="II"
        )


@pytest.mark.parametrize("field", ["width", "radius", "rated_pressure", "inflation_pressure"])
@pytest.mark.parametrize("bad", [-0.254, 0.0, math.nan])
def test_non_positive_dimensions(field: str, bad: float) -> None:
    kwargs: dict[str, float] = dict(
        width=0.254, radius=0.33, rated_pressure=0.93e6, inflation_pressure=0.93e6
    )
    kwargs[field] = bad
    with pytest.raises(ValueError, match=f"{field}={bad!r}"):
        SmileyHorneTire(**kwargs)


@pytest.mark.parametrize("load", [0.0, -100.0, math.nan, math.inf])
def test_bad_load(load: float) -> None:
    with pytest.raises(ValueError, match="load"):
        main_tire().at_load(load)


def test_load_beyond_range() -> None:
    m = MAIN
    fmax = hand_fz(0.2 * 0.66, m["width"], m["radius"], m["inflation"], m["rated"], m["c_tz"])
    with pytest.raises(ValueError, match=r"load=1\.5e\+06"):
        main_tire().at_load(1.5e6)
    with pytest.raises(ValueError, match="load"):
        main_tire().at_load(1.001 * fmax)
