"""The free-castor floor: the lateral probe force that the wind and the deck's motion put on the probe while
the tail wheel is free and the aircraft rolls at a steady speed, whatever the controller (docs/benchmarks.md,
"The floor"; bench/floor.py reads it along a task's nominal track).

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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import layout as L
from .aero import drag_force, hangar_shelter
from .dynamics import deck_gravity
from .integrator import station_loads
from .ship_motion import ship_kinematics, specific_force
from .wind import true_wind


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
