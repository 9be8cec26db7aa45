"""Deck, RSD and environment parameters: the frozen `Deck` dataclass, its TOML parser and checks (SI, deck
frame: x toward the hangar, y to port)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from .schema import REQUIRED, ParameterError, check_section, read_toml


@dataclass(frozen=True)
class Deck:
    """Deck, RSD and environment parameters, SI, deck frame (x toward the hangar, y to port)."""

    name: str
    friction: float  # mu, tire-deck
    friction_wet: float
    rolling_resistance: float  # mu_rr
    rolling_breakaway: float  # x_b, m: pre-rolling distance of the rolling resistance (tire.py)
    rolling_damping_time: float  # tau_b, s: pre-rolling damper sigma_1 = tau_b sigma_0 (on the rolling speed)
    side_load_rolling: str  # rolling resistance growing with side load: "none", "axle" (Eq 42), "quadratic"
    axle_friction: float  # mu_a of Eq 42 (used with side_load_rolling = "axle")
    axle_radius: float  # r_a, m
    side_load_coefficient: float  # c_q of the quadratic form (used with side_load_rolling = "quadratic")
    air_density: float
    gravity: float
    rsd_max_force: float
    rsd_max_speed: tuple[float, float]
    rsd_max_acceleration: tuple[float, float]
    rsd_travel_x: tuple[float, float]
    rsd_travel_y: tuple[float, float]
    float_time_constant: float
    ship_velocity: tuple[float, float]
    deck_motion: bool
    roll_amplitude: tuple[float, ...]  # rad
    roll_frequency: tuple[float, ...]  # rad/s
    roll_phase: tuple[float, ...]  # rad
    pitch_amplitude: tuple[float, ...]
    pitch_frequency: tuple[float, ...]
    pitch_phase: tuple[float, ...]
    deck_x: tuple[float, float]
    deck_y: tuple[float, float]
    hangar_door_x: float
    hangar_door_width: float
    hangar_width: float
    hangar_back_x: float
    stow_pose: tuple[float, float, float]  # x, y, heading (rad)
    source: str = field(default="", compare=False)

    def replace(self, **changes: Any) -> Deck:
        new = replace(self, **changes)
        validate_deck(new)
        return new


_DECK_TOP = {"name": ("str", REQUIRED), "notes": ("str", "")}
_SURFACE = {
    "friction": ("positive", REQUIRED),
    "friction_wet": ("positive", 0.6),
    "rolling_resistance": ("nonnegative", REQUIRED),
    "rolling_breakaway": ("positive", 0.01),
    "rolling_damping_time": ("nonnegative", 0.2),
    "side_load_rolling": ("str", "none"),
    "axle_friction": ("nonnegative", 0.3),
    "axle_radius": ("positive", 0.04),
    "side_load_coefficient": ("nonnegative", 0.25),
}
_AIR = {"density": ("nonnegative", 1.225), "gravity": ("positive", 9.81)}
_RSD = {
    "max_force": ("positive", REQUIRED),
    "max_speed": ("vec2+", REQUIRED),
    "max_acceleration": ("vec2+", REQUIRED),
    "travel_x": ("vec2", REQUIRED),
    "travel_y": ("vec2", REQUIRED),
    "float_time_constant": ("positive", 0.5),
}
_SHIP = {"velocity": ("vec2", (0.0, 0.0))}
_MOTION = {
    "enabled": ("bool", False),
    "roll_amplitude_deg": ("list", (0.0,)),
    "roll_period_s": ("list", (10.0,)),
    "roll_phase_deg": ("list", (0.0,)),
    "pitch_amplitude_deg": ("list", (0.0,)),
    "pitch_period_s": ("list", (8.0,)),
    "pitch_phase_deg": ("list", (0.0,)),
}
_GEOMETRY = {
    "deck_x": ("vec2", REQUIRED),
    "deck_y": ("vec2", REQUIRED),
    "hangar_door_x": ("float", REQUIRED),
    "hangar_door_width": ("positive", REQUIRED),
    "hangar_width": ("positive", REQUIRED),
    "hangar_back_x": ("float", REQUIRED),
    "stow_pose": ("vec3", REQUIRED),
}
_DECK_SECTIONS = ("surface", "air", "rsd", "ship", "deck_motion", "geometry")


def _sinusoids(source: str, prefix: str, amp: tuple, period: tuple, phase: tuple) -> tuple[tuple, tuple, tuple]:
    if not (len(amp) == len(period) == len(phase)) or len(amp) > 3:
        raise ParameterError(f"{source}: deck_motion.{prefix}_* lists must have the same length, at most 3")
    if any(p <= 0 for p in period):
        raise ParameterError(f"{source}: deck_motion.{prefix}_period_s = {list(period)}: periods must be positive")
    return (tuple(math.radians(a) for a in amp), tuple(2 * math.pi / p for p in period),
            tuple(math.radians(p) for p in phase))


def parse_deck(data: dict[str, Any], source: str = "<deck>") -> Deck:
    """Deck from a parsed TOML table (see heliman_env/data/decks/frigate.toml for every key)."""
    unknown = sorted(set(data) - set(_DECK_TOP) - set(_DECK_SECTIONS))
    if unknown:
        raise ParameterError(f"{source}: unknown key or section {unknown[0]!r}; allowed: "
                             f"{', '.join((*_DECK_TOP, *_DECK_SECTIONS))}")
    top = check_section(source, "", {k: v for k, v in data.items() if k in _DECK_TOP}, _DECK_TOP)
    surface = check_section(source, "surface", data.get("surface", {}), _SURFACE)
    air = check_section(source, "air", data.get("air", {}), _AIR)
    rsd = check_section(source, "rsd", data.get("rsd", {}), _RSD)
    ship = check_section(source, "ship", data.get("ship", {}), _SHIP)
    motion = check_section(source, "deck_motion", data.get("deck_motion", {}), _MOTION)
    geo = check_section(source, "geometry", data.get("geometry", {}), _GEOMETRY)
    roll = _sinusoids(source, "roll", motion["roll_amplitude_deg"], motion["roll_period_s"], motion["roll_phase_deg"])
    pitch = _sinusoids(source, "pitch", motion["pitch_amplitude_deg"], motion["pitch_period_s"],
                       motion["pitch_phase_deg"])
    deck = Deck(
        name=top["name"],
        friction=surface["friction"],
        friction_wet=surface["friction_wet"],
        rolling_resistance=surface["rolling_resistance"],
        rolling_breakaway=surface["rolling_breakaway"],
        rolling_damping_time=surface["rolling_damping_time"],
        side_load_rolling=surface["side_load_rolling"],
        axle_friction=surface["axle_friction"],
        axle_radius=surface["axle_radius"],
        side_load_coefficient=surface["side_load_coefficient"],
        air_density=air["density"],
        gravity=air["gravity"],
        rsd_max_force=rsd["max_force"],
        rsd_max_speed=rsd["max_speed"],
        rsd_max_acceleration=rsd["max_acceleration"],
        rsd_travel_x=rsd["travel_x"],
        rsd_travel_y=rsd["travel_y"],
        float_time_constant=rsd["float_time_constant"],
        ship_velocity=ship["velocity"],
        deck_motion=motion["enabled"],
        roll_amplitude=roll[0],
        roll_frequency=roll[1],
        roll_phase=roll[2],
        pitch_amplitude=pitch[0],
        pitch_frequency=pitch[1],
        pitch_phase=pitch[2],
        deck_x=geo["deck_x"],
        deck_y=geo["deck_y"],
        hangar_door_x=geo["hangar_door_x"],
        hangar_door_width=geo["hangar_door_width"],
        hangar_width=geo["hangar_width"],
        hangar_back_x=geo["hangar_back_x"],
        stow_pose=(geo["stow_pose"][0], geo["stow_pose"][1], math.radians(geo["stow_pose"][2])),
        source=source,
    )
    validate_deck(deck)
    return deck


SIDE_LOAD_ROLLING = ("none", "axle", "quadratic")
"""The side-load rolling-resistance models (layout.SIDE_LOAD_MODELS, in the same order)."""


def validate_deck(d: Deck) -> None:
    src = d.source or "<deck>"
    if d.side_load_rolling not in SIDE_LOAD_ROLLING:
        raise ParameterError(f"{src}: surface.side_load_rolling = {d.side_load_rolling!r} is invalid: allowed "
                             f"{list(SIDE_LOAD_ROLLING)}")
    for name in ("rsd_travel_x", "rsd_travel_y", "deck_x", "deck_y"):
        lo, hi = getattr(d, name)
        if not lo < hi:
            raise ParameterError(f"{src}: {name} = [{lo}, {hi}] is invalid: the first value must be below the second")
    if not d.rsd_travel_y[0] <= 0.0 <= d.rsd_travel_y[1] or not d.rsd_travel_x[0] <= 0.0 <= d.rsd_travel_x[1]:
        raise ParameterError(f"{src}: the RSD travel must contain its home position (0, 0)")
    if d.hangar_back_x <= d.hangar_door_x:
        raise ParameterError(f"{src}: hangar_back_x = {d.hangar_back_x} must lie beyond hangar_door_x = "
                             f"{d.hangar_door_x}")
    for name in ("friction", "rolling_resistance", "rsd_max_force", "float_time_constant", "gravity"):
        v = getattr(d, name)
        if not (math.isfinite(v) and v >= 0):
            raise ParameterError(f"{src}: {name} = {v!r} is invalid: must be zero or positive")


def load_deck(name_or_path: str | Path = "frigate") -> Deck:
    """Deck from a packaged name ("frigate") or a .toml path."""
    data, source = read_toml("decks", name_or_path)
    return parse_deck(data, source)
