"""Behaviour, convergence and consistency tests of the whole HeliMan plant (docs/model.md).

Every expected value is either worked out by hand from the documented parameters (the values of
heliman_env/data/*.toml, checked below), in the test or with the shared hand calculations of
heliman_env/sim/validation/hand.py, or is an invariant (symmetry, bit-for-bit reproducibility). No expected
number is taken from a run of the code under test.
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest

from heliman_env.model import Plant, load_aircraft, load_deck
from heliman_env.model import layout as L
from heliman_env.sim.validation.hand import hand_probe_force, hand_station_loads, hand_tow_force
from tests import ROOT

# ---- the documented SH-60B-class values the hand calculations use (heliman_env/data/aircraft/sh60b.toml,
# ---- heliman_env/data/decks/frigate.toml; docs/model.md "Static loads") -------------------------------
M_HELI = 8940.0  # kg, helicopter body
M_CASTOR = 60.0  # kg, castor assembly
M_TOTAL = M_HELI + M_CASTOR
X_MAIN, Y_MAIN = 1.50, 1.395  # main wheels: 1.50 m ahead of the c.m., track 2.79 m
X_PIVOT = -3.33  # castor pivot B behind the c.m.
TRAIL = 0.20  # tail axle behind the pivot
CASTOR_CM_AFT = 0.10  # castor c.m. behind the pivot
Y_TAIL = 0.22  # dual tail tires 0.44 m apart
X_PROBE = 0.10  # main probe ahead of the c.m.
MU_RR, X_BREAKAWAY, TAU_PRE_ROLLING = 0.025, 0.01, 0.2  # rolling resistance, breakaway distance m, damping s
RHO, AREA_X = 1.225, 6.0  # air density, longitudinal drag area C_D A
K_SOFT, CLEARANCE, DAMPING = 5.0e4, 0.010, 2.0e4  # probe (isotropic)
F_RSD_MAX = 25_000.0
TAU_FLOAT = 0.5
G = 9.81

BENCHMARK = ROOT / "benchmarks" / "convergence.py"


@pytest.fixture(scope="module")
def aircraft():
    return load_aircraft("sh60b")


@pytest.fixture(scope="module")
def deck():
    return load_deck("frigate")


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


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


# ======================================================================================= 3. castor
def tow(plant: Plant, vx: float, seconds: float) -> None:
    plant.set_rsd_velocity(vx, 0.0)
    plant.step(round(seconds / plant.dt))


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


# ======================================================================================= 7. convergence
def load_benchmark():
    spec = importlib.util.spec_from_file_location("heliman_convergence_benchmark", BENCHMARK)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_halving_the_default_step_changes_the_trajectory_by_under_half_a_percent(aircraft, deck):
    """The 60 s convergence trajectory of benchmarks/convergence.py (yawed start, lateral straightening,
    fore-aft traverse and backing with float toggles, castor free): the criterion for dt of docs/model.md,
    "Time-step convergence study"."""
    bench = load_benchmark()
    coarse = bench.run_trajectory(0.01, aircraft, deck)
    fine = bench.run_trajectory(0.005, aircraft, deck)
    # the trajectory is a real test: it yaws, swings the castor round and loads the probe
    assert np.ptp(fine["psi"]) > math.radians(20.0)
    assert np.ptp(fine["gamma"]) > math.radians(150.0)
    assert np.ptp(fine["probe_fx"]) > 5000.0 and np.ptp(fine["probe_fy"]) > 5000.0
    errors = bench.relative_errors(coarse, fine)
    assert set(errors) == {"x", "y", "psi", "gamma", "probe_fx", "probe_fy"}
    for name, err in errors.items():
        assert err < 0.005, f"{name}: {100 * err:.3g} % change when halving dt = 0.01 s"


# ======================================================================================= 8-9. batches
N_BATCH = 5
BATCH_INITIAL = {
    "x": np.array([0.0, 1.0, 2.0, -1.0, 5.0]),
    "y": np.array([0.0, 0.2, -0.3, 0.1, 0.0]),
    "heading": np.radians([0.0, 5.0, -10.0, 20.0, 3.0]),
    "castor_angle": np.radians([0.0, 90.0, -45.0, 170.0, 10.0]),
    "castor_mode": np.array([0, 0, 1, 0, 0]),
}


def batch_inputs(k: int):
    """Different, time-varying inputs per env at outer step k."""
    i = np.arange(N_BATCH)
    vx = 0.25 * np.sin(0.01 * k + i)
    vy = 0.10 * np.cos(0.013 * k + 2.0 * i)
    float_on = (k // 100 + i) % 3 == 0
    wind_x = np.array([-10.0, 0.0, 5.0, -3.0, 8.0]) * (k > 200)
    wind_y = np.array([0.0, 3.0, -2.0, 1.0, 0.0])
    mode = np.where((k > 300) & (i == 1), 1, BATCH_INITIAL["castor_mode"])
    return vx, vy, float_on, wind_x, wind_y, mode


def apply_inputs(plant: Plant, k: int, env: int | None = None) -> None:
    vx, vy, float_on, wind_x, wind_y, mode = batch_inputs(k)
    sel = slice(None) if env is None else env
    plant.set_rsd_velocity(vx[sel], vy[sel])
    plant.set_float(float_on[sel])
    plant.set_wind(wind_x[sel], wind_y[sel])
    plant.set_castor_mode(mode[sel])


@pytest.mark.parametrize("parallel", [False, True])
def test_batch_env_equals_a_single_env_bit_for_bit(aircraft, deck, parallel):
    batch = Plant(aircraft, deck, num_envs=N_BATCH, parallel=parallel)
    batch.reset(**BATCH_INITIAL)
    singles = [Plant(aircraft, deck, num_envs=1) for _ in range(N_BATCH)]
    for i, single in enumerate(singles):
        single.reset(**{key: value[i] for key, value in BATCH_INITIAL.items()})
    for k in range(500):  # 500 x 2 steps of 0.01 s
        apply_inputs(batch, k)
        batch.step(2)
        for i, single in enumerate(singles):
            apply_inputs(single, k, env=i)
            single.step(2)
    assert len({tuple(np.round(batch.q[i], 6)) for i in range(N_BATCH)}) == N_BATCH  # envs really differ
    for i, single in enumerate(singles):
        assert np.array_equal(batch.state[i], single.state[0]), f"env {i} state"
        assert np.array_equal(batch.outputs[i], single.outputs[0]), f"env {i} outputs"
        assert np.array_equal(batch.tire_props[i], single.tire_props[0]), f"env {i} tire properties"


def run_recorded(plant: Plant, k0: int, n: int) -> np.ndarray:
    rows = []
    for k in range(k0, k0 + n):
        apply_inputs(plant, k)
        plant.step(3)
        rows.append(np.concatenate([plant.state.ravel(), plant.outputs.ravel()]))
    return np.array(rows)


def test_snapshot_restore_reproduces_the_continuation_bit_for_bit(aircraft, deck):
    plant = Plant(aircraft, deck, num_envs=N_BATCH)
    plant.reset(**BATCH_INITIAL)
    run_recorded(plant, 0, 150)
    snap = plant.snapshot()
    first = run_recorded(plant, 150, 200)
    plant.restore(snap)
    second = run_recorded(plant, 150, 200)
    assert np.array_equal(first, second)
    # restoring into a fresh plant continues the same way
    other = Plant(aircraft, deck, num_envs=N_BATCH)
    other.restore(snap)
    assert np.array_equal(run_recorded(other, 150, 200), first)


def test_snapshot_of_one_env_restored_into_another(aircraft, deck):
    plant = Plant(aircraft, deck, num_envs=N_BATCH)
    plant.reset(**BATCH_INITIAL)
    run_recorded(plant, 0, 100)
    snap = plant.snapshot(env_ids=1)
    plant.restore(snap, env_ids=3)
    assert np.array_equal(plant.state[3], plant.state[1])
    plant.step(200)  # the same inputs now held in both (restore copies the inputs too)
    assert np.array_equal(plant.state[3], plant.state[1])
    assert np.array_equal(plant.outputs[3], plant.outputs[1])


def test_fresh_plants_are_deterministic(aircraft, deck):
    runs = []
    for _ in range(2):
        plant = Plant(aircraft, deck, num_envs=N_BATCH)
        plant.reset(**BATCH_INITIAL)
        runs.append(run_recorded(plant, 0, 300))
    assert np.all(np.isfinite(runs[0]))
    assert np.array_equal(runs[0], runs[1])


def test_peak_probe_force_is_the_largest_over_the_physics_steps(aircraft, deck):
    """A step of n physics steps reports as `peak_probe_force` the largest probe force of its n + 1 states:
    the same motion taken one physics step per call gives that force series directly. A side wind applied
    to the aircraft at rest loads the probe in a transient that overshoots within the first second, so the
    peak of a 1 s step lies inside it, above the force it ends with (the end value alone would miss it)."""
    n = 100  # 1 s of physics steps
    plants = [Plant(aircraft, deck, num_envs=1) for _ in range(2)]
    for p in plants:
        p.reset()
        p.set_wind(0.0, 16.0)  # m/s, across the deck
        p.update_outputs()
    whole, single = plants
    assert whole.readout[0, L.R_PEAK_PROBE_FORCE] == whole.readout[0, L.R_PROBE_FORCE]  # no step yet
    whole.step(n)
    series = []
    for _ in range(n):
        single.step(1)
        series.append(single.readout[0, L.R_PROBE_FORCE])
    assert np.array_equal(whole.state, single.state)  # the same motion, bit for bit
    peak = whole.readout[0, L.R_PEAK_PROBE_FORCE]
    assert peak == max(series)
    assert peak > 1.2 * whole.readout[0, L.R_PROBE_FORCE]  # the transient peaked inside the step
    single.step(1)  # a step starts its peak afresh (not the running maximum of earlier steps)
    assert single.readout[0, L.R_PEAK_PROBE_FORCE] == max(series[-1], single.readout[0, L.R_PROBE_FORCE])
