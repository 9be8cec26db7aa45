"""The RSD of the whole HeliMan plant (docs/model.md): its force limit against a held aircraft and below the
rolling resistance, the yielding claw's velocity, the claw's travel limits, and the float relieving the
lateral deflection.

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
from heliman_env.sim.validation.hand import hand_probe_force
from tests.model.plant_reference import (
    CLEARANCE,
    DAMPING,
    F_RSD_MAX,
    K_SOFT,
    M_TOTAL,
    MU_RR,
    TAU_FLOAT,
    X_BREAKAWAY,
    X_PROBE,
    G,
)


# ======================================================================================= 5. RSD limits
def run_force_limited_push(plant: Plant, fmax: float, steps: int) -> tuple[np.ndarray, np.ndarray]:
    forces, flags = np.empty(steps), np.empty(steps, dtype=bool)
    for k in range(steps):
        plant.step(1)
        forces[k] = np.hypot(*plant.probe_force[0])
        flags[k] = plant.force_limited[0]
    return forces, flags


@pytest.mark.parametrize("fmax", [F_RSD_MAX, 5000.0])
def test_rsd_force_limit_against_a_held_aircraft(aircraft, deck, fmax):
    """Castor locked, the claw drives laterally into the aircraft; the tires could take up to
    mu m g = 70 kN before sliding, so the claw must yield at the RSD limit."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.params[:, L.P_RSD_FORCE_MAX] = fmax
    plant.reset(castor_mode=1)
    plant.set_rsd_velocity(0.0, 0.10)
    forces, flags = run_force_limited_push(plant, fmax, 300)
    assert forces.max() <= fmax * (1.0 + 1e-6)
    assert flags.any()
    assert not flags[:5].any()  # the first 50 ms are far below the limit (0.3 mm of claw travel)
    assert flags[forces >= fmax * (1.0 - 1e-6)].all()  # at the limit -> reported
    assert forces[flags].min() >= 0.9 * fmax  # reported only near the limit


@pytest.mark.parametrize("fmax", [1500.0, 1000.0])
def test_force_limit_below_the_rolling_resistance_cannot_start_the_aircraft(aircraft, deck, fmax):
    """With the RSD limit below the rolling resistance (mu_rr m g = 2207 N) the claw yields and the tires
    hold: the aircraft rolls only its pre-rolling distance and stops. Hand: all tires roll together, z = x_b
    (1 - exp(-s / x_b)) and sum sigma_0 z = F_max with sum sigma_0 = mu_rr m g / x_b, so the quasi-static roll
    is s = -x_b ln(1 - F_max / (mu_rr m g)); the dynamic roll-in overshoots it by less than a factor 2."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.params[:, L.P_RSD_FORCE_MAX] = fmax
    plant.reset()
    plant.set_rsd_velocity(0.25, 0.0)
    plant.step(1000)
    x10 = plant.q[0, 0]
    plant.step(1000)
    assert plant.force_limited[0]
    assert np.hypot(*plant.probe_force[0]) == pytest.approx(fmax, rel=1e-6)
    assert abs(plant.qd[0, 0]) < 1e-6 and abs(plant.q[0, 0] - x10) < 1e-5  # at rest, no creep
    ratio = fmax / (MU_RR * M_TOTAL * G)
    quasi_static = -X_BREAKAWAY * math.log(1.0 - ratio)
    assert quasi_static <= plant.q[0, 0] < 2.0 * quasi_static
    # each tire holds its share of the pull, below its level: sum F_x = -F_max (no drag at rest)
    assert plant.tire_longitudinal_force[0].sum() == pytest.approx(-fmax, rel=1e-6)


def test_claw_velocity_reports_the_yielding_claw(aircraft, deck):
    """claw_velocity is documented as the claw velocity 'after float, limits and yield': while the claw
    yields against an aircraft the tires hold, it stands still although commanded at 0.25 m/s, so 0 must
    be reported (not the command)."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.params[:, L.P_RSD_FORCE_MAX] = 1500.0
    plant.reset()
    plant.set_rsd_velocity(0.25, 0.0)
    plant.step(1500)
    before = plant.claw_position[0].copy()
    plant.step(1)
    actual = (plant.claw_position[0] - before) / plant.dt
    assert plant.force_limited[0] and abs(actual[0]) < 1e-6
    assert abs(plant.claw_velocity[0, 0]) < 1e-6


