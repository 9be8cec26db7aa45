"""Invariants and energy of the plant (docs/model.md, "Equations of motion, Eqs (1)-(10)"): momentum and energy
conserved without external forces, the probe spring's energy conserved to the integrator's accuracy (the
spring force, Eq 32, from the shared hand calculations of heliman_env/sim/validation/hand.py), and each
dissipative element alone never adding energy. Energies and momenta are recomputed from q and q'
(tests/model/dynamics_reference.py) rather than read from the plant.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from heliman_env.model import layout as L
from heliman_env.sim.validation.hand import hand_probe_force
from tests.model.dynamics_reference import (
    AIRCRAFT,
    INTEGRATORS,
    kinetic_energy,
    make_plant,
    mechanical_energy,
    momentum,
    random_reset,
    randomize_geometry,
)

EACH_INTEGRATOR = pytest.mark.parametrize("integrator", INTEGRATORS)


# ------------------------------------------------------------------------------------------------
# Invariants
def free_plant(n, rng, dt=None, integrator="rk4"):
    """Tires, drag and probe off, joint friction and damping off, castor free, all rates nonzero."""
    plant = make_plant(n, dt=dt, integrator=integrator)
    randomize_geometry(plant, rng)
    random_reset(plant, rng)
    return plant


@EACH_INTEGRATOR
def test_momentum_and_energy_conserved_without_external_forces(integrator):
    """Both integrators at a 0.01 s step (the adaptive one then takes internal steps of at most 0.01 s), where
    RK4's own error is far below the bounds: any drift beyond them would be a force the model does not have."""
    rng = np.random.default_rng(30)
    plant = free_plant(4, rng, dt=0.01, integrator=integrator)
    p0 = momentum(plant.q, plant.qd, plant.params)
    e0 = kinetic_energy(plant.q, plant.qd, plant.params)
    worst_p = worst_l = worst_e = 0.0
    for _ in range(20):
        plant.step(round(1.0 / plant.dt))
        p = momentum(plant.q, plant.qd, plant.params)
        worst_p = max(worst_p, np.max(np.hypot(*(p - p0)[:, :2].T) / np.hypot(*p0[:, :2].T)))
        worst_l = max(worst_l, np.max(np.abs(p - p0)[:, 2] / np.abs(p0[:, 2])))
        worst_e = max(worst_e, np.max(np.abs(kinetic_energy(plant.q, plant.qd, plant.params) - e0) / e0))
    np.testing.assert_allclose(plant.time, 20.0)
    print(f"free motion 20 s: linear {worst_p:.2e}, angular {worst_l:.2e}, energy {worst_e:.2e}")
    np.testing.assert_allclose(plant.momentum(), momentum(plant.q, plant.qd, plant.params), rtol=1e-12)
    assert worst_p < 1e-9
    assert worst_l < 1e-9
    assert worst_e < 1e-9


# ------------------------------------------------------------------------------------------------
# Probe spring only: energy conserved to integrator accuracy
def probe_only_plant(dt, claw_offsets, velocities):
    """Probe on (isotropic default spring, damping 1e-12), tires and drag off, joint friction and damping
    off, castor free, claw held still, RSD force limit out of the way."""
    n = len(claw_offsets)
    plant = make_plant(n, dt=dt, probe=True)
    p = plant.params
    p[:, L.P_PROBE_DAMP_X] = 1e-12
    p[:, L.P_PROBE_DAMP_Y] = 1e-12
    p[:, L.P_RSD_FORCE_MAX] = 1e9
    assert np.all(p[:, L.P_PROBE_SOFT_X] == p[:, L.P_PROBE_SOFT_Y])  # isotropic: a potential exists
    assert np.all(p[:, L.P_PROBE_STIFF_X] == p[:, L.P_PROBE_STIFF_Y])
    assert np.all(p[:, L.P_PROBE_CLEAR_X] == p[:, L.P_PROBE_CLEAR_Y])
    heading = np.linspace(-1.0, 1.0, n)
    px = p[:, L.P_PROBE_X] * np.cos(heading)
    py = p[:, L.P_PROBE_X] * np.sin(heading)
    plant.reset(heading=heading, claw=np.stack([px, py], axis=1) + np.asarray(claw_offsets),
                velocity=np.asarray(velocities), yaw_rate=0.01, castor_rate=0.3)
    return plant


