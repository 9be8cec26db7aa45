"""Scenario files: aircraft, deck, initial state, wind, duration, step sizes and the control source.

A scenario is TOML (see heliman_env/data/scenarios/steady-tow.toml and default.toml, and docs/simulator.md,
for every key). Errors name the file, the field, the value and what is allowed.

From a loaded scenario: its aircraft and deck files read (`scenario_aircraft`, `scenario_deck`), its initial
state checked against them and its one-env plant (`build_plant`), what a controller run refuses
(`check_controller_run`), and its length in control periods (`control_steps`, `effective_duration`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.registry import task_names
from ..model import DT_RANGE, Plant, load_aircraft, load_deck
from ..model.params import MAX_WIND_SPEED, Aircraft, Deck, ParameterError, check_value, read_toml, short_repr
from ..model.params.deck import SIDE_LOAD_ROLLING
from ..model.params.schema import key_text

CONTROL_TYPES = ("constant", "table", "controller")
CONTROL_KEYS = {"constant": ("rsd_velocity", "float"), "table": ("table",), "controller": ("controller", "task")}
"""The [control] keys each control type uses (besides `type`); any other key would be ignored, so it is an error."""
CONTROLLER_IGNORES = ("claw_offset", "tire_deflections", "tail_probe")
"""[initial] keys a controller run cannot honour (the task env starts at rest, claw under the probe, tail
probe out): an error with control.type = "controller" or `--controller`."""
MAX_DURATION = 86400.0
"""s: the longest run (24 h of simulated time); history.csv is streamed to disk, so memory does not grow
with it, but a run of days is a mistake more often than a study."""
MAX_ANGLE_DEG = 360.0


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

    def resolve_controller(self, spec: str) -> str:
        """The scenario's controller "NAME" or "NAME:ARG" with ARG, when it is a relative path to something
        beside the scenario file (a policy folder, a config), made relative to the scenario file's folder, so
        a shared scenario finds the folder shared with it from any working directory. An ARG found there is
        passed as written (a shipped policy "pretrained/NAME", an absolute path)."""
        name, sep, argument = spec.partition(":")
        if not sep or not argument or Path(argument).is_absolute():
            return spec
        beside = self.base_dir / argument
        return f"{name}:{beside}" if beside.exists() else spec


_TOP = {
    "name": "str",
    "description": "str",
    "aircraft": "str",
    "deck": "str",
    "duration": "positive",
    "dt": "positive",
    "control_period": "positive",
    "output_interval": "positive",
    "seed": "count",
    "side_load_rolling": "str",
}
_INITIAL = {"x": "float", "y": "float", "heading_deg": "float", "castor_deg": "float", "castor_mode": "str",
            "claw_offset": "vec2", "tire_deflections": "list", "tail_probe": "bool"}
_CONTROL = {"type": "str", "rsd_velocity": "vec2", "float": "bool", "table": "str", "controller": "str",
            "task": "str"}


def _table(source: str, name: str, data: Any, schema: dict[str, str]) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise ParameterError(f"{source}: [{name}] must be a table, got {short_repr(data)}")
    for key in data:
        if key not in schema:
            raise ParameterError(f"{source}: unknown key {name}.{key_text(key)}; allowed keys: {', '.join(schema)}")
    return {k: check_value(source, f"{name}.{k}", v, schema[k]) for k, v in data.items()}


def check_duration(value: Any, control_period: float, name: str) -> float:
    """A run duration (`name` says where it came from, for the message): finite, at least one control
    period and at most MAX_DURATION."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"{name} = {short_repr(value)} is invalid: a finite number of seconds")
    if not control_period <= value <= MAX_DURATION:
        raise ParameterError(f"{name} = {value!r} is invalid: must lie between one control period ({control_period} s) "
                             f"and {MAX_DURATION:g} s (24 h of simulated time)")
    return float(value)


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
    lock = re.fullmatch(r"lock([1-9][0-9]{0,2})?", mode_name)
    if mode_name == "free":
        mode = 0
    elif lock is not None:
        mode = int(lock.group(1) or "1")
    elif mode_name.startswith("lock"):
        raise ParameterError(f"{source}: initial.castor_mode = {short_repr(mode_name)} is invalid: allowed 'free', "
                             "'lock1', 'lock2', ... (lock angle k of the aircraft file)")
    else:
        raise ParameterError(f"{source}: initial.castor_mode = {short_repr(mode_name)} is invalid: allowed 'free' or "
                             "'lockK'")
    side_load = top.get("side_load_rolling")
    if side_load is not None and side_load not in SIDE_LOAD_ROLLING:
        raise ParameterError(f"{source}: side_load_rolling = {short_repr(side_load)} is invalid: allowed "
                             f"{list(SIDE_LOAD_ROLLING)} (with the deck file's coefficients)")
    for key in ("heading_deg", "castor_deg"):
        if abs(init.get(key, 0.0)) > MAX_ANGLE_DEG:
            raise ParameterError(f"{source}: initial.{key} = {init[key]!r} is invalid: must lie in "
                                 f"[-{MAX_ANGLE_DEG:g}, {MAX_ANGLE_DEG:g}]")
    velocity = wind.get("velocity", (0.0, 0.0))
    if math.hypot(*velocity) > MAX_WIND_SPEED:
        raise ParameterError(f"{source}: wind.velocity = {list(velocity)} is invalid: the wind speed must be at most "
                             f"{MAX_WIND_SPEED:g} m/s")
    ctype = ctrl.get("type", "constant")
    if ctype not in CONTROL_TYPES:
        raise ParameterError(f"{source}: control.type = {short_repr(ctype)} is invalid: allowed {list(CONTROL_TYPES)}")
    ignored = sorted(set(ctrl) - {"type", *CONTROL_KEYS[ctype]})
    if ignored:
        raise ParameterError(f"{source}: control.{ignored[0]} is not used with control.type = {ctype!r} (it takes "
                             f"{', '.join('control.' + k for k in CONTROL_KEYS[ctype])}): remove it or change the type")
    if ctype == "controller":
        unused = [k for k in CONTROLLER_IGNORES if k in init]
        if unused:
            raise ParameterError(f"{source}: initial.{unused[0]} cannot be honoured with control.type = 'controller' "
                                 "(the task env starts at rest with the claw under the probe and the tail probe out): "
                                 "remove it, or drive the scenario with a table or constant commands")
    if ctype == "table" and not ctrl.get("table"):
        raise ParameterError(f"{source}: control.type = 'table' needs control.table = 'FILE.csv'")
    if ctype == "controller" and not ctrl.get("controller"):
        raise ParameterError(f"{source}: control.type = 'controller' needs control.controller = 'NAME'")
    task = ctrl.get("task", "stow")
    if task not in task_names():
        raise ParameterError(f"{source}: control.task = {short_repr(task)} is invalid: allowed {task_names()}")
    dt = top.get("dt", 0.01)
    if not DT_RANGE[0] <= dt <= DT_RANGE[1]:
        raise ParameterError(f"{source}: dt = {dt!r} is invalid: the RK4 step must lie in "
                             f"[{DT_RANGE[0]}, {DT_RANGE[1]}] s")
    period = top.get("control_period", 0.1)
    interval = top.get("output_interval", period)
    for name, value, base, base_name in (("control_period", period, dt, "dt"),
                                         ("output_interval", interval, period, "control_period")):
        ratio = value / base
        if not math.isfinite(ratio) or abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ParameterError(f"{source}: {name} = {value} must be a whole multiple of {base_name} = {base}")
    duration = top.get("duration", 60.0)
    check_duration(duration, period, f"{source}: duration")
    return Scenario(
        name=top.get("name", Path(source).stem),
        description=top.get("description", ""),
        aircraft=top.get("aircraft", "sh60b"),
        deck=top.get("deck", "frigate"),
        duration=duration,
        dt=dt,
        control_period=period,
        output_interval=interval,
        seed=int(top.get("seed", 0)),
        initial=InitialState(
            init.get("x", 0.0), init.get("y", 0.0), math.radians(init.get("heading_deg", 0.0)),
            math.radians(init.get("castor_deg", 0.0)), mode, init.get("claw_offset"),
            tuple(init.get("tire_deflections", ())), init.get("tail_probe", False),
        ),
        wind=velocity,
        control=ControlSpec(ctype, ctrl.get("rsd_velocity", (0.0, 0.0)), ctrl.get("float", False),
                            ctrl.get("table", ""), ctrl.get("controller", ""), task),
        side_load_rolling=side_load,
        source=source,
        base_dir=base_dir,
    )


