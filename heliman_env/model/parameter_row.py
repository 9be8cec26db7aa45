"""The packed parameter row of one aircraft on one deck (heliman_env/model/layout.py's P_* slots) and its
per-tire property block: what `Plant` copies into each env's row, and what the linearisation
(model/systems.py) evaluates the compiled derivatives with."""

from __future__ import annotations

import numpy as np

from . import layout as L
from .geometry import geometry_parameters
from .layout import SIDE_LOAD_MODELS
from .params import STATIONS, Aircraft, Deck
from .tire import TIRE_TYPES, tire_properties


def aircraft_parameter_row(aircraft: Aircraft, deck: Deck) -> tuple[np.ndarray, np.ndarray]:
    """The parameter row and the per-tire property block for one (aircraft, deck) pair."""
    p = np.zeros(L.NP)
    tp = np.zeros((L.MAX_TIRES, L.NT))
    a, d = aircraft, deck

    def put(name: str, value: float) -> None:
        p[getattr(L, "P_" + name)] = value

    put("MASS_H", a.helicopter_mass)
    put("INERTIA_H", a.helicopter_yaw_inertia)
    put("MASS_C", a.castor_mass)
    put("INERTIA_C", a.castor_yaw_inertia)
    put("GRAVITY", d.gravity)
    put("CM_HEIGHT", a.cm_height)
    put("R_BH_X", a.castor_pivot[0])
    put("R_BH_Y", a.castor_pivot[1])
    rbc = a.r_bc()
    put("R_BC_X", rbc[0])
    put("R_BC_Y", rbc[1])
    put("PROBE_X", a.probe_position[0])
    put("PROBE_Y", a.probe_position[1])
    put("CPX_X", a.centre_of_pressure_x[0])
    put("CPX_Y", a.centre_of_pressure_x[1])
    put("CPY_X", a.centre_of_pressure_y[0])
    put("CPY_Y", a.centre_of_pressure_y[1])
    put("DRAG_AREA_X", a.drag_area[0])
    put("DRAG_AREA_Y", a.drag_area[1])
    put("AIR_DENSITY", d.air_density)
    put("SHIP_VX", d.ship_velocity[0])
    put("SHIP_VY", d.ship_velocity[1])
    put("JOINT_FRICTION", a.joint_friction)
    put("KINGPIN_RADIUS", a.kingpin_radius)
    put("JOINT_SMOOTHING", a.joint_friction_smoothing)
    put("JOINT_DAMPING", a.joint_viscous_damping)
    put("KINGPIN_INCLINATION", a.kingpin_inclination)
    put("CASTOR_TRAIL", a.castor_trail)
    put("N_LOCKS", len(a.lock_angles))
    for k, angle in enumerate(a.lock_angles):
        p[L.P_LOCK_0 + k] = angle
    put("LOCK_CAPTURE", a.lock_capture)
    put("LOCK_SIDE_LOAD_LIMIT", a.lock_side_load_limit)
    put("MU", d.friction)
    put("MU_RR", d.rolling_resistance)
    put("SIDE_LOAD_MODEL", SIDE_LOAD_MODELS.index(d.side_load_rolling))
    put("AXLE_FRICTION", d.axle_friction)
    put("AXLE_RADIUS", d.axle_radius)
    put("SIDE_LOAD_COEFFICIENT", d.side_load_coefficient)
    put("PROBE_SOFT_X", a.probe_soft_stiffness[0])
    put("PROBE_SOFT_Y", a.probe_soft_stiffness[1])
    put("PROBE_CLEAR_X", a.probe_clearance[0])
    put("PROBE_CLEAR_Y", a.probe_clearance[1])
    put("PROBE_STIFF_X", a.probe_stiffness[0])
    put("PROBE_STIFF_Y", a.probe_stiffness[1])
    put("PROBE_DAMP_X", a.probe_damping[0])
    put("PROBE_DAMP_Y", a.probe_damping[1])
    put("RSD_FORCE_MAX", d.rsd_max_force)
    put("RSD_VMAX_X", d.rsd_max_speed[0])
    put("RSD_VMAX_Y", d.rsd_max_speed[1])
    put("RSD_AMAX_X", d.rsd_max_acceleration[0])
    put("RSD_AMAX_Y", d.rsd_max_acceleration[1])
    put("RSD_X_MIN", d.rsd_travel_x[0])
    put("RSD_X_MAX", d.rsd_travel_x[1])
    put("RSD_Y_MIN", d.rsd_travel_y[0])
    put("RSD_Y_MAX", d.rsd_travel_y[1])
    put("FLOAT_TAU", d.float_time_constant)
    put("TAIL_PROBE_X", a.tail_probe_position[0])
    put("TAIL_PROBE_Y", a.tail_probe_position[1])
    put("TAIL_PROBE_K", a.tail_probe_stiffness)
    put("TAIL_PROBE_C", a.tail_probe_damping)
    put("DECK_MOTION", 1.0 if d.deck_motion else 0.0)
    for k in range(len(d.roll_amplitude)):
        p[L.P_ROLL_A0 + k] = d.roll_amplitude[k]
        p[L.P_ROLL_W0 + k] = d.roll_frequency[k]
        p[L.P_ROLL_P0 + k] = d.roll_phase[k]
    for k in range(len(d.pitch_amplitude)):
        p[L.P_PITCH_A0 + k] = d.pitch_amplitude[k]
        p[L.P_PITCH_W0 + k] = d.pitch_frequency[k]
        p[L.P_PITCH_P0 + k] = d.pitch_phase[k]
    put("MOTION_CENTRE_X", d.motion_centre[0])
    put("MOTION_CENTRE_Y", d.motion_centre[1])
    put("MOTION_CENTRE_Z", d.motion_centre[2])
    if d.ship_motion is not None:
        for index, value in d.ship_motion.parameter_row().items():
            p[index] = value
    put("HANGAR_SHELTER", 1.0 if d.hangar_shelter else 0.0)
    for name in ("ENABLE_TIRES", "ENABLE_DRAG", "ENABLE_PROBE", "ENABLE_JOINT_FRICTION"):
        put(name, 1.0)
    put("N_TIRES", len(a.tires))
    for name, value in geometry_parameters(a, d).items():
        put(name, value)

    loads = a.static_tire_loads(d.gravity)  # castor trailing (reset's default); the step re-solves them
    counts = {s: sum(t.station == s for t in a.tires) for s in STATIONS}
    for i, t in enumerate(a.tires):
        b = L.P_TIRE0 + i * L.TIRE_STRIDE
        k = STATIONS.index(t.station)
        c_tz, tau = TIRE_TYPES[t.tire.tire_type]
        p[b + L.TIRE_BODY] = 1.0 if t.on_castor else 0.0
        p[b + L.TIRE_X] = t.position[0]
        p[b + L.TIRE_Y] = t.position[1]
        p[b + L.TIRE_WIDTH] = t.tire.width
        p[b + L.TIRE_RADIUS] = t.tire.radius
        p[b + L.TIRE_P0] = t.tire.inflation_pressure
        p[b + L.TIRE_PR] = t.tire.rated_pressure
        p[b + L.TIRE_CTZ] = c_tz
        p[b + L.TIRE_TAU] = tau
        p[b + L.TIRE_DAMPING] = t.lateral_damping
        p[b + L.TIRE_STATION] = k
        p[b + L.TIRE_SHARE] = 1.0 / counts[t.station]
        load = loads[i]
        # Pre-rolling stiffness from the static load: the resistance builds over the breakaway distance
        # x_b (z_max = mu_rr F_z / sigma_0 = x_b on a level deck without side-load terms).
        p[b + L.TIRE_RR_STIFFNESS] = d.rolling_resistance * load / d.rolling_breakaway
        p[b + L.TIRE_RR_DAMPING] = d.rolling_damping_time * p[b + L.TIRE_RR_STIFFNESS]
        tire_properties(load, t.tire.width, t.tire.radius, t.tire.inflation_pressure, t.tire.rated_pressure,
                        c_tz, tau, 0.0, tp[i])
    return p, tp
