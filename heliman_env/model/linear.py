"""The plant about an operating point, for linear analysis and control design: a steady straight tow found
by simulating the batched plant, and the plant's own state derivative (dynamics.derivatives, no force
re-derived) evaluated for deviations of a named state from it.

The lateral-directional state about straight towing is

    z = (y, psi, gamma - gamma0, y', psi', gamma', claw_y, d_1 .. d_ntires)

(c.m. lateral position, heading, castor angle, their rates, RSD claw lateral position, tire lateral
deflections, SI) with the lateral claw velocity as input; with the castor locked gamma and gamma' are not
states (the lock holds them: an exact constraint). At psi = 0 the fore-aft motion decouples from z by
symmetry, and so do the tires' pre-rolling deflections: in steady rolling they sit at their level, where
the rolling resistance does not change with the rolling speed to first order.

Four ways to tow (`trim`): castor free (trailing the motion) or locked; the probe held laterally by the claw
(the claw's lateral position is then an input, held) or floated (the float law moves the claw, a state).
`OperatingPoint.state_matrix` is the Jacobian of the plant's derivative (central differences) and
`OperatingPoint.eigenvalues` its spectrum: the stability of the towed aircraft (docs/model.md, "Stability of
the towed aircraft"). The whole plant as python-control systems (every state,
both claw velocities) is heliman_env.model.systems; control design on them is the baselines' business
(baselines/lqr.py, mpc.py).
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
_CASTOR_STATES = ("gamma", "gamma_dot")


def lateral_state_names(n_tires: int, castor_locked: bool = False) -> list[str]:
    """Names of the lateral state z for an aircraft with n_tires tires (d_k: tire k's lateral deflection);
    without gamma and gamma_dot when the castor is locked."""
    base = [n for n in LATERAL_STATE_BASE if not (castor_locked and n in _CASTOR_STATES)]
    return [*base, *(f"d_{k}" for k in range(n_tires))]


def _lateral_indices(n_tires: int, castor_locked: bool = False) -> list[int]:
    base = [i for n, i in zip(LATERAL_STATE_BASE, _LATERAL_INDEX_BASE) if not (castor_locked and n in _CASTOR_STATES)]
    return [*base, *(L.Y_TIRE_D + k for k in range(n_tires))]


@dataclass
class OperatingPoint:
    """A steady straight tow of one aircraft: the plant rows needed to evaluate its derivative."""

    speed: float  # m/s, negative aft
    castor_trim: float  # rad: 0 trailing a forward tow, pi an aft one (locked: the lock angle)
    probe_x: float  # m, probe ahead of the c.m.
    n_tires: int
    _y: np.ndarray  # integrated state row
    _s: np.ndarray  # whole state row (discrete part included)
    _p: np.ndarray
    _tp: np.ndarray
    _u: np.ndarray
    castor_locked: bool = False
    floated: bool = False  # lateral float on: the claw follows the probe laterally (a state, not an input)
    aircraft: Any = None  # the Aircraft and Deck the tow was trimmed with
    deck: Any = None

    @property
    def state_names(self) -> list[str]:
        """Names of the lateral state z of this operating point (`lateral_state_names`)."""
        return lateral_state_names(self.n_tires, self.castor_locked)

    def plant(self, heading_offset: float = 0.0) -> Plant:
        """A one-env Plant in this steady tow (its state, parameters, tire properties and inputs), the heading
        turned by `heading_offset` rad: the nonlinear plant started from the operating point."""
        plant = Plant(self.aircraft or load_aircraft("sh60b"), self.deck or load_deck("frigate"), num_envs=1)
        plant.state[0], plant.params[0], plant.tire_props[0], plant.inputs[0] = self._s, self._p, self._tp, self._u
        plant.state[0, L.Y_PSI] += heading_offset
        plant.update_outputs()
        return plant

    def lateral_derivative(self, z: np.ndarray, claw_vy: float) -> np.ndarray:
        """dz/dt of the plant at deviation z of the lateral state from this operating point, with lateral claw
        velocity claw_vy (m/s; ignored when floated): the plant's own derivative (dynamics.derivatives)."""
        idx = _lateral_indices(self.n_tires, self.castor_locked)
        y = self._y.copy()
        y[idx] = self._y[idx] + z
        s = self._s.copy()
        s[L.S_CLAW_VY] = claw_vy
        dy = np.zeros(L.NY)
        derivatives(y, 0.0, 0.0, 0.0, self._p, self._tp, self._u, s, np.zeros((6, 8)), dy, np.zeros(L.NO), False)
        return dy[idx]

    def jacobian(self, eps: float = 1e-7, branch: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(A, B): central differences of `lateral_derivative` in z and in the lateral claw velocity.

        branch None: about the trim itself (step eps in every state, SI), as the LQR design uses it. The trim
        is a corner of the tire transient (tire.lateral_deflection_rate: d builds over L_b = N / K_y toward
        d_ss, relaxes over L_u): a step of d one way builds, the other relaxes, so d's coefficient is the mean
        of -|u| / L_b and -|u| / L_u, while the slip's comes from the building law; the steady force is then
        K_y L_m psi, L_m the harmonic mean of L_b and L_u, not the tires' cornering power N psi (12 % low on
        the main tires, 18 % on the tail tires). branch "build" or "relax": about a point inside that branch
        for every tire (a lateral velocity of 1e-5 |V| with each d at half, or 1.5 times, its steady value
        d_ss), with steps of 1e-10 in every state: both laws settle at F = N psi and differ only in their lag
        (L_b / |u| or L_u / |u|)."""
        n = len(self.state_names)
        base = np.zeros(n)
        if branch is not None:
            if branch not in ("build", "relax"):
                raise ValueError(f"branch={branch!r}: allowed None, 'build' or 'relax'")
            names = self.state_names
            v0 = 1e-5 * abs(self.speed)
            base[names.index("y_dot")] = v0
            fraction = 0.5 if branch == "build" else 1.5
            for k in range(self.n_tires):
                b = L.P_TIRE0 + k * L.TIRE_STRIDE
                on_castor = self._p[b + L.TIRE_BODY] > 0.5
                heading = self._y[L.Y_PSI] + (self._y[L.Y_GAMMA] if on_castor else 0.0)
                lateral = math.cos(heading) * v0  # the hub's velocity along the tire's y (deck-y velocity v0)
                slip = math.atan2(lateral, abs(self.speed))
                d_ss = -self._tp[k, L.T_CORNERING] * slip / self._tp[k, L.T_STIFFNESS]  # small slip: N psi / K_y
                base[names.index(f"d_{k}")] = fraction * d_ss
            eps = 1e-10
        f = self.lateral_derivative
        a = np.column_stack([(f(base + eps * e, 0.0) - f(base - eps * e, 0.0)) / (2 * eps) for e in np.eye(n)])
        b = (f(base, eps) - f(base, -eps)) / (2 * eps)
        return a, b

    def state_matrix(self, eps: float = 1e-7, branch: str | None = None) -> tuple[np.ndarray, list[str]]:
        """The autonomous lateral dynamics (A, state names) of `jacobian`: with the probe held the claw's
        lateral position is an input, held fixed, so its row and column are dropped; floated, the float law
        makes it a state."""
        a, _ = self.jacobian(eps, branch)
        names = self.state_names
        if not self.floated:
            keep = [k for k, n in enumerate(names) if n != "claw_y"]
            a = a[np.ix_(keep, keep)]
            names = [names[k] for k in keep]
        return a, names

    def eigenvalues(self, eps: float = 1e-7, branch: str | None = "build") -> np.ndarray:
        """Eigenvalues of `state_matrix` (by default on the tires' building branch), 1/s, sorted by real part,
        largest first."""
        a, _ = self.state_matrix(eps, branch)
        lam = np.linalg.eigvals(a)
        return lam[np.argsort(-lam.real)]


def _one_aircraft(aircraft: Any, deck: Any, castor: str) -> tuple[Plant, Any, Any, bool]:
    """A one-aircraft plant for an operating point (default SH-60B on the frigate) and whether the castor is
    locked; checks the castor mode and, locked, that the aircraft has a lock angle."""
    if castor not in CASTOR_MODES:
        raise ValueError(f"castor={castor!r}: allowed {list(CASTOR_MODES)}")
    aircraft = aircraft or load_aircraft("sh60b")
    deck = deck or load_deck("frigate")
    locked = castor == "locked"
    if locked and not aircraft.lock_angles:
        raise ValueError(f"castor='locked': aircraft {aircraft.name!r} has no lock angle")
    return Plant(aircraft, deck, num_envs=1), aircraft, deck, locked


def trim(speed: float, aircraft: Any = None, deck: Any = None, settle_time: float = 30.0, *,
         castor: str = "free", floated: bool = False) -> OperatingPoint:
    """Tow one aircraft straight at `speed` m/s (negative: aft) until steady (settle_time s of simulation):
    castor "free" (trailing the motion) or "locked" (at its first lock angle, 0 = trailing aft), the probe
    held laterally by the claw or `floated`."""
    if abs(speed) < 1e-3:
        raise ValueError(f"speed={speed}: the linearisation needs a rolling tow (|V| > 0)")
    plant, aircraft, deck, locked = _one_aircraft(aircraft, deck, castor)
    angle = aircraft.lock_angles[0] if locked else (0.0 if speed > 0 else math.pi)
    x0 = deck.rsd_travel_x[0] + 1.0 if speed > 0 else deck.rsd_travel_x[1] - 1.0
    plant.reset(x=x0, castor_angle=angle, castor_mode=1 if locked else 0, velocity=(speed, 0.0))
    plant.state[0, L.S_CLAW_VX] = speed  # the claw already at the tow speed
    plant.set_rsd_velocity(speed, 0.0)
    plant.set_float(floated)
    plant.set_wind(0.0, 0.0)
    plant.step(round(settle_time / plant.dt))
    return OperatingPoint(speed, angle, float(plant.params[0, L.P_PROBE_X]), plant.num_tires,
                          plant.state[0, : L.NY].copy(), plant.state[0].copy(), plant.params[0].copy(),
                          plant.tire_props[0].copy(), plant.inputs[0].copy(), castor_locked=locked,
                          floated=bool(floated), aircraft=aircraft, deck=deck)


def rest_point(aircraft: Any = None, deck: Any = None, castor: str = "free") -> OperatingPoint:
    """One aircraft at rest on a level deck, claw under the probe, no wind, tires undeflected, castor
    trailing straight (free) or locked at the first lock angle: the equilibrium of a stationary aircraft."""
    plant, aircraft, deck, locked = _one_aircraft(aircraft, deck, castor)
    angle = aircraft.lock_angles[0] if locked else 0.0
    plant.reset(castor_angle=angle, castor_mode=1 if locked else 0)
    return OperatingPoint(0.0, angle, float(plant.params[0, L.P_PROBE_X]), plant.num_tires,
                          plant.state[0, : L.NY].copy(), plant.state[0].copy(), plant.params[0].copy(),
                          plant.tire_props[0].copy(), plant.inputs[0].copy(), castor_locked=locked,
                          aircraft=aircraft, deck=deck)
