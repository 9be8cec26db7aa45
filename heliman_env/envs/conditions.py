"""Benchmark conditions as data: the per-episode disturbances (wind and gusts, deck motion, domain
randomisation) named in heliman_env/data/conditions.toml (see its header for every key).

`load_conditions()` reads and checks a conditions file; `Condition.draw(rng)` draws one episode's
disturbances from an env's own generator in a fixed order, so a seed reproduces them. The wind and gust
model itself and the deck motion are the plant's (heliman_env/model/wind.py, deck_motion.py); this module
only holds their statistics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..model.params import MAX_WIND_SPEED, ParameterError, finite_number, read_toml, short_repr
from ..model.params.schema import parse_toml_text
from .disturbances import MAX_DELAY

RANDOMISATION_KEYS = ("friction", "rolling_resistance", "mass_scale", "cg_offset_x", "cg_offset_y")
"""In their draw order."""
RANGE_LIMITS: dict[str, tuple[float, float, bool]] = {
    # key: (low, high, low excluded): what each range may span. The randomised parameters are also checked
    # at their box's corners against the aircraft and deck files' own checks when an env is built.
    "wind_speed": (0.0, MAX_WIND_SPEED, False),
    "wind_direction_deg": (-360.0, 360.0, False),
    "gust_period_factor": (0.0, 100.0, True),
    "gust_amplitude_factor": (0.0, 10.0, False),
    "roll_amplitude_deg": (0.0, 89.0, False),
    "pitch_amplitude_deg": (0.0, 89.0, False),
    "roll_period_s": (0.0, 1e4, True),
    "pitch_period_s": (0.0, 1e4, True),
    "friction": (0.0, math.inf, True),
    "rolling_resistance": (0.0, math.inf, False),
    "mass_scale": (0.0, math.inf, True),
    "cg_offset_x": (-math.inf, math.inf, False),
    "cg_offset_y": (-math.inf, math.inf, False),
}
_RANGE_KEYS = ("wind_speed", "wind_direction_deg", "gust_period_factor", "gust_amplitude_factor",
               "roll_amplitude_deg", "roll_period_s", "pitch_amplitude_deg", "pitch_period_s")
_KEYS = ("description", "like", "mixture", "gust_periods_s", "gust_amplitude", "randomisation", "observation_noise",
         "actuation_delay_s", "ship_motion", *_RANGE_KEYS)
SHIP_SOURCES = ("spectrum", "sinusoids")
_SHIP_RANGES = {  # ship_motion keys: (low, high, low excluded) of each range
    "significant_wave_height_m": (0.0, 20.0, False), "peak_period_s": (0.0, 30.0, True),
    "wave_heading_deg": (-360.0, 360.0, False), "ship_speed_mps": (0.0, 20.0, False),
    "roll_amplitude_deg": (0.0, 45.0, False), "roll_period_s": (0.0, 1e4, True),
    "pitch_amplitude_deg": (0.0, 45.0, False), "pitch_period_s": (0.0, 1e4, True),
    "heave_amplitude_m": (0.0, 20.0, False), "heave_period_s": (0.0, 1e4, True),
}
_SHIP_KEYS = ("source", "sea_state", "components", "peak_enhancement", *_SHIP_RANGES)


@dataclass(frozen=True)
class ShipMotionSpec:
    """The statistics of a condition's ship motion (model/ship_motion.py), drawn per episode: from a sea
    (source "spectrum": a NATO sea state, or wave height and peak period ranges; the wave heading relative to
    the ship and the ship's speed) or from one sinusoid per degree of freedom (source "sinusoids")."""

    source: str
    ranges: dict[str, Range]
    components: int = 24
    peak_enhancement: float = 3.3

    def draw(self, rng: np.random.Generator, ship: Any, gravity: float) -> Any:
        """One episode's motion, from `rng` in a fixed order (the ranges as listed in _SHIP_RANGES, then the
        wave components' frequencies and phases)."""
        from ..model import ship_motion as S

        v = {k: rng.uniform(*self.ranges[k]) for k in _SHIP_RANGES if k in self.ranges}
        if self.source == "spectrum":
            return S.from_spectrum(ship, rng, significant_height=v["significant_wave_height_m"],
                                   peak_period=v["peak_period_s"], heading=math.radians(v.get("wave_heading_deg", 0)),
                                   speed=v.get("ship_speed_mps", 0.0), components=self.components,
                                   peak_enhancement=self.peak_enhancement, gravity=gravity)
        parts = {}
        for dof, unit in (("roll", "deg"), ("pitch", "deg"), ("heave", "m")):
            if f"{dof}_amplitude_{unit}" in v:
                amplitude = v[f"{dof}_amplitude_{unit}"]
                parts[dof] = ((math.radians(amplitude) if unit == "deg" else amplitude, v[f"{dof}_period_s"],
                               rng.uniform(-math.pi, math.pi)),)
        return S.from_sinusoids(**parts)


def parse_ship_motion(where: str, data: Any) -> ShipMotionSpec:
    from ..model.ship_motion import MAX_COMPONENTS, SEA_STATES

    if not isinstance(data, dict):
        raise ParameterError(f"{where}: ship_motion = {short_repr(data)}: expected a table")
    unknown = sorted(set(data) - set(_SHIP_KEYS), key=str)
    if unknown:
        raise ParameterError(f"{where}: unknown key ship_motion.{short_repr(unknown[0])}; allowed: "
                             f"{', '.join(_SHIP_KEYS)}")
    source = data.get("source")
    if source not in SHIP_SOURCES:
        raise ParameterError(f"{where}: ship_motion.source = {short_repr(source)}: allowed {list(SHIP_SOURCES)}")
    ranges: dict[str, Range] = {}
    for key, (low, high, open_low) in _SHIP_RANGES.items():
        if key in data:
            r = check_range(f"{where}: ship_motion.{key}", data[key])
            if r is not None and (r[0] < low or r[1] > high or (open_low and r[0] <= low)):
                raise ParameterError(f"{where}: ship_motion.{key} = {list(r)}: must lie in "
                                     f"{'(' if open_low else '['}{low:g}, {high:g}]")
            ranges[key] = r
    if "sea_state" in data:
        state = data["sea_state"]
        if isinstance(state, bool) or state not in SEA_STATES:
            raise ParameterError(f"{where}: ship_motion.sea_state = {short_repr(state)}: allowed {list(SEA_STATES)}")
        hs, tp = SEA_STATES[state]
        ranges.setdefault("significant_wave_height_m", (hs, hs))
        ranges.setdefault("peak_period_s", (tp, tp))
    components = data.get("components", 24)
    if isinstance(components, bool) or not isinstance(components, int) or not 1 <= components <= MAX_COMPONENTS:
        raise ParameterError(f"{where}: ship_motion.components = {short_repr(components)}: an integer 1 to "
                             f"{MAX_COMPONENTS}")
    gamma = data.get("peak_enhancement", 3.3)
    if finite_number(gamma) is None or not 1.0 <= gamma <= 10.0:
        raise ParameterError(f"{where}: ship_motion.peak_enhancement = {short_repr(gamma)}: a number in [1, 10]")
    if source == "spectrum":
        missing = [k for k in ("significant_wave_height_m", "peak_period_s") if k not in ranges]
        if missing:
            raise ParameterError(f"{where}: ship_motion (spectrum) needs sea_state or {', '.join(missing)}")
    else:
        for dof, unit in (("roll", "deg"), ("pitch", "deg"), ("heave", "m")):
            if (f"{dof}_amplitude_{unit}" in ranges) != (f"{dof}_period_s" in ranges):
                raise ParameterError(f"{where}: ship_motion.{dof}_amplitude_{unit} and {dof}_period_s go together")
        if not any(k.endswith("_period_s") and k != "peak_period_s" for k in ranges):
            raise ParameterError(f"{where}: ship_motion (sinusoids) needs at least one of roll, pitch, heave")
    return ShipMotionSpec(source, ranges, components, float(gamma))
Range = tuple[float, float]


@dataclass(frozen=True)
class Randomisation:
    """Domain-randomisation ranges (uniform, per episode); None leaves the nominal value."""

    mass_scale: Range | None = None
    cg_offset_x: Range | None = None  # m, c.m. forward of nominal
    cg_offset_y: Range | None = None
    friction: Range | None = None  # deck mu
    rolling_resistance: Range | None = None

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None, where: str = "randomisation") -> Randomisation:
        if data is not None and not isinstance(data, dict):
            raise ParameterError(f"{where} = {short_repr(data)}: expected a dict of (low, high) ranges, keys "
                                 f"{list(RANDOMISATION_KEYS)}")
        data = dict(data or {})
        unknown = sorted(set(data) - set(RANDOMISATION_KEYS), key=str)
        if unknown:
            raise ParameterError(f"{where} key {short_repr(unknown[0])}: allowed {list(RANDOMISATION_KEYS)}")
        return cls(**{k: check_range(f"{where} {k}", v, k) for k, v in data.items()})

    def checked(self, where: str = "randomisation") -> Randomisation:
        """These ranges, each checked (for a Randomisation made in code rather than from a dict or file)."""
        for f in fields(self):
            check_range(f"{where} {f.name}", getattr(self, f.name), f.name)
        return self

    def merged(self, other: Randomisation) -> Randomisation:
        """These ranges with every range that `other` sets replacing its own."""
        return Randomisation(**{f.name: getattr(other, f.name) if getattr(other, f.name) is not None
                                else getattr(self, f.name) for f in fields(self)})


