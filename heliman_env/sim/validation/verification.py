"""The verification table: each sub-model checked at key points, a hand value against the model's value
(the paper's section III.A).

The hand values come from `hand.py` (the paper's formulas as corrected in docs/model.md, from the parameter
files, never the model function being checked); the model values are read from a Plant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...model import Plant, load_aircraft, load_deck
from ...model.params import Aircraft, Deck
from ..controls import JOYSTICK_DEADBAND, joystick_velocity
from .hand import (
    hand_aircraft_tow_force,
    hand_ellipse,
    hand_lateral_compliance,
    hand_probe_force,
    hand_static_loads,
    hand_static_loads_at,
    hand_tire_of_type,
)


@dataclass
class VerificationRow:
    """One hand calculation set against the model's value of the same quantity."""

    quantity: str
    unit: str
    hand: float
    model: float
    tolerance: float  # relative
    how: str

    @property
    def error(self) -> float:
        """Relative error of the model value against the hand value."""
        return abs(self.model - self.hand) / max(abs(self.hand), 1e-300)

    @property
    def passed(self) -> bool:
        """Whether the model agrees with the hand value within the tolerance."""
        return self.error <= self.tolerance


def _plant(a: Aircraft | None = None, d: Deck | None = None, **reset: object) -> Plant:
    """A one-env plant of the aircraft on the deck (default files), reset with `reset`."""
    p = Plant(a or load_aircraft(), d or load_deck(), num_envs=1)
    p.reset(**reset)
    return p


def _probe_model_force(a: Aircraft, offset: tuple[float, float]) -> float:
    """The model's probe force magnitude, N, with the claw placed `offset` (m, deck frame) off the probe."""
    p = _plant(a, castor_mode=1)
    p.reset(castor_mode=1, claw=p.probe_position[0] + np.array(offset))
    return float(np.hypot(*p.probe_force[0]))


