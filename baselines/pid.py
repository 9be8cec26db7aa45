"""PID baseline: time-domain cascaded PID on the RSD velocities, vectorised over envs.

Structure (docs/benchmarks.md, "PID baseline"):

- Lateral claw velocity, cascaded loops. Outer loop: PID on the probe's lateral offset from the track
  gives a heading reference psi_ref = -sgn(V) sat(Kp_y e_y + Ki_y I_y + Kd_y D_y), the sign following the
  direction of travel (towing aft the geometry reverses). Inner loop: PID on the heading error
  e = psi - psi_ref gives a heading-rate demand u, turned into a lateral claw velocity through the castor-
  free kinematics of the aircraft (main-axle centre rolls along the heading, probe a = 1.4 m behind it):
  psi' = (V sin psi - w cos psi) / a, so w = V tan psi + a u / cos psi makes psi' = -u. The V tan psi
  term is the feedforward that removes the directional instability of forward towing; the feedback
  cascade steers the probe to the centreline. Both loops have filtered derivatives (first-order filter,
  time constant `derivative_filter`) and conditional-integration anti-windup (the integrator holds while
  its loop output is saturated in the direction of the error) with integrator clamps.
- Fore-aft claw velocity: a speed profile (cruise speed, braking curve sqrt(2 a d), final linear approach)
  scaled down by the probe force (force limiting between `force_limit_start` and `force_limit_stop`), by
  the inner loop's heading error while towing to the stow mark (`slow_heading`, `stop_heading`) and so
  that V tan psi stays inside the lateral RSD speed.
- Castor: the tail wheel is freed for steering (towing with it locked and a heading error builds large
  tire side forces) and, with `lock_at_end`, locked again for the end of the roll-out and the stop
  (straighten) or the final approach (traverse); float: engaged when the lateral probe force exceeds
  `float_on` (released below `float_off`) with the castor locked only (a free castor is steered by that
  force, and at rest on a rolling deck the probe is what holds the aircraft).
- Phases, from the task's manoeuvre (heliman_env.envs.registry). Straighten: ALIGN (tow aft, which is
  directionally stable, while the cascade turns the heading and steers the probe to the track) until
  aligned or the aft travel budget is used, then ROLL (tow forward, cascade on, so the castor swings round
  to trail and the tire side forces relax over a few relaxation lengths), then STOP and HOLD at rest.
  Traverse: TOW to the goal, then HOLD. Straighten then traverse (Stow): ALIGN and ROLL, then TOW.

Gains live in baselines/configs/pid.toml (one table per task), tuned in the time domain with the
simulation as the plant by baselines/tune_pid.py. The controller reads the observation and info dict only
(plus the aircraft and deck geometry the plant was built from).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from .common import (
    CONFIG_SCHEMAS,
    BaselineController,
    Measurements,
    build_dataclass,
    force_limit_scale,
    load_config,
    stopping_speed,
    task_names,
)

ALIGN, ROLL, TOW, STOP, HOLD = 0, 1, 2, 3, 4
PHASE_NAMES = ("align", "roll", "tow", "stop", "hold")


@dataclass(frozen=True)
class PIDGains:
    """One task's PID configuration (SI: m, s, rad, N). See the module docstring."""

    # outer (lateral offset -> heading reference) loop
    kp_y: float = 0.3  # rad/m
    ki_y: float = 0.0  # rad/(m s)
    kd_y: float = 0.0  # rad s/m
    psi_ref_max: float = 0.35  # rad
    # inner (heading -> heading-rate demand) loop
    kp_psi: float = 0.5  # 1/s
    ki_psi: float = 0.0  # 1/s^2
    kd_psi: float = 0.0  # -
    rate_max: float = 0.08  # rad/s, heading-rate demand limit
    derivative_filter: float = 0.3  # s, first-order filter on the derivative terms
    integrator_limit: float = 0.1  # rad (outer) and rad/s (inner): clamp of Ki * I
    # speed profile
    cruise_speed: float = 0.25  # m/s
    align_speed: float = 0.15  # m/s (straighten, towing aft)
    roll_speed: float = 0.15  # m/s (straighten, roll-out)
    lateral_acceleration: float = 0.05  # m/s^2, ramp of the lateral command
    acceleration: float = 0.1  # m/s^2, ramp of the fore-aft command (softens the probe's take-up of slack)
    braking: float = 0.05  # m/s^2, deceleration of the braking curve
    approach_gain: float = 0.5  # 1/s, final linear approach
    lateral_margin: float = 0.5  # V |tan psi| <= margin * lateral RSD speed
    slow_heading: float = 0.05  # rad: the tow speed falls linearly from full at this heading error ...
    stop_heading: float = 0.15  # rad: ... to zero at this one (the claw then pivots the aircraft back)
    force_limit_start: float = 15e3  # N
    force_limit_stop: float = 22e3  # N
    # straighten phases
    align_heading: float = 0.02  # rad: ALIGN done when |psi| and |y| are below these
    align_lateral: float = 0.05  # m
    aft_margin: float = 0.3  # m kept from the aft claw travel limit
    aft_budget: float = 3.5  # m of aft travel per ALIGN phase
    roll_distance: float = 1.5  # m of forward roll-out
    forward_budget: float = 4.0  # m of forward travel in ROLL before aligning again
    roll_x_max: float = 4.5  # m, claw x beyond which a straighten roll-out turns back (nose 0.5 m from the hangar face)
    done_heading: float = 0.012  # rad: ROLL done when aligned to these
    done_lateral: float = 0.03  # m
    done_castor: float = 0.05  # rad
    hold_deadband: float = 0.01  # rad: heading error at rest before the claw pivots the aircraft
    # castor and float
    free_castor: bool = True  # free the tail wheel for steering
    lock_at_end: bool = False  # arm the lock for the final straight roll (straighten) or approach (traverse)
    lock_distance: float = 3.0  # m before the goal at which the lock is armed
    float_on: float = 12e3  # N lateral probe force that engages float
    float_off: float = 3e3  # N below which float is released
    stop_speed: float = 0.01  # m/s: STOP -> HOLD
    # castor management in the tow (Traverse, Stow's traverse): lock the tail wheel once aligned, so that the
    # tail tires carry the side loads, and free it to correct a drift before it would miss the goal
    castor_management: bool = False
    manage_lock_heading: float = 0.015  # rad: lock when the heading ...
    manage_lock_lateral: float = 0.1  # m: ... and the probe's offset are within these (both tuned on the
    #   validation scenarios, agents/suites/validation_v2.toml: docs/control.md)
    manage_free_heading: float = 0.025  # rad: free the castor when the heading error exceeds this ...
    manage_free_offset: float = 0.08  # m: ... or the main axle's offset, carried along the heading to the
    #   goal, would exceed this
    manage_lock_distance: float = 1.0  # m before the goal after which the lock is kept (no more correction)


