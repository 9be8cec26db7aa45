"""The plant about an operating point, for linear analysis and control design: a steady straight tow found
by simulating the batched plant, and the plant's own state derivative (dynamics.derivatives, no force
re-derived) evaluated for deviations of a named state from it.

The lateral-directional state about straight towing is

    z = (y, psi, gamma - gamma0, y', psi', gamma', claw_y, d_1 .. d_ntires)

(c.m. lateral position, heading, castor angle, their rates, RSD claw lateral position, tire lateral
deflections, SI) with the lateral claw velocity as input; at psi = 0 the fore-aft motion decouples from z
by symmetry. The whole plant as python-control systems (every state, both claw velocities) is
heliman_env.model.systems; control design on them is the baselines' business (baselines/lqr.py, mpc.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import layout as L
from .dynamics import derivatives
from .params import load_aircraft, load_deck
from .plant import Plant

CASTOR_MODES = ("free", "locked")
LATERAL_STATE_BASE = ("y", "psi", "gamma", "y_dot", "psi_dot", "gamma_dot", "claw_y")
_LATERAL_INDEX_BASE = (L.Y_Y, L.Y_PSI, L.Y_GAMMA, L.Y_YD, L.Y_PSID, L.Y_GAMMAD, L.Y_CLAW_Y)


def lateral_state_names(n_tires: int) -> list[str]:
    """Names of the lateral state z for an aircraft with n_tires tires (d_k: tire k's lateral deflection)."""
    return [*LATERAL_STATE_BASE, *(f"d_{k}" for k in range(n_tires))]


def _lateral_indices(n_tires: int) -> list[int]:
    return [*_LATERAL_INDEX_BASE, *(L.Y_TIRE_D + k for k in range(n_tires))]


@dataclass
class OperatingPoint:
    """A steady straight tow of one aircraft: the plant rows needed to evaluate its derivative."""

    speed: float  # m/s, negative aft
    castor_trim: float  # rad: 0 trailing a forward tow, pi an aft one
    probe_x: float  # m, probe ahead of the c.m.
    n_tires: int
    _y: np.ndarray  # integrated state row
    _s: np.ndarray  # whole state row (discrete part included)
    _p: np.ndarray
    _tp: np.ndarray
    _u: np.ndarray

    def lateral_derivative(self, z: np.ndarray, claw_vy: float) -> np.ndarray:
        """dz/dt of the plant at deviation z of the lateral state from this operating point, with lateral claw
        velocity claw_vy (m/s): the plant's own derivative (dynamics.derivatives)."""
        idx = _lateral_indices(self.n_tires)
        y = self._y.copy()
        y[idx] = self._y[idx] + z
        s = self._s.copy()
        s[L.S_CLAW_VY] = claw_vy
        dy = np.zeros(L.NY)
        derivatives(y, 0.0, 0.0, 0.0, self._p, self._tp, self._u, s, np.zeros((6, 8)), dy, np.zeros(L.NO), False)
        return dy[idx]


def trim(speed: float, aircraft: Any = None, deck: Any = None, settle_time: float = 30.0,
         castor: str = "free") -> OperatingPoint:
    """Tow one aircraft straight at `speed` m/s (negative: aft) until steady (settle_time s of simulation):
    with castor "free" the castor trails the motion (0 towing forward, pi aft); "locked" holds it at the
    aircraft's first lock angle (the tail wheel locked straight, rolling either way)."""
    if abs(speed) < 1e-3:
        raise ValueError(f"speed={speed}: the linearisation needs a rolling tow (|V| > 0)")
    if castor not in CASTOR_MODES:
        raise ValueError(f"castor={castor!r}: allowed {list(CASTOR_MODES)}")
    aircraft = aircraft or load_aircraft("sh60b")
    deck = deck or load_deck("frigate")
    plant = Plant(aircraft, deck, num_envs=1)
    locked = castor == "locked"
    if locked and not aircraft.lock_angles:
        raise ValueError(f"castor='locked': aircraft {aircraft.name!r} has no lock angle")
    angle = aircraft.lock_angles[0] if locked else (0.0 if speed > 0 else math.pi)
    x0 = deck.rsd_travel_x[0] + 1.0 if speed > 0 else deck.rsd_travel_x[1] - 1.0
    plant.reset(x=x0, castor_angle=angle, castor_mode=1 if locked else 0, velocity=(speed, 0.0))
    plant.state[0, L.S_CLAW_VX] = speed  # the claw already at the tow speed
    plant.set_rsd_velocity(speed, 0.0)
    plant.set_wind(0.0, 0.0)
    plant.step(round(settle_time / plant.dt))
    return OperatingPoint(speed, angle, float(plant.params[0, L.P_PROBE_X]), plant.num_tires,
                          plant.state[0, : L.NY].copy(), plant.state[0].copy(), plant.params[0].copy(),
                          plant.tire_props[0].copy(), plant.inputs[0].copy())


def rest_point(aircraft: Any = None, deck: Any = None, castor: str = "free") -> OperatingPoint:
    """One aircraft at rest on a level deck, claw under the probe, no wind, tires undeflected, castor
    trailing straight (free) or locked at the first lock angle: the equilibrium of a stationary aircraft."""
    if castor not in CASTOR_MODES:
        raise ValueError(f"castor={castor!r}: allowed {list(CASTOR_MODES)}")
    aircraft = aircraft or load_aircraft("sh60b")
    deck = deck or load_deck("frigate")
    plant = Plant(aircraft, deck, num_envs=1)
    locked = castor == "locked"
    if locked and not aircraft.lock_angles:
        raise ValueError(f"castor='locked': aircraft {aircraft.name!r} has no lock angle")
    angle = aircraft.lock_angles[0] if locked else 0.0
    plant.reset(castor_angle=angle, castor_mode=1 if locked else 0)
    return OperatingPoint(0.0, angle, float(plant.params[0, L.P_PROBE_X]), plant.num_tires,
                          plant.state[0, : L.NY].copy(), plant.state[0].copy(), plant.params[0].copy(),
                          plant.tire_props[0].copy(), plant.inputs[0].copy())
