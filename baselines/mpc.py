"""MPC baseline: a constraint-aware model predictive controller of both RSD claw velocities, on the
reduced linear model of the plant about a steady tow, acting as a predictive filter on the PID baseline's
commands, with a compliance loop for the probe-force transients the linear model does not foresee.

Model. `heliman_env.linearize(V, rsd="acceleration")` (the whole plant's Jacobian about a straight tow at V,
the claw velocities as states and the claw accelerations as inputs; the drag and deck-gravity disturbance
inputs too), reduced by `heliman_env.reduce_model` (modal residualisation at 5 rad/s: the probe-spring,
tire-spring and castor-shimmy modes at 13 to 80 rad/s, which no controller sampled every 0.1 to 0.5 s can
act on, set to their quasi-steady values; DC gains kept). The reduced state is (x, y, psi, gamma,
gamma_dot, claw_y, claw_vx, claw_vy) in deviations from the moving steady tow. Models at the design speeds
forward and aft (`speeds`) are built at set-up; each step uses the one nearest the supervisor's
feedforward speed (gain scheduling). The measured full state is read from the plant
(`env.unwrapped.core.plant`: pose, rates, claw, tire deflections, claw velocity) and projected onto the
kept modes (`ModalReduction.to_reduced`).

Problem (one QP per aircraft and control period, condensed). Decision: the claw accelerations over
`moves` intervals, the first one control period long, the others `block` s (so the QP's size does not
depend on the control period; horizon about moves x block), held over each interval (zero-order hold,
discretised exactly). Cost: the claw velocities at the end of the first interval against the supervisor's
commands (`q_nominal`, dominant: where no constraint is in the way the MPC sends what the PID would), and
over the rest of the horizon a regulator's cost (the probe's lateral offset, the heading, the lateral and
yaw rates, the lateral claw speed, the fore-aft claw speed against the supervisor's speed profile, the
accelerations) with a terminal cost from the discrete Riccati equation of the block-interval model: the
backup plan that the constraints are checked along. Constraints: the accelerations (hard); soft, with
slack variables penalised quadratically and linearly: each component of the probe force in the helicopter
frame within `force_limit` (the model's prediction plus the measured force's offset from it, low-pass
filtered, which carries the static wind and deck loads; with `feedforward` the measured drag and deck
gravity enter the prediction as well), the claw's travel (less `travel_margin`), its speed limits, and near
the hangar the folded outline's lateral clearance to the door posts and walls (`clearance_margin`).
Solved by quadprog (dense Goldfarb-Idnani active set, the Cholesky factor of the Hessian computed once
per model); docs/control.md gives the solver comparison, the solve times and why this structure.

Compliance. The largest probe forces of the suites come from the first second of an episode, when the
wind and the deck's roll load an aircraft that starts at rest: the castor swings and the probe stiffens
as its load turns lateral (10 times stiffer radially than tangentially), a transient the linear tow model
does not show. While the aircraft rolls slower than `compliance_speed`, with room around it
(`compliance_room` of outline clearance), the claw gives way laterally, `compliance` m/s per N of lateral
probe force over the larger of `compliance_limit` and the sustained force (low-pass, `compliance_filter`)
plus `compliance_margin`: it yields to transients, not to standing loads.

Shooting filter (baselines/shooting.py, `shooting_*` settings). In the first `shooting_start` s of an
episode and while the measured probe force exceeds `shooting_force`, the lateral command is checked on the
plant itself: candidate lateral claw speeds, and the command above, are simulated from the plant's measured
state over `shooting_horizon` control periods with the wind and deck attitude of now held, and the one of
least predicted peak probe force (above `shooting_floor`; the command above wins ties) is sent. It is what
lowers the start transient: the claw moves with the aircraft as the load comes on, then stops it gently.

Supervision. Phases, speed profile, castor and float are the PID baseline's (`baselines.pid`); the MPC sets
both claw velocities in the moving phases of `phases` (default: the aft tow and the tow) with the castor
free, and the shooting filter also acts at rest. In the phases not listed (default: the straighten roll-out,
which starts with the castor swung far from the models' trailing trim), and with the castor locked (the PID
then follows the aircraft's own path), the PID's commands go through unchanged.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import scipy.linalg as sla

from heliman_env.model import readout as R
from heliman_env.model.aero import drag_force
from heliman_env.model.deck_motion import gravity_in_deck_frame
from heliman_env.model.geometry import outline_box

from .common import CONFIG_SCHEMAS, Measurements, build_dataclass, load_config, task_names
from .pid import ALIGN, PHASE_NAMES, ROLL, TOW, PIDController, PIDGains
from .shooting import ShootingFilter

OUTPUTS = ("probe_y", "psi", "y_dot", "psi_dot", "claw_vy", "claw_vx", "probe_fx_h", "probe_fy_h", "claw_x",
           "claw_y", "y")
"""The outputs of the reduced model the MPC reads, in this order."""
(O_PROBE_Y, O_PSI, O_YD, O_PSID, O_CLAW_VY, O_CLAW_VX, O_FX, O_FY, O_CLAW_X, O_CLAW_Y, O_Y) = range(len(OUTPUTS))
FULL_STATES = ("x", "y", "psi", "gamma", "x_dot", "y_dot", "psi_dot", "gamma_dot", "claw_x", "claw_y")
CONTROLS = ("claw_vx", "claw_vy")
DISTURBANCES = ("drag_x", "drag_y", "gravity_x", "gravity_y")
"""The measured disturbances the model takes (heliman_env.model.systems.DISTURBANCE_INPUTS), held over the
horizon at their current values: the drag the current wind adds to the steady tow's, and the deck's
in-plane gravity."""


def _quadprog() -> Any:
    try:
        import quadprog
    except ImportError:  # pragma: no cover - depends on the installation
        raise ImportError("the MPC baseline needs quadprog: pip install 'heliman-gym[control]'") from None
    return quadprog


@dataclass(frozen=True)
class MPCSettings:
    """Horizon, weights (per second of the horizon, SI) and limits of the MPC (baselines/configs/mpc.toml)."""

    speeds: tuple[float, ...] = (0.05, 0.1, 0.15, 0.2, 0.25)  # m/s, design speeds (forward and aft)
    moves: int = 16  # intervals of the horizon
    block: float = 0.5  # s, length of the intervals after the first (the first is the control period)
    cutoff: float = 5.0  # 1/s, modes faster than this are residualised
    q_probe_y: float = 1000.0  # 1/(m^2 s), probe lateral offset
    q_psi: float = 300.0  # 1/(rad^2 s)
    q_rates: float = 100.0  # on y' (1/((m/s)^2 s)) and psi' (1/((rad/s)^2 s))
    q_claw_vy: float = 100.0  # 1/((m/s)^2 s), lateral claw speed
    q_speed: float = 1000.0  # 1/((m/s)^2 s), fore-aft claw speed against the supervisor's
    r_accel: float = 10.0  # 1/((m/s^2)^2 s), claw accelerations
    q_nominal: float = 1e6  # 1/(m/s)^2: the claw velocities after the first interval against the supervisor's
    accel_x: float = 0.1  # m/s^2, fore-aft claw acceleration bound
    accel_y: float = 0.05  # m/s^2, lateral claw acceleration bound
    force_limit: float = 10e3  # N, soft bound on each probe force component (helicopter frame)
    travel_margin: float = 0.2  # m kept from the claw's travel ends
    clearance_margin: float = 0.15  # m of lateral clearance kept to the hangar door posts and walls
    castor_clip: float = 0.3  # rad: castor deviation from trailing fed to the model at most
    force_filter: float = 0.3  # s, time constant of the low-pass on the measured force's offset
    slack_quadratic: float = 1e4  # penalty on the square of each slack (kN, m or m/s)
    slack_linear: float = 1e3  # penalty on each slack
    feedforward: bool = False  # the measured drag and deck gravity enter the prediction
    # supervisor phases (baselines/pid.py) in which the MPC acts (QP, compliance loop, shooting filter); in the
    # others the supervisor's PID commands are sent. Not the roll-out: it starts with the castor swung far
    # from the trailing trim of the linear models (docs/control.md)
    phases: tuple[str, ...] = ("align", "tow", "stop", "hold")
    compliance: float = 3e-5  # m/s per N: lateral claw velocity given way per N of lateral probe force over the limit
    compliance_limit: float = 8e3  # N: lateral probe force above which the claw gives way
    compliance_speed: float = 0.1  # m/s: ... while the aircraft rolls slower than this (the tires barely roll)
    compliance_room: float = 1.0  # m: ... fully with this much outline clearance, not at all with half of it
    compliance_filter: float = 3.0  # s: a sustained lateral force (low-pass, this time constant) ...
    compliance_margin: float = 2e3  # N: ... raises the threshold to itself plus this (only transients give way)
    # shooting filter (baselines/shooting.py): the lateral command checked on the plant itself
    shooting: bool = True  # the shooting filter on (false: the QP's command and the compliance loop only)
    shooting_start: float = 3.0  # s: acts in the first seconds of every episode ...
    shooting_force: float = 9e3  # N: ... and while the measured probe force exceeds this
    shooting_horizon: int = 8  # control periods simulated
    shooting_levels: int = 9  # lateral claw speeds from -max to +max
    shooting_holds: tuple[int, ...] = (1, 2, 4, 8)  # control periods a candidate holds its speed, then stops
    shooting_floor: float = 8e3  # N: predicted peaks below this all count alike
    shooting_offset_weight: float = 20.0  # kN per m of final claw lateral offset from the MPC's own plan


def mpc_schema() -> dict[str, Any]:
    """mpc.toml: [mpc] of MPCSettings keys and [mpc.TASK] tables of them, [supervisor.TASK] of PIDGains keys."""
    settings = {f.name for f in fields(MPCSettings)}
    gains = set(PIDGains.__dataclass_fields__)
    return {"mpc": {**dict.fromkeys(settings), **{t: settings for t in task_names()}},
            "supervisor": {t: gains for t in task_names()}}


CONFIG_SCHEMAS["mpc"] = mpc_schema


def _split_task_tables(table: dict[str, Any]) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    """An [mpc] table's settings, and its [mpc.<task>] sub-tables by task."""
    return ({k: v for k, v in table.items() if not isinstance(v, dict)},
            {k: v for k, v in table.items() if isinstance(v, dict)})


