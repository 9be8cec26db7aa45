"""LQR baseline: the plant linearised about straight towing, discrete LQR designed with python-control,
gain-scheduled over the towing speed.

Linearisation (`linearise`). The operating point (heliman_env.steady_tow) is found by simulation:
one aircraft of the batched plant is towed straight along the track at constant speed V (castor free,
trailing the motion: 0 deg towing forward, 180 deg towing aft) until steady. About it, the lateral-
directional state

    z = (y, psi, gamma - gamma0, y', psi', gamma', claw_y, d_1 .. d_ntires)

(c.m. lateral position, heading, castor angle, their rates, RSD claw lateral position, tire lateral
deflections) with input u = lateral claw velocity is the lateral-directional block of the whole plant's
linearisation, `heliman_env.linearize` (central differences of the plant's own state derivative, so no
force is re-derived here). At psi = 0 the longitudinal motion decouples from z by symmetry (checked in the
tests, which also compare the model against finite differences of the batched plant's RK4 step).

Design (`design`). The model is discretised at the control period (zero-order hold, `control.c2d`) and
augmented with the previous input, so the LQR acts on the input increment (a rate penalty that respects
the RSD's acceleration limit): xi = (z, u_prev), du = -K xi, u = u_prev + du; K from `control.dlqr`.
Weights: Q on the probe's lateral offset and the heading (and a little on the rates and tire
deflections), R on du. Designs at several speeds forward and aft are interpolated linearly in V (gain
scheduling); below `min_speed` (the tires barely roll, the linearisation does not hold) the claw pivots
the aircraft with the PID baseline's heading loop instead.

Supervision. The phases, speed profile, force limiting, castor and float logic are those of the PID
baseline (`baselines.pid`); only the lateral loop differs. The controller reads the full lateral state
from the plant's public readings (`env.unwrapped.core.plant`: q, qd, claw position, tire deflections).

`python -m baselines.lqr` prints the linear models' poles, the closed-loop poles and the loop margins
(loop broken at the plant input: the stable range of gain scalings, and python-control's
`stability_margins` modulus margin with the phase margin it guarantees).
"""

from __future__ import annotations

import argparse
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import control
import numpy as np

from heliman_env.model import load_aircraft, load_deck
from heliman_env.model.linear import OperatingPoint, lateral_state_names
from heliman_env.model.systems import linearize as plant_linearize
from heliman_env.model.systems import steady_tow

from .common import CONFIG_SCHEMAS, Measurements, build_dataclass, load_config, task_names
from .pid import PIDController

LATERAL_STATES = ("y", "psi", "gamma", "y_dot", "psi_dot", "gamma_dot", "claw_y")
"""The lateral-directional states of heliman_env.linearize that the LQR designs on, the tire deflections
d_<tire> following."""


def state_names(n_tires: int) -> list[str]:
    return lateral_state_names(n_tires)


def linearise(speed: float, aircraft: Any = None, deck: Any = None) -> tuple[control.StateSpace, OperatingPoint]:
    """Continuous linear model (A, B, C = I) of the lateral dynamics about straight towing at `speed`: the
    lateral-directional block of `heliman_env.linearize` (the whole plant's linearisation, castor free),
    states y, psi, gamma, y_dot, psi_dot, gamma_dot, claw_y, d_<tire> and input claw_vy."""
    aircraft = aircraft or load_aircraft("sh60b")
    deck = deck or load_deck("frigate")
    full = plant_linearize(speed, "free", aircraft, deck)
    names = list(full.state_labels)
    lateral = [*LATERAL_STATES, *(n for n in names if n.startswith("d_"))]
    idx = [names.index(n) for n in lateral]
    A = np.asarray(full.A)[np.ix_(idx, idx)]
    B = np.asarray(full.B)[idx][:, [list(full.input_labels).index("claw_vy")]]
    lin = control.ss(A, B, np.eye(len(idx)), np.zeros((len(idx), 1)), states=lateral, inputs=["claw_vy"],
                     outputs=lateral, name=f"heliman_lateral_V{round(speed * 1000):+d}mm_s")
    return lin, steady_tow(speed, "free", aircraft, deck).operating_point


