"""Ship motion (model/ship_motion.py) against hand figures: a held aircraft under pure sinusoidal roll about a
centre h below the deck carries the static side load plus the m h (angular acceleration) term; heave changes
the tire loads by m times the heave acceleration; the kinematics against finite differences of the motion;
the three sources (sinusoids, a sea spectrum through the RAOs, a record); the fade-in envelope; the hangar
door's wind shelter."""

from __future__ import annotations

import math

import numpy as np
import pytest

from heliman_env.model import Plant
from heliman_env.model import readout as R
from heliman_env.model import ship_motion as S
from heliman_env.model.aero import hangar_shelter

G = 9.81


def held_plant(aircraft, deck, motion, centre):
    """The aircraft held by the still claw, castor locked (a rigid support), ship motion faded in over the
    first 10 of 20 s before t = 0 (so no start transient), no wind."""
    plant = Plant(aircraft, deck.replace(ship_motion=motion, motion_centre=centre, hangar_shelter=False), num_envs=1)
    plant.reset(castor_mode=1, time=-20.0)
    plant.set_fade(-20.0, -10.0)
    plant.step(2000)
    return plant


def test_roll_about_a_centre_below_the_deck_adds_m_h_times_the_roll_acceleration(aircraft, deck):
    """phi = A sin(W t) about a motion centre h = 6 m below the deck (right under the aircraft): the deck's
    supports (tires and probe) carry, across the deck, m (g sin(phi) - d phi''), d the height of each body's
    c.m. above the centre (the helicopter's at its c.m. height, the castor's at the deck): at the roll
    extremes (1 + W^2 d / g) times the static side load, here 1.24 of it; within 1 %."""
    amplitude, period, h = math.radians(3.0), 10.0, 6.0
    plant = held_plant(aircraft, deck, S.from_sinusoids(roll=((amplitude, period, 0.0),)), (0.0, 0.0, -h))
    w = 2 * math.pi / period
    mh, mc = aircraft.helicopter_mass, aircraft.castor_mass
    measured, expected = [], []
    for _ in range(100):  # one period in 0.1 s steps
        plant.step(10)
        t = plant.time[0]
        phi, phidd = amplitude * math.sin(w * t), -w * w * amplitude * math.sin(w * t)
        side = -(mh * (-G * math.sin(phi) + phidd * (h + aircraft.cm_height)) + mc * (-G * math.sin(phi) + phidd * h))
        measured.append(plant.readout[0, R.column("probe_fy")] + plant.tire_lateral_force[0].sum())
        expected.append(side)
    k = int(np.argmax(np.abs(expected)))
    assert measured[k] == pytest.approx(expected[k], rel=0.01)
    static = (mh + mc) * G * math.sin(amplitude)
    assert abs(expected[k]) / static == pytest.approx(1.0 + w * w * (h + aircraft.cm_height) / G, rel=0.02)
    assert abs(measured[k]) > 1.2 * static


def test_heave_changes_the_tire_loads_by_m_times_the_heave_acceleration(aircraft, deck):
    """z = Z sin(W t): the tires carry m (g + z'') in all; Z = 1 m at 6 s is z'' up to 1.10 m/s^2, 11 % of
    g; within 0.5 %."""
    heave, period = 1.0, 6.0
    plant = held_plant(aircraft, deck, S.from_sinusoids(heave=((heave, period, 0.0),)), (0.0, 0.0, -6.0))
    m = aircraft.helicopter_mass + aircraft.castor_mass
    w = 2 * math.pi / period
    worst = 0.0
    for _ in range(60):
        plant.step(10)
        zdd = -w * w * heave * math.sin(w * plant.time[0])
        total = plant.tire_normal_load[0].sum()
        assert total == pytest.approx(m * (G + zdd), rel=0.005)
        worst = max(worst, abs(total / (m * G) - 1.0))
    assert worst > 0.1  # the heave acceleration was felt