def check_range(name: str, value: Any, key: str | None = None) -> Range | None:
    """A (low, high) pair of finite numbers with low <= high, or None; with `key`, also inside the key's
    RANGE_LIMITS. ParameterError naming `name` otherwise."""
    if value is None:
        return None
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != 2:
        raise ParameterError(f"{name} = {short_repr(value)}: expected a (low, high) pair of numbers")
    lo, hi = (finite_number(v) for v in value)
    if lo is None or hi is None or not lo <= hi:
        raise ParameterError(f"{name} = {short_repr(value)}: need finite numbers low <= high")
    if key is not None and key in RANGE_LIMITS:
        a, b, open_low = RANGE_LIMITS[key]
        if (lo <= a if open_low else lo < a) or hi > b:
            bracket = "(" if open_low else "["
            raise ParameterError(f"{name} = ({lo!r}, {hi!r}): must lie in {bracket}{a:g}, {b:g}]")
    return (lo, hi)


@dataclass(frozen=True)
class EpisodeDisturbance:
    """One episode's draw: the mean true wind (deck frame, m/s), its gusts (per sinusoid amplitude m/s,
    angular frequency rad/s, phases rad), the deck motion (None: level deck), the randomisation draws and
    the name of the condition drawn from (a mixture's component)."""

    wind: tuple[float, float] = (0.0, 0.0)
    gusts: tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...], tuple[float, ...]] | None = None
    deck_motion: dict[str, tuple[float, ...]] | None = None
    parameters: dict[str, float] = field(default_factory=dict)
    condition: str = ""
    ship_motion: Any = None  # a model.ship_motion.ShipMotion, or None


