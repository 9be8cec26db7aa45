"""Deck, RSD and environment parameters: the frozen `Deck` dataclass, its TOML parser and checks (SI, deck
frame: x toward the hangar, y to port)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from .. import free_region
from .schema import REQUIRED, ParameterError, check_section, read_toml

MAX_WIND_SPEED = 60.0
"""m/s (about 117 kn): the largest mean wind, and ship speed, accepted anywhere (scenario files, conditions,
reset options, deck files); far beyond any deck-handling limit, well inside what the model integrates."""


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
    motion_centre: tuple[float, float, float]  # the ship's motion centre, deck frame, m (ship_motion.py)
    ship_length: float  # waterline length, m: these ship particulars feed the parametric RAOs (an estimate)
    ship_beam: float
    ship_draught: float
    heave_period: float  # natural periods, s, and damping ratios
    heave_damping: float
    pitch_period: float
    pitch_damping: float
    roll_period: float
    roll_damping: float
    roll_slope_factor: float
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
    hangar_shelter: bool = True  # the wind fades across the hangar door (aero.hangar_shelter)
    ship_motion: Any = None  # a ship_motion.ShipMotion, or None: the ship holds still (or the legacy deck motion)
    source: str = field(default="", compare=False)

    @property
    def ship_particulars(self) -> Any:
        """The ship as the response amplitude operators read it (ship_motion.ShipParticulars)."""
        from ..ship_motion import ShipParticulars

        return ShipParticulars(self.ship_length, self.ship_beam, self.ship_draught, self.heave_period,
                               self.heave_damping, self.pitch_period, self.pitch_damping, self.roll_period,
                               self.roll_damping, self.roll_slope_factor)

    def replace(self, **changes: Any) -> Deck:
        new = replace(self, **changes)
        validate_deck(new)
        return new

    def contains(self, x: float, y: float) -> bool:
        """True if the point (deck frame, m) lies in the free region: on the deck or in the hangar."""
        return bool(free_region.contains(x, y, self.deck_x[0], self.deck_y[0], self.deck_y[1], self.hangar_door_x,
                                         self.hangar_back_x, self.hangar_width / 2))

    def region_text(self) -> str:
        """The free region in words, for error messages."""
        return (f"the deck x in [{self.deck_x[0]}, {self.hangar_door_x}], y in [{self.deck_y[0]}, {self.deck_y[1]}], "
                f"or the hangar x in ({self.hangar_door_x}, {self.hangar_back_x}], |y| <= {self.hangar_width / 2}")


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
_SHIP = {
    "velocity": ("vec2", (0.0, 0.0)),
    "motion_centre": ("vec3", (40.0, 0.0, -6.0)),
    "length": ("positive", 125.0),
    "beam": ("positive", 14.5),
    "draught": ("positive", 4.5),
    "heave_period": ("positive", 6.5),
    "heave_damping": ("nonnegative", 0.3),
    "pitch_period": ("positive", 6.0),
    "pitch_damping": ("nonnegative", 0.3),
    "roll_period": ("positive", 10.0),
    "roll_damping": ("nonnegative", 0.15),
    "roll_slope_factor": ("nonnegative", 1.0),
}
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
    "hangar_shelter": ("bool", True),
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
        motion_centre=ship["motion_centre"],
        ship_length=ship["length"],
        ship_beam=ship["beam"],
        ship_draught=ship["draught"],
        heave_period=ship["heave_period"],
        heave_damping=ship["heave_damping"],
        pitch_period=ship["pitch_period"],
        pitch_damping=ship["pitch_damping"],
        roll_period=ship["roll_period"],
        roll_damping=ship["roll_damping"],
        roll_slope_factor=ship["roll_slope_factor"],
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
        hangar_shelter=geo["hangar_shelter"],
        source=source,
    )
    validate_deck(deck)
    return deck


SIDE_LOAD_ROLLING = ("none", "axle", "quadratic")
"""The side-load rolling-resistance models (layout.SIDE_LOAD_MODELS, in the same order)."""

FILE_KEYS = {
    "rsd_travel_x": "rsd.travel_x", "rsd_travel_y": "rsd.travel_y", "deck_x": "geometry.deck_x",
    "deck_y": "geometry.deck_y", "friction": "surface.friction", "friction_wet": "surface.friction_wet",
    "rolling_resistance": "surface.rolling_resistance", "rolling_breakaway": "surface.rolling_breakaway",
    "rolling_damping_time": "surface.rolling_damping_time", "side_load_coefficient": "surface.side_load_coefficient",
    "axle_friction": "surface.axle_friction", "axle_radius": "surface.axle_radius", "air_density": "air.density",
    "gravity": "air.gravity", "rsd_max_force": "rsd.max_force", "float_time_constant": "rsd.float_time_constant",
}
"""A Deck field -> the key of the deck file that sets it, for the checks' messages."""