def load_scenario(name_or_path: str | Path = "default") -> Scenario:
    """A scenario from a packaged name ("default") or a .toml path."""
    data, source = read_toml("scenarios", name_or_path)
    if Path(name_or_path).suffix != ".toml":
        # Paths inside a packaged scenario (control tables) are relative to the packaged folder.
        return parse_scenario(data, source, Path(str(resources.files("heliman_env") / "data" / "scenarios")))
    return parse_scenario(data, source, Path(name_or_path).parent)


def scenario_aircraft(scenario: Scenario) -> Aircraft:
    """The scenario's aircraft; an error in finding or reading it also names the scenario file."""
    try:
        return load_aircraft(scenario.resolve(scenario.aircraft))
    except ParameterError as exc:
        raise ParameterError(f"{scenario.source}: aircraft = {scenario.aircraft!r}: {exc}") from None


def scenario_deck(scenario: Scenario) -> Deck:
    """The scenario's deck file, with its side-load rolling-resistance model when the scenario selects one; an
    error in finding or reading it also names the scenario file."""
    try:
        deck = load_deck(scenario.resolve(scenario.deck))
    except ParameterError as exc:
        raise ParameterError(f"{scenario.source}: deck = {scenario.deck!r}: {exc}") from None
    if scenario.side_load_rolling is not None:
        deck = deck.replace(side_load_rolling=scenario.side_load_rolling)
    return deck


