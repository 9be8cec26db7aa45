"""Verification of the Smiley-Horne tire's vertical model against hand calculations: the corrected f1 (Eq
19), the pressure and vertical force at a deflection (Eqs 17, 18) and the deflection at a load (Eq 18
inverted).

Every expected value is computed by hand from the corrected equations of docs/model.md ("Tire, Eqs
(16)-(31), (42)"), here, in tests/model/tire_reference.py or in heliman_env/sim/validation/hand.py (plain
Python and `math`, shared with `heliman validate`), or is an invariant of the equations; nothing the code
under test returns is used as its own reference. The tire kernels are fed hand-computed tire properties where
they need them.
"""

from __future__ import annotations

import pytest

from heliman_env.model import tire as T
from heliman_env.sim.validation.hand import hand_deflection, hand_fz, hand_pressure
from tests.model.tire_reference import MAIN, MAIN_STATIC, TAIL, TAIL_STATIC, main_tire, tail_tire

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
