"""The batched HeliMan plant: N independent aircraft advanced together by one compiled call.

`Plant` owns per-env arrays (state, parameters, tire properties, inputs, outputs, readout, workspace) and
exposes them under physical names; `readout` is the public measurement vector (readout.py) that tasks,
controllers and views read. Parameters are per env, so domain randomisation (mass, c.g., friction, deck
motion) changes rows without recompiling. Everything is SI; angles in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import layout as L
from . import readout as R
from .adaptive import adaptive_step_batch, adaptive_step_batch_parallel
from .equilibrium import settle_rows
from .integrator import place_claws, record_batch, step_batch, step_batch_parallel
from .parameter_row import aircraft_parameter_row
from .params import Aircraft, Deck, ParameterError
from .plant_readers import PlantReaders

DEFAULT_DT = 0.01
"""Default RK4 step, s, from the convergence study in docs/model.md (halving it changes the 60 s
validation trajectories by far less than 0.5 %)."""
DT_RANGE = (1e-4, 0.1)
"""s: the RK4 steps that scenario files and env arguments may ask for (below 0.1 ms a run only takes longer)."""

ADAPTIVE_DT = 0.1
"""Default step of the "adaptive" integrator, s: the plant's step, within which the error control takes its own
internal steps (at most adaptive.MAX_INTERNAL_STEP); 0.1 s is the shortest control period the tasks use."""


@dataclass(frozen=True)
class IntegratorSpec:
    """How a named integrator advances the plant: its default step and the longest step it takes, s."""

    default_dt: float
    max_dt: float
    description: str


INTEGRATORS: dict[str, IntegratorSpec] = {
    "rk4": IntegratorSpec(DEFAULT_DT, 0.1, "classical RK4 at the fixed step dt (integrator.py)"),
    "adaptive": IntegratorSpec(ADAPTIVE_DT, 0.1, "RK4 steps with an embedded third-order error estimate (FSAL), "
                               "chosen by error control within each step dt; the claw's rate limit in continuous "
                               "time (adaptive.py)"),
}
"""The integrators a Plant can use (`Plant(..., integrator=NAME)`); "rk4" is the default."""

EnvIds = "int | Sequence[int] | np.ndarray | slice | None"


def checked_step(integrator: str, dt: float | None) -> float:
    """The step dt, s, of the named integrator (its default for None); a ParameterError names a bad one."""
    if not isinstance(integrator, str) or integrator not in INTEGRATORS:
        raise ParameterError(f"integrator={integrator!r}: allowed {list(INTEGRATORS)}")
    spec = INTEGRATORS[integrator]
    if dt is None:
        return spec.default_dt
    if isinstance(dt, bool) or not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= spec.max_dt):
        raise ParameterError(f"dt={dt!r} s: the {integrator!r} integrator's step must be in (0, {spec.max_dt:g}]")
    return float(dt)


@dataclass(frozen=True)
class PlantSnapshot:
    """Full state of some envs: enough to restore them bit for bit (parameters included)."""

    env_ids: np.ndarray
    state: np.ndarray
    tire_props: np.ndarray
    params: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    readout: np.ndarray

    def tiled(self, n: int) -> PlantSnapshot:
        """A snapshot of n envs (ids 0 .. n-1) whose row i is this snapshot's row i mod its size."""
        rows = np.arange(n) % len(self.env_ids)
        return PlantSnapshot(np.arange(n), self.state[rows], self.tire_props[rows], self.params[rows],
                             self.inputs[rows], self.outputs[rows], self.readout[rows])


