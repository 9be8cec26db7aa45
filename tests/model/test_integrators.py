"""The plant's integrators (model/plant.py INTEGRATORS; docs/model.md, "Integration"): rk4 stays the default,
the adaptive one is checked against a fine RK4 reference, against closed forms for what it treats exactly (the
claw's continuous rate limit), for bit-for-bit determinism, and for its argument errors. The energy and
dissipation checks of tests/model/test_energy.py run for both integrators."""

from __future__ import annotations

import math

import numpy as np
import pytest

from heliman_env.model import INTEGRATORS, ParameterError, Plant, load_aircraft, load_deck
from heliman_env.model.plant import PlantSnapshot

AIRCRAFT = load_aircraft("sh60b")
DECK = load_deck("frigate")
BOUND = 5e-4
"""The issue's accuracy bound: 0.05 % of a signal's range."""
FLOORS = np.array([0.01, 0.01, 1e-3, 1e-3, 100.0, 100.0])
"""m, m, rad, rad, N, N: a signal range below these is replaced by them (a signal the run hardly moves)."""


def test_rk4_is_the_default_and_each_integrator_has_its_own_step():
    plant = Plant(AIRCRAFT, DECK)
    assert (plant.integrator, plant.dt) == ("rk4", 0.01)
    adaptive = Plant(AIRCRAFT, DECK, integrator="adaptive")
    assert (adaptive.integrator, adaptive.dt) == ("adaptive", INTEGRATORS["adaptive"].default_dt)
    assert adaptive.dt > 3 * plant.dt
    assert Plant(AIRCRAFT, DECK, dt=0.02, integrator="adaptive").dt == 0.02


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"integrator": "rk45"}, r"integrator='rk45': allowed \['rk4', 'adaptive'\]"),
    ({"integrator": None}, r"integrator=None: allowed"),
    ({"dt": 0.5}, r"dt=0\.5 s: the 'rk4' integrator's step must be in \(0, 0\.1\]"),
    ({"dt": 0.2, "integrator": "adaptive"}, r"dt=0\.2 s: the 'adaptive' integrator's step must be in \(0, 0\.1\]"),
    ({"dt": -0.01, "integrator": "adaptive"}, r"dt=-0\.01 s"),
    ({"dt": math.nan}, r"dt=nan s"),
    ({"dt": True}, r"dt=True s"),
])
def test_a_bad_integrator_or_step_is_a_parameter_error_naming_it(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        Plant(AIRCRAFT, DECK, **kwargs)


def test_set_integrator_switches_the_plant_and_checks_its_arguments():
    plant = Plant(AIRCRAFT, DECK, dt=0.1)
    plant.set_integrator("adaptive")
    assert (plant.integrator, plant.dt) == ("adaptive", 0.1)
    with pytest.raises(ParameterError, match=r"integrator='euler'"):
        plant.set_integrator("euler")
    with pytest.raises(ParameterError, match=r"dt=0\.3 s"):
        plant.set_integrator("rk4", 0.3)
    assert (plant.integrator, plant.dt) == ("adaptive", 0.1)  # a refused switch changes nothing


def rate_limited_claw(v_command, a_max, t):
    """Closed form of a claw starting at rest that tracks `v_command` at the acceleration limit a_max:
    (position travelled, velocity) at time t."""
    t_reach = abs(v_command) / a_max
    a = math.copysign(a_max, v_command)
    if t <= t_reach:
        return 0.5 * a * t * t, a * t
    return 0.5 * a * t_reach**2 + v_command * (t - t_reach), v_command


def test_the_adaptive_claw_follows_the_continuous_rate_limit_exactly():
    """Both axes reach their commands between steps (0.3652 s and 0.1748 s at 0.25 m/s^2, neither a multiple of any
    step): the adaptive integrator ends an internal step there, so the claw is the closed form to round-off at
    any step; rk4's per-step limit at the same 0.1 s step is not (it reaches the command at a step's end)."""
    vx, vy = 0.0913, 0.0437
    ax, ay = DECK.rsd_max_acceleration
    finals = {}
    for integrator in ("adaptive", "rk4"):
        plant = Plant(AIRCRAFT, DECK, dt=0.1, integrator=integrator)
        plant.reset()
        start = plant.claw_position[0].copy()
        plant.set_rsd_velocity(vx, vy)
        plant.step(10)
        finals[integrator] = (plant.claw_position[0] - start, plant.claw_velocity[0].copy())
    (x, vx_now), (y, vy_now) = rate_limited_claw(vx, ax, 1.0), rate_limited_claw(vy, ay, 1.0)
    travelled, velocity = finals["adaptive"]
    np.testing.assert_allclose(travelled, [x, y], rtol=0, atol=1e-13)
    np.testing.assert_allclose(velocity, [vx_now, vy_now], rtol=0, atol=1e-15)
    assert np.max(np.abs(finals["rk4"][0] - [x, y])) > 1e-4  # the closed form is not what a per-step limit gives


def test_the_exponential_castor_rate_update_is_exact_for_a_damped_castor():
    """The helicopter held (mass and yaw inertia 1e12), tires, probe, drag and Coulomb friction off, the castor
    spinning on its viscous joint alone: I_p gamma'' = -C_B r_mu^2 gamma' about the pivot, I_p = I_C + m_C R_B/C^2,
    so gamma'(t) = gamma'(0) exp(-c t) with c = C_B r_mu^2 / I_p. With C_B raised to make c = 139 /s, RK4 needs
    c h < 2.785 (20 ms); the adaptive integrator takes 50 ms steps and updates the castor rate by its exponential,
    exact up to the difference that measures c (1e-10 of it, times c t = 14)."""
    from heliman_env.model import layout as L

    finals = {}
    for integrator, dt in (("adaptive", 0.1), ("rk4", 0.01)):
        plant = Plant(AIRCRAFT, DECK, dt=dt, integrator=integrator)
        plant.set_enabled(tires=False, probe=False, drag=False, joint_friction=False)
        p = plant.params
        p[:, L.P_MASS_H] = 1e12
        p[:, L.P_INERTIA_H] = 1e12
        p[:, L.P_JOINT_DAMPING] = 2e5  # N s/m: C_B r_mu^2 = 500 N m s
        plant.reset(castor_rate=3.0)
        plant.step(round(0.1 / dt))
        finals[integrator] = float(plant.qd[0, 3])
        if integrator == "adaptive":
            assert plant.integrator_statistics["accepted"][0] <= 3  # 50 ms steps: 7 times c h = 2.785
    inertia = AIRCRAFT.castor_yaw_inertia + AIRCRAFT.castor_mass * (AIRCRAFT.r_bc()[0] ** 2 + AIRCRAFT.r_bc()[1] ** 2)
    c = 2e5 * AIRCRAFT.kingpin_radius**2 / inertia
    exact = 3.0 * math.exp(-c * 0.1)
    print(f"c = {c:.1f} /s: gamma'(0.1 s) exact {exact:.6e}, adaptive {finals['adaptive']:.6e}, "
          f"rk4 {finals['rk4']:.3e}")
    assert c > 2.785 / 0.05  # the step it takes is beyond RK4's stability region for this damping
    assert abs(finals["adaptive"] - exact) <= 1e-7 * exact
    assert abs(finals["rk4"] - exact) > exact  # at 0.01 s RK4 holds it (c h = 1.4) but is 2.7 times off


SCHEDULE = ((0.0, 0.0, 0.0, False), (1.0, 0.0, 0.08, False), (3.0, 0.0, 0.0, True), (4.0, 0.2, 0.0, False),
            (7.0, 0.2, 0.0, True), (9.0, 0.0, 0.0, True))
"""(start s, claw vx, vy m/s, float): settle, claw to port, float, traverse, float again, stop."""


def short_trajectory(integrator, dt, duration=10.0):
    """A 10 s run exercising the free castor, the probe, float and claw starts and stops: x, y, psi, gamma, the
    probe force (deck frame) every 0.1 s, and the plant."""
    plant = Plant(AIRCRAFT, DECK, dt=dt, integrator=integrator)
    plant.reset(heading=math.radians(8.0), castor_angle=math.radians(25.0))
    rows = []
    for k in range(round(duration / 0.1)):
        for t0, vx, vy, floating in SCHEDULE:
            if abs(k * 0.1 - t0) < 1e-9:
                plant.set_rsd_velocity(vx, vy)
                plant.set_float(floating)
        plant.step(round(0.1 / dt))
        rows.append([*plant.q[0], *plant.probe_force[0]])
    return np.array(rows), plant


def test_the_adaptive_integrator_is_within_the_bound_of_a_fine_reference():
    reference, _ = short_trajectory("rk4", 0.00125)
    run, plant = short_trajectory("adaptive", INTEGRATORS["adaptive"].default_dt)
    scale = np.maximum(np.ptp(reference, axis=0), FLOORS)
    errors = np.max(np.abs(run - reference), axis=0) / scale
    print("adaptive against rk4 at 1.25 ms, % of range:", np.round(100 * errors, 4))
    assert np.all(errors <= BOUND)
    stats = plant.integrator_statistics
    assert stats["accepted"][0] > 0 and plant.finite.all()


def test_an_armed_lock_engages_where_the_castor_reaches_its_capture_band():
    """A castor swinging freely onto its armed lock (tires, probe and drag off): the adaptive integrator ends a step
    where the castor reaches the capture band, so the yaw rate the engagement leaves the aircraft matches a 0.1 ms
    rk4 reference better than rk4 at its 0.01 s step does (a pin engaging up to a step late)."""
    def engaged(integrator, dt):
        plant = Plant(AIRCRAFT, DECK, dt=dt, integrator=integrator)
        plant.set_enabled(tires=False, probe=False, drag=False)
        plant.reset(castor_angle=math.radians(20.0), castor_rate=-2.0, castor_mode=1)
        plant.step(round(1.0 / dt))
        assert plant.castor_locked[0]
        return plant.qd[0, :3].copy()

    reference = engaged("rk4", 1e-4)
    rk4_error = np.abs(engaged("rk4", 0.01) - reference).max()
    adaptive_error = np.abs(engaged("adaptive", 0.1) - reference).max()
    print(f"rates after the engagement: rk4 at 0.01 s off by {rk4_error:.2e}, adaptive {adaptive_error:.2e}")
    assert adaptive_error < rk4_error


def moving_snapshot(n):
    """n envs towing with lateral motion from different yawed starts, castor free (heliman speed's state)."""
    from heliman_env.speed import moving_plant

    _, snap = moving_plant(n)
    return snap


def test_the_adaptive_integrator_gives_every_env_the_same_bits_in_any_batch():
    snap = moving_snapshot(8)
    batch = Plant(AIRCRAFT, DECK, num_envs=8, integrator="adaptive")
    batch.restore(snap)
    batch.step(20)
    threaded = Plant(AIRCRAFT, DECK, num_envs=8, integrator="adaptive", parallel=True)
    threaded.restore(snap)
    threaded.step(20)
    np.testing.assert_array_equal(threaded.state, batch.state)
    np.testing.assert_array_equal(threaded.readout, batch.readout)
    for i in (0, 3, 7):
        alone = Plant(AIRCRAFT, DECK, num_envs=1, integrator="adaptive")
        alone.restore(PlantSnapshot(np.array([0]), *(a[[i]] for a in (snap.state, snap.tire_props, snap.params,
                                                                      snap.inputs, snap.outputs, snap.readout))))
        alone.step(20)
        np.testing.assert_array_equal(alone.state[0], batch.state[i])
        np.testing.assert_array_equal(alone.readout[0], batch.readout[i])
        np.testing.assert_array_equal(alone.outputs[0], batch.outputs[i])


def test_the_adaptive_integrator_continues_a_restored_snapshot_bit_for_bit():
    plant = Plant(AIRCRAFT, DECK, num_envs=4, integrator="adaptive")
    plant.restore(moving_snapshot(4))
    plant.step(7)
    middle = plant.snapshot()
    plant.step(9)
    again = Plant(AIRCRAFT, DECK, num_envs=4, integrator="adaptive")
    again.restore(middle)
    again.step(9)
    np.testing.assert_array_equal(again.state, plant.state)
    np.testing.assert_array_equal(again.readout, plant.readout)