@dataclass(frozen=True)
class LQRSettings:
    """Weights (SI) and schedule of the LQR design (baselines/configs/lqr.toml)."""

    speeds: tuple[float, ...] = (0.05, 0.1, 0.15, 0.2, 0.25)  # m/s, design speeds (forward and aft)
    q_probe_y: float = 1.0  # 1/m^2 on the probe's lateral offset (y + probe_x psi)
    q_psi: float = 10.0  # 1/rad^2
    q_rates: float = 1.0  # on y', psi', (1/(m/s)^2, 1/(rad/s)^2)
    q_tire: float = 0.0  # on tire deflections, 1/m^2
    q_castor: float = 0.0  # on the castor angle deviation
    q_u: float = 10.0  # on the claw velocity itself (augmented state), 1/(m/s)^2
    r_du: float = 1000.0  # on the input increment per step, 1/(m/s)^2
    castor_clip: float = 0.3  # rad: castor deviation fed back at most (large swings are not linear)
    min_speed: float = 0.03  # m/s below which the lateral loop is off


@dataclass
class Design:
    speed: float
    A: np.ndarray
    B: np.ndarray
    Ad: np.ndarray
    Bd: np.ndarray
    K: np.ndarray  # (1, n + 1) on (z, u_prev)
    names: list[str] = field(default_factory=list)


def design(speed: float, settings: LQRSettings, dt: float = 0.1, aircraft: Any = None, deck: Any = None) -> Design:
    lin, op = linearise(speed, aircraft, deck)
    A, B = np.asarray(lin.A), np.asarray(lin.B)
    n = A.shape[0]
    names = state_names(op.n_tires)
    disc = control.c2d(control.ss(A, B, np.eye(n), np.zeros((n, 1))), dt, method="zoh")
    Ad, Bd = np.asarray(disc.A), np.asarray(disc.B)
    Aa = np.block([[Ad, Bd], [np.zeros((1, n)), np.ones((1, 1))]])
    Ba = np.vstack([Bd, np.ones((1, 1))])
    px = op.probe_x
    c_probe = np.zeros(n + 1)
    c_probe[0], c_probe[1] = 1.0, px
    Q = settings.q_probe_y * np.outer(c_probe, c_probe)
    Q[1, 1] += settings.q_psi
    Q[3, 3] += settings.q_rates
    Q[4, 4] += settings.q_rates
    Q[2, 2] += settings.q_castor
    for k in range(7, n):
        Q[k, k] += settings.q_tire
    Q[n, n] += settings.q_u
    Q += 1e-9 * np.eye(n + 1)
    K, _S, _E = control.dlqr(Aa, Ba, Q, np.array([[settings.r_du]]))
    return Design(speed, A, B, Ad, Bd, np.asarray(K), names)


def lqr_schema() -> dict[str, Any]:
    """lqr.toml: [lqr] of LQRSettings keys, [supervisor.TASK] of PIDGains keys."""
    from .pid import PIDGains

    gains = set(PIDGains.__dataclass_fields__)
    return {"lqr": set(LQRSettings.__dataclass_fields__), "supervisor": {t: gains for t in task_names()}}


CONFIG_SCHEMAS["lqr"] = lqr_schema


def load_lqr_settings(config: str | Path | None) -> LQRSettings:
    data = load_config(config, "lqr").get("lqr", {})
    if "speeds" in data:
        data["speeds"] = tuple(float(v) for v in data["speeds"])
    return build_dataclass(LQRSettings, data, "LQR config [lqr]")