def mpc_task_tables(config: str | Path | None) -> list[str]:
    """The tasks with an [mpc.<task>] table in the MPC config."""
    return list(_split_task_tables(load_config(config, "mpc").get("mpc", {}))[1])


def load_mpc_settings(config: str | Path | None, overrides: dict[str, Any] | None = None,
                      task: str | None = None) -> MPCSettings:
    """The settings of the MPC config's [mpc] table, updated by its [mpc.<task>] table for `task` (if any),
    then by `overrides`."""
    data, task_tables = _split_task_tables(load_config(config, "mpc").get("mpc", {}))
    where = f"MPC config [mpc.{task}]" if task in task_tables else "MPC config [mpc]"
    data.update(task_tables.get(task, {}) if task else {})
    data.update(overrides or {})
    if "speeds" in data:
        data["speeds"] = tuple(float(v) for v in data["speeds"])
    if "phases" in data:
        ph = data["phases"]
        if not isinstance(ph, (list, tuple)) or any(not isinstance(x, str) or x not in PHASE_NAMES for x in ph):
            raise ValueError(f"{where}: phases={ph!r}: a list of supervisor phases from {list(PHASE_NAMES)}")
        data["phases"] = tuple(dict.fromkeys(ph))
    if "shooting_holds" in data:
        holds = data["shooting_holds"]
        if not isinstance(holds, (list, tuple)) or not holds or any(
                isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in holds):
            raise ValueError(f"{where}: shooting_holds={holds!r}: a list of positive integers "
                             "(control periods)")
        data["shooting_holds"] = tuple(holds)
    s = build_dataclass(MPCSettings, data, where)
    for f in fields(MPCSettings):
        v = getattr(s, f.name)
        if f.name == "speeds":
            if not v or any(not (0.0 < x <= 1.0) for x in v):
                raise ValueError(f"{where}: speeds={list(v)!r}: positive design speeds, m/s")
        elif f.name in ("moves", "shooting_horizon", "shooting_levels"):
            if isinstance(v, bool) or not isinstance(v, int) or v < 2:
                raise ValueError(f"{where}: {f.name}={v!r}: an integer >= 2")
        elif f.name in ("shooting_holds", "phases"):
            continue
        elif f.name in ("feedforward", "shooting"):
            if not isinstance(v, bool):
                raise ValueError(f"{where}: {f.name}={v!r}: true or false")
        elif isinstance(v, bool) or not isinstance(v, (int, float)) or v < 0:
            raise ValueError(f"{where}: {f.name}={v!r}: a number >= 0")
    if s.block <= 0 or s.cutoff <= 0:
        raise ValueError(f"{where}: block={s.block}, cutoff={s.cutoff}: must be positive")
    return s


