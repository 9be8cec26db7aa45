"""The free-castor floor of a scenario: the lateral probe force that its wind and deck motion put on the
probe while the tail wheel is free and the aircraft rolls along the task's nominal track, whatever the
controller (docs/benchmarks.md, "The floor").

A free castor carries no side load in steady rolling (it swivels until its tires' side force has no moment
about the pivot), and rolling main tires give way laterally only at V x their slip angle. So, quasi-
statically, the aircraft turns about its main axle and the probe alone balances the moment of the side
loads about it (yaw inertia neglected), heading along the track:

    F_probe,y (x_p - x_m) = -[ m g_y,H (0 - x_m) + m_c g_y,C (x_B - x_m) / 2 + D_y (x_cp - x_m) + M_rr ],

x_m the main axle, x_p the probe, x_cp the lateral centre of pressure and x_B the castor pivot (helicopter
frame, from the c.m.); g_y,H and g_y,C the lateral specific force at the helicopter's and the castor's
c.m. (the plant's own: gravity of the deck's attitude less the ship's acceleration, model/ship_motion.py,
or the v1 tasks' deck motion); D_y the side drag of the apparent wind (aero.drag_force, Eq 39, sheltered by
the hangar door as the plant's, aero.hangar_shelter); half the castor's side load reaches the pivot (its
c.m. is halfway to its tires). M_rr is the rolling-resistance couple of the load transfer across the main
track: the main tires' resistance mu_rr N_k opposes the travel, so with unequal loads (the plant's own
station loads, integrator.station_loads) it turns the aircraft by s mu_rr (y_L N_L + y_R N_R), s = +1
towed forward, -1 aft: its sign flips with the direction of travel.

The nominal track of a task (Task.nominal_track) is a list of legs, each forward or aft, a distance or to
the goal, flown at the RSD's top speed after its acceleration; the floor of a leg is the largest |F_probe,y|
over its time, the wind and the deck motion read at that time of the scenario's own record (the times of
the episode: the nominal track starts at t = 0). A scenario's floor is the largest over its legs;
`floor_forward` and `floor_aft` split it by direction (0 where the task has no leg that way).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model import layout as L
from ..model.aero import drag_force, hangar_shelter
from ..model.dynamics import deck_gravity
from ..model.integrator import station_loads
from ..model.ship_motion import ship_kinematics, specific_force
from ..model.wind import true_wind

SAMPLE = 0.5
"""s: the floor is evaluated along the nominal track at this interval (the gusts' shortest period is 3 s)."""


@dataclass(frozen=True)
class Levers:
    """The aircraft's geometry the floor reads, helicopter frame from the c.m., m."""

    main_x: float  # the main axle
    probe_x: float
    pivot_x: float
    pressure_x: float  # the lateral centre of pressure
    main_y: tuple[float, ...]  # each main tire's lateral position (the track)
    main_station: tuple[int, ...]


def levers(aircraft: Any) -> Levers:
    mains = [t for t in aircraft.tires if not t.on_castor]
    return Levers(float(np.mean([t.position[0] for t in mains])), float(aircraft.probe_position[0]),
                  float(aircraft.castor_pivot[0]), float(aircraft.centre_of_pressure_y[0]),
                  tuple(float(t.position[1]) for t in mains),
                  tuple(0 if t.station == "main_left" else 1 for t in mains))


def floor_force(p: np.ndarray, u: np.ndarray, lev: Levers, t: float, x: float, y: float, direction: float,
                speed: float) -> float:
    """The free-castor floor of the lateral probe force, N (helicopter frame, heading 0 along the track), of
    parameter row p and input row u (a plant env's), at time t, s, with the c.m. at (x, y) towed at `speed`
    m/s in `direction` (+1 forward, -1 aft); see the module docstring."""
    vx = direction * speed
    ship = p[L.P_SHIP_MOTION] > 0.5
    if ship:
        kin = np.asarray(ship_kinematics(t, p))
        ox, oy, oz = p[L.P_MOTION_CENTRE_X], p[L.P_MOTION_CENTRE_Y], p[L.P_MOTION_CENTRE_Z]
        gx, gy, gz = specific_force(kin, x - ox, y - oy, p[L.P_CM_HEIGHT] - oz, vx, 0.0)
        castor_x = x + p[L.P_R_BH_X] - p[L.P_R_BC_X]
        _gcx, gcy, gcz = specific_force(kin, castor_x - ox, y - oy, -oz, vx, 0.0)
    else:
        _roll, _pitch, gx, gy, gz = deck_gravity(t, p)
        gcy, gcz = gy, gz
    _wind_x, wind_y = true_wind(t, u)
    shelter = 1.0
    if p[L.P_HANGAR_SHELTER] > 0.5:
        shelter = hangar_shelter(x, 0.0, p[L.P_OUTLINE_NOSE], p[L.P_OUTLINE_TAIL], p[L.P_HANGAR_DOOR_X])
    side_air = shelter * (wind_y - p[L.P_SHIP_VY])
    drag_y = drag_force(side_air, p[L.P_AIR_DENSITY], p[L.P_DRAG_AREA_Y])
    loads = station_loads(p, 0.0, gx, gy, -gz, -gcz, not ship)
    couple = direction * p[L.P_MU_RR] * sum(yk * loads[k] / lev.main_station.count(k)
                                            for yk, k in zip(lev.main_y, lev.main_station, strict=True))
    moment = (p[L.P_MASS_H] * gy * (0.0 - lev.main_x) + 0.5 * p[L.P_MASS_C] * gcy * (lev.pivot_x - lev.main_x)
              + drag_y * (lev.pressure_x - lev.main_x) + couple)
    return -moment / (lev.probe_x - lev.main_x)


def track_times(distance: float, speed: float, acceleration: float) -> float:
    """s: the time of a leg of `distance` m at the RSD's top speed after its acceleration and braking."""
    ramp = speed / acceleration
    if distance <= speed * ramp:
        return 2.0 * math.sqrt(distance / acceleration)
    return distance / speed + ramp


def leg_positions(distance: float, speed: float, acceleration: float, times: np.ndarray) -> np.ndarray:
    """m along a leg at `times` from its start (trapezoidal speed profile, symmetric)."""
    total = track_times(distance, speed, acceleration)
    ramp = min(speed / acceleration, total / 2.0)
    top = acceleration * ramp
    out = np.empty_like(times)
    for k, t in enumerate(times):
        if t <= ramp:
            out[k] = 0.5 * acceleration * t * t
        elif t >= total - ramp:
            left = max(total - t, 0.0)
            out[k] = distance - 0.5 * acceleration * left * left
        else:
            out[k] = 0.5 * acceleration * ramp * ramp + top * (t - ramp)
    return out


def scenario_floors(plant: Any, task: Any, goals: np.ndarray, starts: np.ndarray, env_ids: np.ndarray,
                    speed: float, acceleration: float) -> np.ndarray:
    """(len(env_ids), 2) floors, N: forward and aft, of the envs' scenarios as drawn (their parameter and
    input rows at the reset), along the task's nominal track from each env's start (x, y) to its goal x."""
    lev = levers(plant.aircraft)
    out = np.zeros((len(env_ids), 2))
    for row, i in enumerate(env_ids):
        p, u = plant.params[i], plant.inputs[i]
        t0, x0 = 0.0, float(starts[row, 0])
        y0 = float(starts[row, 1])
        for direction_name, distance in task.nominal_track:
            direction = 1.0 if direction_name == "forward" else -1.0
            length = abs(float(goals[row]) - x0) if distance == "goal" else float(distance)
            if length <= 0.0:
                continue
            span = track_times(length, speed, acceleration)
            times = np.arange(0.0, span + 1e-9, SAMPLE)
            xs = x0 + direction * leg_positions(length, speed, acceleration, times)
            force = max(abs(floor_force(p, u, lev, t0 + t, x, y0, direction, speed)) for t, x in zip(times, xs,
                                                                                                 strict=True))
            column = 0 if direction > 0 else 1
            out[row, column] = max(out[row, column], force)
            t0 += span
            x0 = float(xs[-1])
    return out