def energy_drift(plant, duration, chunk_s=0.5, probe=True, tires=False):
    e0 = mechanical_energy(plant, tires=tires, probe=probe)
    chunk = round(chunk_s / plant.dt)
    worst = np.zeros(plant.num_envs)
    rmin = np.inf
    for _ in range(round(duration / chunk_s)):
        plant.step(chunk)
        worst = np.maximum(worst, np.abs(mechanical_energy(plant, tires=tires, probe=probe) - e0) / e0)
        rmin = min(rmin, np.hypot(*(plant.claw_position - plant.probe_position).T).min())
    return worst, rmin


def orbiting_probe(dt):
    """The probe orbits the claw 15 mm out, inside the large-stiffness branch (past the 10 mm clearance)
    all the time, so the force is smooth and RK4 keeps its order."""
    p = AIRCRAFT
    r = 0.015
    force = hand_probe_force(r, p.probe_soft_stiffness[0], p.probe_clearance[0], p.probe_stiffness[0])
    v = math.sqrt(force * r / p.total_mass)
    offsets = [(r, 0.0), (0.0, r), (-r * 0.6, r * 0.8)]
    velocities = [(0.0, v), (-v, 0.0), (-0.8 * v, -0.6 * v)]
    return probe_only_plant(dt, offsets, velocities)


def test_probe_spring_conserves_energy_to_rk4_accuracy():
    err1, rmin = energy_drift(orbiting_probe(0.01), 60.0)
    assert rmin > AIRCRAFT.probe_clearance[0]  # loaded past the clearance throughout
    err2, _ = energy_drift(orbiting_probe(0.005), 60.0)
    ratio = err1.max() / err2.max()
    print(f"probe spring 60 s: rel energy error {err1.max():.2e} (dt 0.01), {err2.max():.2e} (dt 0.005), "
          f"ratio {ratio:.1f}")
    assert err1.max() < 2e-4
    assert ratio > 12.0  # at least fourth order (measured about 32: fifth order in energy)


def test_probe_spring_energy_through_the_clearance_knee():
    """Radial oscillation through the soft branch and the knee at the clearance: the force is only C0
    there, RK4 drops to low order, but the energy still holds to 1e-2 over 60 s at the default step."""
    offsets = [(0.015, 0.0), (0.0, -0.02)]
    velocities = [(0.0, 0.0), (0.0, 0.0)]
    err1, rmin = energy_drift(probe_only_plant(0.01, offsets, velocities), 60.0)
    err4, _ = energy_drift(probe_only_plant(0.0025, offsets, velocities), 60.0)
    print(f"probe knee 60 s: rel energy error {err1.max():.2e} (dt 0.01), {err4.max():.2e} (dt 0.0025)")
    assert rmin < AIRCRAFT.probe_clearance[0]
    assert err1.max() < 1e-2
    assert err4.max() < err1.max() / 4.0


# ------------------------------------------------------------------------------------------------
# Dissipation: each dissipative element alone never adds energy
def energy_history(plant, duration, tires=False, probe=False, each_step=None):
    e = [mechanical_energy(plant, tires=tires, probe=probe)]
    for _ in range(round(duration / plant.dt)):
        plant.step(1)
        e.append(mechanical_energy(plant, tires=tires, probe=probe))
        if each_step is not None:
            each_step(plant)
    return np.array(e)


