"""The free-castor floor (heliman_env/bench/floor.py) against the plant, towed forward and aft with the tail
wheel free on a rolled deck and in a side wind, and against the hand figures of the moment balance about
the main axle; the rolling-resistance couple flips with the direction of travel; the per-scenario floor and
excess in a bench run."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import heliman_env  # noqa: F401
from heliman_env.bench.floor import leg_positions, track_times
from heliman_env.controllers import make_controller, setup_controller
from heliman_env.envs.conditions import _parse_file
from heliman_env.model import Plant
from heliman_env.model import readout as R
from heliman_env.model import ship_motion as S
from heliman_env.model.floor import floor_force, levers

G, MU_RR = 9.81, 0.025
X_MAIN, X_PROBE, X_PIVOT, X_CP, HALF_TRACK, CM_HEIGHT = 1.50, 0.10, -3.33, -1.0, 1.395, 1.6


def rolled(deck, degrees):
    """The deck held at a steady roll (a ship motion whose one sinusoid has a 10^5 s period, at its crest)."""
    return deck.replace(ship_motion=S.from_sinusoids(roll=((math.radians(degrees), 1e5, math.pi / 2),)),
                        hangar_shelter=False)


def test_the_floor_by_hand_at_3_deg_of_roll(aircraft, deck):
    """4,918 N of the helicopter's side weight by the lever x_m / (x_m - x_p), 53 N of half the castor's at the
    pivot, and the rolling-resistance couple mu_rr m g sin(phi) h over the probe's arm, 131 N, which towing
    aft adds and towing forward takes away: 5,102 N aft, 4,840 N forward."""
    phi = math.radians(3.0)
    d = rolled(deck, 3.0)
    plant = Plant(aircraft, d, num_envs=1)
    lev = levers(aircraft)
    side = G * math.sin(phi)
    arm = X_MAIN - X_PROBE
    base = X_MAIN / arm * aircraft.helicopter_mass * side + 0.5 * (X_MAIN - X_PIVOT) / arm * aircraft.castor_mass * side
    couple = MU_RR * aircraft.helicopter_mass * side * CM_HEIGHT / arm
    aft = floor_force(plant.params[0], plant.inputs[0], lev, 0.0, 0.0, 0.0, -1.0, 0.25)
    forward = floor_force(plant.params[0], plant.inputs[0], lev, 0.0, 0.0, 0.0, 1.0, 0.25)
    assert abs(aft) == pytest.approx(base + couple, rel=2e-3)
    assert abs(forward) == pytest.approx(base - couple, rel=2e-3)
    assert abs(aft) - abs(forward) > 200.0  # the couple's flip is far above the tolerances below


def backed_probe_force(aircraft, deck, wind_y: float) -> tuple[float, float]:
    """(plant, floor) lateral probe force, N, after backing 60 s at 0.25 m/s, castor free and trailing."""
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(x=15.0, castor_angle=math.pi)
    plant.set_wind(0.0, wind_y)
    plant.set_rsd_velocity(-0.25, 0.0)
    plant.step(6000)
    assert abs(plant.q[0, 2]) < 0.01
    r = plant.readout[0]
    floor = floor_force(plant.params[0], plant.inputs[0], levers(aircraft), r[R.TIME], r[R.X], r[R.Y], -1.0, 0.25)
    return float(r[R.column("probe_fy_h")]), floor


@pytest.mark.parametrize(("roll_deg", "wind"), [(3.0, 0.0), (0.0, 10.0), (2.0, 8.0)])
def test_towed_aft_the_plant_carries_the_floor(aircraft, deck, roll_deg, wind):
    measured, floor = backed_probe_force(aircraft, rolled(deck, roll_deg), wind)
    assert measured == pytest.approx(floor, rel=0.01)


def test_towed_forward_the_plant_carries_the_floor(aircraft, deck):
    """Forward the free castor's tow diverges unsteered: the PID baseline steers four Traverse-v2 tows on a
    deck rolled a steady 3 deg at random phases (roll -3 .. 3 deg); at every control step after 20 s with the
    aircraft straight (heading within 0.5 deg, castor within 6 deg of trailing) at its top speed (not braking),
    the lateral probe force is the forward floor (where it exceeds 1 kN): the mean ratio within 1 %, each
    within 4 %."""
    condition = _parse_file({"rolled": {"ship_motion": {"source": "sinusoids", "roll_amplitude_deg": [3.0, 3.0],
                                                         "roll_period_s": [1e4, 1e4]}}}, "test")["rolled"]
    env = gym.make_vec("HeliMan/Traverse-v2", num_envs=4, vectorization_mode="vector_entry_point",
                       disturbance=condition, hangar_shelter=False)
    ctrl = make_controller("pid", {})
    setup_controller(ctrl, env, "pid")
    obs, info = env.reset(seed=11)
    ctrl.reset(np.ones(4, dtype=bool))
    plant = env.unwrapped.core.plant
    lev = levers(aircraft)
    ratios, forces = [], []
    for _ in range(200):
        obs, _r, _te, _tr, info = env.step(np.asarray(ctrl(obs, info), dtype=np.float32))
        for i in range(4):
            r = plant.readout[i]
            if (r[R.TIME] > 20.0 and r[R.FORWARD_SPEED] > 0.24 and abs(r[R.HEADING]) < math.radians(0.5)
                    and abs(r[R.CASTOR_ANGLE]) < 0.1 and r[R.CASTOR_LOCKED] < 0.5):
                floor = floor_force(plant.params[i], plant.inputs[i], lev, r[R.TIME], r[R.X], r[R.Y], 1.0,
                                    r[R.FORWARD_SPEED])
                ratios.append(r[R.column("probe_fy_h")] / floor)
                forces.append(abs(floor))
    env.close()
    ratios, forces = np.array(ratios), np.array(forces)
    loaded = forces > 1000.0  # the ratio of small forces is the steering's noise
    assert loaded.sum() > 100 and forces.max() > 4000.0
    assert np.mean(ratios[loaded]) == pytest.approx(1.0, abs=0.01)
    assert np.abs(ratios[loaded] - 1.0).max() < 0.04


def test_the_nominal_track_profile():
    """18 m at 0.25 m/s with 0.25 m/s^2: 1 s of acceleration and of braking, 73 s in all; positions on it."""
    assert track_times(18.0, 0.25, 0.25) == pytest.approx(73.0)
    x = leg_positions(18.0, 0.25, 0.25, np.array([0.0, 1.0, 36.5, 73.0]))
    np.testing.assert_allclose(x, [0.0, 0.125, 9.0, 18.0], atol=1e-12)
    assert track_times(0.04, 0.25, 0.25) == pytest.approx(0.8)  # too short to reach the top speed


def test_a_bench_run_records_floor_and_excess():
    from heliman_env.bench.runner import run_bench

    result = run_bench("zero", "traverse", "sea_state", episodes=3, version="v4", record_traces=False, progress=False)
    for e in result.episodes:
        assert e["floor_kN"] == max(e["floor_forward_kN"], e["floor_aft_kN"]) > 0.0
        assert e["excess_kN"] == pytest.approx(e["peak_probe_force_kN"] - e["floor_kN"])
        assert e["floor_aft_kN"] == 0.0  # Traverse's nominal track is one forward leg
        assert not e["safe_success"]  # the zero controller does not finish
    assert result.summary["safe_success_rate"] == 0.0 and result.summary["force_budget_kN"] == pytest.approx(15.0)
