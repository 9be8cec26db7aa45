"""Episodes of the v2 tasks start in their conditions (task.Start.in_equilibrium, model/equilibrium.py).

On 20 windy and 20 sea_state scenarios of suite v4, the static hold force computed by hand (the probe and
the main tires carry the side loads: their moment about the main axle over the probe's arm, half the
castor's side load at the pivot; the probe carries the fore-aft load whole) against the plant:
- a windy episode's probe force at t = 0 is that of its wind at t = 0;
- with each scenario's conditions held at their t = 0 values (the gust of t = 0 held, the deck at its
  attitude of t = 0), the zero controller's peak probe force over the first 5 s is within 5 % of it (where
  it exceeds 500 N); the same conditions stepped onto the aircraft at rest (the v1 start) miss it by more
  than 20 % in most scenarios.
With the live conditions the hold follows the gusts and the deck's motion; how it shares their changes with
the tires' frictional holds is in docs/benchmarks.md ("Episodes that start in their conditions").
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import heliman_env  # noqa: F401
from heliman_env.bench.suite import load_suite
from heliman_env.model import Plant
from heliman_env.model import layout as L
from heliman_env.model import readout as R
from heliman_env.model.ship_motion import DOF, PITCH, ROLL, ShipMotion
from heliman_env.model.wind import true_wind

G, RHO = 9.81, 1.225
X_MAIN, X_PROBE, X_PIVOT, X_CP, AREA_X, AREA_Y = 1.50, 0.10, -3.33, -1.0, 6.0, 30.0


def hand_hold(aircraft, heading: float, wind: tuple[float, float], roll: float, pitch: float) -> float:
    """|probe force|, N, of the aircraft held at `heading` (rad) on a deck at (roll, pitch) in the apparent
    wind `wind` (deck frame, m/s), by hand (module docstring)."""
    gx, gy = G * math.sin(pitch), -G * math.cos(pitch) * math.sin(roll)
    c, s = math.cos(heading), math.sin(heading)
    gxh, gyh = c * gx + s * gy, -s * gx + c * gy
    wxh, wyh = c * wind[0] + s * wind[1], -s * wind[0] + c * wind[1]
    drag_x, drag_y = 0.5 * RHO * wxh * abs(wxh) * AREA_X, 0.5 * RHO * wyh * abs(wyh) * AREA_Y
    mh, mc = aircraft.helicopter_mass, aircraft.castor_mass
    moment = mh * gyh * (0.0 - X_MAIN) + 0.5 * mc * gyh * (X_PIVOT - X_MAIN) + drag_y * (X_CP - X_MAIN)
    return math.hypot(drag_x + (mh + mc) * gxh, moment / (X_PROBE - X_MAIN))


def drawn(condition: str):
    """20 Traverse-v2 scenarios of suite v4, reset: the env, and per scenario the start pose and castor, the
    wind at t = 0 and the deck's attitude at t = 0."""
    suite = load_suite("traverse", condition, "v4")
    env = gym.make_vec(suite.env_id, num_envs=20, vectorization_mode="vector_entry_point", **suite.env_kwargs())
    env.reset(seed=suite.base_seed)
    plant = env.unwrapped.core.plant
    rows = []
    for i in range(20):
        p = plant.params[i]
        attitude = np.zeros(len(DOF))
        if p[L.P_SHIP_MOTION] > 0.5:
            n = int(p[L.P_SHIP_NC])
            stride = L.SHIP_COMPONENT_STRIDE
            comps = np.array([p[L.P_SHIP_C0 + c * stride: L.P_SHIP_C0 + (c + 1) * stride] for c in range(n)])
            motion = ShipMotion(comps[:, 0], comps[:, 1:].reshape(n, 6, 2), float(p[L.P_SHIP_T0]))
            attitude = motion.evaluate(np.array([0.0]))[0][0]
        rows.append({"pose": plant.q[i].copy(), "wind": true_wind(0.0, plant.inputs[i]), "attitude": attitude,
                     "probe_force": float(plant.readout[i, R.PROBE_FORCE])})
    return env, rows


def held(aircraft, deck, rows, settled: bool) -> np.ndarray:
    """Peak probe force, N, over the first 5 s of each scenario with its conditions held at t = 0, the claw
    still: settled into its equilibrium first, or (the v1 start) not."""
    plant = Plant(aircraft, deck.replace(hangar_shelter=False), num_envs=len(rows))
    for i, row in enumerate(rows):
        coefficients = np.zeros((1, len(DOF), 2))
        coefficients[0, :, 0] = row["attitude"]  # frequency 0: the attitude held, no rate, no acceleration
        motion = ShipMotion(np.zeros(1), coefficients)
        plant.set_parameters(deck=deck.replace(ship_motion=motion, hangar_shelter=False), env_ids=[i])
        x, y, heading, castor = row["pose"]
        plant.reset(i, x=x, y=y, heading=heading, castor_angle=castor)
        plant.set_wind(*row["wind"], env_ids=i)
    if settled:
        assert plant.settle().max() < 1e-8
    peak = plant.readout[:, R.PROBE_FORCE].copy()
    for _ in range(50):
        plant.step(10)
        peak = np.maximum(peak, plant.readout[:, R.PEAK_PROBE_FORCE])
    return peak


@pytest.fixture(scope="module")
def windy():
    env, rows = drawn("windy")
    env.close()
    return rows


@pytest.fixture(scope="module")
def sea_state():
    env, rows = drawn("sea_state")
    env.close()
    return rows


def test_a_windy_episode_starts_holding_its_wind(aircraft, windy):
    for row in windy:
        heading = row["pose"][2]
        assert row["probe_force"] == pytest.approx(hand_hold(aircraft, heading, row["wind"], 0.0, 0.0), rel=0.005)


@pytest.mark.parametrize("condition", ["windy", "sea_state"])
def test_held_conditions_give_the_hand_hold_force_for_five_seconds(aircraft, deck, condition, request):
    rows = request.getfixturevalue(condition)
    hand = np.array([hand_hold(aircraft, r["pose"][2], r["wind"], r["attitude"][ROLL], r["attitude"][PITCH])
                     for r in rows])
    settled = held(aircraft, deck, rows, settled=True)
    loaded = hand > 500.0  # a few hundred newtons of fore-aft load are shared with the tires' pre-rolling
    assert loaded.sum() >= 10
    np.testing.assert_allclose(settled[loaded], hand[loaded], rtol=0.05)
    # the v1 start (the same conditions stepped onto the aircraft at rest) fails the check: its tires' frictional
    # holds take the load from nothing, or its transient overshoots
    stepped = held(aircraft, deck, rows, settled=False)
    assert np.mean(np.abs(stepped[loaded] / hand[loaded] - 1.0) > 0.2) > 0.5