def _zoh(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation over h s."""
    n, m = B.shape
    M = sla.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * h)
    return M[:n, :n], M[:n, n:]


class TowModel:
    """The condensed prediction of one design speed (see the module docstring): every matrix that does not
    depend on the measurements, built once."""

    def __init__(self, speed: float, settings: MPCSettings, control_period: float, aircraft: Any, deck: Any) -> None:
        from heliman_env.model.systems import linearize, reduce_model, steady_tow

        s = settings
        self.speed = speed
        self.point = steady_tow(speed, "free", aircraft, deck)
        full = linearize(self.point, "free", aircraft, deck, inputs=(*CONTROLS, *DISTURBANCES), rsd="acceleration")
        self.full_states = list(full.state_labels)
        self.red = reduce_model(full, s.cutoff)
        sys = self.red.system
        A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
        labels = list(sys.output_labels)
        rows = [labels.index(o) for o in OUTPUTS]
        C, D = C[rows], D[rows]
        nd = len(DISTURBANCES)
        m = B.shape[1] - nd
        Bd, Dd = B[:, m:], D[:, m:]
        B, D = B[:, :m], D[:, :m]
        n, N = A.shape[0], s.moves
        self.n, self.N = n, N
        self.h = np.array([control_period] + [s.block] * (N - 1))
        self.t_end = np.cumsum(self.h)
        steps = {h: _zoh(A, np.hstack([B, Bd]), h) for h in set(self.h.tolist())}
        # z_{k+1} = Phi_k z_k + Gamma_k a_k + Gamma_dk d: stacked z_1 .. z_N = Sz z0 + Sa a + Sd d
        Sz = np.zeros((N, n, n))
        Sa = np.zeros((N, n, m * N))
        Sd = np.zeros((N, n, nd))
        Pz, Pa, Pd = np.eye(n), np.zeros((n, m * N)), np.zeros((n, nd))
        for k in range(N):
            Phi, Gam = steps[self.h[k]]
            Pz = Phi @ Pz
            Pa = Phi @ Pa
            Pa[:, m * k : m * (k + 1)] += Gam[:, :m]
            Pd = Phi @ Pd + Gam[:, m:]
            Sz[k], Sa[k], Sd[k] = Pz, Pa, Pd
        steps = {h: (Phi, Gam[:, :m]) for h, (Phi, Gam) in steps.items()}
        self.Yd = np.einsum("oi,kij->koj", C, Sd) + Dd[None]
        self.Dd0 = Dd
        # outputs at the end of interval k: y_k = C z_{k+1} + D a_k
        self.Yz = np.einsum("oi,kij->koj", C, Sz)
        self.Ya = np.einsum("oi,kij->koj", C, Sa)
        for k in range(N):
            self.Ya[k][:, m * k : m * (k + 1)] += D
        self.C0, self.D0 = C, D
        # cost
        w = np.zeros(len(OUTPUTS))
        w[O_PROBE_Y], w[O_PSI], w[O_YD], w[O_PSID] = s.q_probe_y, s.q_psi, s.q_rates, s.q_rates
        w[O_CLAW_VY], w[O_CLAW_VX] = s.q_claw_vy, s.q_speed
        W = np.einsum("k,o->ko", self.h, w)  # (N, outputs)
        Ya2 = self.Ya.reshape(N * len(OUTPUTS), m * N)
        Yz2 = self.Yz.reshape(N * len(OUTPUTS), n)
        Wf = W.reshape(-1)
        r_vx = np.zeros((N, len(OUTPUTS)))
        r_vx[:, O_CLAW_VX] = 1.0  # the reference per unit of (v_ref - V)
        r_vx = r_vx.reshape(-1)
        Ra = np.kron(np.diag(self.h), np.diag([s.r_accel] * m))
        # terminal cost: the Riccati solution of the block-interval model, on the deviation from the target
        Phi_b, Gam_b = steps[self.h[-1]]
        Qz = s.block * (C.T * w) @ C + 1e-6 * np.eye(n)
        P = sla.solve_discrete_are(Phi_b, Gam_b, Qz, s.block * s.r_accel * np.eye(m))
        vx_col = list(sys.state_labels).index("claw_vx") if "claw_vx" in sys.state_labels else None
        z_target = np.zeros(n)
        if vx_col is not None:
            z_target[vx_col] = 1.0  # per unit of (v_ref - V)
        else:  # claw_vx is not a coordinate: the target through the lift of the full claw velocity
            full_vx = self.full_states.index("claw_vx")
            z_target = self.red.to_reduced[:, full_vx].copy()
        SzN, SaN = Sz[-1], Sa[-1]
        H = 2.0 * (Ya2.T @ (Wf[:, None] * Ya2) + Ra + SaN.T @ P @ SaN)
        self.H = H
        self.Gz = 2.0 * (Ya2.T @ (Wf[:, None] * Yz2) + SaN.T @ P @ SzN)  # gradient = Gz z0 + Gd d + Gr dv
        Yd2 = self.Yd.reshape(N * len(OUTPUTS), nd)
        self.Gd = 2.0 * (Ya2.T @ (Wf[:, None] * Yd2) + SaN.T @ P @ Sd[-1])
        self.Gr = -2.0 * (Ya2.T @ (Wf * r_vx) + SaN.T @ P @ z_target)
        self.m = m
        # the slack variables (force kN, travel m, speed m/s, clearance m) follow the 2N accelerations
        self.n_slack = 4
        nv = m * N + self.n_slack
        G = np.zeros((nv, nv))
        G[: m * N, : m * N] = H
        # the nominal term: q_nominal |v0 + a_0 h_0 - v_supervisor|^2 (v0 the measured claw velocity)
        G[:m, :m] += 2.0 * s.q_nominal * self.h[0] ** 2 * np.eye(m)
        G[m * N :, m * N :] = 2.0 * s.slack_quadratic * np.eye(self.n_slack)
        G += 1e-9 * np.eye(nv)
        self.G = G
        L = np.linalg.cholesky(G)
        self.G_factor = np.linalg.inv(L.T)  # quadprog's factorized form: G = R^T R, pass R^-1
        self.nv = nv
        # the trim values the full state is measured against
        pt = self.point.states
        self.trim = np.array([pt[nm] for nm in self.full_states[:-2]] + [self.point.inputs["claw_vx"], 0.0])
        self.claw_x_offset = pt["claw_x"] - pt["x"]
        self.castor_trim = pt["gamma"]
        # the steady tow's own drag (its relative air: the ship's wind less the tow speed, psi = 0)
        sv = deck.ship_velocity
        self.trim_drag = np.array([drag_force(-sv[0] - pt["x_dot"], deck.air_density, aircraft.drag_area[0]),
                                   drag_force(-sv[1] - pt["y_dot"], deck.air_density, aircraft.drag_area[1])])


class MPCController(PIDController):
    """Constraint-aware MPC of both claw velocities under the PID baseline's supervision (module docstring).

    Options: `config` (MPC TOML, default baselines/configs/mpc.toml: [mpc], updated by [mpc.<task>] for the
    env's task), `pid_config` (the supervisory gains,
    default pid.toml; the MPC file's [supervisor.<task>] tables override them), `settings` (dict overriding
    MPCSettings), `supervisor` (dict overriding the supervisory gains)."""

    name = "mpc"

    def __init__(self, config: str | Path | None = None, pid_config: str | Path | None = None,
                 settings: dict[str, Any] | None = None, supervisor: dict[str, Any] | None = None) -> None:
        super().__init__(config=pid_config, gains=supervisor)
        self.mpc_config = config
        self.supervisor_tables = load_config(config, "mpc").get("supervisor", {})
        self.setting_overrides = dict(settings or {})
        self.settings = load_mpc_settings(config, settings)  # set up again with the task's table
        for task in mpc_task_tables(config):  # fail early on a bad value in any of them
            load_mpc_settings(config, settings, task)
        self.solve_times: list[float] = []
        self.qp = _quadprog()

    def setup(self, env: Any) -> None:
        super().setup(env)
        table = {**self.supervisor_tables.get(self.geo.task, {}), **self.overrides}
        if table:
            build_dataclass(PIDGains, table, f"MPC config [supervisor.{self.geo.task}]")
            self.gains = replace(self.gains, **table)
        self.settings = load_mpc_settings(self.mpc_config, self.setting_overrides, self.geo.task)
        self.phase_ids = np.array([PHASE_NAMES.index(name) for name in self.settings.phases], dtype=int)
        core = env.unwrapped.core
        self.plant = core.plant
        self.aircraft, self.deck = core.aircraft, core.deck
        self.models = _build_models(self.settings, core.control_period, core.aircraft, core.deck)
        self.design_speeds = np.array(sorted(self.models))
        self.nose, self.tail, self.half_width = outline_box(core.aircraft)
        d = core.deck
        self.door_x, self.half_door, self.half_hangar = d.hangar_door_x, d.hangar_door_width / 2, d.hangar_width / 2
        self.force_offset = np.zeros((self.num_envs, 2))
        self.solve_times = []
        st = self.settings
        self.shooting = ShootingFilter(
            core.plant, core.control_period, start=st.shooting_start, force=st.shooting_force,
            horizon=st.shooting_horizon, levels=st.shooting_levels, holds=st.shooting_holds, floor=st.shooting_floor,
            offset_weight=st.shooting_offset_weight, clearance_margin=st.clearance_margin,
            delay_steps=core.delay.steps if core.delay is not None else 0) if st.shooting else None
        self.core = core

    def _setup_state(self, n: int) -> None:
        super()._setup_state(n)
        self.force_offset = np.zeros((n, 2))
        self.force_base = np.zeros(n)
        self.mpc_active = np.zeros(n, dtype=bool)

    def _reset_state(self, m: np.ndarray) -> None:
        super()._reset_state(m)
        self.force_offset[m] = 0.0
        self.force_base[m] = 0.0
        self.mpc_active[m] = False

    def describe(self) -> dict[str, Any]:
        times = np.asarray(self.solve_times)
        timing = {}
        if times.size:
            timing = {"solves": int(times.size), "solve_time_median_ms": float(np.median(times) * 1e3),
                      "solve_time_p99_ms": float(np.percentile(times, 99) * 1e3),
                      "solve_time_max_ms": float(times.max() * 1e3)}
        shooting = self.shooting.describe() if getattr(self, "shooting", None) is not None else {}
        return {"config": str(self.mpc_config or "mpc.toml"), "settings": asdict(self.settings), **timing,
                "shooting": shooting, "supervisor": super().describe()}

    # ------------------------------------------------------------------ the MPC
    def _commands(self, m: Measurements, v: np.ndarray, w: np.ndarray, v_ff: np.ndarray, direction: np.ndarray,
                  active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ph = self.phase
        moving = (ph == ALIGN) | (ph == ROLL) | (ph == TOW)
        side = np.where(ph == ALIGN, -1.0, np.where(ph == ROLL, 1.0, np.sign(np.where(np.abs(v) > 1e-3, v,
                                                                                      m.x_to_goal))))
        own = np.isin(ph, self.phase_ids)  # the phases the MPC acts in; the others keep the PID's commands
        use = moving & ~m.locked & (side != 0) & own
        p = self.plant
        force_h = p.probe_force_helicopter
        claw_v = p.claw_velocity
        v_out, w_out = v.copy(), w.copy()
        dt = self.geo.control_period
        alpha = dt / (self.settings.force_filter + dt)
        ids = np.flatnonzero(use)
        drag, gravity = self._disturbances() if self.settings.feedforward and ids.size else (None, None)
        for i in ids:
            speed = side[i] * max(abs(v_ff[i]), self.design_speeds[self.design_speeds > 0].min())
            key = self.design_speeds[np.argmin(np.abs(self.design_speeds - speed))]
            model = self.models[key]
            t0 = time.perf_counter()
            d = np.r_[drag[i] - model.trim_drag, gravity[i]] if drag is not None else np.zeros(len(DISTURBANCES))
            a = self._solve(i, model, v[i], force_h[i], d, alpha, np.array([v[i], w[i]]))
            self.solve_times.append(time.perf_counter() - t0)
            if a is None:
                continue
            v_out[i] = claw_v[i, 0] + a[0] * dt
            w_out[i] = claw_v[i, 1] + a[1] * dt
        self.mpc_active = use
        if self.settings.compliance > 0:
            # the claw gives way to a lateral probe force the model does not foresee (fast, nonlinear: the
            # probe stiffening as the load turns lateral, the castor swinging at rest)
            st = self.settings
            fy = p.probe_force[:, 1]
            beta = dt / (st.compliance_filter + dt)
            self.force_base += beta * (fy - self.force_base)
            threshold = np.maximum(st.compliance_limit, np.abs(self.force_base) + st.compliance_margin)
            over = np.maximum(np.abs(fy) - threshold, 0.0) * np.sign(fy)
            slow = np.abs(p.qd[:, 0]) < self.settings.compliance_speed
            room = np.clip(2.0 * p.clearance / max(self.settings.compliance_room, 1e-9) - 1.0, 0.0, 1.0)
            w_out = np.where(use & slow, w_out - self.settings.compliance * room * over, w_out)
        v_out = np.clip(v_out, -self.geo.vmax_x, self.geo.vmax_x)
        w_out = np.clip(w_out, -self.geo.vmax_y, self.geo.vmax_y)
        self.v_cmd = np.where(use, v_out, self.v_cmd)
        if self.shooting is not None:
            # in every phase: the start transient and the peaks of a rolling deck come at rest as well
            ids = np.flatnonzero(self.shooting.active() & own)
            w_out[ids] = self.shooting(ids, v_out[ids], w_out[ids], self.v_target[ids],
                                       self.gains.acceleration * dt, self._in_flight(ids))
        return np.where(own, v_out, v), np.where(own, w_out, w)

    def _in_flight(self, ids: np.ndarray) -> np.ndarray | None:
        """With an actuation delay of whole control periods, the claw velocities (m/s) already given that take
        effect in the coming periods, soonest first (n, whole, 2); None without one."""
        delay = self.core.delay
        if delay is None or delay.whole == 0:
            return None
        return delay.pending(ids)[:, :, :2] * self.core.speed_limit[ids, None, :2]  # actions are fractions

    def _disturbances(self) -> tuple[np.ndarray, np.ndarray]:
        """Per env the drag of the current relative air (N, helicopter frame, model.aero) and the deck's
        in-plane gravity (m/s^2, deck frame, model.deck_motion), from the plant's readout (the apparent
        wind, the aircraft's velocity and the deck attitude are all observed)."""
        r = self.plant.readout
        a, d = self.aircraft, self.deck
        drag = np.array([[drag_force(r[i, R.WIND_X_H] - r[i, R.FORWARD_SPEED], d.air_density, a.drag_area[0]),
                          drag_force(r[i, R.WIND_Y_H] - r[i, R.SIDE_SPEED], d.air_density, a.drag_area[1])]
                         for i in range(len(r))])
        gravity = np.array([gravity_in_deck_frame(r[i, R.ROLL], r[i, R.PITCH], d.gravity)[:2] for i in range(len(r))])
        return drag, gravity

    def _full_state(self, i: int, model: TowModel) -> np.ndarray:
        """Env i's deviation from the moving steady tow of `model`, in the full model's state order."""
        p = self.plant
        q, qd = p.q[i], p.qd[i]
        values = {"x": 0.0, "y": q[1], "psi": q[2], "x_dot": qd[0], "y_dot": qd[1], "psi_dot": qd[2],
                  "gamma_dot": qd[3], "claw_x": p.claw_position[i, 0] - q[0], "claw_y": p.claw_position[i, 1]}
        gamma = (q[3] - model.castor_trim + math.pi) % (2 * math.pi) - math.pi
        values["gamma"] = model.castor_trim + np.clip(gamma, -self.settings.castor_clip, self.settings.castor_clip)
        x = np.zeros(len(model.full_states))
        for k, name in enumerate(model.full_states[:-2]):
            if name.startswith("d_"):
                x[k] = p.tire_lateral_deflection[i, k - len(FULL_STATES)]
            else:
                x[k] = values[name]
        x[-2:] = p.claw_velocity[i]
        dev = x - model.trim
        dev[model.full_states.index("x")] = 0.0
        dev[model.full_states.index("claw_x")] = x[model.full_states.index("claw_x")] - model.claw_x_offset
        return dev

    def _solve(self, i: int, model: TowModel, v_ref: float, force_h: np.ndarray, d: np.ndarray,
               alpha: float, nominal: np.ndarray) -> np.ndarray | None:
        """The first interval's claw accelerations of env i (None if the QP fails)."""
        q, A, b = self.build_qp(i, model, v_ref, force_h, d, alpha, nominal)
        try:
            sol = self.qp.solve_qp(model.G_factor, -q, -A.T, -b, 0, True)[0]
        except ValueError:
            return None
        return sol[: model.m]

    def build_qp(self, i: int, model: TowModel, v_ref: float, force_h: np.ndarray, d: np.ndarray, alpha: float,
                 nominal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Env i's QP: minimise 1/2 x' G x + q' x subject to A x <= b, x = (accelerations, slacks), G the
        model's (`TowModel.G`); updates the force offset estimate."""
        s, geo = self.settings, self.geo
        N, m = model.N, model.m
        dev = self._full_state(i, model)
        z0 = model.red.to_reduced @ dev
        # the measured force's offset from the model's (static wind and deck loads, unmodelled transients)
        predicted = model.C0[[O_FX, O_FY]] @ z0 + model.Dd0[[O_FX, O_FY]] @ d
        measured = np.array([force_h[0], force_h[1]])
        if not self.mpc_active[i]:
            self.force_offset[i] = measured - predicted
        self.force_offset[i] += alpha * (measured - predicted - self.force_offset[i])
        grad = model.Gz @ z0 + model.Gd @ d + model.Gr * (v_ref - model.speed)
        grad[:m] += 2.0 * s.q_nominal * model.h[0] * (self.plant.claw_velocity[i] - nominal)
        Yz, Ya = model.Yz, model.Ya
        free_d = model.Yd @ d  # (N, outputs): the disturbances' part of every predicted output
        na = m * N
        rows: list[np.ndarray] = []  # A x <= b, x = (accelerations, slacks)
        bounds: list[np.ndarray] = []

        def soft(coef: np.ndarray, free: np.ndarray, upper: np.ndarray, lower: np.ndarray, slack: int,
                 scale: float) -> None:
            """lower <= coef a + free <= upper, relaxed by slack `slack` (in units of `scale`)."""
            sl = np.zeros((len(coef), model.n_slack))
            sl[:, slack] = -scale
            rows.append(np.hstack([coef, sl]))
            bounds.append(upper - free)
            rows.append(np.hstack([-coef, sl]))
            bounds.append(free - lower)

        lim = s.force_limit
        for o, off in ((O_FX, self.force_offset[i, 0]), (O_FY, self.force_offset[i, 1])):
            free = Yz[:, o] @ z0 + free_d[:, o] + off
            soft(Ya[:, o], free, np.full(N, lim), np.full(N, -lim), 0, 1e3)
        x_claw = self.plant.q[i, 0] + model.claw_x_offset + model.speed * model.t_end  # the moving trim's claw
        free = Yz[:, O_CLAW_X] @ z0 + free_d[:, O_CLAW_X] + x_claw
        tm = s.travel_margin
        soft(Ya[:, O_CLAW_X], free, np.full(N, geo.travel_x[1] - tm), np.full(N, geo.travel_x[0] + tm), 1, 1.0)
        free = Yz[:, O_CLAW_Y] @ z0 + free_d[:, O_CLAW_Y]
        soft(Ya[:, O_CLAW_Y], free, np.full(N, geo.travel_y[1] - tm), np.full(N, geo.travel_y[0] + tm), 1, 1.0)
        free = Yz[:, O_CLAW_VX] @ z0 + free_d[:, O_CLAW_VX] + model.speed
        soft(Ya[:, O_CLAW_VX], free, np.full(N, geo.vmax_x), np.full(N, -geo.vmax_x), 2, 1.0)
        free = Yz[:, O_CLAW_VY] @ z0 + free_d[:, O_CLAW_VY]
        soft(Ya[:, O_CLAW_VY], free, np.full(N, geo.vmax_y), np.full(N, -geo.vmax_y), 2, 1.0)
        self._clearance_rows(i, model, z0, free_d, soft)
        A = np.vstack(rows)
        b = np.concatenate(bounds)
        # hard bounds on the accelerations, slacks >= 0
        amax = np.tile([s.accel_x, s.accel_y], N)
        eye = np.eye(model.nv)
        A = np.vstack([A, eye[:na], -eye[:na], -eye[na:]])
        b = np.concatenate([b, amax, amax, np.zeros(model.n_slack)])
        return np.concatenate([grad, np.full(model.n_slack, s.slack_linear)]), A, b

    def _clearance_rows(self, i: int, model: TowModel, z0: np.ndarray, free_d: np.ndarray, soft: Any) -> None:
        """Rows keeping the folded outline inside the door posts and hangar walls (small-angle lateral offsets
        of the outline's sides, linear in y and psi, along the nominal fore-aft path)."""
        if not self.geo.traverses:
            return
        x_now = self.plant.q[i, 0]
        xs = x_now + model.speed * model.t_end
        margin = self.settings.clearance_margin
        Yz, Ya = model.Yz, model.Ya
        coefs, frees, limits = [], [], []
        for k, xc in enumerate(xs):
            y_a, y_f = Ya[k, O_Y], Yz[k, O_Y] @ z0 + free_d[k, O_Y]
            p_a, p_f = Ya[k, O_PSI], Yz[k, O_PSI] @ z0 + free_d[k, O_PSI]
            if xc - self.tail < self.door_x < xc + self.nose:  # the outline spans the door
                c = self.door_x - xc
                coefs.append(y_a + c * p_a)
                frees.append(y_f + c * p_f)
                limits.append(self.half_door - self.half_width - margin)
            for lever in (self.nose, -self.tail):
                if xc + lever > self.door_x:  # this end is inside the hangar
                    coefs.append(y_a + lever * p_a)
                    frees.append(y_f + lever * p_f)
                    limits.append(self.half_hangar - self.half_width - margin)
        if coefs:
            lim = np.array(limits)
            soft(np.array(coefs), np.array(frees), lim, -lim, 3, 1.0)


_MODELS: dict[tuple, dict[float, TowModel]] = {}


def _build_models(settings: MPCSettings, control_period: float, aircraft: Any, deck: Any) -> dict[float, TowModel]:
    """The TowModel of every design speed, forward and aft (cached per settings, period, aircraft, deck)."""
    key = (settings, round(control_period, 9), aircraft, deck)
    if key not in _MODELS:
        _MODELS[key] = {sign * v: TowModel(sign * v, settings, control_period, aircraft, deck)
                        for v in settings.speeds for sign in (1.0, -1.0)}
    return _MODELS[key]
