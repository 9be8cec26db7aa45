"""Operator baseline: how an ASIST operator flies the RSD with the paper's Fig 14 joystick.

The env runs in `action_mode="joystick"`: the fore-aft axis is a ramp beyond a 0.1 deadband, the lateral
axis a simple on/off (full lateral RSD speed beyond the deadband). The operator

- pushes the fore-aft stick to a steady tow speed and eases it off as the aircraft nears its mark (the
  same phases as the PID baseline: straighten by towing aft then rolling forward; traverse to the stow
  mark), easing off further when the probe force climbs;
- steers bang-bang, tap and look: when the aircraft's "steering error" (heading error, plus a lead
  toward the centreline, signed for the direction of travel) exceeds `on_error`, the lateral stick goes
  fully over for a pulse about as long as the pivot needs (a |error| / lateral RSD speed, times
  `pulse_gain`), then it is released and the operator watches for `wait_steps` before the next pulse;
  what the operator sees is `reaction_steps` control periods old;
- presses float when the lateral probe force builds past `float_on` and the aircraft is not being
  steered (and releases it below `float_off`): the classic way of dumping side load.

It frees the tail wheel for steering, like the PID baseline. Options: `config` (default
baselines/configs/operator.toml), `gains` (dict overriding the task's table).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from heliman_env.envs.wrappers import JOYSTICK_DEADBAND

from .common import CONFIG_SCHEMAS, Measurements, build_dataclass, load_config, task_names
from .pid import PIDController, PIDGains, wrap


@dataclass(frozen=True)
class OperatorSettings:
    on_error: float = 0.012  # rad: steering error that makes the operator push the lateral stick
    pulse_gain: float = 1.0  # pulse length = gain * a |error| / lateral RSD speed (the pivot it needs)
    max_pulse_steps: int = 20  # control periods
    wait_steps: int = 5  # control periods the operator watches after a pulse before the next one
    lead: float = 0.25  # rad/m: heading lead per metre of probe offset (steer toward the centreline)
    lead_max: float = 0.25  # rad
    reaction_steps: int = 3  # control periods of reaction delay
    speed_fraction: float = 0.8  # of the RSD's fore-aft speed while towing
    float_on: float = 10e3  # N lateral probe force
    float_off: float = 2e3  # N


def wrap_angle(a: np.ndarray) -> np.ndarray:
    return wrap(a)


def operator_schema() -> dict[str, Any]:
    """operator.toml: [default] and one table per task, each of OperatorSettings and PIDGains keys."""
    keys = set(OperatorSettings.__dataclass_fields__) | set(PIDGains.__dataclass_fields__)
    return {name: keys for name in ("default", *task_names())}


CONFIG_SCHEMAS["operator"] = operator_schema


class OperatorController(PIDController):
    """Bang-bang lateral joystick with float, after an ASIST operator (see the module docstring)."""

    name = "operator"
    action_mode = "joystick"
    # An operator's hand works the joystick continuously: the reaction, pulse and wait times above are counted
    # in control periods of 0.1 s, so the harness builds this controller's env at 0.1 s, not the 0.5 s default.
    env_settings = {"control_period": 0.1}  # noqa: RUF012 (read-only class data)

    def __init__(self, config: str | Path | None = None, gains: dict[str, Any] | None = None) -> None:
        super().__init__(config=None)
        self.operator_config = config
        self.operator_overrides = dict(gains or {})
        load_config(config, "operator")

    def setup(self, env: Any) -> None:
        super().setup(env)
        data = load_config(self.operator_config, "operator")
        section = {**data.get("default", {}), **data.get(self.geo.task, {}), **self.operator_overrides}
        pid_keys = set(PIDGains.__dataclass_fields__)
        op = {k: v for k, v in section.items() if k not in pid_keys}
        sup = {k: v for k, v in section.items() if k in pid_keys}
        self.op = build_dataclass(OperatorSettings, op, f"operator config [{self.geo.task}]")
        if sup:
            from dataclasses import replace

            self.gains = replace(self.gains, **sup)
        from dataclasses import replace as _replace

        speed = self.op.speed_fraction * self.geo.vmax_x
        self.gains = _replace(self.gains, cruise_speed=min(self.gains.cruise_speed, speed), lateral_acceleration=1e9,
                              float_on=self.op.float_on, float_off=self.op.float_off)
        self.history = np.zeros((max(self.op.reaction_steps, 0) + 1, self.num_envs))
        self.stick = np.zeros(self.num_envs)
        self.timer = np.zeros(self.num_envs)
        self.cooldown = np.zeros(self.num_envs)

    def describe(self) -> dict[str, Any]:
        return {"config": str(self.operator_config or "operator.toml"),
                "operator": asdict(self.op) if hasattr(self, "op") else {}}

    def _reset_state(self, m: np.ndarray) -> None:
        super()._reset_state(m)
        if hasattr(self, "history"):
            self.history[:, m] = 0.0
            self.stick[m] = 0.0
            self.timer[m] = 0.0
            self.cooldown[m] = 0.0

    def lateral(self, m: Measurements, v_ff: np.ndarray, direction: np.ndarray, active: np.ndarray) -> np.ndarray:
        o = self.op
        lead = np.clip(o.lead * m.y_probe, -o.lead_max, o.lead_max)
        psi_ref = np.where(direction != 0, -direction * lead, 0.0)
        self.psi_ref = psi_ref
        err = wrap(m.psi - psi_ref)
        # what the operator sees now acts after the reaction delay
        self.history = np.roll(self.history, 1, axis=0)
        self.history[0] = err
        seen = self.history[-1]
        # steering a forward tow: stick toward the heading error (claw follows the nose); aft the same sign
        # turns the nose back (psi' = (V sin psi - w cos psi)/a for either direction)
        pulsing = self.timer > 0
        watching = ~pulsing & (self.cooldown > 0)
        decide = ~pulsing & ~watching & (np.abs(seen) > o.on_error)
        length = np.clip(np.round(o.pulse_gain * self.geo.lever * np.abs(seen)
                                  / (self.geo.vmax_y * self.geo.control_period)), 1, o.max_pulse_steps)
        self.stick = np.where(decide, np.sign(seen), np.where(pulsing, self.stick, 0.0))
        self.timer = np.where(decide, length, np.maximum(self.timer - 1, 0))
        self.cooldown = np.where(decide, length + o.wait_steps, np.maximum(self.cooldown - 1, 0))
        return self.stick * self.geo.vmax_y

    def _float_allowed(self, m: Measurements, at_rest: np.ndarray) -> np.ndarray:
        # the operator dumps side load whenever the lateral stick is idle
        return self.stick == 0

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        a = super().act(obs, info)
        vx = a[:, 0].astype(np.float64)  # fraction of the RSD speed
        db = JOYSTICK_DEADBAND
        jx = np.where(np.abs(vx) > 1e-3, np.sign(vx) * (db + (1.0 - db) * np.abs(vx)), 0.0)
        jy = np.where(np.abs(a[:, 1]) > 0.5, np.sign(a[:, 1]), 0.0)
        a[:, 0] = jx
        a[:, 1] = jy
        return a