class GainSchedule:
    """LQR gains at design speeds forward (+) and aft (-), linearly interpolated in the speed."""

    def __init__(self, designs: list[Design]) -> None:
        self.designs = sorted(designs, key=lambda d: d.speed)
        self.speeds = np.array([d.speed for d in self.designs])
        self.gains = np.stack([d.K[0] for d in self.designs])

    def __call__(self, speed: np.ndarray) -> np.ndarray:
        """(N, n + 1) gains for speeds (N,); envs of one sign use that side's designs (clamped)."""
        out = np.zeros((len(speed), self.gains.shape[1]))
        for side in (1.0, -1.0):
            sel = np.flatnonzero(np.sign(self.speeds) == side)
            if sel.size == 0:
                continue
            sp = self.speeds[sel]
            order = np.argsort(sp)
            sp, gk = sp[order], self.gains[sel][order]
            m = np.sign(speed) == side
            if not m.any():
                continue
            v = np.clip(speed[m], sp[0], sp[-1])
            for j in range(gk.shape[1]):
                out[m, j] = np.interp(v, sp, gk[:, j])
        return out


_CACHE: dict[tuple, GainSchedule] = {}


def build_schedule(settings: LQRSettings, dt: float, aircraft: Any = None, deck: Any = None) -> GainSchedule:
    key = (settings, dt, aircraft, deck)
    if key not in _CACHE:
        designs = [design(s * v, settings, dt, aircraft, deck) for v in settings.speeds for s in (1.0, -1.0)]
        _CACHE[key] = GainSchedule(designs)
    return _CACHE[key]


class LQRController(PIDController):
    """Gain-scheduled discrete LQR on the lateral claw velocity under the PID baseline's supervision.

    Options: `config` (LQR TOML, default baselines/configs/lqr.toml), `pid_config` (the supervisory
    gains, default pid.toml; the LQR file's [supervisor.<task>] tables override them), `weights` (dict
    overriding LQRSettings), `supervisor` (dict overriding the supervisory gains)."""

    name = "lqr"

    def __init__(self, config: str | Path | None = None, pid_config: str | Path | None = None,
                 weights: dict[str, Any] | None = None, supervisor: dict[str, Any] | None = None) -> None:
        super().__init__(config=pid_config, gains=supervisor)
        self.lqr_config = config
        self.supervisor_tables = load_config(config, "lqr").get("supervisor", {})
        base = load_lqr_settings(config)
        if weights:
            merged = {**asdict(base), **weights}
            if "speeds" in merged:
                merged["speeds"] = tuple(float(v) for v in merged["speeds"])
            base = build_dataclass(LQRSettings, merged, "LQR weights")
        self.settings = base

    def setup(self, env: Any) -> None:
        super().setup(env)
        table = {**self.supervisor_tables.get(self.geo.task, {}), **self.overrides}
        if table:
            from dataclasses import replace

            from .pid import PIDGains

            build_dataclass(PIDGains, table, f"LQR config [supervisor.{self.geo.task}]")
            self.gains = replace(self.gains, **table)
        core = env.unwrapped.core
        self.plant = core.plant
        self.schedule = build_schedule(self.settings, core.control_period, core.aircraft, core.deck)
        self.n_tires = self.plant.num_tires

    def describe(self) -> dict[str, Any]:
        return {"config": str(self.lqr_config or "lqr.toml"), "settings": asdict(self.settings),
                "supervisor": super().describe()}

    def lateral(self, m: Measurements, v_ff: np.ndarray, direction: np.ndarray, active: np.ndarray) -> np.ndarray:
        p = self.plant
        q, qd = p.q, p.qd
        trim = np.where(direction < 0, np.pi, 0.0)
        dgam = np.clip((q[:, 3] - trim + np.pi) % (2 * np.pi) - np.pi, -self.settings.castor_clip,
                       self.settings.castor_clip)
        z = np.column_stack([q[:, 1], q[:, 2], dgam, qd[:, 1], qd[:, 2], qd[:, 3], p.claw_position[:, 1],
                             p.tire_lateral_deflection, self.w_cmd])
        # the state is relative to the track and to the goal heading (0 in every task)
        speed = np.where(direction == 0, 0.0, np.where(np.abs(v_ff) < 0.05, direction * 0.05, v_ff))
        K = self.schedule(speed)
        du = -np.sum(K * z, axis=1)
        w = self.w_cmd + du
        # at rest the linear model does not apply (the tires do not roll): the claw pivots the aircraft
        # with the PID baseline's heading loop (psi' = -w cos psi / a), as the PID does
        pivot = super().lateral(m, v_ff, direction, active)
        w = np.where(np.abs(v_ff) < self.settings.min_speed, pivot, w)
        return np.clip(w, -self.geo.vmax_y, self.geo.vmax_y)


