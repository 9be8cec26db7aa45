"""Verification of the Smiley-Horne tire's lateral properties against hand calculations: the relaxation
lengths, half footprint and cornering power (Eqs 20-23), the steady side force (Eqs 24, 25), and the worked
table of the default main and tail tires.

Every expected value is computed by hand from the corrected equations of docs/model.md ("Tire, Eqs
(16)-(31), (42)"), here, in tests/model/tire_reference.py or in heliman_env/sim/validation/hand.py (plain
Python and `math`, shared with `heliman validate`), or is an invariant of the equations; nothing the code
under test returns is used as its own reference. The tire kernels are fed hand-computed tire properties where
they need them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from heliman_env.model import tire as T
from heliman_env.sim.validation.hand import hand_fz, hand_tire
from tests.model.tire_reference import (
    MAIN,
    MAIN_STATIC,
    MU,
    TAIL,
    TAIL_STATIC,
    hand_fss,
    hand_main,
    main_tire,
    tail_tire,
)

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
