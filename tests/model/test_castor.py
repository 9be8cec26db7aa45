"""The castor of the whole HeliMan plant (docs/model.md): a free castor trails when towed and when backing,
mirror-symmetrically, a forward tow with it free diverges like a reversing trailer while backing is stable,
its probe carries side drag and deck roll by the main axle's lever; a locked castor holds under side load.

Every expected value is either worked out by hand from the documented parameters (the values of
heliman_env/data/*.toml, checked in test_statics.py; tests/model/plant_reference.py), in the test or with the
shared hand calculations of heliman_env/sim/validation/hand.py, or is an invariant (symmetry, bit-for-bit
reproducibility). No expected number is taken from a run of the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from heliman_env.model import Plant
from heliman_env.model import layout as L
from tests.model.plant_reference import M_CASTOR, M_HELI, MU_RR, RHO, TRAIL, X_MAIN, X_PIVOT, X_PROBE, G, tow, wrap


@pytest.mark.parametrize("start_deg", [90.0, -90.0])
def test_free_castor_at_90_deg_trails_after_a_short_forward_tow(aircraft, deck, start_deg):
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(castor_angle=math.radians(start_deg))
    tow(plant, 0.25, 9.0)  # about 2.1 m
    assert plant.q[0, 0] > 2.0
    assert abs(math.degrees(wrap(plant.q[0, 3]))) < 2.0


def test_free_castor_mirror_symmetry(aircraft, deck):
    """Starting at +90 and -90 deg are mirror images: y, psi, gamma and F_y change sign, x does not."""
    runs = []
    for start in (90.0, -90.0):
        plant = Plant(aircraft, deck, num_envs=1)
        plant.reset(castor_angle=math.radians(start))
        tow(plant, 0.25, 9.0)
        runs.append((plant.q[0].copy(), plant.probe_force[0].copy()))
    (qa, fa), (qb, fb) = runs
    np.testing.assert_allclose(qa * [1, -1, -1, -1], qb, atol=1e-9)
    np.testing.assert_allclose(fa * [1, -1], fb, atol=1e-6)


def test_free_castor_near_180_deg_swings_round_to_trail_when_towed_forward(aircraft, deck):
    """Castor pointing forward (180 deg) is an unstable equilibrium for a forward tow: exactly 180 deg
    it stays only by symmetry (not tested); perturbed to 175 deg it swings round and trails."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(castor_angle=math.radians(175.0))
    tow(plant, 0.25, 10.0)
    assert abs(math.degrees(wrap(plant.q[0, 3]))) < 2.0


@pytest.mark.parametrize("start_deg", [90.0, 180.0, 170.0])
def test_free_castor_trails_forward_of_the_pivot_when_backing(aircraft, deck, start_deg):
    """Backing (-x), trailing means the tail wheel ahead of the pivot in the helicopter frame: 180 deg."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(x=15.0, castor_angle=math.radians(start_deg))
    tow(plant, -0.25, 12.0)
    assert abs(math.degrees(wrap(plant.q[0, 3] - math.pi))) < 2.0


def yaw_rate_fit(plant: Plant, vx: float, t_from: float, t_to: float) -> float:
    plant.set_rsd_velocity(vx, 0.0)
    t, psi = [], []
    while plant.time[0] < t_to - 1e-9:
        plant.step(50)
        t.append(plant.time[0])
        psi.append(plant.q[0, 2])
    t, psi = np.array(t), np.array(psi)
    sel = t >= t_from - 1e-9
    return float(np.polyfit(t[sel], np.log(np.abs(psi[sel])), 1)[0])


def test_forward_tow_with_free_castor_diverges_like_a_reversing_trailer(aircraft, deck):
    """Towed nose-first from a probe 1.40 m behind the main axle, with the castor free, the aircraft is a
    single-axle trailer pushed backwards. Kinematics (no main-tire side slip, probe held on the track):
    l psi' = v sin(psi), so a small heading error grows as exp(v t / l), v / l = 0.25 / 1.40 = 0.179 /s.
    Tire compliance lowers the rate a little: 10 % tolerance."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(heading=math.radians(0.01))
    rate = yaw_rate_fit(plant, 0.25, 10.0, 25.0)
    assert rate == pytest.approx(0.25 / (X_MAIN - X_PROBE), rel=0.10)


def test_backing_with_free_castor_is_directionally_stable(aircraft, deck):
    """Backing, the same kinematics give l psi' = -v sin(psi): the heading error decays at v / l."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(x=15.0, heading=math.radians(2.0), castor_angle=math.pi)
    rate = yaw_rate_fit(plant, -0.25, 5.0, 25.0)
    assert rate == pytest.approx(-0.25 / (X_MAIN - X_PROBE), rel=0.10)


def backed_under_side_load(aircraft, deck, wind_y: float) -> float:
    """Lateral probe force (helicopter frame, N) after backing 60 s at 0.25 m/s, castor free and trailing,
    in a steady side wind `wind_y` (m/s) on `deck`: backing is directionally stable, so it settles."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(x=15.0, castor_angle=math.pi)
    plant.set_wind(0.0, wind_y)
    plant.set_rsd_velocity(-0.25, 0.0)
    plant.step(6000)
    assert abs(plant.q[0, 2]) < 0.01  # still on its track: the moment arms are the body's
    return float(plant.readout[0, L.R_PROBE_FY_H])