@dataclass(frozen=True)
class Condition:
    """A named benchmark condition (see heliman_env/data/conditions.toml)."""

    name: str
    description: str = ""
    mixture: tuple[Condition, ...] = ()
    wind_speed: Range | None = None
    wind_direction_deg: Range = (-180.0, 180.0)
    gust_periods_s: tuple[float, ...] = ()
    gust_period_factor: Range = (1.0, 1.0)
    gust_amplitude: float = 0.0
    gust_amplitude_factor: Range = (1.0, 1.0)
    roll_amplitude_deg: Range | None = None
    roll_period_s: Range = (10.0, 10.0)
    pitch_amplitude_deg: Range | None = None
    pitch_period_s: Range = (8.0, 8.0)
    randomisation: Randomisation = field(default_factory=Randomisation)
    observation_noise: dict[str, float] = field(default_factory=dict)  # SI std per observed quantity
    actuation_delay: float = 0.0  # s (a whole number of physics steps)
    ship_motion: ShipMotionSpec | None = None

    def draw(self, rng: np.random.Generator, randomisation: Randomisation | None = None, ship: Any = None,
             gravity: float = 9.81) -> EpisodeDisturbance:
        """One episode's disturbances from `rng` (the order of the file header); `randomisation` overrides the
        condition's own ranges key by key; `ship` (model.ship_motion.ShipParticulars) is needed by a ship
        motion drawn from a sea."""
        if self.mixture:
            component = self.mixture[min(int(rng.random() * len(self.mixture)), len(self.mixture) - 1)]
            return component.draw(rng, randomisation, ship, gravity)
        wind = (0.0, 0.0)
        gusts = None
        if self.wind_speed is not None:
            speed = rng.uniform(*self.wind_speed)
            direction = math.radians(rng.uniform(*self.wind_direction_deg)) if self.wind_direction_deg != (
                -180.0, 180.0) else rng.uniform(-math.pi, math.pi)
            wind = (speed * math.cos(direction), speed * math.sin(direction))
            if self.gust_periods_s:
                amp, freq, px, py = [], [], [], []
                for period in self.gust_periods_s:
                    amp.append(self.gust_amplitude * speed * rng.uniform(*self.gust_amplitude_factor))
                    freq.append(2.0 * math.pi / (period * rng.uniform(*self.gust_period_factor)))
                    px.append(rng.uniform(-math.pi, math.pi))
                    py.append(rng.uniform(-math.pi, math.pi))
                gusts = (tuple(amp), tuple(freq), tuple(px), tuple(py))
        motion = None
        if self.roll_amplitude_deg is not None or self.pitch_amplitude_deg is not None:
            roll = self.roll_amplitude_deg or (0.0, 0.0)
            pitch = self.pitch_amplitude_deg or (0.0, 0.0)
            motion = {
                "roll_amplitude": (math.radians(rng.uniform(*roll)),),
                "roll_frequency": (2 * math.pi / rng.uniform(*self.roll_period_s),),
                "roll_phase": (rng.uniform(-math.pi, math.pi),),
                "pitch_amplitude": (math.radians(rng.uniform(*pitch)),),
                "pitch_frequency": (2 * math.pi / rng.uniform(*self.pitch_period_s),),
                "pitch_phase": (rng.uniform(-math.pi, math.pi),),
            }
        r = self.randomisation if randomisation is None else self.randomisation.merged(randomisation)
        drawn = {k: rng.uniform(*getattr(r, k)) for k in RANDOMISATION_KEYS if getattr(r, k) is not None}
        ship_motion = self.ship_motion.draw(rng, ship, gravity) if self.ship_motion is not None else None
        return EpisodeDisturbance(wind, gusts, motion, drawn, self.name, ship_motion)

    @property
    def windy(self) -> bool:
        return self.wind_speed is not None or any(c.windy for c in self.mixture)