def assert_dissipative(e, min_loss):
    """Non-increasing step to step (1e-9 of the initial energy for round-off), and a real overall loss."""
    rise = np.diff(e, axis=0) / e[0]
    assert rise.max() <= 1e-9, f"energy rose by {rise.max():.2e} of E0 in one step"
    assert np.all(e[-1] < (1.0 - min_loss) * e[0]), f"overall loss only {1 - (e[-1] / e[0]).max():.2e}"


def moving_free_plant(n, integrator="rk4", **enabled):
    """Tires, drag and probe off (unless enabled), joint friction and damping off, everything moving."""
    plant = make_plant(n, integrator=integrator, **enabled)
    plant.reset(velocity=np.array([[0.3, 0.0], [0.0, 0.2], [0.1, -0.1]])[:n], yaw_rate=0.05,
                castor_rate=np.array([2.0, -3.0, 1.0])[:n], castor_angle=np.array([0.0, 1.0, 2.0])[:n])
    return plant


@EACH_INTEGRATOR
def test_castor_coulomb_friction_alone_dissipates(integrator):
    plant = moving_free_plant(3, integrator, joint_friction=True)
    plant.params[:, L.P_JOINT_FRICTION] = 0.5
    plant.params[:, L.P_KINGPIN_RADIUS] = 0.1
    powers = []
    e = energy_history(plant, 20.0, each_step=lambda pl: powers.append(-pl.joint_moment * pl.qd[:, 3]))
    assert np.max(powers) <= 0.0
    assert_dissipative(e, min_loss=0.01)


@EACH_INTEGRATOR
def test_castor_viscous_damping_alone_dissipates(integrator):
    plant = moving_free_plant(3, integrator)
    plant.params[:, L.P_JOINT_DAMPING] = 8000.0
    e = energy_history(plant, 20.0)
    assert_dissipative(e, min_loss=0.01)
    assert np.all(np.abs(plant.qd[:, 3]) < 0.01)  # the relative rotation is damped out


@EACH_INTEGRATOR
def test_probe_damping_alone_dissipates(integrator):
    plant = moving_free_plant(3, integrator, probe=True)
    plant.params[:, L.P_RSD_FORCE_MAX] = 1e9  # no claw yield: the damper is the only loss
    plant.reset(velocity=np.array([[0.05, 0.0], [0.0, 0.02], [0.01, -0.01]]), yaw_rate=0.01, castor_rate=0.5)
    e = energy_history(plant, 10.0, probe=True)
    assert_dissipative(e, min_loss=0.1)


@EACH_INTEGRATOR
def test_rolling_resistance_alone_dissipates(integrator):
    """Rolling straight (no slip, so no lateral tire force): Eq 16 alone slows the aircraft."""
    plant = make_plant(3, tires=True, integrator=integrator)
    heading = np.array([0.0, math.pi, 1.0])
    speed = np.array([0.3, -0.2, 0.1])
    plant.reset(heading=heading, velocity=np.stack([speed * np.cos(heading), speed * np.sin(heading)], axis=1))
    lateral = []
    e = energy_history(plant, 10.0, tires=True,
                       each_step=lambda pl: lateral.append(np.abs(pl.tire_lateral_force).max()))
    assert max(lateral) < 1e-6
    assert_dissipative(e, min_loss=0.5)


def pushed_sideways(damping, integrator="rk4"):
    """Tires on, mu_rr = 0, the aircraft at rest pushed sideways along its own y axis. Yaw is frozen
    (huge I_H) and the castor locked trailing, so no tire rolls: each hub moves only laterally, d' = -v,
    and the lateral damping C_y is the one loss (or none with damping=False)."""
    plant = make_plant(3, tires=True, integrator=integrator)
    p = plant.params
    p[:, L.P_MU_RR] = 0.0
    p[:, L.P_INERTIA_H] = 1e12
    if not damping:
        for i in range(plant.num_tires):
            p[:, L.P_TIRE0 + i * L.TIRE_STRIDE + L.TIRE_DAMPING] = 0.0
    heading = np.array([0.0, 0.7, -2.0])
    speed = np.array([0.2, -0.1, 0.15])
    plant.reset(heading=heading, castor_mode=1, castor_angle=0.0,
                velocity=np.stack([-speed * np.sin(heading), speed * np.cos(heading)], axis=1))
    assert np.all(plant.castor_locked)
    return plant


