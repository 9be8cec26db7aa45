"""Shared pieces of the classical baselines: the measurements every controller reads from the vector
env's observation batch and info dict, the aircraft geometry read from the plant's parameter objects,
the castor-mode (steer toggle) and float logic, and the speed profile with force limiting.

Nothing here models a force: geometry comes from the `Aircraft` and `Deck` objects the plant was built
from, and every measured quantity from the observation, decoded into named SI quantities by the task's
observation specification (`core.decode_observation`, heliman_env/envs/observation.py), or from the info
dict (SI)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from heliman_env.controllers import Controller
from heliman_env.model.params import ParameterError, finite_number, integer, short_repr
from heliman_env.model.params.schema import key_text, read_toml_file

CONFIG_DIR = Path(__file__).resolve().parent / "configs"

@dataclass(frozen=True)
class Geometry:
    """What the controllers need to know about the aircraft and the deck (SI)."""

    lever: float  # main-axle centre ahead of the probe, m (the kinematic steering arm a)
    probe_x: float  # probe ahead of the c.m., m
    vmax_x: float
    vmax_y: float
    amax_x: float
    amax_y: float
    force_max: float
    travel_x: tuple[float, float]
    travel_y: tuple[float, float]
    control_period: float
    task: str
    straightens: bool  # the task's manoeuvre starts by straightening the aircraft
    traverses: bool  # ... and (or only) traverses it to the goal
    actions: str  # the env's action set: "full" (float and steer switches too) or "rsd"
    n_locks: int

    @classmethod
    def from_env(cls, env: Any) -> Geometry:
        core = env.unwrapped.core
        a, d = core.aircraft, core.deck
        mains = [t.position[0] for t in a.tires if not t.on_castor]
        return cls(
            lever=float(np.mean(mains)) - a.probe_position[0], probe_x=a.probe_position[0],
            vmax_x=d.rsd_max_speed[0], vmax_y=d.rsd_max_speed[1], amax_x=d.rsd_max_acceleration[0],
            amax_y=d.rsd_max_acceleration[1], force_max=d.rsd_max_force, travel_x=tuple(d.rsd_travel_x),
            travel_y=tuple(d.rsd_travel_y), control_period=core.control_period, task=core.task.name,
            straightens="straighten" in core.task.manoeuvre, traverses="traverse" in core.task.manoeuvre,
            actions=core.actions, n_locks=len(a.lock_angles),
        )  # fmt: skip


class Measurements:
    """Per-step measurements of all envs (arrays (N,)), SI, from the decoded observation and the info dict."""

    def __init__(self, obs: np.ndarray, info: dict[str, Any], geo: Geometry, decode: Any) -> None:
        q = decode(obs)
        self.x_to_goal = q["x_to_goal"]  # goal x minus c.m. x
        self.y_probe = q["probe_lateral"]  # probe minus goal y
        self.y_axle = q["axle_lateral"]  # main-axle centre minus goal y
        self.psi = q["heading_error"]
        self.u = q["forward_speed"]
        self.v = q["side_speed"]
        self.yaw_rate = q["yaw_rate"]
        self.gamma = q["castor_angle"]
        self.claw_vx = q["claw_vx"]
        self.claw_vy = q["claw_vy"]
        self.locked = q["castor_locked"]
        self.armed = q["lock_armed"]
        self.side = np.column_stack([q[k] for k in q if k.startswith("side_force_ratio_")]) if any(
            k.startswith("side_force_ratio_") for k in q) else np.zeros((len(self.psi), 0))
        self.max_side = np.max(np.abs(self.side), axis=1) if self.side.shape[1] else np.zeros(len(self.psi))
        self.force_y_h = q["probe_fy_h"]
        if "probe_force_magnitude" in info:
            self.force = np.asarray(info["probe_force_magnitude"], dtype=np.float64)
        else:
            self.force = np.hypot(q["probe_fx_h"], q["probe_fy_h"])
        if "rsd_position" in info:
            self.claw = np.asarray(info["rsd_position"], dtype=np.float64)
        else:
            self.claw = np.stack([q["claw_x"], q["claw_y"]], axis=1)
        self.mode = (np.asarray(info["castor_mode"]).astype(int) if "castor_mode" in info
                     else (self.locked | self.armed).astype(int))
        self.speed = np.hypot(self.u, self.v)


class CastorLogic:
    """The steer switch (action 3) for a desired castor mode: held at +1 for the lock, -1 for free (the env
    changes the mode once the switch has been held for its switch time)."""

    def __init__(self, n: int) -> None:
        self.n = n

    def reset(self, mask: np.ndarray) -> None:
        """The switch holds no memory."""

    def __call__(self, desired_mode: np.ndarray, enabled: bool) -> np.ndarray:
        if not enabled:
            return np.full(self.n, -1.0)
        return np.where(desired_mode > 0, 1.0, -1.0)


class FloatLogic:
    """Float with hysteresis: engaged when |lateral probe force| exceeds `on` (N), released below `off`."""

    def __init__(self, n: int) -> None:
        self.state = np.zeros(n, dtype=bool)

    def reset(self, mask: np.ndarray) -> None:
        self.state[mask] = False

    def __call__(self, lateral_force: np.ndarray, on: float, off: float,
                 allowed: np.ndarray | bool = True) -> np.ndarray:
        f = np.abs(lateral_force)
        self.state = np.where(self.state, f > off, f > on) & allowed
        return self.state.copy()


def force_limit_scale(force: np.ndarray, start: float, stop: float) -> np.ndarray:
    """Speed scale 1 below `start` N of probe force, falling linearly to 0 at `stop` N."""
    return np.clip((stop - force) / max(stop - start, 1e-9), 0.0, 1.0)


def stopping_speed(distance: np.ndarray, vmax: float, decel: float, gain: float) -> np.ndarray:
    """Signed speed toward a target `distance` away: the smallest of vmax, the braking curve
    sqrt(2 decel |d|) and gain |d| (the final linear approach)."""
    d = np.abs(distance)
    return np.sign(distance) * np.minimum(np.minimum(vmax, np.sqrt(2.0 * decel * d)), gain * d)


CONFIG_SCHEMAS: dict[str, Any] = {}
"""The tables of each controller config (registered by the controller's module, by its default file name):
a function giving, per top-level table, the set of its keys, or for a table of tables a dict of its own
(None: a plain value, not a table). load_config checks every file against it, so a misspelt section or
key is an error naming it, not silently ignored."""


def task_names() -> list[str]:
    from heliman_env.envs.registry import task_names as names

    return names()


def check_tables(data: dict[str, Any], schema: dict[str, Any], where: str, prefix: str = "") -> None:
    """Every table and key of `data` named in `schema` (see CONFIG_SCHEMAS); ParameterError naming the file
    (`where`) and the unknown section or key with what is allowed otherwise."""
    for name, value in data.items():
        label = f"{prefix}{key_text(name)}"
        if name not in schema:
            tables = [k for k, v in schema.items() if v is not None]
            plain = sorted(k for k, v in schema.items() if v is None)
            allowed = ", ".join([*(f"[{prefix}{k}]" for k in tables), *(f"{prefix}{k}" for k in plain)])
            kind = "section" if isinstance(value, dict) else "key"
            raise ParameterError(f"{where}: unknown {kind} {'[' + label + ']' if kind == 'section' else label}; "
                                 f"allowed: {allowed}")
        expected = schema[name]
        if expected is None:
            if isinstance(value, dict):
                raise ParameterError(f"{where}: {label} must be a value, not a table")
            continue
        if not isinstance(value, dict):
            raise ParameterError(f"{where}: [{label}] must be a table, got {short_repr(value)}")
        if isinstance(expected, dict):
            check_tables(value, expected, where, f"{label}.")
        else:
            unknown = sorted((k for k in value if k not in expected), key=str)
            if unknown:
                raise ParameterError(f"{where}: unknown key {label}.{key_text(unknown[0])}; allowed: "
                                     f"{', '.join(sorted(expected))}")


def load_config(path: str | Path | None, default_name: str, section: str | None = None) -> dict[str, Any]:
    """Read a controller config (TOML); a name without a suffix is a file in baselines/configs. Its tables
    and keys are checked against the controller's schema (CONFIG_SCHEMAS[default_name])."""
    if path is None:
        path = CONFIG_DIR / f"{default_name}.toml"
    p = Path(path)
    if p.suffix == "" and not p.exists():
        p = CONFIG_DIR / f"{p.name}.toml"
    if not p.exists():
        raise FileNotFoundError(f"controller config {str(path)!r} not found")
    data = read_toml_file(p, "controller config")  # ParameterError naming the file: bad TOML, not UTF-8, ...
    if default_name in CONFIG_SCHEMAS:
        check_tables(data, CONFIG_SCHEMAS[default_name](), str(p))
    if section is not None:
        data = data.get(section, {})
        if not isinstance(data, dict):
            raise ParameterError(f"{p}: [{section}] must be a table, got {short_repr(data)}")
    return data


def build_dataclass(cls: type, values: dict[str, Any], where: str) -> Any:
    """cls(**values), each value of the kind of its field's default (a finite number for a number, a bool for a
    bool, a string for a string); ParameterError naming `where` and the key otherwise."""
    if not isinstance(values, dict):
        raise ParameterError(f"{where}: expected a table of settings, got {short_repr(values)}")
    names = {f.name for f in fields(cls)}
    unknown = sorted(set(values) - names, key=str)
    if unknown:
        raise ParameterError(f"{where}: unknown key {short_repr(unknown[0])}; allowed: {sorted(names)}")
    out = cls(**values)
    for f in fields(cls):
        v, default = getattr(out, f.name), f.default
        if isinstance(default, bool):
            ok = isinstance(v, bool)
        elif isinstance(default, int):  # a count (control periods, intervals, levels): sizes arrays and loops
            if integer(v) is None or not 0 <= v <= MAX_COUNT:
                raise ParameterError(f"{where}: {f.name}={short_repr(v)} must be an integer from 0 to {MAX_COUNT}")
            ok = True
        elif isinstance(default, float):
            ok = finite_number(v) is not None
        elif isinstance(default, str):
            ok = isinstance(v, str)
        elif isinstance(default, tuple):
            if not isinstance(v, (tuple, list)) or len(v) > MAX_ENTRIES:
                raise ParameterError(f"{where}: {f.name}={short_repr(v)} must be a list of at most {MAX_ENTRIES} "
                                     "entries")
            ok = True
        else:
            ok = True
        if not ok:
            raise ParameterError(f"{where}: {f.name}={short_repr(v)} must be {type(default).__name__}"
                                 + (" (a finite number)" if isinstance(default, (int, float)) else ""))
    return out


MAX_COUNT = 1000
"""Largest count a controller setting holds (control periods of a delay or a pulse, horizon intervals,
shooting levels): the shipped ones are at most 20; each sizes a per-env array or an optimisation."""
MAX_ENTRIES = 32
"""Longest list a controller setting holds (design speeds, shooting holds): each entry is a design or a
candidate (the shipped lists have 4 and 5)."""


class BaselineController(Controller):
    """Common set-up of the baselines: geometry, castor and float logic, per-env phase bookkeeping."""

    def setup(self, env: Any) -> None:
        super().setup(env)
        self.geo = Geometry.from_env(env)
        self.decode = env.unwrapped.core.decode_observation
        n = self.num_envs
        self.castor = CastorLogic(n)
        self.float_logic = FloatLogic(n)
        self._setup_state(n)

    def _setup_state(self, n: int) -> None:
        raise NotImplementedError

    def reset(self, mask: np.ndarray | None = None) -> None:
        if not hasattr(self, "geo"):
            return
        m = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        self.castor.reset(m)
        self.float_logic.reset(m)
        self._reset_state(m)

    def _reset_state(self, mask: np.ndarray) -> None:
        raise NotImplementedError