AREA_Y, X_CP_Y, CM_HEIGHT = 30.0, -1.0, 1.6  # lateral C_D A m^2, its centre of pressure, c.m. height m


def test_free_castor_probe_carries_the_side_drag_by_the_main_axle_lever(aircraft, deck):
    """A rolling free castor carries no side load and the rolling main tires hold the main axle laterally, so
    the probe alone balances the moment about the main axle: F_p = (x_m - x_cp) / (x_m - x_p) D_y =
    2.50 / 1.40 x 0.5 rho w^2 A_y = 1.786 x 1837.5 N = 3281 N for a 10 m/s side wind: more than the whole
    drag (the main tires push the other way). This is the floor of benchmarks/free_castor_floor.py."""
    drag = 0.5 * RHO * 10.0**2 * AREA_Y
    expected = -(X_MAIN - X_CP_Y) / (X_MAIN - X_PROBE) * drag
    assert backed_under_side_load(aircraft, deck, 10.0) == pytest.approx(expected, rel=0.01)


def test_free_castor_probe_carries_the_deck_roll_by_the_main_axle_lever(aircraft, deck):
    """The same balance for the weight's side component on a deck rolled a steady 3 deg: the helicopter's at
    the c.m., x_m / (x_m - x_p) = 1.071 of it; half the castor's at the pivot (its c.m. halfway from the
    pivot to its tires), (x_m - x_B) / (x_m - x_p) = 3.45 of that; and the yaw moment of the rolling
    resistances, mu_rr times the roll moment m g sin(phi) h, which the load transfer across the main track
    makes (the castor swivels its own away), over the probe's arm: 4918 + 53 + 131 = 5102 N."""
    phi = math.radians(3.0)
    rolled = deck.replace(deck_motion=True, roll_amplitude=(phi,), roll_frequency=(0.0,), roll_phase=(math.pi / 2,))
    side = G * math.sin(phi)
    arm = X_MAIN - X_PROBE
    expected = (X_MAIN / arm * M_HELI * side + 0.5 * (X_MAIN - X_PIVOT) / arm * M_CASTOR * side
                + MU_RR * M_HELI * side * CM_HEIGHT / arm)
    assert abs(backed_under_side_load(aircraft, rolled, 0.0)) == pytest.approx(expected, rel=0.01)


# ======================================================================================= 4. castor lock
def test_locked_castor_holds_exactly_under_side_load(aircraft, deck):
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(castor_angle=0.0, castor_mode=1)
    assert plant.castor_locked[0]
    plant.set_rsd_velocity(0.0, 0.10)  # push the aircraft sideways at the probe
    side_loads = []
    for _ in range(40):  # 0.4 s: 20 mm of claw travel, below the RSD force limit
        plant.step(1)
        assert plant.q[0, 3] == 0.0 and plant.qd[0, 3] == 0.0
        assert plant.castor_locked[0]
        side_loads.append(plant.lock_side_load[0])
    assert side_loads[-1] > 1000.0
    assert not plant.force_limited[0]
    plant.set_rsd_velocity(0.0, 0.0)
    for _ in range(30):  # hold the deflected aircraft until it is at rest (its modes on the tires' lateral and
        # pre-rolling springs decay at about 0.65 /s)
        plant.step(100)
        assert plant.q[0, 3] == 0.0
    assert np.all(np.abs(plant.qd[0]) < 1e-9)
    # Static castor about its pivot: the lock carries the moment of the tail tires' forces, the side forces
    # at the trail and the rolling resistances the tires hold at rest (pre-rolling, opposite on the two
    # tires after the yaw) at +-Y_TAIL: M_B = sum (-TRAIL F_y - y F_x) (castor frame, castor aligned), and
    # the side load is |M_B| / trail.
    tail = [i for i, t in enumerate(aircraft.tires) if t.on_castor]
    tail_side = abs(plant.tire_lateral_force[0, tail].sum())
    assert tail_side > 1000.0
    moment = sum(-TRAIL * plant.tire_lateral_force[0, i]
                 - aircraft.tires[i].position[1] * plant.tire_longitudinal_force[0, i] for i in tail)
    assert abs(plant.joint_moment[0]) == pytest.approx(abs(moment), rel=1e-6)
    assert plant.lock_side_load[0] == pytest.approx(abs(moment) / TRAIL, rel=1e-6)


def test_the_same_push_turns_a_free_castor(aircraft, deck):
    """Control for the lock test: without the lock the same side push does turn the castor."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(castor_angle=0.0, castor_mode=0)
    plant.set_rsd_velocity(0.0, 0.10)
    plant.step(40)
    assert abs(math.degrees(plant.q[0, 3])) > 1.0
    assert plant.lock_side_load[0] == 0.0