# ---------------------------------------------------------------------------------------------- report
def gain_range(Aa: np.ndarray, Ba: np.ndarray, K: np.ndarray) -> tuple[float, float]:
    """Range of scalings k of the LQR gain (around k = 1) for which the discrete closed loop stays stable."""
    ks = np.logspace(-2, 2, 801)
    stable = np.array([np.abs(np.linalg.eigvals(Aa - k * Ba @ K)).max() < 1.0 for k in ks])
    i = int(np.argmin(np.abs(ks - 1.0)))
    if not stable[i]:
        return (math.nan, math.nan)
    lo = hi = i
    while lo > 0 and stable[lo - 1]:
        lo -= 1
    while hi < len(ks) - 1 and stable[hi + 1]:
        hi += 1
    return float(ks[lo]), float(ks[hi])


def report(settings: LQRSettings | None = None, dt: float = 0.1) -> str:
    """Markdown: open-loop poles of the linear models, closed-loop poles and loop margins.

    Margins of the loop broken at the plant input, L(z) = K (zI - A_aug)^-1 B_aug: the range of gain
    scalings with a stable closed loop (eigenvalues), and python-control's `stability_margins` modulus
    margin s_m = min |1 + L| with the phase margin it guarantees, 2 asin(s_m / 2). (The loop has two
    integrators, the lateral position and the input increment, and forward an unstable pole, so the
    classical crossover margins that `margin` reports are not meaningful here.)"""
    settings = settings or LQRSettings()
    lines = ["| V (m/s) | open-loop unstable pole (1/s) | slowest closed-loop pole (1/s) | stable for gain x | "
             "modulus margin | guaranteed phase margin (deg) |", "|---|---|---|---|---|---|"]
    for s in (1.0, -1.0):
        for v in settings.speeds:
            d = design(s * v, settings, dt)
            ol = np.linalg.eigvals(d.A)
            unstable = sorted(ol[ol.real > 1e-6], key=lambda z: -z.real)
            n = d.A.shape[0]
            Aa = np.block([[d.Ad, d.Bd], [np.zeros((1, n)), np.ones((1, 1))]])
            Ba = np.vstack([d.Bd, np.ones((1, 1))])
            cl = np.linalg.eigvals(Aa - Ba @ d.K)
            cl_c = np.log(cl.astype(complex)) / dt
            slow = max(cl_c, key=lambda z: z.real)
            loop = control.ss(Aa, Ba, d.K, np.zeros((1, 1)), dt)
            _gm, _pm, sm, *_ = control.stability_margins(loop)
            lo, hi = gain_range(Aa, Ba, d.K)
            us = ", ".join(f"{z.real:+.3f}" for z in unstable) or "none"
            slow_txt = f"{slow.real:+.3f}" + (f" {slow.imag:+.3f}j" if abs(slow.imag) > 1e-6 else "")
            pm_bound = math.degrees(2 * math.asin(min(sm, 2.0) / 2))
            lo_txt = "0" if lo <= 0.0100001 else f"{lo:.2f}"  # stable down to the sweep's end: open loop stable
            lines.append(f"| {s * v:+.2f} | {us} | {slow_txt} | {lo_txt} to {hi:.2f} | {sm:.2f} | {pm_bound:.0f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="LQR baseline: linear models, poles and margins")
    ap.add_argument("--config", default=None, help="LQR config TOML (default baselines/configs/lqr.toml)")
    args = ap.parse_args(argv)
    print(report(load_lqr_settings(args.config)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
