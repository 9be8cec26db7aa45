"""heliman_env.nonlinear_system / linearize / reduce_model: the python-control systems over the plant.

Checked against independent references: the batched plant's own RK4 step (the state mapping), its
readings (the outputs), a tight adaptive integration of the nonlinear system (the linear models'
responses to small inputs), the kinematic tow instability V / l with l read from the aircraft's geometry,
the tire relaxation rate V / L_u with L_u from the plant's tire properties, and the PBH rank test."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import heliman_env
from heliman_env.model import Plant, load_aircraft, load_deck
from heliman_env.model import layout as L
from heliman_env.model.systems import INPUTS, PlantRows

control = pytest.importorskip("control")


def _main_axle_lever() -> float:
    """Main-axle centre ahead of the probe, m, from the aircraft's geometry (the kinematic steering arm)."""
    a = load_aircraft()
    mains = [t.position[0] for t in a.tires if not t.on_castor]
    return float(np.mean(mains)) - a.probe_position[0]


@pytest.fixture(scope="module")
def forward():
    return heliman_env.linearize(0.2)


def test_nonlinear_system_names_and_rk4_step_match_the_batched_plant():
    """One RK4 step of the nlsys's update function from a perturbed state equals the batched plant's step
    (claw velocity held at its command, no limit active): the named states map onto the plant's state."""
    sys = heliman_env.nonlinear_system()
    assert list(sys.state_labels) == ["x", "y", "psi", "gamma", "x_dot", "y_dot", "psi_dot", "gamma_dot", "claw_x",
                                      "claw_y", "d_main_left", "d_main_right", "d_tail_left", "d_tail_right",
                                      "z_main_left", "z_main_right", "z_tail_left", "z_tail_right"]
    assert list(sys.input_labels) == list(INPUTS)
    assert {"probe_fx", "probe_fy", "probe_force", "fy_main_left", "fy_tail_right", "psi"} <= set(sys.output_labels)
    plant = Plant(load_aircraft(), load_deck(), num_envs=1, dt=0.01)
    plant.reset(x=1.0, y=0.05, heading=0.03, castor_angle=0.2, velocity=(0.15, 0.01), yaw_rate=0.004,
                castor_rate=-0.02, claw_offset=(0.012, -0.004), tire_deflections=np.array([1e-3, -2e-3, 5e-4, 0.0]))
    u = np.array([0.15, 0.02, 0.0, 3.0, -4.0])
    plant.state[0, L.S_CLAW_VX], plant.state[0, L.S_CLAW_VY] = u[0], u[1]
    plant.set_rsd_velocity(u[0], u[1])
    plant.set_wind(u[3], u[4])
    q, qd = plant.q[0].copy(), plant.qd[0].copy()
    plant.state[0, L.Y_TIRE_Z : L.Y_TIRE_Z + 4] = [2e-5, -1e-5, 4e-6, 0.0]  # within z_max (about 1 cm)
    x0 = np.r_[q, qd, plant.claw_position[0], plant.state[0, L.Y_TIRE_D : L.Y_TIRE_D + 4],
               plant.state[0, L.Y_TIRE_Z : L.Y_TIRE_Z + 4]]
    plant.step(1)
    h = 0.01
    # the plant solves the tire loads at the start of a step and holds them over its RK4 stages; the
    # system's rows solve them at every evaluation (so: solved at x0, then held, for the exact comparison)
    rows = PlantRows(load_aircraft(), load_deck(), "free")
    np.testing.assert_array_equal(sys._rhs(0.0, x0, u), rows.derivative(x0, u))
    rows.follow_loads = False
    f = lambda x: rows.derivative(x, u)  # noqa: E731
    k1 = f(x0)
    k2 = f(x0 + 0.5 * h * k1)
    k3 = f(x0 + 0.5 * h * k2)
    k4 = f(x0 + h * k3)
    x1 = x0 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    after = np.r_[plant.q[0], plant.qd[0], plant.claw_position[0], plant.state[0, L.Y_TIRE_D : L.Y_TIRE_D + 4],
                  plant.state[0, L.Y_TIRE_Z : L.Y_TIRE_Z + 4]]
    np.testing.assert_allclose(x1, after, rtol=0, atol=1e-12)
    g = lambda x: sys._rhs(0.0, x, u)  # noqa: E731  (the loads following the castor within the step)
    k1 = g(x0)
    k2 = g(x0 + 0.5 * h * k1)
    k3 = g(x0 + 0.5 * h * k2)
    k4 = g(x0 + h * k3)
    np.testing.assert_allclose(x0 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), after, rtol=0, atol=1e-7)