def verification_rows() -> list[VerificationRow]:
    """Hand calculations against the model at key points (paper section III.A)."""
    a, d = load_aircraft(), load_deck()
    g = d.gravity
    rows: list[VerificationRow] = []
    exact = 1e-9
    plant = _plant(a, d, castor_mode=1)
    names = plant.tire_names
    loads = hand_static_loads(a, g)
    model_loads = dict(zip(names, plant.tire_normal_load[0]))
    for name in ("main_left", "tail_left"):
        rows.append(VerificationRow(f"static load, {name}", "N", loads[name], float(model_loads[name]), exact,
                                    "lever rule about the c.m., castor trailing"))
    for castor_deg in (90.0, 180.0):
        turned = _plant(a, d, castor_angle=math.radians(castor_deg))
        hand_turned = hand_static_loads_at(a, g, math.radians(castor_deg))
        model_turned = dict(zip(names, turned.tire_normal_load[0]))
        for name in ("main_left", "tail_left") if castor_deg == 90.0 else ("tail_left",):
            rows.append(VerificationRow(f"static load, {name}, castor at {castor_deg:.0f} deg", "N",
                                        hand_turned[name], float(model_turned[name]), exact,
                                        "3x3 statics (vertical, pitch, roll) with the castor and tail tires turned"))
    for i, t in enumerate(a.tires):
        if t.name not in ("main_left", "tail_left"):
            continue
        tire = t.tire
        hand = hand_tire_of_type(loads[t.name], tire.width, tire.radius, tire.inflation_pressure,
                                 tire.rated_pressure, tire.tire_type)
        tp = plant.tire_properties
        for key, col, label, unit, scale in (
                ("dz", "vertical_deflection", "vertical deflection d_z (18)-(19)", "mm", 1e3),
                ("k", "lateral_stiffness", "lateral stiffness K_y (20)", "kN/m", 1e-3),
                ("lu", "unyawed_relaxation_length", "unyawed relaxation length L_u (21)", "m", 1.0),
                ("ly", "yawed_relaxation_length", "yawed relaxation length L_y (22)", "m", 1.0),
                ("n", "cornering_power", "cornering power N (23)", "kN/rad", 1e-3)):
            rows.append(VerificationRow(f"{t.name}: {label}", unit, getattr(hand, key) * scale,
                                        float(tp[col][0, i]) * scale, 1e-8, "bisection on Eq 18-19, then the formulas"))
    # Steady tow: rolling resistance (+ drag) at 0.25 m/s, castor locked.
    tow = _plant(a, d, castor_mode=1)
    tow.set_rsd_velocity(0.25, 0.0)
    tow.step(3000)
    rows.append(VerificationRow("steady tow force at 0.25 m/s (probe x, helicopter frame)", "N",
                                hand_aircraft_tow_force(a, d, 0.25), float(tow.probe_force_helicopter[0, 0]), 1e-4,
                                "sum mu_rr F_z (16, steady rolling) + drag (38); model after 30 s of tow"))
    # Probe spring, Eq (32): soft range, stiff range, and the corrected ellipse (35) on an anisotropic probe.
    soft, clear, stiff = a.probe_soft_stiffness[0], a.probe_clearance[0], a.probe_stiffness[0]
    xi = math.radians(30.0)
    for mag in (0.005, 0.015):
        off = (mag * math.cos(xi), mag * math.sin(xi))
        rows.append(VerificationRow(f"probe force at {mag * 1e3:.0f} mm deflection, 30 deg (32)", "N",
                                    hand_probe_force(mag, soft, clear, stiff), _probe_model_force(a, off), exact,
                                    f"clearance {clear * 1e3:.0f} mm, soft {soft:.0f} N/m, stiff {stiff:.3g} N/m"))
    aniso = a.replace(probe_stiffness=(2.0e6, 1.0e6), probe_clearance=(0.010, 0.005))
    mag = 0.015
    k_eff = hand_ellipse(2.0e6, 1.0e6, xi)
    c_eff = hand_ellipse(0.010, 0.005, xi)
    ks_eff = hand_ellipse(*aniso.probe_soft_stiffness, xi)
    rows.append(VerificationRow("probe force, anisotropic probe (K_x 2e6, K_y 1e6 N/m; D 10 / 5 mm), 15 mm at "
                                "30 deg (35)", "N", hand_probe_force(mag, ks_eff, c_eff, k_eff),
                                _probe_model_force(aniso, (mag * math.cos(xi), mag * math.sin(xi))), exact,
                                "ellipse radius 1/sqrt((cos/K_x)^2 + (sin/K_y)^2) for K, K_s and D"))
    # RSD force limit: a claw placed 30 mm off yields to |F_s| = F_max, i.e. to the inverse of (32).
    lim = _plant(a, d, castor_mode=1)
    lim.reset(castor_mode=1, claw=lim.probe_position[0] + np.array([0.0, 0.030]))
    lim.step(1)
    fmax = d.rsd_max_force
    rows.append(VerificationRow("claw deflection after yielding at the RSD force limit", "mm",
                                1e3 * (clear + (fmax - clear * soft) / stiff),
                                1e3 * float(np.hypot(*lim.probe_deflection[0])), 1e-9,
                                f"D + (F_max - D K_s) / K, F_max = {fmax / 1e3:.0f} kN"))
    # Float (40)-(41), continuous form: the lateral deflection decays as exp(-t / tau).
    fl = _plant(a, d, castor_mode=1)
    fl.reset(castor_mode=1, claw=fl.probe_position[0] + np.array([0.0, 0.004]))
    fl.set_float(True)
    d0 = fl.claw_position[0, 1] - fl.probe_position[0, 1]
    fl.step(50)
    d1 = fl.claw_position[0, 1] - fl.probe_position[0, 1]
    rows.append(VerificationRow("float time constant (lateral deflection 4 mm -> after 0.5 s)", "s",
                                d.float_time_constant, -0.5 / math.log(d1 / d0), 1e-6,
                                "tau_float of the deck file; model: -t / ln(d(t) / d(0))"))
    # Lateral stiffness of the whole system at the probe (case 1): probe spring in series with the tires.
    # The claw is moved 15 mm to port slowly (5 mm/s) and the aircraft left to settle: a sudden offset makes
    # the aircraft oscillate in yaw, and the main tires, rolling back and forth, relax part of their
    # deflection (Eqs 27-28). Loaded slowly, the tires' pre-rolling resistance holds the aircraft's yaw, so
    # the mains barely roll and the hand figure holds to about 1e-5.
    comp = hand_lateral_compliance(a, d)
    st = _plant(a, d, castor_mode=1)
    y0 = st.probe_position[0, 1]
    st.set_rsd_velocity(0.0, 0.005)
    st.step(300)
    st.set_rsd_velocity(0.0, 0.0)
    st.step(1000)
    offset = float(st.claw_position[0, 1] - y0)
    f_hand = (offset - clear + clear * soft / stiff) / (1.0 / stiff + comp)
    rows.append(VerificationRow(f"system lateral stiffness: probe force with the claw {offset * 1e3:.0f} mm to port, "
                                "aligned, castor locked, settled", "N", f_hand,
                                float(st.probe_force_helicopter[0, 1]), 1e-3,
                                f"probe (32) in series with the tire springs (20), {comp * 1e6:.3f} mm/kN at the "
                                f"probe: {1e-6 / (1 / stiff + comp):.3f} MN/m beyond the clearance"))
    # Joystick (Fig 14).
    vmax = d.rsd_max_speed
    jx, jy = 0.55, -0.3
    hand_vx = (jx - JOYSTICK_DEADBAND) / (1 - JOYSTICK_DEADBAND) * vmax[0]
    vx, vy = joystick_velocity(jx, jy, *vmax)
    rows.append(VerificationRow(f"joystick jx = {jx}: fore-aft claw speed (Fig 14 ramp)", "m/s", hand_vx, float(vx),
                                exact, f"deadband {JOYSTICK_DEADBAND}, ramp to {vmax[0]} m/s"))
    rows.append(VerificationRow(f"joystick jy = {jy}: lateral claw speed (Fig 14 on/off)", "m/s", -vmax[1], float(vy),
                                exact, "full lateral speed beyond the deadband"))
    return rows