def pid_schema() -> dict[str, Any]:
    """pid.toml: [default] and one table per task, each of PIDGains keys."""
    keys = set(PIDGains.__dataclass_fields__)
    return {name: keys for name in ("default", *task_names())}


CONFIG_SCHEMAS["pid"] = pid_schema


def load_pid_gains(config: str | Path | None, task: str) -> PIDGains:
    data = load_config(config, "pid")
    base = data.get("default", {})
    section = {**base, **data.get(task, {})}
    return build_dataclass(PIDGains, section, f"PID config [{task}]")


def wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


class PIDController(BaselineController):
    """Cascaded time-domain PID on the RSD (see the module docstring); batched over envs.

    Options: `config` (TOML path or name in baselines/configs, default pid.toml), `gains` (dict
    overriding the task's table)."""

    name = "pid"

    def __init__(self, config: str | Path | None = None, gains: dict[str, Any] | None = None) -> None:
        self.config = config
        self.overrides = dict(gains or {})
        load_config(config, "pid")  # fail early on a missing file
        if self.overrides:
            bad = sorted(set(self.overrides) - set(PIDGains.__dataclass_fields__))
            if bad:
                raise ValueError(f"PID gains: unknown key {bad[0]!r}; allowed: {sorted(PIDGains.__dataclass_fields__)}")

    def setup(self, env: Any) -> None:
        super().setup(env)
        g = load_pid_gains(self.config, self.geo.task)
        self.gains = replace(g, **self.overrides) if self.overrides else g

    def describe(self) -> dict[str, Any]:
        return {"config": str(self.config or "pid.toml"), "gains": asdict(self.gains) if hasattr(self, "gains") else {}}

    # ------------------------------------------------------------------ state
    def _setup_state(self, n: int) -> None:
        self.phase = np.zeros(n, dtype=int)
        self.phase_x = np.zeros(n)  # c.m. x (via claw x) at the start of the phase
        self.i_y = np.zeros(n)
        self.i_psi = np.zeros(n)
        self.d_y = np.zeros(n)
        self.d_psi = np.zeros(n)
        self.prev_ey = np.full(n, np.nan)
        self.prev_epsi = np.full(n, np.nan)
        self.v_cmd = np.zeros(n)
        self.w_cmd = np.zeros(n)
        self.psi_ref = np.zeros(n)
        self.steps = np.zeros(n, dtype=int)

    def _reset_state(self, m: np.ndarray) -> None:
        first = ALIGN if self.geo.straightens else TOW
        self.phase[m] = first
        self.phase_x[m] = np.nan
        for arr in (self.i_y, self.i_psi, self.d_y, self.d_psi, self.v_cmd, self.w_cmd, self.psi_ref):
            arr[m] = 0.0
        self.prev_ey[m] = np.nan
        self.prev_epsi[m] = np.nan
        self.steps[m] = 0

    # ------------------------------------------------------------------ loops
    def _filtered_derivative(self, e: np.ndarray, prev: np.ndarray, d: np.ndarray) -> np.ndarray:
        dt = self.geo.control_period
        raw = np.where(np.isfinite(prev), (e - prev) / dt, 0.0)
        alpha = self.gains.derivative_filter / (self.gains.derivative_filter + dt)
        return alpha * d + (1.0 - alpha) * raw

    def lateral(self, m: Measurements, v_ff: np.ndarray, direction: np.ndarray, active: np.ndarray) -> np.ndarray:
        """Lateral claw velocity (m/s) of the cascade, for envs moving in `direction` (+1 forward, -1 aft,
        0 at rest) at the feedforward speed v_ff."""
        g, dt, geo = self.gains, self.geo.control_period, self.geo
        ey = m.y_probe
        self.d_y = self._filtered_derivative(ey, self.prev_ey, self.d_y)
        self.prev_ey = ey.copy()
        outer = g.kp_y * ey + g.ki_y * self.i_y + g.kd_y * self.d_y
        outer_sat = np.clip(outer, -g.psi_ref_max, g.psi_ref_max)
        moving = direction != 0
        psi_ref = np.where(moving, -direction * outer_sat, 0.0)
        self.psi_ref = psi_ref
        # outer anti-windup: integrate only while moving and not pushing further into saturation
        grow = moving & active & ~((np.abs(outer) >= g.psi_ref_max) & (np.sign(outer) == np.sign(ey)))
        if g.ki_y > 0:
            self.i_y = np.where(grow, self.i_y + ey * dt, self.i_y)
            lim = g.integrator_limit / g.ki_y
            self.i_y = np.clip(self.i_y, -lim, lim)
        e = wrap(m.psi - psi_ref)
        self.d_psi = self._filtered_derivative(e, self.prev_epsi, self.d_psi)
        self.prev_epsi = e.copy()
        u = g.kp_psi * e + g.ki_psi * self.i_psi + g.kd_psi * self.d_psi
        u_sat = np.clip(u, -g.rate_max, g.rate_max)
        cos_psi = np.maximum(np.cos(m.psi), 0.2)
        w = v_ff * np.tan(np.clip(m.psi, -1.3, 1.3)) + geo.lever * u_sat / cos_psi
        w_sat = np.clip(w, -geo.vmax_y, geo.vmax_y)
        saturated = (np.abs(u) >= g.rate_max) | (np.abs(w) >= geo.vmax_y)
        grow = active & ~(saturated & (np.sign(u) == np.sign(e)))
        if g.ki_psi > 0:
            self.i_psi = np.where(grow, self.i_psi + e * dt, self.i_psi)
            lim = g.integrator_limit / g.ki_psi
            self.i_psi = np.clip(self.i_psi, -lim, lim)
        return w_sat

    def _speed_limits(self, m: Measurements, v: np.ndarray) -> np.ndarray:
        g, geo = self.gains, self.geo
        tan = np.abs(np.tan(np.clip(m.psi, -1.3, 1.3)))
        vmax_heading = g.lateral_margin * geo.vmax_y / np.maximum(tan, 1e-6)
        scale = force_limit_scale(m.force, g.force_limit_start, g.force_limit_stop)
        # the heading-tracking error of the inner loop (psi_ref of the last step): a heading that runs away
        # from its reference stops the tow so that the claw can pivot it back
        e = np.abs(wrap(m.psi - self.psi_ref))
        heading_scale = np.clip((g.stop_heading - e) / max(g.stop_heading - g.slow_heading, 1e-9), 0, 1)
        heading_scale = np.where(self.phase == TOW, heading_scale, 1.0)
        return np.sign(v) * np.minimum(np.abs(v), vmax_heading) * scale * heading_scale

    def _feedforward(self, m: Measurements, v_cmd: np.ndarray) -> np.ndarray:
        """Mean claw fore-aft speed over the next step (the RSD tracks the command at its acceleration)."""
        dv = self.geo.amax_x * self.geo.control_period
        v_next = np.clip(v_cmd, m.claw_vx - dv, m.claw_vx + dv)
        return 0.5 * (m.claw_vx + v_next)

    # ------------------------------------------------------------------ act
    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        g, geo = self.gains, self.geo
        m = Measurements(obs, info, geo, self.decode)
        n = len(m.psi)
        claw_x = m.claw[:, 0]
        self.phase_x = np.where(np.isnan(self.phase_x), claw_x, self.phase_x)
        ph = self.phase
        aligned_align = (np.abs(m.psi) < g.align_heading) & (np.abs(m.y_probe) < g.align_lateral)
        aligned_done = ((np.abs(m.psi) < g.done_heading) & (np.abs(m.y_probe) < g.done_lateral)
                        & (np.abs(wrap(m.gamma)) < g.done_castor))
        travelled = claw_x - self.phase_x
        # ---- phase transitions
        aft_exhausted = (claw_x < geo.travel_x[0] + g.aft_margin) | (-travelled > g.aft_budget)
        to_next = (ph == ALIGN) & (aligned_align | aft_exhausted) & (self.steps > 0)
        nxt = ROLL if geo.straightens else TOW
        self._enter(to_next, nxt, claw_x)
        ph = self.phase
        # stow: the traverse goes on correcting, so the roll-out ends at the ALIGN tolerances
        roll_aligned = aligned_align if geo.traverses else aligned_done
        roll_done = (ph == ROLL) & (travelled > g.roll_distance) & roll_aligned
        if not geo.traverses and g.lock_at_end and geo.actions == "full" and geo.n_locks:
            roll_done &= m.locked  # keep rolling until the armed lock has engaged
        self._enter(roll_done, TOW if geo.traverses else STOP, claw_x)
        too_far = (travelled > g.forward_budget) | (claw_x > g.roll_x_max) if not geo.traverses else (
            travelled > g.forward_budget)
        roll_back = (ph == ROLL) & too_far & ~roll_aligned
        self._enter(roll_back, ALIGN, claw_x)
        ph = self.phase
        stopped = (ph == STOP) & (np.abs(m.claw_vx) < g.stop_speed) & (np.abs(self.v_cmd) < 1e-9)
        self._enter(stopped, HOLD, claw_x)
        ph = self.phase
        # ---- fore-aft speed
        v = np.zeros(n)
        v = np.where(ph == ALIGN, -g.align_speed, v)
        v = np.where(ph == ROLL, g.roll_speed, v)
        if geo.traverses:
            # distance for the probe: the goal is a c.m. position, the probe rides with the c.m.
            v_tow = stopping_speed(m.x_to_goal, g.cruise_speed, g.braking, g.approach_gain)
            v = np.where(ph == TOW, v_tow, v)
            v = np.where(ph == ROLL, np.minimum(v, np.maximum(v_tow, 0.0)), v)  # never roll past the goal
        v = self._speed_limits(m, v)
        v = np.where((ph == STOP) | (ph == HOLD), 0.0, v)
        self.v_target = v  # the profile's speed, which the ramp below approaches (read by the MPC's filter)
        dv = g.acceleration * geo.control_period
        v = np.clip(v, self.v_cmd - dv, self.v_cmd + dv)
        self.v_cmd = v
        v_ff = self._feedforward(m, v)
        direction = np.where(np.abs(v_ff) > 0.02, np.sign(v_ff), 0.0)
        direction = np.where((ph == ALIGN), -1.0, direction)
        direction = np.where((ph == ROLL), 1.0, direction)
        active = (ph != HOLD) & (ph != STOP)
        w = self.lateral(m, v_ff, direction, active)
        # at rest: pivot only outside a deadband (moving the claw builds tire side forces)
        at_rest = (ph == HOLD) | (ph == STOP)
        w = np.where(at_rest & (np.abs(m.psi) < g.hold_deadband), 0.0, w)
        # ---- castor mode
        desired = np.zeros(n, dtype=int)
        if not g.free_castor:
            desired[:] = 1
        if g.lock_at_end and geo.traverses:
            near = (np.abs(m.x_to_goal) < g.lock_distance) & (np.abs(m.psi) < g.done_heading)
            desired = np.where(near | m.locked, 1, desired)
        if not geo.traverses and g.lock_at_end:
            # arm the lock once aligned in the roll-out (it engages as the trailing castor passes 0 deg) and
            # keep it for the stop: a free castor at rest swings with the deck's roll
            # (a locked castor cannot be steered: armed only well inside the done tolerances, released in the
            # roll-out if the heading drifts beyond them)
            tight = (np.abs(m.psi) < 0.7 * g.done_heading) & (np.abs(m.y_probe) < g.done_lateral)
            arm = ((ph == ROLL) & (travelled > 0.5 * g.roll_distance) & tight) | (ph == STOP) | (ph == HOLD)
            keep = m.locked & (np.abs(m.psi) < g.done_heading)
            desired = np.where(arm | keep, 1, desired)
        if g.castor_management and geo.traverses:
            desired = np.where(ph == TOW, self._managed_castor(m), desired)
        steer = self.castor(desired, geo.actions == "full" and geo.n_locks > 0)
        # when locked, follow the aircraft's own path (no side slip) instead of steering
        w = np.where(m.locked, v_ff * np.tan(np.clip(m.psi, -1.3, 1.3)), w)
        # ---- float: relieve a lateral force that the steering does not need
        # (steering a free castor needs the lateral force, and at rest on a rolling deck the probe is what
        # holds the aircraft: float only with the castor locked)
        fl = self.float_logic(m.force_y_h, g.float_on, g.float_off, allowed=self._float_allowed(m, at_rest))
        dw = g.lateral_acceleration * geo.control_period
        w = np.clip(w, self.w_cmd - dw, self.w_cmd + dw)
        v, w = self._commands(m, v, w, v_ff, direction, active)
        self.w_cmd = w
        self.steps += 1
        a = np.empty((n, 4), dtype=np.float32)
        a[:, 0] = np.clip(v / geo.vmax_x, -1, 1)
        a[:, 1] = np.clip(w / geo.vmax_y, -1, 1)
        a[:, 2] = np.where(fl, 1.0, -1.0)
        a[:, 3] = steer
        return a[:, :2] if geo.actions == "rsd" else a

    def _managed_castor(self, m: Measurements) -> np.ndarray:
        """The castor mode the tow asks for (castor_management): a locked aircraft rolls straight along its
        heading, so the main axle's offset at the goal is its offset now plus the heading times the distance
        left. Lock once aligned; keep the lock while that prediction and the heading stay within their
        tolerances (and in the last `manage_lock_distance` m, where a correction could not settle); otherwise
        free the tail wheel, and the cascade steers."""
        g = self.gains
        aligned = (np.abs(m.psi) < g.manage_lock_heading) & (np.abs(m.y_probe) < g.manage_lock_lateral)
        predicted = m.y_axle + np.sin(m.psi) * np.maximum(m.x_to_goal, 0.0)
        drifting = (np.abs(m.psi) > g.manage_free_heading) | (np.abs(predicted) > g.manage_free_offset)
        keep = (m.locked | m.armed) & (~drifting | (np.abs(m.x_to_goal) < g.manage_lock_distance))
        return np.where(aligned | keep, 1, 0)

    def _commands(self, m: Measurements, v: np.ndarray, w: np.ndarray, v_ff: np.ndarray, direction: np.ndarray,
                  active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The final fore-aft and lateral claw velocity commands (m/s) from the supervisor's: a hook for
        controllers that keep these phases and switches but set the RSD velocities themselves (baselines/
        mpc.py); the PID sends the supervisor's."""
        return v, w

    def _float_allowed(self, m: Measurements, at_rest: np.ndarray) -> np.ndarray:
        return m.locked

    def _enter(self, mask: np.ndarray, phase: int, claw_x: np.ndarray) -> None:
        if not mask.any():
            return
        self.phase[mask] = phase
        self.phase_x[mask] = claw_x[mask]
        self.i_y[mask] = 0.0
        self.i_psi[mask] = 0.0