class Plant(PlantReaders):
    """N independent HeliMan aircraft on one deck type, advanced by one compiled RK4 call.

    Inputs (per env, held over a `step`): RSD claw velocity commands, float, castor mode, true wind, tail
    probe engagement, or prescribed probe forces in place of the RSD. After each step every force and
    deflection of the model can be read per env (properties below, SI units)."""

    def __init__(self, aircraft: Aircraft, deck: Deck, num_envs: int = 1, dt: float | None = None,
                 parallel: bool = False, integrator: str = "rk4") -> None:
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ParameterError(f"num_envs={num_envs!r}: must be a positive integer")
        dt = checked_step(integrator, dt)
        self.aircraft = aircraft
        self.deck = deck
        self.num_envs = int(num_envs)
        self.integrator = integrator
        self.dt = float(dt)
        self.parallel = bool(parallel)
        n = self.num_envs
        self.params = np.zeros((n, L.NP))
        self.tire_props = np.zeros((n, L.MAX_TIRES, L.NT))
        self.state = np.zeros((n, L.NS))
        self.inputs = np.zeros((n, L.NU))
        self.outputs = np.zeros((n, L.NO))
        self.readout = np.zeros((n, R.NR))
        self._work = np.zeros((n, L.NW))
        self._mats = np.zeros((n, 6, 8))
        self._jacobians = np.zeros((n, 4, 5))  # the held equilibrium's Newton steps (equilibrium.py)
        self.tire_names = tuple(t.name for t in aircraft.tires)
        self.num_tires = len(aircraft.tires)
        self._initial_tire_props = np.zeros_like(self.tire_props)
        self.set_parameters(aircraft, deck)
        self.reset()

    # ---------------------------------------------------------------- parameters
    def _ids(self, env_ids: EnvIds) -> np.ndarray:
        if env_ids is None:
            return np.arange(self.num_envs)
        ids = np.arange(self.num_envs)[env_ids] if isinstance(env_ids, slice) else np.atleast_1d(env_ids)
        ids = np.asarray(ids)
        if ids.dtype == bool:
            if ids.shape != (self.num_envs,):
                raise ValueError(f"env mask of shape {ids.shape}: expected ({self.num_envs},)")
            return np.flatnonzero(ids)
        if ids.size and (ids.min() < 0 or ids.max() >= self.num_envs):
            raise IndexError(f"env_ids {ids.tolist()} out of range 0..{self.num_envs - 1}")
        return ids.astype(np.int64)

    def set_parameters(self, aircraft: Aircraft | None = None, deck: Deck | None = None,
                       env_ids: EnvIds = None) -> None:
        """Set the aircraft and/or deck of some envs (domain randomisation); no recompilation.

        The tire set must keep its names and order (the state layout depends on it)."""
        aircraft = aircraft or self.aircraft
        deck = deck or self.deck
        if tuple(t.name for t in aircraft.tires) != self.tire_names:
            raise ParameterError(f"aircraft tires {[t.name for t in aircraft.tires]} differ from the plant's "
                                 f"{list(self.tire_names)}: build a new Plant for another gear layout")
        row, tp = aircraft_parameter_row(aircraft, deck)
        ids = self._ids(env_ids)
        self.params[ids] = row
        self.tire_props[ids] = tp
        self._initial_tire_props[ids] = tp
        self.state[ids, L.S_SHIP_VALID] = 0.0  # the ship's kinematics kept for the old parameters

    def set_enabled(self, *, tires: bool | None = None, drag: bool | None = None, probe: bool | None = None,
                    joint_friction: bool | None = None, env_ids: EnvIds = None) -> None:
        """Switch sub-models on or off (verification and invariant studies)."""
        ids = self._ids(env_ids)
        for flag, index in ((tires, L.P_ENABLE_TIRES), (drag, L.P_ENABLE_DRAG), (probe, L.P_ENABLE_PROBE),
                            (joint_friction, L.P_ENABLE_JOINT_FRICTION)):
            if flag is not None:
                self.params[ids, index] = 1.0 if flag else 0.0

    # ---------------------------------------------------------------- reset, step
    def reset(self, env_ids: EnvIds = None, *, x: float | np.ndarray = 0.0, y: float | np.ndarray = 0.0,
              heading: float | np.ndarray = 0.0, castor_angle: float | np.ndarray = 0.0,
              castor_mode: int | np.ndarray = 0, velocity: tuple[float, float] | np.ndarray = (0.0, 0.0),
              yaw_rate: float | np.ndarray = 0.0, castor_rate: float | np.ndarray = 0.0,
              claw: np.ndarray | None = None, claw_offset: np.ndarray | tuple[float, float] | None = None,
              tire_deflections: np.ndarray | float = 0.0, time: float | np.ndarray = 0.0) -> None:
        """Put envs at rest (or at the given rates) at a pose, at env time `time`, s (the wind's gusts and the
        ship's motion are functions of it); the claw under the probe (shifted by `claw_offset`, deck frame,
        m) unless its position `claw` is given.

        castor_mode 0 is free, k >= 1 the lock at lock angle k-1 (engaged at once if the castor is within
        the capture tolerance of it). Inputs are cleared to: no RSD motion, float off, no wind."""
        ids = self._ids(env_ids)
        s = self.state
        s[ids] = 0.0
        s[ids, L.Y_X] = x
        s[ids, L.Y_Y] = y
        s[ids, L.Y_PSI] = heading
        s[ids, L.Y_GAMMA] = castor_angle
        vel = np.broadcast_to(np.asarray(velocity, dtype=float), (len(ids), 2))
        s[ids, L.Y_XD] = vel[:, 0]
        s[ids, L.Y_YD] = vel[:, 1]
        s[ids, L.Y_PSID] = yaw_rate
        s[ids, L.Y_GAMMAD] = castor_rate
        s[ids, L.Y_TIRE_D : L.Y_TIRE_D + self.num_tires] = tire_deflections
        s[ids, L.S_TIME] = time
        self.tire_props[ids] = self._initial_tire_props[ids]
        offsets = np.zeros((len(ids), 2))
        if claw_offset is not None:
            offsets[:] = np.broadcast_to(np.asarray(claw_offset, dtype=float), (len(ids), 2))
        if claw is None:
            place_claws(s, self.params, ids, offsets)  # under the probe (plus claw_offset)
        else:
            c = np.broadcast_to(np.asarray(claw, dtype=float), (len(ids), 2))
            s[ids, L.Y_CLAW_X] = c[:, 0]
            s[ids, L.Y_CLAW_Y] = c[:, 1]
        self.inputs[ids] = 0.0
        modes = np.broadcast_to(np.asarray(castor_mode), (len(ids),)).astype(int)
        n_locks = self.params[ids, L.P_N_LOCKS].astype(int)
        bad = (modes < 0) | (modes > n_locks)
        if bad.any():
            raise ParameterError(f"castor_mode={modes[bad][0]}: allowed 0 (free) to {n_locks[bad][0]} (lock angles)")
        self.inputs[ids, L.U_CASTOR_MODE] = modes
        # Arm and capture the lock exactly as a step would (the mode stored is the one applied).
        s[ids, L.S_MODE] = -1.0
        self.outputs[ids] = 0.0
        self.update_outputs(ids)

    def update_outputs(self, env_ids: EnvIds = None) -> None:
        """Apply the selected castor modes and recompute the outputs and readout at the current state, without
        advancing time (after inputs were set before the first step, so that t = 0 reads them)."""
        record_batch(self.state, self.params, self.tire_props, self.inputs, self._work, self._mats, self.outputs,
                     self.readout, self._ids(env_ids))

    def settle(self, env_ids: EnvIds = None) -> np.ndarray:
        """Put envs, at rest at their poses with the claw on the probe, into the held static equilibrium of
        their loads at their current time and inputs (equilibrium.py: the probe and the main tires carry
        them; pre-rolling deflections zero); returns each env's largest residual acceleration."""
        ids = self._ids(env_ids)
        residuals = np.zeros(len(ids))
        settle_rows(self.state, self.params, self.tire_props, self.inputs, self._work, self._mats, self.outputs,
                    self.readout, self._jacobians, ids, residuals)
        return residuals

    def set_fade(self, start: float | np.ndarray | None, end: float | np.ndarray = 0.0,
                 env_ids: EnvIds = None) -> None:
        """Fade the wind, its gusts and the ship's motion in over the env times [start, end], s (a quintic
        smootherstep: wind.disturbance_envelope); None: no fade (full disturbances at every time)."""
        ids = self._ids(env_ids)
        self.state[ids, L.S_SHIP_VALID] = 0.0
        if start is None:
            self.params[ids, L.P_FADE] = 0.0
            return
        start = np.broadcast_to(np.asarray(start, dtype=float), (len(ids),))
        end = np.broadcast_to(np.asarray(end, dtype=float), (len(ids),))
        if not (np.isfinite(start).all() and np.isfinite(end).all() and (end > start).all()):
            raise ParameterError(f"fade over [{start.tolist()}, {end.tolist()}] s: finite, start before end")
        self.params[ids, L.P_FADE] = 1.0
        self.params[ids, L.P_FADE_T0] = start
        self.params[ids, L.P_FADE_T1] = end

    def step(self, n_substeps: int = 1) -> None:
        """Advance every env by n_substeps steps of dt with the current inputs (RK4 steps, or with the
        "adaptive" integrator error-controlled RK4 steps within each)."""
        if self.integrator == "adaptive":
            kernel = adaptive_step_batch_parallel if self.parallel else adaptive_step_batch
        else:
            kernel = step_batch_parallel if self.parallel else step_batch
        kernel(self.state, self.params, self.tire_props, self.inputs, self._work, self._mats, self.outputs,
               self.readout, self.dt, int(n_substeps))

    def set_integrator(self, integrator: str, dt: float | None = None) -> None:
        """Advance this plant with another integrator from now on (INTEGRATORS), at step dt (None: keep the
        current step). The state carries over; a caller that sized its steps from plant.dt (an env's physics
        substeps) must keep dt."""
        self.dt = checked_step(integrator, self.dt if dt is None else dt)
        self.integrator = integrator

    @property
    def integrated_state_names(self) -> dict[str, int]:
        """Names of the integrated state's components (x, y, psi, gamma, their rates x_dot ... gamma_dot, claw_x,
        claw_y, then d_<tire> and z_<tire>: each tire's lateral and pre-rolling deflection) and their columns."""
        base = ("x", "y", "psi", "gamma", "x_dot", "y_dot", "psi_dot", "gamma_dot", "claw_x", "claw_y")
        names = dict(zip(base, (L.Y_X, L.Y_Y, L.Y_PSI, L.Y_GAMMA, L.Y_XD, L.Y_YD, L.Y_PSID, L.Y_GAMMAD,
                                L.Y_CLAW_X, L.Y_CLAW_Y)))
        names.update({f"d_{t}": L.Y_TIRE_D + k for k, t in enumerate(self.tire_names)})
        names.update({f"z_{t}": L.Y_TIRE_Z + k for k, t in enumerate(self.tire_names)})
        return names

    @property
    def integrator_statistics(self) -> dict[str, Any]:
        """Counts of the adaptive integrator per env since the plant was built ((N,) arrays): derivative
        evaluations, accepted and rejected internal steps, and under "limiting", per integrated state component
        (`integrated_state_names`), how often its error estimate was the largest: the state that bounded the
        step. All zero for the rk4 integrator."""
        w = self._work[:, L.W_STATS : L.W_STATS + L.NSTATS]
        return {"evaluations": w[:, L.STAT_EVALUATIONS].copy(), "accepted": w[:, L.STAT_ACCEPTED].copy(),
                "rejected": w[:, L.STAT_REJECTED].copy(),
                "limiting": {name: w[:, L.STAT_LIMITING + j].copy()
                             for name, j in self.integrated_state_names.items()}}

    # ---------------------------------------------------------------- inputs
    def set_rsd_velocity(self, vx: float | np.ndarray, vy: float | np.ndarray, env_ids: EnvIds = None) -> None:
        """Commanded claw velocity, deck frame, m/s (clipped to the RSD's speed, rate-limited)."""
        ids = self._ids(env_ids)
        self.inputs[ids, L.U_RSD_VX] = vx
        self.inputs[ids, L.U_RSD_VY] = vy
        self.inputs[ids, L.U_PROBE_FORCE_MODE] = 0.0

    def set_float(self, on: bool | np.ndarray, env_ids: EnvIds = None) -> None:
        """Lateral float engaged (True) or not."""
        self.inputs[self._ids(env_ids), L.U_FLOAT] = np.asarray(on, dtype=float)

    def set_castor_mode(self, mode: int | np.ndarray, env_ids: EnvIds = None) -> None:
        """Castor mode: 0 free, k >= 1 lock at lock angle k-1 (engages when the castor reaches it)."""
        ids = self._ids(env_ids)
        modes = np.broadcast_to(np.asarray(mode), (len(ids),)).astype(int)
        n_locks = self.params[ids, L.P_N_LOCKS].astype(int)
        bad = (modes < 0) | (modes > n_locks)
        if bad.any():
            raise ParameterError(f"castor mode {modes[bad][0]}: allowed 0 (free) to {n_locks[bad][0]}")
        self.inputs[ids, L.U_CASTOR_MODE] = modes

    def set_wind(self, wx: float | np.ndarray, wy: float | np.ndarray, env_ids: EnvIds = None) -> None:
        """Mean true wind, deck frame, m/s (drag uses it less the ship velocity); gusts are cleared."""
        ids = self._ids(env_ids)
        self.inputs[ids, L.U_WIND_X] = wx
        self.inputs[ids, L.U_WIND_Y] = wy
        self.inputs[ids, L.U_GUSTS] = 0.0
        self.inputs[ids, L.U_GUST_A : L.U_GUST_PY + L.GUST_COMPONENTS] = 0.0

    def set_gusts(self, amplitude: np.ndarray, frequency: np.ndarray, phase_x: np.ndarray, phase_y: np.ndarray,
                  env_ids: EnvIds = None) -> None:
        """Gusts on the mean wind (wind.py): per env up to 3 sinusoids, amplitudes m/s, angular frequencies
        rad/s, phases rad on the deck x and y axes (arrays broadcast to (envs, 3))."""
        ids = self._ids(env_ids)
        k = L.GUST_COMPONENTS
        for col, values in ((L.U_GUST_A, amplitude), (L.U_GUST_W, frequency), (L.U_GUST_PX, phase_x),
                            (L.U_GUST_PY, phase_y)):
            self.inputs[ids, col : col + k] = np.broadcast_to(np.asarray(values, dtype=float), (len(ids), k))
        self.inputs[ids, L.U_GUSTS] = 1.0

    def set_probe_force(self, fx: float | np.ndarray, fy: float | np.ndarray, env_ids: EnvIds = None) -> None:
        """Prescribe the probe force, deck frame, N, in place of the RSD (the paper's probe-force files)."""
        ids = self._ids(env_ids)
        self.inputs[ids, L.U_PROBE_FORCE_MODE] = 1.0
        self.inputs[ids, L.U_PROBE_FX] = fx
        self.inputs[ids, L.U_PROBE_FY] = fy

    def set_tail_probe(self, engaged: bool | np.ndarray, env_ids: EnvIds = None) -> None:
        """Tail probe engaged in the deck track (lateral spring-damper to y = 0)."""
        self.inputs[self._ids(env_ids), L.U_TAIL_PROBE] = np.asarray(engaged, dtype=float)

    # ---------------------------------------------------------------- snapshot
    def snapshot(self, env_ids: EnvIds = None) -> PlantSnapshot:
        ids = self._ids(env_ids)
        return PlantSnapshot(ids.copy(), self.state[ids].copy(), self.tire_props[ids].copy(),
                             self.params[ids].copy(), self.inputs[ids].copy(), self.outputs[ids].copy(),
                             self.readout[ids].copy())

    def held_snapshot(self, env_ids: EnvIds = None) -> PlantSnapshot:
        """A snapshot of some envs as a planning model: their state, on the nominal aircraft and deck this
        plant was built with (no randomised parameter), with the disturbances of now held: the true wind
        of now (the readout's apparent wind turned to the deck frame, plus the ship's velocity) as a steady
        wind without gusts, and the deck roll and pitch of now as a fixed tilt (one sinusoid of zero
        frequency at its crest). Restored into another plant (`restore`), it predicts without reading
        anything of the disturbances' future (a controller's model, baselines/shooting.py)."""
        snap = self.snapshot(env_ids)
        r = snap.readout
        heading = snap.state[:, L.Y_PSI]
        c, s = np.cos(heading), np.sin(heading)
        wind_x = c * r[:, L.R_WIND_X_H] - s * r[:, L.R_WIND_Y_H]  # apparent wind, deck frame
        wind_y = s * r[:, L.R_WIND_X_H] + c * r[:, L.R_WIND_Y_H]
        motion = snap.params[:, L.P_DECK_MOTION].copy()
        row, tires = aircraft_parameter_row(self.aircraft, self.deck)
        snap.params[:] = row
        snap.tire_props[:] = tires
        snap.inputs[:, L.U_WIND_X] = wind_x + row[L.P_SHIP_VX]
        snap.inputs[:, L.U_WIND_Y] = wind_y + row[L.P_SHIP_VY]
        snap.inputs[:, L.U_GUSTS] = 0.0
        snap.params[:, L.P_DECK_MOTION] = motion
        for column, amplitude, frequency, phase in ((L.R_ROLL, L.P_ROLL_A0, L.P_ROLL_W0, L.P_ROLL_P0),
                                                    (L.R_PITCH, L.P_PITCH_A0, L.P_PITCH_W0, L.P_PITCH_P0)):
            for first in (amplitude, frequency, phase):
                snap.params[:, first : first + 3] = 0.0
            now = r[:, column]
            snap.params[:, amplitude] = np.abs(now)
            snap.params[:, phase] = np.where(now < 0, -0.5 * math.pi, 0.5 * math.pi)
        return snap

    def restore(self, snap: PlantSnapshot, env_ids: EnvIds = None) -> None:
        """Restore a snapshot into its own envs, or into `env_ids` (same count)."""
        ids = snap.env_ids if env_ids is None else self._ids(env_ids)
        if len(ids) != len(snap.env_ids):
            raise ValueError(f"snapshot holds {len(snap.env_ids)} envs, {len(ids)} env ids given")
        self.state[ids] = snap.state
        self.tire_props[ids] = snap.tire_props
        self.params[ids] = snap.params
        self.inputs[ids] = snap.inputs
        self.outputs[ids] = snap.outputs
        self.readout[ids] = snap.readout