@EACH_INTEGRATOR
def test_tire_lateral_damping_alone_dissipates(integrator):
    sliding = []
    e = energy_history(pushed_sideways(True, integrator), 5.0, tires=True,
                       each_step=lambda pl: sliding.append(pl.tire_sliding.any()))
    assert not any(sliding)
    assert_dissipative(e, min_loss=0.5)
    # The same motion without C_y keeps its energy (to RK4 accuracy): the loss above is the damping's.
    e0 = energy_history(pushed_sideways(False, integrator), 5.0, tires=True)
    assert np.max(np.abs(e0[-1] / e0[0] - 1.0)) < 1e-3


@EACH_INTEGRATOR
def test_tires_pushed_sideways_do_not_add_energy_default_aircraft(integrator):
    """The default aircraft at rest pushed sideways, tires on, mu_rr = 0, castor free, yaw free. The tire
    forces yaw it, so the main tires roll slowly at small slip while their force builds: KE + sum 1/2 K d^2
    must still never rise. (With Eq 28's build-up length L_y it rose by about 2.6e-4 of E0 in one step: the
    tire charged K d faster than the hub travelled, by 1 + L_h/L_y; the secant build-up length fixes it,
    see test_rolling_tire_transient_returns_no_net_work_over_a_cycle.)"""
    plant = make_plant(3, tires=True, integrator=integrator)
    plant.params[:, L.P_MU_RR] = 0.0
    plant.reset(heading=np.array([0.0, 0.5, 1.0]), velocity=np.array([[0.0, 0.2], [0.0, -0.1], [0.0, 0.3]]))
    e = energy_history(plant, 5.0, tires=True)
    assert_dissipative(e, min_loss=0.1)


def test_rolling_tire_transient_returns_no_net_work_over_a_cycle():
    """A passive tire cannot return more work to its hub than it received over a cycle that brings its
    state back (d = 0 at both ends). Cycle on the default main tire: roll at u = 0.2 m/s while the hub
    moves sideways at v = 0.01 m/s (slip 0.05 rad, below saturation) for 0.5 s, stop rolling, then let the
    deflection spring back to zero at rest (d' = -v, property (b)). Hub power F_y v integrated (midpoint)."""
    from heliman_env.model.tire import lateral_deflection_rate, lateral_force

    plant = make_plant(1, tires=True)
    load, _, k, lu, _ly, corner = plant.tire_props[0, 0]
    mu = plant.params[0, L.P_MU]

    def run(u, v, duration, d, dt=1e-4):
        work = 0.0
        for _ in range(round(duration / dt)):
            r1 = lateral_deflection_rate(d, u, v, k, lu, corner, load, mu)
            mid = d + 0.5 * dt * r1
            r2 = lateral_deflection_rate(mid, u, v, k, lu, corner, load, mu)
            work += lateral_force(k, mid, 0.0, r2, load, mu) * v * dt
            d += dt * r2
        return d, work

    d1, w_in = run(0.2, 0.01, 0.5, 0.0)
    assert d1 < 0.0 and abs(k * d1) < 0.5 * mu * load  # built up, far from sliding
    d2, w_out = run(0.0, d1 / 0.1, 0.1, d1)
    assert abs(d2) < 1e-9
    net = w_in + w_out
    print(f"tire cycle: work to hub while rolling {w_in:+.3f} J, at rest {w_out:+.3f} J, net {net:+.3f} J")
    assert net <= 1e-6 * abs(w_in)