def _parse(name: str, data: dict[str, Any], raw: dict[str, Any], source: str, seen: tuple[str, ...]) -> Condition:
    where = f"{source}: [{name}]"
    if not isinstance(data, dict):
        raise ParameterError(f"{where} must be a table, got {short_repr(data)}")
    unknown = sorted(set(data) - set(_KEYS))
    if unknown:
        raise ParameterError(f"{where}: unknown key {short_repr(unknown[0])}; allowed: {', '.join(_KEYS)}")
    if "like" in data:
        base = data["like"]
        if not isinstance(base, str) or base not in raw or base in (*seen, name) or not isinstance(raw[base], dict):
            raise ParameterError(f"{where}: like = {short_repr(base)} names no other condition of the file (or a "
                                 "cycle)")
        merged = {k: v for k, v in raw[base].items() if k != "description"}
        merged.update({k: v for k, v in data.items() if k != "like"})
        if "like" in raw[base]:
            return _parse(name, {**merged, "like": raw[base]["like"]}, raw, source, (*seen, name))
        data = merged
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ParameterError(f"{where}: description = {short_repr(description)}: expected a string")
    kw: dict[str, Any] = {"name": name, "description": description}
    for key in _RANGE_KEYS:
        if key in data:
            kw[key] = check_range(f"{where}: {key}", data[key], key)
    if "gust_periods_s" in data:
        periods = data["gust_periods_s"]
        if (not isinstance(periods, list) or len(periods) > 3
                or not all(finite_number(p) is not None and p > 0 for p in periods)):
            raise ParameterError(f"{where}: gust_periods_s = {short_repr(periods)}: up to 3 positive finite periods, s")
        kw["gust_periods_s"] = tuple(float(p) for p in periods)
    if "gust_amplitude" in data:
        a = finite_number(data["gust_amplitude"])
        if a is None or not 0 <= a <= 1:
            raise ParameterError(f"{where}: gust_amplitude = {short_repr(data['gust_amplitude'])}: a fraction of the "
                                 "wind speed, in [0, 1]")
        kw["gust_amplitude"] = a
    if "randomisation" in data:
        kw["randomisation"] = Randomisation.from_dict(data["randomisation"], f"{where}: randomisation")
    if "observation_noise" in data:
        noise = data["observation_noise"]
        if not isinstance(noise, dict) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0
                for v in noise.values()):
            raise ParameterError(f"{where}: observation_noise = {noise!r}: a table of observed quantity = standard "
                                 "deviation >= 0 (SI units)")
        kw["observation_noise"] = {str(k): float(v) for k, v in noise.items()}
    if "actuation_delay_s" in data:
        delay = data["actuation_delay_s"]
        if isinstance(delay, bool) or not isinstance(delay, (int, float)) or not (
                finite_number(delay) is not None and 0 <= delay <= MAX_DELAY):
            raise ParameterError(f"{where}: actuation_delay_s = {short_repr(delay)}: a delay from 0 to {MAX_DELAY:g} s")
        kw["actuation_delay"] = float(delay)
    if "ship_motion" in data:
        if "roll_amplitude_deg" in data or "pitch_amplitude_deg" in data:
            raise ParameterError(f"{where}: ship_motion and the legacy roll/pitch keys (attitude only) exclude each "
                                 "other")
        kw["ship_motion"] = parse_ship_motion(where, data["ship_motion"])
    if "mixture" in data:
        names = data["mixture"]
        if (not isinstance(names, list) or not names
                or any(not isinstance(n, str) or n not in raw or n in (*seen, name) for n in names)):
            raise ParameterError(f"{where}: mixture = {short_repr(names)}: a list of other conditions of the file (no "
                                 "cycle)")
        kw["mixture"] = tuple(_parse(n, raw[n], raw, source, (*seen, name)) for n in names)
    return check_condition(Condition(**kw), where)