def test_outputs_are_the_plants_readings():
    plant = Plant(load_aircraft(), load_deck(), num_envs=1)
    plant.reset(heading=0.05, castor_angle=0.3, claw_offset=(0.013, 0.006), velocity=(0.1, 0.0))
    x = np.r_[plant.q[0], plant.qd[0], plant.claw_position[0], plant.state[0, L.Y_TIRE_D : L.Y_TIRE_D + 4],
              plant.state[0, L.Y_TIRE_Z : L.Y_TIRE_Z + 4]]
    plant.state[0, L.S_CLAW_VX] = 0.1
    plant.update_outputs()
    sys = heliman_env.nonlinear_system()
    y = dict(zip(sys.output_labels, sys._out(0.0, x, np.array([0.1, 0.0, 0.0, 0.0, 0.0]))))
    assert y["probe_fx"] == pytest.approx(plant.probe_force[0, 0], rel=1e-12)
    assert y["probe_fy_h"] == pytest.approx(plant.probe_force_helicopter[0, 1], rel=1e-12)
    assert [y[f"fy_{t}"] for t in plant.tire_names] == pytest.approx(list(plant.tire_lateral_force[0]), rel=1e-12)
    assert y["probe_x"] == pytest.approx(plant.probe_position[0, 0], rel=1e-12)


def test_locked_castor_leaves_gamma_out():
    sys = heliman_env.linearize(0.2, "locked")
    assert "gamma" not in sys.state_labels and "gamma_dot" not in sys.state_labels
    assert sys.nstates == 12
    with pytest.raises(ValueError, match=r"castor='stuck'.*allowed"):
        heliman_env.linearize(0.2, "stuck")
    with pytest.raises(ValueError, match=r"inputs=\[.float.\]: choose \(each once\) from"):
        heliman_env.linearize(0.2, inputs=("float",))
    with pytest.raises(ValueError, match="rsd='jerk'"):
        heliman_env.linearize(0.2, rsd="jerk")


@pytest.mark.parametrize("speed", [0.2, 0.1, -0.2])
def test_tow_eigenvalue_is_v_over_l(speed):
    """The heading mode of a free-castored tow: psi' = V psi / l in the kinematic model (the main axle
    rolls along the heading, the probe l behind it is towed at V): unstable forward, stable aft."""
    lam = np.linalg.eigvals(np.asarray(heliman_env.linearize(speed).A))
    expected = speed / _main_axle_lever()
    nearest = lam[np.argmin(np.abs(lam - expected))]
    assert abs(nearest.imag) < 1e-9
    assert nearest.real == pytest.approx(expected, rel=0.06)
    assert (lam.real > 1e-6).sum() == (1 if speed > 0 else 0)


def _pulse_responses(speed: float, axis: int, amp: float = 0.002, horizon: float = 10.0):
    """Responses to a smooth 2 s pulse of claw velocity (raised cosine) on `axis`: the nonlinear plant
    (RK45, tight tolerances), the full linear model and its reduction (acceleration inputs), as deviations
    from the steady tow."""
    point = heliman_env.steady_tow(speed)
    rows = PlantRows(load_aircraft(), load_deck(), "free")
    x0, u0 = point.state_vector(), point.input_vector()
    t = np.linspace(0.0, horizon, 1001)
    dv = lambda s: amp * (np.sin(np.pi * s / 2.0) ** 2 if s < 2.0 else 0.0)  # noqa: E731
    acc = np.array([amp * (np.pi / 2 * np.sin(np.pi * s) if s < 2.0 else 0.0) for s in t])

    def inputs(s: float) -> np.ndarray:
        u = u0.copy()
        u[axis] += dv(s)
        return u

    sol = solve_ivp(lambda s, x: rows.derivative(x, inputs(s)), (0.0, horizon), x0, t_eval=t, rtol=1e-9,
                    atol=1e-12, max_step=0.004)
    nl = np.array([rows.outputs(sol.y[:, k], inputs(t[k])) for k in range(len(t))]) - rows.outputs(x0, u0)
    for name in ("x", "claw_x", "probe_x"):  # the steady tow moves at V
        nl[:, rows.outputs_names.index(name)] -= speed * t
    lin = heliman_env.linearize(point, rsd="acceleration")
    red = heliman_env.reduce_model(lin)
    a = np.zeros((2, len(t)))
    a[axis] = acc
    _, y_lin = control.forced_response(lin, t, a)
    _, y_red = control.forced_response(red.system, t, a)
    names = list(lin.output_labels)
    return {n: (nl[:, rows.outputs_names.index(n)], y_lin[names.index(n)], y_red[names.index(n)])
            for n in rows.outputs_names if n in names}  # the linear models hold the z_<tire> at the trim


