"""Shooting filter: the MPC's lateral claw command chosen by simulating candidates on the plant itself.

The linear tow model of the MPC (baselines/mpc.py) does not show what makes the largest probe forces of the
suites: the aircraft starting at rest under a wind and deck load applied at t = 0, taking up the probe's
clearance and striking its stiff range (docs/control.md), and the probe loads of a rolling deck. This filter
simulates them. For the envs it acts on, it copies the plant's state (`Plant.held_snapshot`) into a
planning plant of the nominal aircraft and deck, once per candidate, holds the measured disturbances over
the horizon (the wind now, gusts frozen; the deck's roll and pitch now, as a fixed tilt: nothing of their
future is read), and steps every candidate with the plant's own RK4 kernel for `horizon` control periods.
Candidate 0 holds the MPC's own lateral command; each other one holds a lateral claw speed (`levels` speeds
from the RSD's -max to +max) for `holds[k]` periods, then stops the claw. The fore-aft command starts at
the MPC's and goes on by the supervisor's ramp towards its profile speed: what the supervisor will ask for
(a take-up from rest sets the aircraft oscillating on the probe, which a held command does not show). Cost:
the largest probe force over the horizon's physics steps, counted from `floor` up (below it every
candidate is as good), plus `offset_weight` per metre of the candidate's final claw lateral
position away from candidate 0's, so that the MPC's command stands unless another one lowers the predicted
peak, plus a penalty far above any force saving for each metre the folded outline comes inside
`clearance_margin` of the deck edges, door posts and hangar walls at the end of any period. The first
period of the cheapest candidate is sent (receding horizon).

With an actuation delay (an env option), the rollouts apply each command as late as the env does, the
commands already in flight first. It acts in the first `start` s of every episode and whenever the measured
probe force exceeds `force`.
All envs that need it are simulated in one batched call per period (no Python per candidate)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from heliman_env.model import readout as R
from heliman_env.model.plant import Plant

CLEARANCE_WEIGHT = 1e3
"""kN of cost per m that the outline comes inside the clearance margin: far above any force saving."""


class ShootingFilter:
    """The filter of the module docstring for one controller's plant (batched over its envs)."""

    def __init__(self, plant: Plant, control_period: float, *, start: float, force: float, horizon: int,
                 levels: int, holds: tuple[int, ...], floor: float, offset_weight: float,
                 clearance_margin: float, delay_steps: int = 0) -> None:
        self.plant = plant
        self.substeps = max(1, round(control_period / plant.dt))
        # an actuation delay: a command takes effect `delay_split` physics steps into the period `delay_whole`
        # periods after it is given (heliman_env/envs/disturbances.py); the rollouts apply them so
        self.delay_whole, self.delay_split = divmod(int(delay_steps), self.substeps)
        self.start, self.force, self.horizon = float(start), float(force), int(horizon)
        self.floor, self.offset_weight = float(floor), float(offset_weight)
        self.clearance_margin = float(clearance_margin)
        vmax = float(plant.deck.rsd_max_speed[1])
        speeds = np.linspace(-vmax, vmax, int(levels))
        holds = sorted({min(int(h), self.horizon) for h in holds})
        # candidate rows: lateral speed per period (NaN: the MPC's command); candidate 0 is the MPC's
        rows = [np.full(self.horizon, np.nan)]
        for v in speeds:
            for h in holds if v != 0 else holds[:1]:
                row = np.zeros(self.horizon)
                row[:h] = v
                rows.append(row)
        self.candidates = np.array(rows)
        self._planner: Plant | None = None
        self.times: list[float] = []  # s per env and call

    def active(self) -> np.ndarray:
        """The envs the filter acts on this period."""
        p = self.plant
        force = np.hypot(p.probe_force[:, 0], p.probe_force[:, 1])
        return (p.time < self.start - 1e-9) | (force > self.force)

    def __call__(self, ids: np.ndarray, vx: np.ndarray, vy: np.ndarray, vx_target: np.ndarray | None = None,
                 ramp: float = 0.0, in_flight: np.ndarray | None = None) -> np.ndarray:
        """The lateral claw command (m/s) of envs `ids`, given the MPC's commands vx, vy for them. The fore-aft
        command of the rollouts goes on from vx towards `vx_target` by `ramp` m/s per period (the supervisor's
        ramp); without a target it is held. With an actuation delay of whole periods, `in_flight` (n, whole, 2)
        are the claw velocities (m/s) already given that take effect in the coming periods, soonest first."""
        if not ids.size:
            return vy
        t0 = time.perf_counter()
        n_env, n_cand = len(ids), len(self.candidates)
        n = n_env * n_cand
        if self._planner is None or self._planner.num_envs != n:
            p = self.plant
            self._planner = Plant(p.aircraft, p.deck, num_envs=n, dt=p.dt, integrator=p.integrator)
        q = self._planner
        snap = self.plant.held_snapshot(ids)  # the nominal model, the wind and deck attitude of now held
        q.restore(snap.tiled(n), env_ids=np.arange(n))  # row c * n_env + j: candidate c of env j
        peak = np.zeros(n)
        room = np.full(n, np.inf)
        gap = np.zeros_like(vx) if vx_target is None else vx_target - vx
        vy_nominal = np.tile(vy, n_cand)
        for k in range(self.horizon):
            j = k - self.delay_whole  # the candidate's period that takes effect in period k
            if j < 0:
                vx_k, vy_k = np.tile(in_flight[:, k, 0], n_cand), np.tile(in_flight[:, k, 1], n_cand)
            else:
                col = np.repeat(self.candidates[:, j], n_env)
                vx_k = np.tile(vx + np.clip(gap, -j * ramp, j * ramp), n_cand)
                vy_k = np.where(np.isnan(col), vy_nominal, col)
            if self.delay_split:
                q.step(self.delay_split)  # the command due in the last period is still in force
                np.maximum(peak, q.readout[:, R.PEAK_PROBE_FORCE], out=peak)
            q.set_rsd_velocity(vx_k, vy_k)
            q.step(self.substeps - self.delay_split)
            np.maximum(peak, q.readout[:, R.PEAK_PROBE_FORCE], out=peak)
            np.minimum(room, q.clearance, out=room)
        y_end = q.claw_position[:, 1].reshape(n_cand, n_env)
        short = np.maximum(self.clearance_margin - room, 0.0).reshape(n_cand, n_env)  # m inside the margin
        cost = (np.maximum(peak, self.floor).reshape(n_cand, n_env) / 1e3
                + self.offset_weight * np.abs(y_end - y_end[0]) + CLEARANCE_WEIGHT * short)
        best = np.argmin(cost, axis=0)  # ties: the lowest index, candidate 0 first
        first = self.candidates[best, 0]
        self.times.append((time.perf_counter() - t0) / n_env)
        return np.where(np.isnan(first), vy, first)

    def describe(self) -> dict[str, Any]:
        t = np.asarray(self.times)
        if not t.size:
            return {"candidates": len(self.candidates)}
        return {"candidates": len(self.candidates), "calls": int(t.size),
                "time_per_env_median_ms": float(np.median(t) * 1e3), "time_per_env_max_ms": float(t.max() * 1e3)}
