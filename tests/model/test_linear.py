"""heliman_env.model.linear: the steady tow found by simulation and the plant's lateral derivative about it,
checked against central differences of one RK4 step of the batched plant (the plant's own integrator)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sla

from heliman_env.model import Plant, load_aircraft, load_deck
from heliman_env.model import layout as L
from heliman_env.model.linear import _lateral_indices, lateral_state_names, trim


@pytest.fixture(scope="module")
def operating_point():
    return trim(0.2)


def _jacobian(op, n: int, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    a = np.column_stack([(op.lateral_derivative(eps * e, 0.0) - op.lateral_derivative(-eps * e, 0.0)) / (2 * eps)
                         for e in np.eye(n)])
    b = (op.lateral_derivative(np.zeros(n), eps) - op.lateral_derivative(np.zeros(n), -eps)) / (2 * eps)
    return a, b


def test_trim_is_a_steady_straight_tow(operating_point):
    op = operating_point
    n = len(lateral_state_names(op.n_tires))
    assert n == 7 + op.n_tires and op.castor_trim == 0.0 and op.probe_x == pytest.approx(0.10)
    rates = op.lateral_derivative(np.zeros(n), 0.0)
    assert np.abs(rates).max() < 1e-6  # at rest in the lateral state
    assert op._y[L.Y_XD] == pytest.approx(0.2, rel=1e-3)


def test_lateral_derivative_matches_finite_differences_of_the_batched_plant(operating_point):
    """expm(A dt) and the input response, A and B the Jacobians of the lateral derivative, must agree with
    central differences of one RK4 step (dt = 1 ms) of the batched plant about the same operating point; the
    longitudinal states do not respond to lateral perturbations at psi = 0 (decoupling)."""
    op = operating_point
    idx = _lateral_indices(op.n_tires)
    n = len(idx)
    A, B = _jacobian(op, n)
    dt, eps = 1e-3, 1e-6
    plant = Plant(load_aircraft(), load_deck(), num_envs=2 * (n + 1), dt=dt)
    plant.state[:] = op._s
    plant.params[:] = op._p
    plant.tire_props[:] = op._tp
    plant.inputs[:] = op._u
    for j in range(n):
        plant.state[2 * j, idx[j]] += eps
        plant.state[2 * j + 1, idx[j]] -= eps
    for k, sign in ((2 * n, 1.0), (2 * n + 1, -1.0)):  # input: claw lateral velocity, held
        plant.state[k, L.S_CLAW_VY] += sign * eps
        plant.inputs[k, L.U_RSD_VY] = sign * eps
    plant.step(1)
    Y = plant.state[:, idx]
    phi = np.column_stack([(Y[2 * j] - Y[2 * j + 1]) / (2 * eps) for j in range(n)])
    expected = sla.expm(A * dt)
    scale = np.abs(expected).max(axis=0)
    assert np.all(np.abs(phi - expected).max(axis=0) / scale < 1e-3)
    gamma = (Y[2 * n] - Y[2 * n + 1]) / (2 * eps)
    series = sum(np.linalg.matrix_power(A * dt, k) / math.factorial(k + 1) for k in range(10)) @ B * dt
    np.testing.assert_allclose(gamma, series, rtol=1e-4, atol=1e-9 * np.abs(series).max())
    lon = [L.Y_XD, L.Y_CLAW_X]
    dlon = np.column_stack([(plant.state[2 * j, lon] - plant.state[2 * j + 1, lon]) / (2 * eps) for j in range(n)])
    assert np.abs(dlon).max() < 1e-6


def test_trim_refuses_a_standstill():
    with pytest.raises(ValueError, match="rolling tow"):
        trim(0.0)


# ---------------------------------------------------------------------------------------- stability
# docs/model.md, "Stability of the towed aircraft": the heading mode of the eight ways to tow, against the
# shared hand quasi-static rate (heliman_env/sim/validation/hand.py) and the full nonlinear plant.
V = 0.25  # m/s
LONG = load_deck().replace(rsd_travel_x=(-3.0, 400.0))  # room for minutes of tow


def heading_rate_on_the_plant(op, seconds: float, start: float = math.radians(0.05)) -> float:
    """Slope of log|psi| of the nonlinear plant started from the operating point with the heading `start` off,
    fitted after the first 10 s (the fast modes gone)."""
    plant = op.plant(heading_offset=start)
    t, psi = [], []
    for k in range(round(seconds / 0.1)):
        plant.step(10)
        t.append(0.1 * (k + 1))
        psi.append(abs(plant.q[0, 2]))
    t, psi = np.array(t), np.array(psi)
    return float(np.polyfit(t[t >= 10.0], np.log(psi[t >= 10.0]), 1)[0])


def test_locked_and_floated_operating_points():
    op = trim(V, castor="locked", floated=True)
    assert op.castor_locked and op.floated and op.castor_trim == 0.0
    assert op.state_names == ["y", "psi", "y_dot", "psi_dot", "claw_y", *(f"d_{k}" for k in range(op.n_tires))]
    assert np.abs(op.lateral_derivative(np.zeros(len(op.state_names)), 0.0)).max() < 1e-6
    assert op._s[L.S_LOCK_ENGAGED] == 1.0 and op._u[L.U_FLOAT] == 1.0
    held, _ = trim(V, castor="locked").state_matrix()
    assert held.shape == (len(op.state_names) - 1,) * 2  # the held claw is an input, not a state
    with pytest.raises(ValueError, match="castor='stuck'"):
        trim(V, castor="stuck")


def test_the_trim_is_a_corner_of_the_tire_law_and_each_branch_has_the_cornering_power():
    """At the trim (d = 0, no slip) the tire transient switches law: a step of d one way builds (length L_b =
    N / K_y), the other way relaxes (L_u), so central differences there take the mean of the two -|u| / L
    for d's coefficient (or -|u| / L_u, should the trim's round-off slip be exactly 0) and the building law's
    for the slip: a steady force below the cornering power N psi. Inside either branch the law settles at
    the Smiley-Horne N psi (hand, Eqs 20-23: the main tire at its static load, L_b = L_y + L_h)."""
    from heliman_env.sim.validation.hand import hand_static_loads, hand_tire_of_type

    a, d = load_aircraft(), load_deck()
    main = a.tires[0]
    ht = hand_tire_of_type(hand_static_loads(a, d.gravity)[main.name], main.tire.width, main.tire.radius,
                           main.tire.inflation_pressure, main.tire.rated_pressure, main.tire.tire_type)
    build, relax = -V / (ht.n / ht.k), -V / ht.lu
    op = trim(V, castor="locked")
    names = op.state_names
    k, v = names.index("d_0"), names.index("y_dot")
    corner, _ = op.jacobian()
    assert corner[k, k] == pytest.approx(0.5 * (build + relax), rel=1e-3) or corner[k, k] == pytest.approx(relax)
    assert corner[k, v] == pytest.approx(-1.0, rel=1e-6)
    # the corner's steady deflection per unit slip, |d / psi| = |A_dv / A_dd| |u|, i.e. its cornering stiffness / K_y
    assert abs(corner[k, v] / corner[k, k]) * V < 0.9 * ht.n / ht.k
    for branch, rate in (("build", build), ("relax", relax)):
        A, _ = op.jacobian(branch=branch)
        assert A[k, k] == pytest.approx(rate, rel=1e-3), branch
        steady = abs(A[k, v] / A[k, k]) * V  # |d| per unit slip at d' = 0: the cornering stiffness over K_y
        assert steady == pytest.approx(ht.n / ht.k, rel=1e-3), branch


@pytest.mark.parametrize(("castor", "speed", "floated", "tolerance"), [
    ("free", V, False, 0.05), ("free", -V, False, 0.05), ("locked", V, False, 0.05), ("locked", -V, False, 0.10),
    ("locked", V, True, 0.05), ("locked", -V, True, 0.05),
])
def test_heading_mode_against_the_hand_quasi_static_rate(castor, speed, floated, tolerance):
    """The building branch's heading mode against hand_towed_heading_rate: tires as steady cornering
    springs, no inertia (the free castor's single axle diverges at V / 1.4 m whatever the probe's compliance;
    the locked aircraft's cornering-power centre is 0.27 m ahead of the c.m., the probe 0.10 m: towed forward
    from behind it, it diverges slowly; floated it is nearly neutral, turned only by the claw's 2.2 kN pull)."""
    from heliman_env.sim.validation.hand import hand_towed_heading_rate

    op = trim(speed, aircraft=load_aircraft(), deck=LONG, castor=castor, floated=floated)
    lam = op.eigenvalues(branch="build")
    hand = hand_towed_heading_rate(load_aircraft(), load_deck(), speed, castor == "locked", floated)
    slow = lam[np.abs(lam) < 0.5]
    mode = slow[np.argmin(np.abs(slow - hand))]
    assert abs(mode.imag) < 1e-9
    assert mode.real == pytest.approx(hand, rel=tolerance)
    relax = op.eigenvalues(branch="relax")
    assert np.min(np.abs(relax - mode)) < 0.01 * abs(mode)  # the slow mode does not care which branch


@pytest.mark.parametrize("speed", [V, -V])
def test_a_locked_traverse_with_the_probe_held_diverges_forward_and_converges_aft(speed):
    """docs/model.md used to call the locked traverse stable; the analysis says it diverges forward (+0.008
    /s: towed from behind the tires' cornering-power centre) and converges aft (-0.010 /s). The nonlinear
    plant, started 0.05 deg off the steady tow, does what the hand rate says, to 5 %."""
    from heliman_env.sim.validation.hand import hand_towed_heading_rate

    op = trim(speed, aircraft=load_aircraft(), deck=LONG, castor="locked")
    hand = hand_towed_heading_rate(load_aircraft(), load_deck(), speed, True, False)
    assert math.copysign(1.0, hand) == math.copysign(1.0, speed)
    rate = heading_rate_on_the_plant(op, 300.0)
    assert rate == pytest.approx(hand, rel=0.05)


def test_a_locked_traverse_with_the_probe_floated_is_neutral():
    """Floated, the locked aircraft rolls along its heading (case 2): the heading changes by the hand rate
    |V| F_T a / J_n = 3.0e-5 /s, 0.2 % a minute, and not at the held rate."""
    from heliman_env.sim.validation.hand import hand_towed_heading_rate

    op = trim(V, aircraft=load_aircraft(), deck=LONG, castor="locked", floated=True)
    start = math.radians(0.05)
    plant = op.plant(heading_offset=start)
    plant.step(6000)
    rate = math.log(plant.q[0, 2] / start) / 60.0
    hand = hand_towed_heading_rate(load_aircraft(), load_deck(), V, True, True)
    assert hand == pytest.approx(3.0e-5, rel=0.05)
    assert abs(rate - hand) < 0.2 * hand
