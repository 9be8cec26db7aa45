"""Scenario files: aircraft, deck, initial state, wind, duration, step sizes and the control source.

A scenario is TOML (see heliman_env/data/scenarios/steady-tow.toml and default.toml, and docs/simulator.md,
for every key). Errors name the file, the field, the value and what is allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from ..envs.registry import task_names
from ..model.params import ParameterError, check_value, tomllib
from ..model.params.deck import SIDE_LOAD_ROLLING

CONTROL_TYPES = ("constant", "table", "controller")


@dataclass(frozen=True)
class InitialState:
    x: float = 0.0
    y: float = 0.0
    heading: float = 0.0  # rad
    castor_angle: float = 0.0  # rad
    castor_mode: int = 0  # 0 free, k lock angle k-1
    claw_offset: tuple[float, float] | None = None  # claw relative to the probe, deck frame, m (None: under it)
    tire_deflections: tuple[float, ...] = ()  # initial lateral deflections per tire, m
    tail_probe: bool = False  # tail probe engaged in the deck track


@dataclass(frozen=True)
class ControlSpec:
    """How the RSD is driven: `constant` (fixed claw velocity command and float), `table` (a control table
    file, path relative to the scenario) or `controller` (a baseline by name, for a task's observations)."""

    type: str = "constant"
    rsd_velocity: tuple[float, float] = (0.0, 0.0)
    float_on: bool = False
    table: str = ""
    controller: str = ""
    task: str = "stow"


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    aircraft: str
    deck: str
    duration: float
    dt: float
    control_period: float
    output_interval: float
    seed: int
    initial: InitialState
    wind: tuple[float, float]
    control: ControlSpec
    side_load_rolling: str | None = None  # rolling resistance growing with side load; None: the deck file's
    source: str = field(default="", compare=False)
    base_dir: Path = field(default=Path("."), compare=False)

    def resolve(self, name: str) -> str:
        """A parameter name or a path relative to the scenario file."""
        if name.endswith(".toml"):
            return self.resolve_path(name)
        return name

    def resolve_path(self, name: str) -> str:
        """A file path (a control table, a .toml) relative to the scenario file's folder unless absolute."""
        p = Path(name)
        return str(p if p.is_absolute() else self.base_dir / p)


_TOP = {
    "name": "str",
    "description": "str",
    "aircraft": "str",
    "deck": "str",
    "duration": "positive",
    "dt": "positive",
    "control_period": "positive",
    "output_interval": "positive",
    "seed": "nonnegative",
    "side_load_rolling": "str",
}
_INITIAL = {"x": "float", "y": "float", "heading_deg": "float", "castor_deg": "float", "castor_mode": "str",
            "claw_offset": "vec2", "tire_deflections": "list", "tail_probe": "bool"}
_CONTROL = {"type": "str", "rsd_velocity": "vec2", "float": "bool", "table": "str", "controller": "str",
            "task": "str"}


def _table(source: str, name: str, data: Any, schema: dict[str, str]) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise ParameterError(f"{source}: [{name}] must be a table")
    for key in data:
        if key not in schema:
            raise ParameterError(f"{source}: unknown key {name}.{key}; allowed keys: {', '.join(schema)}")
    return {k: check_value(source, f"{name}.{k}", v, schema[k]) for k, v in data.items()}


def parse_scenario(data: dict[str, Any], source: str = "<scenario>", base_dir: Path = Path(".")) -> Scenario:
    sections = ("initial", "wind", "control")
    top_data = {k: v for k, v in data.items() if k not in sections}
    for key in top_data:
        if key not in _TOP:
            raise ParameterError(f"{source}: unknown key {key!r}; allowed: {', '.join((*_TOP, *sections))}")
    top = {k: check_value(source, k, v, _TOP[k]) for k, v in top_data.items()}
    init = _table(source, "initial", data.get("initial", {}), _INITIAL)
    wind = _table(source, "wind", data.get("wind", {}), {"velocity": "vec2"})
    ctrl = _table(source, "control", data.get("control", {}), _CONTROL)
    mode_name = init.get("castor_mode", "free")
    if mode_name == "free":
        mode = 0
    elif mode_name.startswith("lock"):
        try:
            mode = int(mode_name[4:] or "1")
        except ValueError:
            mode = -1
        if mode < 1:
            raise ParameterError(f"{source}: initial.castor_mode = {mode_name!r} is invalid: allowed 'free', "
                                 "'lock1', 'lock2', ... (lock angle k of the aircraft file)")
    else:
        raise ParameterError(f"{source}: initial.castor_mode = {mode_name!r} is invalid: allowed 'free' or 'lockK'")
    side_load = top.get("side_load_rolling")
    if side_load is not None and side_load not in SIDE_LOAD_ROLLING:
        raise ParameterError(f"{source}: side_load_rolling = {side_load!r} is invalid: allowed "
                             f"{list(SIDE_LOAD_ROLLING)} (with the deck file's coefficients)")
    ctype = ctrl.get("type", "constant")
    if ctype not in CONTROL_TYPES:
        raise ParameterError(f"{source}: control.type = {ctype!r} is invalid: allowed {list(CONTROL_TYPES)}")
    if ctype == "table" and not ctrl.get("table"):
        raise ParameterError(f"{source}: control.type = 'table' needs control.table = 'FILE.csv'")
    if ctype == "controller" and not ctrl.get("controller"):
        raise ParameterError(f"{source}: control.type = 'controller' needs control.controller = 'NAME'")
    task = ctrl.get("task", "stow")
    if task not in task_names():
        raise ParameterError(f"{source}: control.task = {task!r} is invalid: allowed {task_names()}")
    dt = top.get("dt", 0.01)
    period = top.get("control_period", 0.1)
    interval = top.get("output_interval", period)
    for name, value, base, base_name in (("control_period", period, dt, "dt"),
                                         ("output_interval", interval, period, "control_period")):
        ratio = value / base
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ParameterError(f"{source}: {name} = {value} must be a whole multiple of {base_name} = {base}")
    return Scenario(
        name=top.get("name", Path(source).stem),
        description=top.get("description", ""),
        aircraft=top.get("aircraft", "sh60b"),
        deck=top.get("deck", "frigate"),
        duration=top.get("duration", 60.0),
        dt=dt,
        control_period=period,
        output_interval=interval,
        seed=int(top.get("seed", 0)),
        initial=InitialState(
            init.get("x", 0.0), init.get("y", 0.0), math.radians(init.get("heading_deg", 0.0)),
            math.radians(init.get("castor_deg", 0.0)), mode, init.get("claw_offset"),
            tuple(init.get("tire_deflections", ())), init.get("tail_probe", False),
        ),
        wind=wind.get("velocity", (0.0, 0.0)),
        control=ControlSpec(ctype, ctrl.get("rsd_velocity", (0.0, 0.0)), ctrl.get("float", False),
                            ctrl.get("table", ""), ctrl.get("controller", ""), task),
        side_load_rolling=side_load,
        source=source,
        base_dir=base_dir,
    )


def load_scenario(name_or_path: str | Path = "default") -> Scenario:
    """A scenario from a packaged name ("default") or a .toml path."""
    path = Path(name_or_path)
    if path.suffix != ".toml":
        folder = resources.files("heliman_env") / "data" / "scenarios"
        packaged = folder / f"{name_or_path}.toml"
        if not packaged.is_file():
            names = sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))
            raise ParameterError(f"scenario {str(name_or_path)!r} not found: give a .toml path or one of {names}")
        # Paths inside a packaged scenario (control tables) are relative to the packaged folder.
        return parse_scenario(tomllib.loads(packaged.read_text()), f"scenarios/{name_or_path}.toml",
                              Path(str(folder)))
    if not path.is_file():
        raise ParameterError(f"scenario file {str(path)!r} does not exist")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML: {exc}") from None
    return parse_scenario(data, str(path), path.parent)