def build_plant(scenario: Scenario, aircraft: Aircraft | None = None, deck: Deck | None = None) -> Plant:
    """A one-env plant set to the scenario's initial state and wind (aircraft, deck: override the
    scenario's files; the scenario's side_load_rolling, when given, overrides the deck's). The initial state is
    checked against the aircraft and deck first: lock angles, one deflection per tire (each within the tire's
    width), the c.m. on the deck and the claw inside the RSD's travel."""
    aircraft = aircraft or scenario_aircraft(scenario)
    deck = deck or scenario_deck(scenario)
    plant = Plant(aircraft, deck, num_envs=1, dt=scenario.dt)
    s = scenario.initial
    src = scenario.source
    check_initial_pose(scenario, aircraft, deck)
    if s.tire_deflections and len(s.tire_deflections) != plant.num_tires:
        raise ParameterError(f"{src}: initial.tire_deflections has {len(s.tire_deflections)} values, the aircraft "
                             f"has {plant.num_tires} tires {list(plant.tire_names)} (one value each, m)")
    for tire, d in zip(aircraft.tires, s.tire_deflections):
        if abs(d) > tire.tire.width:
            raise ParameterError(f"{src}: initial.tire_deflections: {d!r} m for tire {tire.name!r} is invalid: at most "
                                 f"the tire's width, {tire.tire.width} m, either way")
    plant.reset(x=s.x, y=s.y, heading=s.heading, castor_angle=s.castor_angle, castor_mode=s.castor_mode,
                claw_offset=s.claw_offset, tire_deflections=np.array(s.tire_deflections) if s.tire_deflections else 0.0)
    claw = plant.claw_position[0]
    (x0, x1), (y0, y1) = deck.rsd_travel_x, deck.rsd_travel_y
    if not (x0 <= claw[0] <= x1 and y0 <= claw[1] <= y1):
        where = "with initial.claw_offset " if s.claw_offset is not None else "under the probe "
        raise ParameterError(f"{src}: the RSD claw starts {where}at ({claw[0]:.3f}, {claw[1]:.3f}) m, outside its "
                             f"travel x in [{x0}, {x1}], y in [{y0}, {y1}] of the deck {deck.name!r}: move the initial "
                             "pose or the claw offset")
    plant.set_wind(*scenario.wind)
    plant.set_tail_probe(s.tail_probe)
    return plant


def check_initial_pose(scenario: Scenario, aircraft: Aircraft, deck: Deck) -> None:
    """The scenario's initial castor mode against the aircraft's lock angles, and its c.m. in the deck's free
    region (Deck.contains, model/free_region.py)."""
    s, src = scenario.initial, scenario.source
    n_locks = len(aircraft.lock_angles)
    if s.castor_mode > n_locks:
        raise ParameterError(f"{src}: initial.castor_mode = 'lock{s.castor_mode}' but the aircraft {aircraft.name!r} "
                             f"has {n_locks} lock angle(s): allowed 'free' or lock1..lock{n_locks}")
    if not deck.contains(s.x, s.y):
        raise ParameterError(f"{src}: initial.x, initial.y = ({s.x}, {s.y}) m is invalid: the c.m. must lie in the "
                             f"free region of the deck {deck.name!r} ({deck.region_text()})")


def check_controller_run(scenario: Scenario, label: str) -> None:
    """A controller run (`label`: where the controller came from) cannot honour some [initial] keys: refuse a
    scenario that sets them, rather than ignore them."""
    s = scenario.initial
    given = {"claw_offset": s.claw_offset is not None, "tire_deflections": bool(s.tire_deflections),
             "tail_probe": s.tail_probe}
    unused = [k for k in CONTROLLER_IGNORES if given[k]]
    if unused:
        raise ParameterError(f"{scenario.source}: initial.{unused[0]} cannot be honoured by {label} (the task env "
                             "starts at rest with the claw under the probe and the tail probe out): remove it from the "
                             "scenario, or run it with its table or constant commands")


def control_steps(scenario: Scenario, duration: float | None) -> int:
    """The control periods a run takes: those of the duration (--duration or the scenario's), at least one."""
    return max(1, round((duration if duration is not None else scenario.duration) / scenario.control_period))


def effective_duration(scenario: Scenario, duration: float | None) -> float:
    """The simulated time a run asks for, s: whole control periods of the duration (--duration or the scenario's)."""
    return control_steps(scenario, duration) * scenario.control_period