@pytest.mark.parametrize(
    ("start", "command", "axis", "bound"),
    [
        ({"x": 19.0}, (0.25, 0.0), 0, 1),  # fore-aft, into the hangar end of the travel
        ({"x": -2.0}, (-0.25, 0.0), 0, 0),
        ({"y": 1.3}, (0.0, 0.10), 1, 1),  # lateral, to port
        ({"y": -1.3}, (0.0, -0.10), 1, 0),
    ],
)
def test_claw_stays_in_its_travel_and_reports_the_limit(aircraft, deck, start, command, axis, bound):
    box = np.array([deck.rsd_travel_x, deck.rsd_travel_y])  # [[x_min, x_max], [y_min, y_max]]
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(**start)
    plant.set_rsd_velocity(*command)
    hits, at_limit, speeds, gaps = [], [], [], []
    for _ in range(1200):
        plant.step(1)
        c = plant.claw_position[0]
        assert box[0, 0] <= c[0] <= box[0, 1] and box[1, 0] <= c[1] <= box[1, 1]
        hits.append(plant.travel_limit_hit[0])
        # "at the limit": within the contact distance the integrator documents (TRAVEL_CONTACT, 5 mm)
        at_limit.append(abs(c[axis] - box[axis, bound]) <= 0.005)
        speeds.append(abs(plant.claw_velocity[0, axis]))
        gaps.append(abs(c[axis] - box[axis, bound]))
    hits, at_limit = np.array(hits), np.array(at_limit)
    assert at_limit[-1] and hits[-1]  # pressed against the limit and reported as such
    assert not hits[~at_limit].any()  # never reported away from it
    first = int(np.argmax(at_limit))
    assert first > 100 and at_limit[first:].all()  # reached after travelling, then held there
    # The RSD brakes at its acceleration limit before the travel end: it arrives (almost) at rest instead
    # of stopping dead from full speed (hand bound: a few steps of braking, a dt each).
    amax = deck.rsd_max_acceleration[axis]
    arrive = int(np.argmax(np.array(gaps) < 1e-4))
    assert gaps[arrive] < 1e-4
    assert speeds[arrive] <= 3 * amax * plant.dt


# ======================================================================================= 6. float
def test_float_relieves_the_lateral_deflection_exponentially(aircraft, deck):
    """Float law R_RSD,y' = R_P,y' - (R_RSD,y - R_P,y) / tau: the deflection e = R_RSD,y - R_P,y obeys
    e' = -e / tau whatever the aircraft does, so e(t) = e0 exp(-t / tau)."""
    e0 = 0.020  # m: 20.5 kN on the probe, below the RSD limit
    plant = Plant(aircraft, deck, num_envs=1, dt=0.01)
    plant.reset(claw=(X_PROBE, e0))
    assert plant.probe_deflection[0, 1] == pytest.approx(e0, abs=1e-15)
    f0 = plant.probe_force[0, 1]
    assert f0 == pytest.approx(hand_probe_force(e0, K_SOFT, CLEARANCE, 2.0e6), rel=1e-12)  # bilinear, Eq 32
    plant.set_float(True)
    for t in (0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0):
        plant.step(round((t - plant.time[0]) / plant.dt))
        assert plant.time[0] == pytest.approx(t, abs=1e-9)
        e = plant.claw_position[0, 1] - plant.probe_position[0, 1]
        assert e == pytest.approx(e0 * math.exp(-plant.time[0] / TAU_FLOAT), rel=1e-3)
        if t >= 1.0:
            # inside the clearance the probe force is F_y = K_soft e + C e' = e (K_soft - C / tau)
            assert np.hypot(*plant.probe_deflection[0]) < CLEARANCE
            assert plant.probe_force[0, 1] == pytest.approx(e * (K_SOFT - DAMPING / TAU_FLOAT), rel=1e-6)
    assert abs(plant.probe_force[0, 1]) < 1e-3 * f0  # relieved