def validate_deck(d: Deck) -> None:
    """Physical checks beyond the types: ordered ranges, the RSD home on its track, a hangar that fits the
    deck, positive friction (the tire side-force ratio divides by it), the stow pose inside the free region."""
    src = d.source or "<deck>"
    if d.side_load_rolling not in SIDE_LOAD_ROLLING:
        raise ParameterError(f"{src}: surface.side_load_rolling = {d.side_load_rolling!r} is invalid: allowed "
                             f"{list(SIDE_LOAD_ROLLING)}")
    for name in ("rsd_travel_x", "rsd_travel_y", "deck_x", "deck_y"):
        lo, hi = getattr(d, name)
        if not lo < hi:
            raise ParameterError(f"{src}: {FILE_KEYS[name]} = [{lo}, {hi}] is invalid: the first value must be below "
                                 "the second")
    if not d.rsd_travel_y[0] <= 0.0 <= d.rsd_travel_y[1] or not d.rsd_travel_x[0] <= 0.0 <= d.rsd_travel_x[1]:
        raise ParameterError(f"{src}: the RSD travel must contain its home position (0, 0)")
    if d.hangar_back_x <= d.hangar_door_x:
        raise ParameterError(f"{src}: hangar_back_x = {d.hangar_back_x} must lie beyond hangar_door_x = "
                             f"{d.hangar_door_x}")
    if not d.deck_x[0] < d.hangar_door_x <= d.deck_x[1]:
        raise ParameterError(f"{src}: geometry.hangar_door_x = {d.hangar_door_x} is invalid: the hangar face must lie "
                             f"on the deck, deck_x[0] < hangar_door_x <= deck_x[1] (deck_x = {list(d.deck_x)})")
    if not (d.deck_y[0] < -d.hangar_door_width / 2 and d.hangar_door_width / 2 < d.deck_y[1]):
        raise ParameterError(f"{src}: geometry.hangar_door_width = {d.hangar_door_width} is invalid: the door (centred "
                             f"on y = 0) must fit between the deck edges deck_y = {list(d.deck_y)}")
    if d.hangar_door_width > d.hangar_width:
        raise ParameterError(f"{src}: geometry.hangar_door_width = {d.hangar_door_width} is invalid: at most "
                             f"hangar_width = {d.hangar_width}")
    for name in ("friction", "friction_wet", "rolling_breakaway", "axle_radius", "rsd_max_force",
                 "float_time_constant", "gravity"):
        v = getattr(d, name)
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ParameterError(f"{src}: {FILE_KEYS[name]} = {v!r} is invalid: must be positive (the model divides by "
                                 "it)")
    for name in ("rolling_resistance", "rolling_damping_time", "axle_friction", "side_load_coefficient", "air_density"):
        v = getattr(d, name)
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise ParameterError(f"{src}: {FILE_KEYS[name]} = {v!r} is invalid: must be zero or positive")
    if not math.hypot(*d.ship_velocity) <= MAX_WIND_SPEED:
        raise ParameterError(f"{src}: ship.velocity = {list(d.ship_velocity)} is invalid: at most {MAX_WIND_SPEED} m/s")
    for name in ("roll_amplitude", "pitch_amplitude"):
        amplitudes = getattr(d, name)
        if not all(math.isfinite(a) and abs(a) < math.pi / 2 for a in amplitudes):
            raise ParameterError(f"{src}: deck_motion.{name}_deg = {[math.degrees(a) for a in amplitudes]} is invalid: "
                                 "amplitudes must lie strictly between -90 and 90 deg")
    if not all(math.isfinite(v) and abs(v) <= 1e3 for v in d.motion_centre):
        raise ParameterError(f"{src}: ship.motion_centre = {list(d.motion_centre)} is invalid: finite, within 1000 m "
                             "of the deck origin")
    if d.ship_motion is not None and d.deck_motion:
        raise ParameterError(f"{src}: ship motion and the legacy deck_motion exclude each other: give one")
    x, y, heading = d.stow_pose
    if not (all(math.isfinite(v) for v in d.stow_pose) and d.contains(x, y)):
        raise ParameterError(f"{src}: geometry.stow_pose = [{x}, {y}, {math.degrees(heading)}] is invalid: the c.m. "
                             f"must lie inside the free region ({d.region_text()})")


def load_deck(name_or_path: str | Path = "frigate") -> Deck:
    """Deck from a packaged name ("frigate") or a .toml path."""
    data, source = read_toml("decks", name_or_path)
    return parse_deck(data, source)
