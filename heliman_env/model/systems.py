"""The plant as python-control input/output systems, for control design: the nonlinear system over the
plant's own state derivative (`dynamics.derivatives`, where every force of the model is evaluated; nothing
is re-derived here), its linearisation about a steady straight tow, and a modally reduced linear model.

State vector (named; `STATE_UNITS` gives the units), castor free:

    x, y                   m      c.m. position, deck frame
    psi                    rad    heading
    gamma                  rad    castor angle relative to the helicopter (0 trailing a forward tow)
    x_dot, y_dot           m/s    c.m. velocity, deck frame
    psi_dot, gamma_dot     rad/s  heading and castor rates
    claw_x, claw_y         m      RSD claw position, deck frame
    d_<tire>               m      lateral deflection of each tire (plant tire order: main_left, ...)
    z_<tire>               m      pre-rolling (rolling-resistance) deflection of each tire (model/tire.py)

With the castor locked the joint is rigid: gamma is held at the lock angle and gamma, gamma_dot leave the
state. The linear models (`linearize`) leave the z_<tire> out, held at their trim values: in steady rolling
each sits at its level z_max, where the rolling resistance is saturated at its level and does not change
with z to first order (heliman_env.model.linear); at rest this drops the pre-rolling springs (the linear
model at rest keeps only the rolling-resistance damper).

Inputs: claw_vx, claw_vy (m/s, deck frame: the claw's velocity, i.e. the kinematic RSD after its rate
limit), float (> 0.5 engaged: the lateral claw then follows the float law and claw_vy is ignored),
wind_x, wind_y (true wind over the deck, deck frame, m/s). Outputs: the states, then the probe position
probe_x, probe_y (m), the probe force on the helicopter probe_fx, probe_fy (deck frame, N), probe_fx_h,
probe_fy_h (helicopter frame, N), its magnitude probe_force (N), and each tire's lateral force on its hub
fy_<tire> (tire frame, N).

What the continuous system leaves out (they are discrete parts of the plant's integrator, between RK4
steps): the RSD's rate limit and end-of-travel slowdown (the claw velocity is an input here), the clamp at
the travel ends and the force-limit yield of the claw, the clamp of a sliding tire's deflection (the
derivative itself stops a sliding tire's deflection from growing), the lock capture; and deck motion and
gusts (the deck is level, the wind an input).

python-control is imported when a system is built (the `control` extra).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from . import layout as L
from .aero import drag_force
from .deck_motion import gravity_in_deck_frame
from .dynamics import derivatives
from .integrator import update_tire_loads
from .linear import CASTOR_MODES, OperatingPoint, rest_point, trim
from .parameter_row import aircraft_parameter_row
from .params import Aircraft, Deck, load_aircraft, load_deck

BASE_STATES = ("x", "y", "psi", "gamma", "x_dot", "y_dot", "psi_dot", "gamma_dot", "claw_x", "claw_y")
_BASE_INDEX = (L.Y_X, L.Y_Y, L.Y_PSI, L.Y_GAMMA, L.Y_XD, L.Y_YD, L.Y_PSID, L.Y_GAMMAD, L.Y_CLAW_X, L.Y_CLAW_Y)
STATE_UNITS = {"x": "m", "y": "m", "psi": "rad", "gamma": "rad", "x_dot": "m/s", "y_dot": "m/s",
               "psi_dot": "rad/s", "gamma_dot": "rad/s", "claw_x": "m", "claw_y": "m"}
"""Units of the base states; every d_<tire> is in m."""
INPUTS = ("claw_vx", "claw_vy", "float", "wind_x", "wind_y")
PROBE_OUTPUTS = ("probe_x", "probe_y", "probe_fx", "probe_fy", "probe_fx_h", "probe_fy_h", "probe_force")
CONTROL_INPUTS = ("claw_vx", "claw_vy")
"""The inputs of `linearize` by default: the two RSD claw velocities."""
DISTURBANCE_INPUTS = ("drag_x", "drag_y", "gravity_x", "gravity_y")
"""Disturbance inputs `linearize` can add, in which the plant's derivative is linear: the drag force
components (N, helicopter frame, each acting at its centre of pressure) and the in-plane gravity of a
tilted deck (m/s^2, deck frame, on both bodies)."""
DISTURBANCE_UNITS = {"drag_x": "N", "drag_y": "N", "gravity_x": "m/s^2", "gravity_y": "m/s^2"}


def _control() -> Any:
    try:
        import control
    except ImportError:  # pragma: no cover - depends on the installation
        raise ImportError("python-control is needed for the plant's systems: "
                          "pip install 'heliman-gym[control]'") from None
    return control


def _resolve(aircraft: str | Path | Aircraft, deck: str | Path | Deck) -> tuple[Aircraft, Deck]:
    a = aircraft if isinstance(aircraft, Aircraft) else load_aircraft(aircraft)
    d = deck if isinstance(deck, Deck) else load_deck(deck)
    return a, d


def _check_castor(castor: str, aircraft: Aircraft) -> bool:
    if castor not in CASTOR_MODES:
        raise ValueError(f"castor={castor!r}: allowed {list(CASTOR_MODES)}")
    if castor == "locked" and not aircraft.lock_angles:
        raise ValueError(f"castor='locked': aircraft {aircraft.name!r} has no lock angle")
    return castor == "locked"


class PlantRows:
    """One aircraft's parameter, tire, input and discrete-state rows and the map between the named state
    vector and the plant's integrated state: `derivative(x, u)` and `outputs(x, u)` evaluate the plant's
    own `dynamics.derivatives` (numpy arrays in the order of `states` and `INPUTS`)."""

    def __init__(self, aircraft: Aircraft, deck: Deck, castor: str = "free", pre_rolling: bool = True) -> None:
        self.aircraft, self.deck = aircraft, deck
        self.locked = _check_castor(castor, aircraft)
        self.castor = castor
        self.params, self.tire_props = aircraft_parameter_row(aircraft, deck)
        self.params[L.P_DECK_MOTION] = 0.0  # a level deck (deck motion is time-varying, not in this system)
        self.tire_names = tuple(t.name for t in aircraft.tires)
        self.n_tires = len(self.tire_names)
        base = [(n, i) for n, i in zip(BASE_STATES, _BASE_INDEX)
                if not (self.locked and n in ("gamma", "gamma_dot"))]
        z_names = [f"z_{t}" for t in self.tire_names] if pre_rolling else []
        z_index = [L.Y_TIRE_Z + k for k in range(self.n_tires)] if pre_rolling else []
        self.states = tuple([n for n, _ in base] + [f"d_{t}" for t in self.tire_names] + z_names)
        self.index = np.array([i for _, i in base] + [L.Y_TIRE_D + k for k in range(self.n_tires)] + z_index)
        self.outputs_names = (*self.states, *PROBE_OUTPUTS, *(f"fy_{t}" for t in self.tire_names))
        self.y = np.zeros(L.NY)
        self.s = np.zeros(L.NS)
        self.u = np.zeros(L.NU)
        if self.locked:
            self.y[L.Y_GAMMA] = aircraft.lock_angles[0]
            self.s[L.S_LOCK_ENGAGED] = 1.0
            self.s[L.S_MODE] = 1.0
            self.u[L.U_CASTOR_MODE] = 1.0
        self.follow_loads = True  # False: hold the tire loads last solved (as the plant does over a step)
        self._mat = np.zeros((6, 8))
        self._dy = np.zeros(L.NY)
        self._out = np.zeros(L.NO)

    @classmethod
    def linear(cls, aircraft: Aircraft, deck: Deck, point: TowPoint) -> PlantRows:
        """The rows `linearize` differentiates: without the pre-rolling deflections, held at their values in
        the steady tow `point`."""
        rows = cls(aircraft, deck, point.castor, pre_rolling=False)
        for k, t in enumerate(rows.tire_names):
            rows.y[L.Y_TIRE_Z + k] = point.states[f"z_{t}"]
        return rows

    def state_vector(self, point: TowPoint) -> np.ndarray:
        """This state vector's values in the steady tow `point`."""
        return np.array([point.states[n] for n in self.states])

    def set_attitude(self, roll: float, pitch: float) -> None:
        """A constant deck roll and pitch, rad (0, 0: level): the in-plane gravity of a tilted deck."""
        p = self.params
        tilted = roll != 0.0 or pitch != 0.0
        p[L.P_DECK_MOTION] = 1.0 if tilted else 0.0
        for a0, w0, p0, value in ((L.P_ROLL_A0, L.P_ROLL_W0, L.P_ROLL_P0, roll),
                                  (L.P_PITCH_A0, L.P_PITCH_W0, L.P_PITCH_P0, pitch)):
            p[a0 : a0 + 3] = (value, 0.0, 0.0)
            p[w0 : w0 + 3] = 0.0
            p[p0 : p0 + 3] = (0.5 * math.pi, 0.0, 0.0)  # A sin(0 t + pi/2) = A

    def _load(self, x: np.ndarray, u: np.ndarray) -> None:
        self.y[self.index] = x
        self.s[: L.NY] = self.y
        self.s[L.S_CLAW_VX] = u[0]
        self.s[L.S_CLAW_VY] = u[1]
        self.u[L.U_FLOAT] = u[2]
        self.u[L.U_WIND_X] = u[3]
        self.u[L.U_WIND_Y] = u[4]
        # the quasi-static tire loads for this castor angle and heading (and deck tilt): the plant solves
        # them at the start of a step, here they follow the state continuously
        if self.follow_loads:
            update_tire_loads(self.y, self.s, self.params, self.tire_props, 0.0)

    def derivative(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """dx/dt at state x (named order) and inputs u (INPUTS order)."""
        self._load(np.asarray(x, dtype=float), np.asarray(u, dtype=float))
        self._dy[:] = 0.0
        derivatives(self.y, 0.0, 0.0, 0.0, self.params, self.tire_props, self.u, self.s, self._mat, self._dy,
                    self._out, False)
        return self._dy[self.index].copy()

    def outputs(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The outputs (outputs_names order) at state x and inputs u."""
        x = np.asarray(x, dtype=float)
        self._load(x, np.asarray(u, dtype=float))
        self._out[:] = 0.0
        derivatives(self.y, 0.0, 0.0, 0.0, self.params, self.tire_props, self.u, self.s, self._mat, self._dy,
                    self._out, True)
        o = self._out
        probe = [o[L.O_PROBE_X], o[L.O_PROBE_Y], o[L.O_PROBE_FX], o[L.O_PROBE_FY], o[L.O_PROBE_FX_H],
                 o[L.O_PROBE_FY_H], o[L.O_PROBE_FORCE]]
        tires = [o[L.O_TIRE0 + k * L.TO_STRIDE + L.TO_FY] for k in range(self.n_tires)]
        return np.concatenate([x, probe, tires])


def nonlinear_system(aircraft: str | Path | Aircraft = "sh60b", deck: str | Path | Deck = "frigate",
                     castor: str = "free", name: str | None = None) -> Any:
    """The plant as a `control.NonlinearIOSystem` (continuous time) over its own state derivative, with
    the named states, inputs and outputs of the module docstring. `castor` is "free" or "locked" (at the
    aircraft's first lock angle; gamma and gamma_dot then leave the state)."""
    control = _control()
    a, d = _resolve(aircraft, deck)
    rows = PlantRows(a, d, castor)

    def updfcn(t: float, x: np.ndarray, u: np.ndarray, params: dict) -> np.ndarray:
        return rows.derivative(x, u)

    def outfcn(t: float, x: np.ndarray, u: np.ndarray, params: dict) -> np.ndarray:
        return rows.outputs(x, u)

    return control.nlsys(updfcn, outfcn, states=list(rows.states), inputs=list(INPUTS),
                         outputs=list(rows.outputs_names), name=name or f"heliman_{castor}")


@dataclass(frozen=True)
class TowPoint:
    """A steady straight tow (or rest) of one aircraft: the named state, input and output values about
    which `linearize` works (SI). x and claw_x grow at `speed`: the tow is a steady motion, and the model
    depends only on claw_x - x."""

    speed: float  # m/s, negative aft
    castor: str
    states: dict[str, float]
    inputs: dict[str, float]
    outputs: dict[str, float]
    operating_point: OperatingPoint = field(repr=False, compare=False)

    def state_vector(self) -> np.ndarray:
        return np.array(list(self.states.values()))

    def input_vector(self) -> np.ndarray:
        return np.array(list(self.inputs.values()))


def steady_tow(speed: float, castor: str = "free", aircraft: str | Path | Aircraft = "sh60b",
               deck: str | Path | Deck = "frigate", settle_time: float = 30.0) -> TowPoint:
    """The steady straight tow at `speed` m/s (negative aft; 0: at rest, claw under the probe), found by
    simulating the batched plant (heliman_env.model.linear.trim) with the castor free (trailing the
    motion) or locked."""
    a, d = _resolve(aircraft, deck)
    _check_castor(castor, a)
    if not (isinstance(speed, (int, float)) and math.isfinite(speed)):
        raise ValueError(f"speed={speed!r}: a finite number of m/s")
    return _steady_tow(float(speed), castor, a, d, float(settle_time))


@lru_cache(maxsize=64)
def _steady_tow(speed: float, castor: str, a: Aircraft, d: Deck, settle_time: float) -> TowPoint:
    if speed == 0.0:
        op = rest_point(a, d, castor)
    else:
        op = trim(speed, a, d, settle_time, castor=castor)
    rows = PlantRows(a, d, castor)
    x0 = op._y[rows.index].copy()
    u0 = np.array([op._s[L.S_CLAW_VX], op._s[L.S_CLAW_VY], 0.0, 0.0, 0.0])
    y0 = rows.outputs(x0, u0)
    return TowPoint(speed, castor, dict(zip(rows.states, x0.tolist())), dict(zip(INPUTS, u0.tolist())),
                    dict(zip(rows.outputs_names, y0.tolist())), op)


def _jacobians(rows: PlantRows, x0: np.ndarray, u0: np.ndarray, inputs: list[str]) -> tuple[np.ndarray, ...]:
    """A, B, C, D by central differences of the plant's derivative and outputs (steps scaled to each
    variable: 1e-6 of its magnitude, at least 1e-7). A disturbance input's column is the difference of two
    evaluations divided by the difference of the disturbance they make (the derivative is linear in it):
    drag through the wind (the drag from model.aero.drag_force), gravity through a constant deck roll or
    pitch (from model.deck_motion.gravity_in_deck_frame)."""
    n, m = len(x0), len(inputs)
    f0 = rows.outputs(x0, u0)
    A, B = np.zeros((n, n)), np.zeros((n, m))
    C, D = np.zeros((len(f0), n)), np.zeros((len(f0), m))
    for j in range(n):
        h = max(1e-7, 1e-6 * abs(x0[j]))
        e = np.zeros(n)
        e[j] = h
        A[:, j] = (rows.derivative(x0 + e, u0) - rows.derivative(x0 - e, u0)) / (2 * h)
        C[:, j] = (rows.outputs(x0 + e, u0) - rows.outputs(x0 - e, u0)) / (2 * h)
    p = rows.params
    for k, name in enumerate(inputs):
        if name in INPUTS:
            i = INPUTS.index(name)
            h = max(1e-7, 1e-6 * abs(u0[i]))
            lo, hi = u0.copy(), u0.copy()
            lo[i] -= h
            hi[i] += h
            scale = 2 * h
        elif name in ("drag_x", "drag_y"):
            # the relative air along the axis at the tow (psi = 0: helicopter and deck axes agree)
            axis = 0 if name == "drag_x" else 1
            air = u0[3 + axis] - p[L.P_SHIP_VX + axis] - x0[rows.states.index("x_dot" if axis == 0 else "y_dot")]
            area = p[L.P_DRAG_AREA_X + axis]
            lo, hi = u0.copy(), u0.copy()
            lo[3 + axis] -= 1.0
            hi[3 + axis] += 1.0
            scale = drag_force(air + 1.0, p[L.P_AIR_DENSITY], area) - drag_force(air - 1.0, p[L.P_AIR_DENSITY], area)
        else:
            # gravity_x from a pitch, gravity_y from a roll of +-1 mrad
            lo = hi = u0
            tilt = 1e-3
            angles = ((0.0, tilt), (0.0, -tilt)) if name == "gravity_x" else ((tilt, 0.0), (-tilt, 0.0))
            g = [gravity_in_deck_frame(r, q, p[L.P_GRAVITY])[0 if name == "gravity_x" else 1] for r, q in angles]
            rows.set_attitude(*angles[0])
            f_hi, y_hi = rows.derivative(x0, u0), rows.outputs(x0, u0)
            rows.set_attitude(*angles[1])
            f_lo, y_lo = rows.derivative(x0, u0), rows.outputs(x0, u0)
            rows.set_attitude(0.0, 0.0)
            B[:, k] = (f_hi - f_lo) / (g[0] - g[1])
            D[:, k] = (y_hi - y_lo) / (g[0] - g[1])
            continue
        B[:, k] = (rows.derivative(x0, hi) - rows.derivative(x0, lo)) / scale
        D[:, k] = (rows.outputs(x0, hi) - rows.outputs(x0, lo)) / scale
    return A, B, C, D


RSD_MODELS = ("velocity", "acceleration")


def linearize(speed: float | TowPoint, castor: str = "free", aircraft: str | Path | Aircraft = "sh60b",
              deck: str | Path | Deck = "frigate", *, inputs: tuple[str, ...] | list[str] = CONTROL_INPUTS,
              rsd: str = "velocity", settle_time: float = 30.0) -> Any:
    """The plant linearised about a steady straight tow at `speed` m/s (negative: aft; 0: at rest), as a
    continuous `control.StateSpace` in deviations from that tow (`steady_tow` gives its values), with the
    named states, inputs and outputs of the module docstring.

    The Jacobians are central differences of the plant's own derivative and outputs. `inputs` picks the
    inputs (default the two claw velocities; also wind_x, wind_y, and the disturbances DISTURBANCE_INPUTS:
    drag force and deck gravity; float is a switch and is not linearised). With rsd="acceleration" the RSD
    is a rate-limited actuator: the claw velocities become states claw_vx, claw_vy and the inputs are the
    claw accelerations claw_ax, claw_ay (m/s^2, deck frame), so that a reduced model keeps the inertial part
    of the probe force (m a). Towing forward with the castor free the model has the directional
    instability of the tow, an eigenvalue near V / l (l: main axle ahead of the probe); at rest the tires
    act as lateral springs and the rolling resistance as a viscous damper (valid while no tire slides)."""
    control = _control()
    point = speed if isinstance(speed, TowPoint) else steady_tow(speed, castor, aircraft, deck, settle_time)
    a, d = _resolve(aircraft, deck)
    rows = PlantRows.linear(a, d, point)
    allowed = [i for i in (*INPUTS, *DISTURBANCE_INPUTS) if i != "float"]
    bad = [i for i in inputs if i not in allowed]
    if bad or not inputs or len(set(inputs)) != len(inputs):
        raise ValueError(f"inputs={list(inputs)!r}: choose (each once) from {allowed}")
    if rsd not in RSD_MODELS:
        raise ValueError(f"rsd={rsd!r}: allowed {list(RSD_MODELS)}")
    A, B, C, D = _jacobians(rows, rows.state_vector(point), point.input_vector(), list(inputs))
    v = round(point.speed * 1000)
    name = f"heliman_lin_{point.castor}_{'p' if v >= 0 else 'm'}{abs(v)}mm_s"
    states, outputs = list(rows.states), list(rows.outputs_names)
    if rsd == "acceleration":
        # x' = A x + B_v v + B_w w, v' = a: the claw velocities join the state (and the outputs)
        claw = [k for k, i in enumerate(inputs) if i in CONTROL_INPUTS]
        rest = [k for k, i in enumerate(inputs) if i not in CONTROL_INPUTS]
        n, nv, no = A.shape[0], len(claw), C.shape[0]
        A = np.block([[A, B[:, claw]], [np.zeros((nv, n + nv))]])
        C = np.block([[C, D[:, claw]], [np.zeros((nv, n)), np.eye(nv)]])
        B = np.vstack([np.hstack([np.zeros((n, nv)), B[:, rest]]),
                       np.hstack([np.eye(nv), np.zeros((nv, len(rest)))])])
        D = np.vstack([np.hstack([np.zeros((no, nv)), D[:, rest]]), np.zeros((nv, nv + len(rest)))])
        claw_names = [inputs[k] for k in claw]
        states += claw_names
        outputs += claw_names
        inputs = [inputs[k].replace("claw_v", "claw_a") for k in claw] + [inputs[k] for k in rest]
        name += "_accel"
    return control.ss(A, B, C, D, states=states, inputs=list(inputs), outputs=outputs, name=name)


STATE_SCALES = {"x": 1.0, "y": 1.0, "psi": 0.1, "gamma": 0.1, "x_dot": 0.1, "y_dot": 0.1, "psi_dot": 0.01,
                "gamma_dot": 0.1, "claw_x": 1.0, "claw_y": 1.0, "claw_vx": 0.1, "claw_vy": 0.1}
"""Typical deviations (SI) that weigh the states when `reduce_model` picks the physical coordinates of the
reduced model; a tire deflection's is 1 mm."""


@dataclass(frozen=True)
class ModalReduction:
    """A linear model reduced by `reduce_model`.

    system: the reduced `control.StateSpace`: its states are physical states of the full model (the ones
    that best span the kept modes, `coordinates`), its inputs and outputs the full model's.
    to_reduced (r, n): z = to_reduced x, the reduced state of a full-state deviation x (its projection on
    the kept modes, read in the reduced coordinates). from_reduced (n, r) and feedthrough (n, m): the full
    state the reduced one stands for, x = from_reduced z + feedthrough u (the fast modes at their
    quasi-steady values). kept, dropped: eigenvalues (1/s) of the kept modes and of the residualised ones;
    uncontrollable: eigenvalues of the slow modes that no input reaches (stable, left out)."""

    system: Any
    coordinates: tuple[str, ...]
    to_reduced: np.ndarray
    from_reduced: np.ndarray
    feedthrough: np.ndarray
    kept: np.ndarray
    dropped: np.ndarray
    uncontrollable: np.ndarray
    cutoff: float
    method: str = ("modal residualisation: the modes faster than the cutoff set to their quasi-steady values "
                   "(singular perturbation, DC gain kept), the stable slow modes no input reaches left out")


def _controllable_basis(A: np.ndarray, B: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """Orthonormal basis of the controllable subspace of (A, B) (Krylov staircase with SVD rank steps)."""
    n = A.shape[0]
    scale = max(np.abs(A).max(), np.abs(B).max(), 1e-300)
    basis = np.zeros((n, 0))
    block = B / scale
    for _ in range(n):
        if basis.shape[1]:
            block = block - basis @ (basis.T @ block)
        if block.size == 0:
            break
        u, sv, _ = np.linalg.svd(block, full_matrices=False)
        keep = sv > rtol * max(1.0, sv.max() if sv.size else 0.0)
        if not keep.any():
            break
        new = u[:, keep]
        basis = np.hstack([basis, new])
        if basis.shape[1] >= n:
            break
        block = (A / scale) @ new
    return basis


COORDINATE_PREFERENCE = ("x", "y", "psi", "gamma", "claw_x", "claw_y", "claw_vx", "claw_vy", "gamma_dot", "psi_dot",
                         "y_dot", "x_dot")
"""The order in which `reduce_model` tries the states as coordinates of the reduced model (tire deflections
last)."""


def _pick_coordinates(basis: np.ndarray, names: list[str], k: int) -> list[int]:
    """k states, in COORDINATE_PREFERENCE order, whose rows of the slow basis (weighed by their typical
    scales) are well independent: a state is taken when it raises the rank at a singular-value ratio of at
    least 1e-4."""
    order = [names.index(n) for n in COORDINATE_PREFERENCE if n in names]
    order += [i for i in range(len(names)) if i not in order]
    scales = np.array([STATE_SCALES.get(nm, 1e-3) for nm in names])
    rows = basis / scales[:, None]
    chosen: list[int] = []
    for i in order:
        trial = [*chosen, i]
        sv = np.linalg.svd(rows[trial], compute_uv=False)
        if sv[-1] > 1e-4 * sv[0]:
            chosen = trial
        if len(chosen) == k:
            return sorted(chosen)
    raise ValueError(f"no {k} states span the kept modes")


def reduce_model(sys: Any, cutoff: float = 5.0,
                 coordinates: list[str] | tuple[str, ...] | None = None) -> ModalReduction:
    """Modal residualisation of a linear model (`linearize`): the modes with |eigenvalue| <= cutoff (1/s)
    are kept, the faster ones (which must be stable) are residualised, their states set to their
    quasi-steady values, so that the DC gain from every input to every output is kept exactly; then the
    stable slow modes that no input reaches (at a straight tow, the left-minus-right tire deflections) are
    left out. The slow and fast modes are separated by an ordered real Schur form and a Sylvester equation
    (no eigenvectors, so repeated or defective eigenvalues at rest are fine).

    For the HeliMan tow this removes the probe-spring, tire-spring and castor-shimmy modes (13 to 80 rad/s),
    which a controller sampled every 0.1 to 0.5 s cannot act on, and keeps the translations, the tow's
    directional mode and the slow castor modes. The reduced states are `coordinates` (physical states of the
    full model; by default the ones that span the kept modes best, by pivoted QR on their typical scales)."""
    import scipy.linalg as sla

    control = _control()
    if not (isinstance(cutoff, (int, float)) and math.isfinite(cutoff) and cutoff > 0):
        raise ValueError(f"cutoff={cutoff!r}: a positive rate, 1/s")
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    names = list(sys.state_labels)
    T, Z, r = sla.schur(A, output="real", sort=lambda re, im: math.hypot(re, im) <= cutoff)
    lam = np.linalg.eigvals(A)
    slow_vals = lam[np.abs(lam) <= cutoff]
    fast_vals = lam[np.abs(lam) > cutoff]
    if r == 0:
        raise ValueError(f"cutoff={cutoff}: no mode is slower; eigenvalues {np.sort_complex(lam)}")
    if np.any(fast_vals.real >= 0):
        raise ValueError(f"cutoff={cutoff}: a residualised mode is not stable ({fast_vals[fast_vals.real >= 0]})")
    T11, T12, T22 = T[:r, :r], T[:r, r:], T[r:, r:]
    X = sla.solve_sylvester(T11, -T22, -T12) if r < len(A) else np.zeros((r, 0))
    # x = Z [[I, X], [0, I]] w: w_s the slow coordinates, w_f the fast ones, decoupled
    basis_s = Z[:, :r]
    basis_f = Z[:, :r] @ X + Z[:, r:]
    proj = Z.T
    proj_s = proj[:r] - X @ proj[r:]
    proj_f = proj[r:]
    Bs, Bf = proj_s @ B, proj_f @ B
    T22_inv = np.linalg.inv(T22) if r < len(A) else np.zeros((0, 0))
    Dr = D - C @ basis_f @ T22_inv @ Bf
    feed = -basis_f @ T22_inv @ Bf
    # the slow modes no input reaches: left out if they are stable
    Qc = _controllable_basis(T11, Bs)
    uncontrollable = np.zeros(0, dtype=complex)
    if Qc.shape[1] < r:
        Qu = sla.null_space(Qc.T)
        Auu = Qu.T @ T11 @ Qu
        eig_u = np.linalg.eigvals(Auu)
        if np.all(eig_u.real < -1e-9):
            uncontrollable = eig_u
            basis_s, proj_s = basis_s @ Qc, Qc.T @ proj_s
            T11, Bs = Qc.T @ T11 @ Qc, Qc.T @ Bs
            slow_vals = np.linalg.eigvals(T11)
    k = T11.shape[0]
    # physical coordinates: k states of the full model that span the kept modes
    if coordinates is None:
        chosen = _pick_coordinates(basis_s, names, k)
    else:
        bad = [c for c in coordinates if c not in names]
        if bad or len(coordinates) != k:
            raise ValueError(f"coordinates={list(coordinates)!r}: {k} of the states {names}")
        chosen = [names.index(c) for c in coordinates]
    E = basis_s[chosen]  # (k, k): the chosen states on the slow subspace
    if np.linalg.cond(E) > 1e10:
        raise ValueError(f"coordinates {[names[i] for i in chosen]} do not span the kept modes")
    Ei = np.linalg.inv(E)
    Ar = E @ T11 @ Ei
    Br = E @ Bs
    Cr = C @ basis_s @ Ei
    coords = tuple(names[i] for i in chosen)
    reduced = control.ss(Ar, Br, Cr, Dr, states=list(coords), inputs=list(sys.input_labels),
                         outputs=list(sys.output_labels), name=f"{sys.name}_reduced")
    return ModalReduction(reduced, coords, E @ proj_s, basis_s @ Ei, feed, np.sort_complex(slow_vals),
                          np.sort_complex(fast_vals), np.sort_complex(uncontrollable), float(cutoff))