def check_condition(c: Condition, where: str | None = None) -> Condition:
    """A condition's ranges against RANGE_LIMITS, and its strongest gust: the mean wind plus its gusts at
    their largest must stay within MAX_WIND_SPEED. Returns the condition (ParameterError otherwise)."""
    where = where or f"condition {c.name!r}"
    for key in _RANGE_KEYS:
        check_range(f"{where}: {key}", getattr(c, key), key)
    c.randomisation.checked(f"{where}: randomisation")
    if c.wind_speed is not None:
        peak = c.wind_speed[1] * (1.0 + c.gust_amplitude * c.gust_amplitude_factor[1] * len(c.gust_periods_s))
        if not peak <= MAX_WIND_SPEED:
            raise ParameterError(f"{where}: the wind with its gusts reaches {peak:.4g} m/s (wind_speed up to "
                                 f"{c.wind_speed[1]:g} m/s, gust_amplitude {c.gust_amplitude:g} times up to "
                                 f"{c.gust_amplitude_factor[1]:g} for each of {len(c.gust_periods_s)} gust periods): "
                                 f"at most {MAX_WIND_SPEED:g} m/s")
    for component in c.mixture:
        check_condition(component, f"{where} (mixture {component.name!r})")
    return c


def leaf_conditions(c: Condition) -> list[Condition]:
    """The conditions an episode of `c` may draw from: itself, or every component of its mixture."""
    return [leaf for m in c.mixture for leaf in leaf_conditions(m)] if c.mixture else [c]


_PACKAGED: dict[str, Condition] | None = None


def load_conditions(path: str | Path | None = None) -> dict[str, Condition]:
    """The conditions of a TOML file (default: the packaged heliman_env/data/conditions.toml)."""
    global _PACKAGED
    if path is None:
        if _PACKAGED is None:
            text = (resources.files("heliman_env") / "data" / "conditions.toml").read_text(encoding="utf-8")
            _PACKAGED = _parse_file(parse_toml_text(text, "conditions.toml"), "conditions.toml")
        return dict(_PACKAGED)
    data, source = read_toml("conditions", path)
    return _parse_file(data, source)


def _parse_file(raw: dict[str, Any], source: str) -> dict[str, Condition]:
    if not raw:
        raise ParameterError(f"{source}: no condition: give at least one [NAME] table")
    try:
        return {name: _parse(name, data, raw, source, ()) for name, data in raw.items()}
    except RecursionError:
        raise ParameterError(f"{source}: like or mixture chains nested too deeply") from None


def get_condition(condition: str | Condition, conditions: dict[str, Condition] | None = None) -> Condition:
    """A condition by name (ValueError naming the allowed ones) or the Condition itself."""
    if isinstance(condition, Condition):
        return check_condition(condition)
    table = conditions if conditions is not None else load_conditions()
    if not isinstance(condition, str) or condition not in table:
        raise ParameterError(f"disturbance={short_repr(condition)}: allowed {list(table)}")
    return table[condition]