@pytest.mark.parametrize("speed", [0.2, -0.2])
def test_linear_models_agree_with_the_nonlinear_plant_for_small_inputs(speed):
    """A 2 mm/s lateral claw pulse (2 mm of claw travel; castor swings about 1.5 deg): the full linear
    model follows the nonlinear plant to 1 % of each response's peak in y, psi, gamma and to 3 % of the
    force peak in the probe force; the reduced model to 1 % and 3 % as well (the residualised modes are
    barely excited by a smooth input). A fore-aft pulse: x to 1 %; the fore-aft probe force to 1 % (full)
    and 25 % (reduced: the lightly damped 15 rad/s probe mode it leaves out rings after the pulse)."""
    r = _pulse_responses(speed, 1)
    force_peak = max(np.abs(r["probe_fx"][0]).max(), np.abs(r["probe_fy"][0]).max())
    for name in ("y", "psi", "gamma", "claw_y"):
        nl, lin, red = r[name]
        peak = np.abs(nl).max()
        assert np.abs(lin - nl).max() < 0.01 * peak, name
        assert np.abs(red - nl).max() < 0.01 * peak, name
    for name in ("probe_fx", "probe_fy"):
        nl, lin, red = r[name]
        assert np.abs(lin - nl).max() < 0.03 * force_peak, name
        assert np.abs(red - nl).max() < 0.03 * force_peak, name
    r = _pulse_responses(speed, 0)
    nl, lin, red = r["x"]
    assert np.abs(lin - nl).max() < 0.01 * np.abs(nl).max()
    assert np.abs(red - nl).max() < 0.01 * np.abs(nl).max()
    nl, lin, red = r["probe_fx"]
    assert np.abs(lin - nl).max() < 0.01 * np.abs(nl).max()
    assert np.abs(red - nl).max() < 0.25 * np.abs(nl).max()


def test_reduced_model_is_controllable_and_keeps_the_low_frequency_response(forward):
    red = heliman_env.reduce_model(forward)
    sys = red.system
    A, B = np.asarray(sys.A), np.asarray(sys.B)
    n = A.shape[0]
    assert red.coordinates == ("x", "y", "psi", "gamma", "gamma_dot", "claw_y")
    assert np.all(np.abs(red.kept) <= 5.0) and np.all(np.abs(red.dropped) > 5.0)
    for lam in np.linalg.eigvals(A):  # PBH: rank [lam I - A, B] = n for every eigenvalue
        assert np.linalg.matrix_rank(np.hstack([lam * np.eye(n) - A, B]), tol=1e-8) == n
    # the full model is not: the left-minus-right deflections of each tire pair decay on their own. At a
    # straight tow the tire transient sits on the switch between relaxing (length L_u) and building up
    # (length N / K_y), where it is not differentiable; the central difference averages the two
    props = Plant(load_aircraft(), load_deck()).tire_properties
    lu = props["unyawed_relaxation_length"][0]
    lb = props["cornering_power"][0] / props["lateral_stiffness"][0]
    expected = sorted(-0.1 * (1 / lu[k] + 1 / lb[k]) for k in (0, 2))
    assert sorted(red.uncontrollable.real) == pytest.approx(expected, rel=1e-4)
    # the frequency response at 0.05 rad/s (the integrators make the DC gain infinite) is kept
    w = 0.05
    full = np.asarray(forward(1j * w))
    reduced = np.asarray(sys(1j * w))
    labels = list(forward.output_labels)
    for out in ("y", "psi", "probe_fy"):
        k = labels.index(out)
        np.testing.assert_allclose(reduced[k], full[k], rtol=0.01, atol=1e-6 * np.abs(full[k]).max())


def test_reduce_model_refuses_bad_cutoffs(forward):
    with pytest.raises(ValueError, match="cutoff"):
        heliman_env.reduce_model(forward, cutoff=-1.0)
    with pytest.raises(ValueError, match="not stable"):
        heliman_env.reduce_model(forward, cutoff=0.1)  # would residualise the unstable tow mode


def test_disturbance_inputs_are_the_plants_response_to_wind_and_deck_tilt():
    """The plant's derivative is linear in the drag force and the deck's in-plane gravity: the linear model's
    drag and gravity columns reproduce the derivative's change for a 9 m/s beam wind (the drag from
    model.aero) and a 0.5 deg deck roll (the gravity from model.deck_motion)."""
    from heliman_env.model.aero import drag_force
    from heliman_env.model.deck_motion import gravity_in_deck_frame

    a, d = load_aircraft(), load_deck()
    point = heliman_env.steady_tow(0.2)
    sys = heliman_env.linearize(point, inputs=("claw_vx", "claw_vy", "drag_x", "drag_y", "gravity_x", "gravity_y"))
    B = np.asarray(sys.B)
    rows = PlantRows.linear(a, d, point)
    x0, u0 = rows.state_vector(point), point.input_vector()
    f0 = rows.derivative(x0, u0)
    u = u0.copy()
    u[4] = 9.0  # wind_y
    change = rows.derivative(x0, u) - f0
    np.testing.assert_allclose(change, B[:, 3] * drag_force(9.0, d.air_density, a.drag_area[1]), rtol=1e-6,
                               atol=1e-9 * np.abs(change).max())
    # a 0.5 deg roll: the tire loads follow the tilt (left-right transfer, linear in g_y, in the column) and
    # lose 1 - cos(roll) = 4e-5 of their normal load, a second-order drop of the rolling resistance (x_dot
    # row) that a linear column does not carry
    roll = np.radians(0.5)
    rows.set_attitude(roll, 0.0)
    change = rows.derivative(x0, u0) - f0
    gy = gravity_in_deck_frame(roll, 0.0, d.gravity)[1]
    np.testing.assert_allclose(change, B[:, 5] * gy, rtol=1e-3, atol=2e-4 * np.abs(change).max())
