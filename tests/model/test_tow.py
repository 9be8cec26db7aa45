"""The whole HeliMan plant towed and on a slope (docs/model.md): the steady tow force is rolling resistance
plus drag, the tires hold the aircraft on a slope below atan(mu_rr) and let it roll on a steeper one, a side
load adds to the rolling resistance, and the rolling resistance reverses continuously.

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
from heliman_env.sim.validation.hand import hand_tow_force
from tests.model.plant_reference import AREA_X, M_TOTAL, MU_RR, RHO, X_BREAKAWAY, G


# ======================================================================================= 2. steady tow
def tow_force(speed: float, wind_x: float = 0.0) -> float:
    """Fore-aft probe force, N, for a steady straight tow of the documented aircraft at `speed` in a deck-x
    wind, by hand (`hand_tow_force`: rolling resistance of Eq 16 in steady rolling, mu_rr m g, plus the drag
    of Eq 38)."""
    return hand_tow_force(speed, [M_TOTAL * G], MU_RR, RHO, AREA_X, wind_x)


@pytest.mark.parametrize("wind_x", [0.0, -10.0, 10.0])
def test_steady_tow_force_is_rolling_resistance_plus_drag(aircraft, deck, wind_x):
    plant = Plant(aircraft, deck, num_envs=1, dt=0.01)
    plant.reset()
    plant.set_wind(wind_x, 0.0)
    plant.set_rsd_velocity(0.25, 0.0)
    plant.step(2000)  # 20 s: 1 s ramp, then the probe transient dies out; 5 m of the 24 m travel
    expected = tow_force(0.25, wind_x)
    assert plant.qd[0, 0] == pytest.approx(0.25, rel=1e-6)
    assert plant.probe_force[0, 0] == pytest.approx(expected, rel=0.01)
    assert abs(plant.probe_force[0, 1]) < 1e-6 * expected
    assert abs(plant.q[0, 2]) < 1e-9 and abs(plant.q[0, 3]) < 1e-9  # straight, castor trailing
    # every tire carries its own share at the level of the pre-rolling law: F_x = -mu_rr F_z on each, its
    # pre-rolling deflection at z_max = mu_rr F_z / sigma_0 = the breakaway distance
    np.testing.assert_allclose(plant.tire_longitudinal_force[0], -MU_RR * aircraft.static_tire_loads(G), rtol=1e-9)
    np.testing.assert_allclose(plant.tire_rolling_deflection[0], X_BREAKAWAY, rtol=1e-9)


# ======================================================================================= 2b. slopes
def on_slope(aircraft, deck, pitch_deg: float, castor_mode: int) -> Plant:
    """The aircraft at rest on a deck pitched by a constant `pitch_deg` (bow down: in-plane gravity along +x,
    the aircraft's axis), probe disengaged: nothing but the tires holds it."""
    sloped = deck.replace(deck_motion=True, pitch_amplitude=(math.radians(pitch_deg),), pitch_frequency=(0.0,),
                          pitch_phase=(math.pi / 2,))
    plant = Plant(aircraft, sloped, num_envs=1)
    plant.set_enabled(probe=False)
    plant.reset(castor_mode=castor_mode)
    return plant


@pytest.mark.parametrize("castor_mode", [0, 1])
@pytest.mark.parametrize("pitch_deg", [1.0, 1.3, 1.4])
def test_tires_hold_the_aircraft_on_a_slope_below_atan_mu_rr(aircraft, deck, pitch_deg, castor_mode):
    """Below atan(mu_rr) = 1.432 deg the slope force m g sin(theta) (1.54 kN at 1 deg) is under the rolling
    resistance mu_rr m g cos(theta) (2.21 kN): the tires roll their pre-rolling distance and hold. Hand, all
    tires rolling together: quasi-statically s = -x_b ln(1 - tan(theta) / mu_rr) (12.0 mm at 1 deg, 23.8 mm
    at 1.3 deg, 38.0 mm at 1.4 deg). Released at once, the roll-in is that to within 10 % up to 1.3 deg (the
    pre-rolling damper is about half critical); at 1.4 deg, 98 % of the breakaway force, the aircraft gains
    speed before the tires load and brakes on the last 2 %, so it rolls further (under 3 times) and settles
    slowly. Then no creep: under 1 mm/s over 60 s up to 1.3 deg and nothing measurable after the roll-in;
    at 1.4 deg under 0.03 mm/s after 30 s and slowing."""
    plant = on_slope(aircraft, deck, pitch_deg, castor_mode)
    plant.step(3000)
    x30 = plant.q[0, 0]
    plant.step(3000)
    x60 = plant.q[0, 0]
    quasi_static = -X_BREAKAWAY * math.log(1.0 - math.tan(math.radians(pitch_deg)) / MU_RR)
    print(f"slope {pitch_deg} deg, castor mode {castor_mode}: {1e3 * x60:.2f} mm in 60 s (quasi-static roll-in "
          f"{1e3 * quasi_static:.1f} mm), last 30 s {1e3 * (x60 - x30):.2e} mm")
    assert 0.99 * quasi_static < x60 < (3.0 if pitch_deg > 1.35 else 1.1) * quasi_static
    if pitch_deg < 1.35:
        assert x60 / 60.0 < 1e-3
    if pitch_deg < 1.35:
        assert abs(x60 - x30) < 1e-6 and abs(plant.qd[0, 0]) < 1e-7
    else:  # still settling on the last 2 % of the tires' stiffness: microns per second, slowing
        assert abs(x60 - x30) < 1e-3 and 0.0 <= plant.qd[0, 0] < 1e-5
        return
    # at rest the tires carry the slope force: sum F_x = -m g sin(theta) (tire frame = deck x here)
    slope_force = M_TOTAL * G * math.sin(math.radians(pitch_deg))
    assert plant.tire_longitudinal_force[0].sum() == pytest.approx(-slope_force, rel=1e-6)


@pytest.mark.parametrize("pitch_deg", [1.46, 2.0])
def test_the_aircraft_rolls_away_on_a_slope_steeper_than_atan_mu_rr(aircraft, deck, pitch_deg):
    """Above atan(mu_rr) the tires break away and the aircraft accelerates at g (sin - mu_rr cos) (hand:
    0.0031 m/s^2 at 1.46 deg, 0.0973 m/s^2 at 2 deg), less the drag (1 % at the speeds reached here)."""
    plant = on_slope(aircraft, deck, pitch_deg, castor_mode=1)
    plant.step(1000)
    v10 = plant.qd[0, 0]
    plant.step(1000)
    theta = math.radians(pitch_deg)
    hand = G * (math.sin(theta) - MU_RR * math.cos(theta))
    assert v10 > 0.0
    assert (plant.qd[0, 0] - v10) / 10.0 == pytest.approx(hand, rel=0.01)


@pytest.mark.parametrize("model", ["none", "axle", "quadratic"])
def test_side_load_adds_to_the_rolling_resistance_of_a_rolling_tire(aircraft, deck, model):
    """Towed at 0.1 m/s with the claw 15 mm to port of the probe (castor locked), every tire rolls carrying
    a side force; in steady rolling its resistance is the level of the selected side-load model, with F_y
    the elastic part K_y d: mu_rr F_z, + 2 mu_a (r_a / w) |K_y d| (Eq 42), or + c_q (K_y d)^2 / N."""
    d = deck.replace(side_load_rolling=model)
    plant = Plant(aircraft, d, num_envs=1)
    plant.reset(castor_mode=1, claw_offset=(0.0, 0.015))
    plant.set_rsd_velocity(0.1, 0.0)
    plant.step(1500)
    props = plant.tire_properties
    side = props["lateral_stiffness"][0] * plant.tire_lateral_deflection[0]
    assert np.abs(side[:2]).min() > 500.0  # the mains carry a side force (the tow relaxes it slowly)
    widths = np.array([t.tire.width for t in aircraft.tires])
    extra = {"none": 0.0 * side, "axle": 2.0 * d.axle_friction * d.axle_radius / widths * np.abs(side),
             "quadratic": d.side_load_coefficient * side**2 / props["cornering_power"][0]}[model]
    np.testing.assert_allclose(-plant.tire_longitudinal_force[0], MU_RR * props["vertical_load"][0] + extra,
                               rtol=1e-4)


def test_rolling_resistance_reverses_continuously(aircraft, deck):
    """Towed forward and then back at 2 cm/s, castor locked: each tire's rolling resistance passes from
    -mu_rr F_z to +mu_rr F_z without a jump. Hand bound per 10 ms step: the spring sigma_0 z' dt with z' at
    most 2 |u| (unloading) plus the damper sigma_1 a dt (the claw reverses at 0.25 m/s^2): 30.8 N + 38.5 N
    on a main tire, 9 % of its level (a jump would be 200 %)."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(castor_mode=1)
    levels = MU_RR * aircraft.static_tire_loads(G)
    forces = []
    for vx in (0.02, -0.02):
        plant.set_rsd_velocity(vx, 0.0)
        for _ in range(400):
            plant.step(1)
            forces.append(plant.tire_longitudinal_force[0].copy())
    forces = np.array(forces)
    np.testing.assert_allclose(forces[399], -levels, rtol=1e-3)  # rolling forward: the full level
    np.testing.assert_allclose(forces[-1], levels, rtol=1e-3)  # and back
    assert np.max(np.abs(np.diff(forces, axis=0)) / levels) < 0.1
