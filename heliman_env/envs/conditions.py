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

from ..model.params import ParameterError, read_toml
from ..model.params.schema import tomllib

RANDOMISATION_KEYS = ("friction", "rolling_resistance", "mass_scale", "cg_offset_x", "cg_offset_y")
"""In their draw order."""
_RANGE_KEYS = ("wind_speed", "wind_direction_deg", "gust_period_factor", "gust_amplitude_factor",
               "roll_amplitude_deg", "roll_period_s", "pitch_amplitude_deg", "pitch_period_s")
_KEYS = ("description", "like", "mixture", "gust_periods_s", "gust_amplitude", "randomisation", *_RANGE_KEYS)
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
        data = dict(data or {})
        unknown = sorted(set(data) - set(RANDOMISATION_KEYS))
        if unknown:
            raise ValueError(f"{where} key {unknown[0]!r}: allowed {list(RANDOMISATION_KEYS)}")
        return cls(**{k: check_range(f"{where} {k}", v) for k, v in data.items()})

    def merged(self, other: Randomisation) -> Randomisation:
        """These ranges with every range that `other` sets replacing its own."""
        return Randomisation(**{f.name: getattr(other, f.name) if getattr(other, f.name) is not None
                                else getattr(self, f.name) for f in fields(self)})


def check_range(name: str, value: Any) -> Range | None:
    """A (low, high) pair of finite numbers with low <= high, or None."""
    if value is None:
        return None
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r}: expected a (low, high) pair of numbers") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise ValueError(f"{name}=({lo}, {hi}): need finite low <= high")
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

    def draw(self, rng: np.random.Generator, randomisation: Randomisation | None = None) -> EpisodeDisturbance:
        """One episode's disturbances from `rng` (the order of the file header); `randomisation` overrides the
        condition's own ranges key by key."""
        if self.mixture:
            component = self.mixture[min(int(rng.random() * len(self.mixture)), len(self.mixture) - 1)]
            return component.draw(rng, randomisation)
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
        return EpisodeDisturbance(wind, gusts, motion, drawn, self.name)

    @property
    def windy(self) -> bool:
        return self.wind_speed is not None or any(c.windy for c in self.mixture)


def _parse(name: str, data: dict[str, Any], raw: dict[str, Any], source: str, seen: tuple[str, ...]) -> Condition:
    where = f"{source}: [{name}]"
    if not isinstance(data, dict):
        raise ParameterError(f"{where} must be a table")
    unknown = sorted(set(data) - set(_KEYS))
    if unknown:
        raise ParameterError(f"{where}: unknown key {unknown[0]!r}; allowed: {', '.join(_KEYS)}")
    if "like" in data:
        base = data["like"]
        if base not in raw or base in (*seen, name):
            raise ParameterError(f"{where}: like = {base!r} names no other condition of the file (or a cycle)")
        merged = {k: v for k, v in raw[base].items() if k != "description"}
        merged.update({k: v for k, v in data.items() if k != "like"})
        if "like" in raw[base]:
            return _parse(name, {**merged, "like": raw[base]["like"]}, raw, source, (*seen, name))
        data = merged
    kw: dict[str, Any] = {"name": name, "description": str(data.get("description", ""))}
    for key in _RANGE_KEYS:
        if key in data:
            try:
                kw[key] = check_range(key, data[key])
            except ValueError as exc:
                raise ParameterError(f"{where}: {exc}") from None
    if "gust_periods_s" in data:
        periods = data["gust_periods_s"]
        if (not isinstance(periods, list) or len(periods) > 3
                or not all(isinstance(p, (int, float)) and not isinstance(p, bool) and p > 0 for p in periods)):
            raise ParameterError(f"{where}: gust_periods_s = {periods!r}: up to 3 positive periods, s")
        kw["gust_periods_s"] = tuple(float(p) for p in periods)
    if "gust_amplitude" in data:
        a = data["gust_amplitude"]
        if isinstance(a, bool) or not isinstance(a, (int, float)) or not (math.isfinite(a) and a >= 0):
            raise ParameterError(f"{where}: gust_amplitude = {a!r}: a fraction >= 0 of the wind speed")
        kw["gust_amplitude"] = float(a)
    if "randomisation" in data:
        try:
            kw["randomisation"] = Randomisation.from_dict(data["randomisation"], "randomisation")
        except (ValueError, TypeError) as exc:
            raise ParameterError(f"{where}: {exc}") from None
    if "mixture" in data:
        names = data["mixture"]
        if not isinstance(names, list) or not names or any(n not in raw or n == name for n in names):
            raise ParameterError(f"{where}: mixture = {names!r}: a list of other conditions of the file")
        kw["mixture"] = tuple(_parse(n, raw[n], raw, source, (*seen, name)) for n in names)
    return Condition(**kw)


_PACKAGED: dict[str, Condition] | None = None


def load_conditions(path: str | Path | None = None) -> dict[str, Condition]:
    """The conditions of a TOML file (default: the packaged heliman_env/data/conditions.toml)."""
    global _PACKAGED
    if path is None:
        if _PACKAGED is None:
            text = (resources.files("heliman_env") / "data" / "conditions.toml").read_text()
            _PACKAGED = _parse_file(tomllib.loads(text), "conditions.toml")
        return dict(_PACKAGED)
    data, source = read_toml("conditions", path)
    return _parse_file(data, source)


def _parse_file(raw: dict[str, Any], source: str) -> dict[str, Condition]:
    return {name: _parse(name, data, raw, source, ()) for name, data in raw.items()}


def get_condition(condition: str | Condition, conditions: dict[str, Condition] | None = None) -> Condition:
    """A condition by name (ValueError naming the allowed ones) or the Condition itself."""
    if isinstance(condition, Condition):
        return condition
    table = conditions if conditions is not None else load_conditions()
    if condition not in table:
        raise ValueError(f"disturbance={condition!r}: allowed {list(table)}")
    return table[condition]