def test_kinematics_are_the_derivatives_of_the_motion():
    """ship_kinematics' roll and pitch rates and accelerations (ZYX Euler, deck frame) against central
    differences of the attitude of a motion with every degree of freedom."""
    motion = S.from_sinusoids(roll=((0.08, 9.0, 0.3),), pitch=((0.03, 7.0, 1.0),), yaw=((0.02, 11.0, 0.5),),
                              heave=((0.8, 6.0, 0.2),), sway=((0.5, 8.0, 0.0),), surge=((0.3, 10.0, 0.0),))
    from heliman_env.model import layout as L

    p = np.zeros(L.NP)
    p[L.P_GRAVITY] = G
    for index, value in motion.parameter_row().items():
        p[index] = value
    t, h = 3.7, 1e-4
    k = np.array(S.ship_kinematics(t, p))
    q = motion.evaluate(np.array([t]))[0]
    assert k[0] == pytest.approx(q[0, S.ROLL]) and k[1] == pytest.approx(q[0, S.PITCH])
    assert k[15] == pytest.approx(q[0, S.HEAVE])

    def omega(tt):
        phi, th, ps = motion.evaluate(np.array([tt]))[0][0, 3:6]
        dphi, dth, dps = motion.evaluate(np.array([tt]))[1][0, 3:6]
        # body rates from the Euler rates, by the rotation matrices themselves: R^T dR/dt = [omega]x
        def rot(a, b, c):
            rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
            ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
            rz = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]])
            return rz @ ry @ rx
        d = 1e-6
        ahead = rot(phi + d * dphi, th + d * dth, ps + d * dps)
        dr = (ahead - rot(phi - d * dphi, th - d * dth, ps - d * dps)) / (2 * d)
        w = rot(phi, th, ps).T @ dr
        return np.array([w[2, 1], w[0, 2], w[1, 0]])

    np.testing.assert_allclose(k[3:6], omega(t), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(k[6:9], (omega(t + h) - omega(t - h)) / (2 * h), rtol=1e-4, atol=1e-8)


def test_a_spectrum_gives_its_sea_state_and_head_seas_do_not_roll(deck):
    """Synthesised waves: 4 sqrt(m0) of the components' energy is the significant height; a beam sea rolls
    the ship, a head sea pitches and heaves it and does not roll it (the roll RAO is 0 at heading 180 deg)."""
    ship = deck.ship_particulars
    hs, tp = S.SEA_STATES[4]
    w = np.linspace(0.05, 6.0, 20000)
    assert 4.0 * math.sqrt(np.sum(S.jonswap(w, hs, tp) * (w[1] - w[0]))) == pytest.approx(hs, rel=1e-3)
    rng = np.random.default_rng(3)
    beam = S.from_spectrum(ship, rng, significant_height=hs, peak_period=tp, heading=math.pi / 2, speed=5.0)
    head = S.from_spectrum(ship, rng, significant_height=hs, peak_period=tp, heading=math.pi, speed=5.0)
    t = np.arange(0.0, 600.0, 0.5)
    qb, qh = beam.evaluate(t)[0], head.evaluate(t)[0]
    assert np.abs(qh[:, S.ROLL]).max() < 1e-12 and np.abs(qh[:, S.PITCH]).max() > math.radians(0.3)
    assert np.abs(qb[:, S.ROLL]).max() > math.radians(2.0) and np.abs(qb[:, S.PITCH]).max() < 1e-12
    assert len(beam.frequencies) == 24 and (beam.frequencies > 0).all()


def test_a_record_is_reproduced_within_its_band():
    """A record of two sinusoids below the cut-off (0.05 and 0.12 Hz) comes back from its cosine series to
    2e-3 rad away from the ends (0.05 rad amplitude); the mirrored series has no jump where it repeats."""
    dt = 0.1
    t = np.arange(0.0, 200.0, dt)
    roll = 0.05 * np.sin(2 * math.pi * 0.05 * t + 0.4) + 0.02 * np.cos(2 * math.pi * 0.12 * t)
    values = np.zeros((t.size, 6))
    values[:, S.ROLL] = roll
    motion = S.from_record(t, values)
    inner = (t > 20.0) & (t < 180.0)
    got = motion.evaluate(t)[0][:, S.ROLL]
    np.testing.assert_allclose(got[inner], roll[inner], atol=2e-3)
    edge = t[0] - dt / 2  # the series is the record mirrored about its ends: even about them, no jump
    before, after = motion.evaluate(np.array([edge - 3.0, edge + 3.0]))[0][:, S.ROLL]
    assert before == pytest.approx(after, abs=1e-12)
    with pytest.raises(ValueError, match="at most 128"):
        S.from_record(np.arange(0.0, 2000.0, dt), np.zeros((20000, 6)))


def test_the_fade_in_envelope_is_smooth_and_complete(aircraft, deck):
    """Faded in over [-10, -4] s: nothing before, everything after, and the roll's rate continuous."""
    motion = S.from_sinusoids(roll=((0.05, 8.0, 0.0),))
    plant = Plant(aircraft, deck.replace(ship_motion=motion), num_envs=1)
    plant.set_fade(-10.0, -4.0)
    from heliman_env.model import layout as L

    p = plant.params[0]
    assert S.ship_kinematics(-10.5, p)[0] == 0.0
    assert S.ship_kinematics(-3.0, p)[0] == pytest.approx(0.05 * math.sin(2 * math.pi / 8.0 * -3.0))
    rates = [S.ship_kinematics(tt, p)[3] for tt in np.linspace(-10.5, -3.5, 200)]
    assert np.abs(np.diff(rates)).max() < 0.003  # no jump at either end of the fade
    assert p[L.P_FADE] == 1.0


@pytest.mark.parametrize(("x", "expected"), [(0.0, 1.0), (4.9, 1.0), (10.5 + 6.87, 0.0), (10.5 - 6.235 + 6.87, 0.5),
                                             (10.5, 6.87 / 12.47)])
def test_hangar_shelter_is_the_outline_fraction_outside_the_door(x, expected):
    """The folded outline (nose 5.6 m ahead of the c.m., 12.47 m long, tail 6.87 m behind) across the door
    plane at 10.5 m: fully out while its nose is short of the door, fully in once its tail passes it, half in
    halfway, and with the c.m. in the door plane the tail's share outside."""
    assert hangar_shelter(x, 0.0, 5.6, 12.47 - 5.6, 10.5) == pytest.approx(expected)
