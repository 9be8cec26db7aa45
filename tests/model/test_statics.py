"""The whole HeliMan plant at rest (docs/model.md, "Static loads"): the documented values are the packaged
ones, and the static tire loads match hand statics, balance weight and moments, and follow the castor.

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
from heliman_env.sim.validation.hand import hand_station_loads
from tests.model.plant_reference import (
    AREA_X,
    CASTOR_CM_AFT,
    CLEARANCE,
    DAMPING,
    F_RSD_MAX,
    K_SOFT,
    M_CASTOR,
    M_HELI,
    M_TOTAL,
    MU_RR,
    RHO,
    TAU_FLOAT,
    TAU_PRE_ROLLING,
    TRAIL,
    X_BREAKAWAY,
    X_MAIN,
    X_PIVOT,
    X_PROBE,
    Y_MAIN,
    Y_TAIL,
    G,
    tow,
    wrap,
)


def test_packaged_values_are_the_documented_ones(aircraft, deck):
    """The hand calculations below use the design's numbers: check the packaged files carry them."""
    assert aircraft.helicopter_mass == M_HELI and aircraft.castor_mass == M_CASTOR
    mains = [t for t in aircraft.tires if not t.on_castor]
    tails = [t for t in aircraft.tires if t.on_castor]
    assert sorted(t.position for t in mains) == [(X_MAIN, -Y_MAIN), (X_MAIN, Y_MAIN)]
    assert aircraft.castor_pivot == (X_PIVOT, 0.0)
    assert aircraft.castor_cm_from_pivot == (-CASTOR_CM_AFT, 0.0)
    for t in tails:
        pos = aircraft.tire_position_in_helicopter_frame(t)
        assert pos[0] == pytest.approx(X_PIVOT - TRAIL, abs=1e-12)
        assert abs(pos[1]) == pytest.approx(Y_TAIL, abs=1e-12)
    assert aircraft.probe_position == (X_PROBE, 0.0)
    assert aircraft.drag_area[0] == AREA_X
    assert aircraft.probe_soft_stiffness == (K_SOFT, K_SOFT)
    assert aircraft.probe_clearance == (CLEARANCE, CLEARANCE)
    assert aircraft.probe_damping == (DAMPING, DAMPING)
    assert (deck.rolling_resistance, deck.air_density) == (MU_RR, RHO)
    assert (deck.rolling_breakaway, deck.rolling_damping_time) == (X_BREAKAWAY, TAU_PRE_ROLLING)
    assert (deck.rsd_max_force, deck.float_time_constant, deck.gravity) == (F_RSD_MAX, TAU_FLOAT, G)
    assert deck.rsd_max_speed == (0.25, 0.10) and deck.rsd_max_acceleration == (0.25, 0.25)


# ======================================================================================= 1. statics
def hand_static_loads() -> tuple[float, float]:
    """Per-tire static load of a main and of a tail tire, N, from the 3-station statics by hand.

    Vertical and pitch balance about the helicopter c.m. (castor weight at its own c.m.): the lever rule of
    `hand_station_loads`. Roll: symmetric gear, c.m. on the centreline -> equal left/right, dual tail tires
    share equally."""
    f_main, f_tail = hand_station_loads(M_TOTAL * G, M_CASTOR * G, X_MAIN, X_PIVOT - TRAIL, X_PIVOT - CASTOR_CM_AFT)
    return f_main / 2.0, f_tail / 2.0


def test_static_tire_loads_match_hand_statics(aircraft, deck):
    main, tail = hand_static_loads()
    expected = np.array([main if not t.on_castor else tail for t in aircraft.tires])
    np.testing.assert_allclose(aircraft.static_tire_loads(G), expected, rtol=1e-12)
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset()
    np.testing.assert_allclose(plant.tire_normal_load[0], expected, rtol=1e-12)
    plant.step(100)  # level deck, at rest: the loads stay
    np.testing.assert_allclose(plant.tire_normal_load[0], expected, rtol=1e-12)


def test_static_tire_loads_balance_weight_and_moments(aircraft):
    loads = aircraft.static_tire_loads(G)
    weight = aircraft.total_mass * G
    assert loads.sum() == pytest.approx(weight, rel=1e-12)
    # moment about the helicopter c.m. of the tire reactions and the two weights (castor at its c.m.)
    moment = np.zeros(2)
    for tire, f in zip(aircraft.tires, loads):
        moment += f * aircraft.tire_position_in_helicopter_frame(tire)
    moment -= aircraft.castor_mass * G * aircraft.castor_cm_in_helicopter_frame()
    assert np.all(np.abs(moment) < 1e-9 * weight)
    assert np.all(loads > 0)


@pytest.mark.parametrize("castor_deg", [0.0, 45.0, 90.0, 180.0, -120.0])
def test_static_loads_follow_the_castor(aircraft, deck, castor_deg):
    """The station loads are solved for the castor where it is (they used to be those of the trailing castor
    whatever its angle): at 180 deg the tail tires, 0.4 m nearer the c.m., carry 29.0 kN between them
    instead of 26.7 kN, at 90 deg the tail station's lateral offset loads the two mains unequally. Hand: the
    three balances as a 3x3 system (hand_static_loads_at), at rest and after the castor stood there 1 s."""
    from heliman_env.sim.validation.hand import hand_static_loads_at

    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(castor_angle=math.radians(castor_deg))
    hand = hand_static_loads_at(aircraft, G, math.radians(castor_deg))
    expected = np.array([hand[t.name] for t in aircraft.tires])
    np.testing.assert_allclose(plant.tire_normal_load[0], expected, rtol=1e-9)
    plant.step(100)
    np.testing.assert_allclose(plant.tire_normal_load[0], expected, rtol=1e-6)
    assert plant.tire_normal_load[0].sum() == pytest.approx(M_TOTAL * G, rel=1e-12)
    if castor_deg == 180.0:
        tail = sum(expected[i] for i, t in enumerate(aircraft.tires) if t.on_castor)
        assert tail == pytest.approx(29_014.0, abs=1.0)
        # the derived properties follow the load: K_y of Eq 20 at the tail tires' new load
        from heliman_env.sim.validation.hand import hand_tire_of_type

        t = aircraft.tires[2]
        ht = hand_tire_of_type(expected[2], t.tire.width, t.tire.radius, t.tire.inflation_pressure,
                               t.tire.rated_pressure, t.tire.tire_type)
        assert plant.tire_properties["lateral_stiffness"][0, 2] == pytest.approx(ht.k, rel=1e-8)


def test_tire_loads_follow_a_swinging_castor(aircraft, deck):
    """Towed aft from trailing, the free castor swings round to 180 deg; the loads then are the 180 deg ones."""
    from heliman_env.sim.validation.hand import hand_static_loads_at

    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(x=15.0, castor_angle=math.radians(170.0))
    tow(plant, -0.25, 12.0)
    gamma = plant.q[0, 3]
    assert abs(math.degrees(wrap(gamma - math.pi))) < 2.0
    hand = hand_static_loads_at(aircraft, G, gamma)
    np.testing.assert_allclose(plant.tire_normal_load[0], [hand[t.name] for t in aircraft.tires], rtol=1e-5)
