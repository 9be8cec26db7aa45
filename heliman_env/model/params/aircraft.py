"""Aircraft parameters: the frozen `Aircraft` dataclass, its TOML parser and the physical checks.

Files are SI. The aircraft file may give airframe points in the manufacturer's frame instead
(`frame = "manufacturer"`: [fuselage station, buttline] in inches, station increasing aft, buttline
positive to starboard, with the c.m. station and buttline in [reference]); they are converted on load to
the helicopter frame (m from the c.m., x to the nose, y to port). Castor-assembly offsets are always
metres in the castor frame. Derived constants (static loads) are computed here once, not per step.
"""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..layout import MAX_LOCK_ANGLES, MAX_TIRES, N_STATIONS
from ..tire import TIRE_TYPES, SmileyHorneTire
from .schema import REQUIRED, ParameterError, check_section, read_toml, short_repr

INCH = 0.0254
STATIONS = ("main_left", "main_right", "tail")


@dataclass(frozen=True)
class TireMount:
    """One tire: its name, station, position (helicopter frame for mains, castor frame about the castor
    c.m. for tail tires), m, its Smiley-Horne description and lateral damping C_y, N s/m (Eq 31)."""

    name: str
    station: str
    position: tuple[float, float]
    tire: SmileyHorneTire
    lateral_damping: float

    @property
    def on_castor(self) -> bool:
        return self.station == "tail"


@dataclass(frozen=True)
class Aircraft:
    """Aircraft parameters, SI, helicopter frame (x to the nose, y to port, origin at the c.m.)."""

    name: str
    helicopter_mass: float
    helicopter_yaw_inertia: float
    castor_mass: float
    castor_yaw_inertia: float
    cm_height: float
    castor_pivot: tuple[float, float]  # R_B/H
    castor_cm_from_pivot: tuple[float, float]  # castor c.m. relative to B, castor frame (= -R_B/C)
    joint_friction: float  # mu_B
    kingpin_radius: float  # r_mu, m
    joint_friction_smoothing: float  # beta, s/rad
    joint_viscous_damping: float  # C_B, N s/m
    kingpin_inclination: float  # kappa, rad
    lock_angles: tuple[float, ...]  # rad
    lock_capture: float  # rad
    lock_side_load_limit: float  # N
    tires: tuple[TireMount, ...]
    probe_position: tuple[float, float]
    probe_soft_stiffness: tuple[float, float]  # N/m, deck x/y
    probe_clearance: tuple[float, float]  # m
    probe_stiffness: tuple[float, float]  # N/m
    probe_damping: tuple[float, float]  # N s/m
    drag_area: tuple[float, float]  # C_D A, m^2, helicopter x and y
    centre_of_pressure_x: tuple[float, float]
    centre_of_pressure_y: tuple[float, float]
    tail_probe_position: tuple[float, float]
    tail_probe_stiffness: float
    tail_probe_damping: float
    outline_length: float
    outline_width: float
    outline_nose: float  # nose ahead of the c.m., m
    source: str = field(default="", compare=False)

    @property
    def total_mass(self) -> float:
        return self.helicopter_mass + self.castor_mass

    @property
    def castor_trail(self) -> float:
        """Mean distance from the pivot back to the tail tires' axle, m (for the lock side load)."""
        tails = [t for t in self.tires if t.on_castor]
        cm = self.castor_cm_from_pivot
        return abs(sum(t.position[0] + cm[0] for t in tails) / max(len(tails), 1))

    def r_bc(self) -> tuple[float, float]:
        """R_B/C: the pivot relative to the castor c.m., castor frame, m."""
        return (-self.castor_cm_from_pivot[0], -self.castor_cm_from_pivot[1])

    def tire_position_in_helicopter_frame(self, tire: TireMount, castor_angle: float = 0.0) -> np.ndarray:
        """Contact point of a tire relative to the c.m., helicopter frame, at a castor angle (rad)."""
        if not tire.on_castor:
            return np.array(tire.position)
        c, s = math.cos(castor_angle), math.sin(castor_angle)
        rel = np.array(tire.position) + np.array(self.castor_cm_from_pivot)  # from the pivot
        return np.array(self.castor_pivot) + np.array([c * rel[0] - s * rel[1], s * rel[0] + c * rel[1]])

    def castor_cm_in_helicopter_frame(self) -> np.ndarray:
        return np.array(self.castor_pivot) + np.array(self.castor_cm_from_pivot)

    def station_load_coefficients(self) -> np.ndarray:
        """Quasi-static station loads per unit acceleration: rows (normal g_n, in-plane g_x, in-plane g_y),
        columns the stations (main left, main right, tail), kg; castor trailing (Section 4, deck motion).

        Vertical force and the two moment balances about the c.m. for the weights at the two bodies'
        c.m. and the in-plane gravity acting at the c.m. height."""
        positions = np.zeros((N_STATIONS, 2))
        for k, station in enumerate(STATIONS):
            pts = [self.tire_position_in_helicopter_frame(t) for t in self.tires if t.station == station]
            if not pts:
                raise ParameterError(f"{self.source}: no tire at station {station!r}; each of {STATIONS} needs one")
            positions[k] = np.mean(pts, axis=0)
        a = np.vstack([np.ones(3), positions[:, 0], positions[:, 1]])
        xc, yc = self.castor_cm_in_helicopter_frame()
        m, mc, h = self.total_mass, self.castor_mass, self.cm_height
        rhs = np.array([[m, mc * xc, mc * yc], [0.0, h * m, 0.0], [0.0, 0.0, h * m]]).T
        try:
            return np.linalg.solve(a, rhs).T
        except np.linalg.LinAlgError:
            raise ParameterError(f"{self.source}: the three gear stations are collinear: no static solution") from None

    def static_station_loads(self, gravity: float) -> np.ndarray:
        """Static vertical load at each station on a level deck, N."""
        return self.station_load_coefficients()[0] * gravity

    def static_tire_loads(self, gravity: float) -> np.ndarray:
        """Static vertical load of each tire on a level deck, N (a station's load shared equally)."""
        station = self.static_station_loads(gravity)
        counts = {s: sum(t.station == s for t in self.tires) for s in STATIONS}
        return np.array([station[STATIONS.index(t.station)] / counts[t.station] for t in self.tires])

    def with_cg_offset(self, dx: float, dy: float) -> Aircraft:
        """The aircraft with its c.m. moved by (dx, dy), helicopter frame, m (domain randomisation): every
        airframe point shifts by (-dx, -dy); castor-frame offsets are unchanged."""
        if dx == 0.0 and dy == 0.0:
            return self

        def sh(p: tuple[float, float]) -> tuple[float, float]:
            return (p[0] - dx, p[1] - dy)

        tires = tuple(t if t.on_castor else replace(t, position=sh(t.position)) for t in self.tires)
        return self.replace(
            castor_pivot=sh(self.castor_pivot), tires=tires, probe_position=sh(self.probe_position),
            centre_of_pressure_x=sh(self.centre_of_pressure_x), centre_of_pressure_y=sh(self.centre_of_pressure_y),
            tail_probe_position=sh(self.tail_probe_position), outline_nose=self.outline_nose - dx,
        )

    def replace(self, **changes: Any) -> Aircraft:
        """A copy with fields changed (domain randomisation); re-validated."""
        new = replace(self, **changes)
        validate_aircraft(new, gravity=9.81)
        return new


_AIRCRAFT_TOP = {"name": ("str", REQUIRED), "frame": ("str", "body"), "notes": ("str", "")}
_MASS = {
    "helicopter_mass": ("positive", REQUIRED),
    "helicopter_yaw_inertia": ("positive", REQUIRED),
    "castor_mass": ("positive", REQUIRED),
    "castor_yaw_inertia": ("positive", REQUIRED),
    "cm_height": ("nonnegative", 1.5),
}
_REFERENCE = {"cm_station": ("float", REQUIRED), "cm_buttline": ("float", 0.0)}
_CASTOR = {
    "pivot": ("vec2", REQUIRED),
    "cm_aft_of_pivot": ("nonnegative", REQUIRED),
    "joint_friction": ("nonnegative", 0.1),
    "kingpin_radius": ("positive", 0.05),
    "friction_smoothing": ("positive", 5.0),
    "viscous_damping": ("nonnegative", 0.0),
    "kingpin_inclination_deg": ("float", 0.0),
    "lock_angles_deg": ("list", (0.0,)),
    "lock_capture_deg": ("positive", 0.5),
    "lock_side_load_limit": ("positive", 1e9),
}
_TIRE_TYPE = {
    "width": ("positive", REQUIRED),
    "radius": ("positive", REQUIRED),
    "rated_pressure": ("positive", REQUIRED),
    "inflation_pressure": ("positive", REQUIRED),
    "smiley_horne_type": ("str", "VII"),
    "lateral_damping": ("nonnegative", 0.0),
}
_TIRE = {"name": ("str", REQUIRED), "station": ("str", REQUIRED), "position": ("vec2", REQUIRED),
         "type": ("str", REQUIRED)}
_PROBE = {
    "position": ("vec2", REQUIRED),
    "soft_stiffness": ("vec2+", REQUIRED),
    "clearance": ("vec2+", REQUIRED),
    "stiffness": ("vec2+", REQUIRED),
    "damping": ("vec2+", REQUIRED),
}
_DRAG = {
    "area_x": ("nonnegative", REQUIRED),
    "area_y": ("nonnegative", REQUIRED),
    "centre_of_pressure_x": ("vec2", (0.0, 0.0)),
    "centre_of_pressure_y": ("vec2", (0.0, 0.0)),
}
_TAIL_PROBE = {"position": ("vec2", (-3.0, 0.0)), "stiffness": ("nonnegative", 0.0),
               "damping": ("nonnegative", 0.0)}
_OUTLINE = {"length": ("positive", REQUIRED), "width": ("positive", REQUIRED),
            "nose_ahead_of_cm": ("float", REQUIRED)}
_AIRCRAFT_SECTIONS = ("mass", "reference", "castor", "tire_types", "tires", "probe", "drag", "tail_probe",
                      "outline")


def _airframe_point(frame: str, ref: dict[str, Any] | None, v: tuple[float, float]) -> tuple[float, float]:
    if frame == "body":
        return v
    assert ref is not None
    return ((ref["cm_station"] - v[0]) * INCH, (ref["cm_buttline"] - v[1]) * INCH)


def parse_aircraft(data: dict[str, Any], source: str = "<aircraft>", gravity: float = 9.81) -> Aircraft:
    """Aircraft from a parsed TOML table (see heliman_env/data/aircraft/sh60b.toml for every key)."""
    top = check_section(source, "", {k: v for k, v in data.items() if k not in _AIRCRAFT_SECTIONS},
                   {**_AIRCRAFT_TOP})
    unknown = sorted(set(data) - set(_AIRCRAFT_TOP) - set(_AIRCRAFT_SECTIONS))
    if unknown:
        raise ParameterError(f"{source}: unknown section {unknown[0]!r}; allowed: {', '.join(_AIRCRAFT_SECTIONS)}")
    frame = top["frame"]
    if frame not in ("body", "manufacturer"):
        raise ParameterError(f"{source}: frame = {frame!r} is invalid: allowed 'body' (m) or 'manufacturer' (in)")
    ref = check_section(source, "reference", data.get("reference", {}), _REFERENCE) if frame == "manufacturer" else None

    def need(name: str) -> Any:
        if name not in data:
            raise ParameterError(f"{source}: missing section [{name}]")
        return data[name]

    mass = check_section(source, "mass", need("mass"), _MASS)
    castor = check_section(source, "castor", need("castor"), _CASTOR)
    probe = check_section(source, "probe", need("probe"), _PROBE)
    drag = check_section(source, "drag", need("drag"), _DRAG)
    tail_probe = check_section(source, "tail_probe", data.get("tail_probe", {}), _TAIL_PROBE)
    outline = check_section(source, "outline", need("outline"), _OUTLINE)
    types_raw = need("tire_types")
    if not isinstance(types_raw, dict) or not types_raw:
        raise ParameterError(f"{source}: [tire_types] must hold at least one named tire type table")
    tire_types = {}
    for tname, traw in types_raw.items():
        t = check_section(source, f"tire_types.{tname}", traw, _TIRE_TYPE)
        if t["smiley_horne_type"] not in TIRE_TYPES:
            raise ParameterError(
                f"{source}: tire_types.{tname}.smiley_horne_type = {t['smiley_horne_type']!r} is invalid: "
                f"allowed {sorted(TIRE_TYPES)}"
            )
        tire_types[tname] = (
            SmileyHorneTire(t["width"], t["radius"], t["rated_pressure"], t["inflation_pressure"],
                            t["smiley_horne_type"]),
            t["lateral_damping"],
        )
    tires_raw = need("tires")
    if not isinstance(tires_raw, list) or not tires_raw:
        raise ParameterError(f"{source}: [[tires]] must list at least one tire per station")
    if len(tires_raw) > MAX_TIRES:
        raise ParameterError(f"{source}: {len(tires_raw)} tires given; at most {MAX_TIRES} (dual at each station)")
    cm_from_pivot = (-castor["cm_aft_of_pivot"], 0.0)
    mounts = []
    names: dict[str, int] = {}
    for k, traw in enumerate(tires_raw):
        t = check_section(source, f"tires[{k}]", traw, _TIRE)
        if not t["name"].isidentifier():
            raise ParameterError(f"{source}: tires[{k}].name = {short_repr(t['name'])} is invalid: a name of letters, "
                                 "digits and underscores (it names the history.csv columns <name>_fz, ...)")
        if t["name"] in names:
            raise ParameterError(f"{source}: tires[{k}].name = {t['name']!r} is the name of tires[{names[t['name']]}] "
                                 "too: every tire needs its own name (it names the history.csv columns)")
        names[t["name"]] = k
        if t["station"] not in STATIONS:
            raise ParameterError(
                f"{source}: tires[{k}].station = {t['station']!r} is invalid: allowed {list(STATIONS)}")
        if t["type"] not in tire_types:
            raise ParameterError(
                f"{source}: tires[{k}].type = {t['type']!r} is invalid: allowed {sorted(tire_types)}")
        if t["station"] == "tail":
            # Given about the pivot in the castor frame; stored about the castor c.m.
            pos = (t["position"][0] - cm_from_pivot[0], t["position"][1] - cm_from_pivot[1])
        else:
            pos = _airframe_point(frame, ref, t["position"])
        spec, damping = tire_types[t["type"]]
        mounts.append(TireMount(t["name"], t["station"], pos, spec, damping))
    locks = tuple(math.radians(a) for a in castor["lock_angles_deg"])
    if len(locks) > MAX_LOCK_ANGLES:
        raise ParameterError(
            f"{source}: castor.lock_angles_deg has {len(locks)} angles; at most {MAX_LOCK_ANGLES} allowed")
    aircraft = Aircraft(
        name=top["name"],
        helicopter_mass=mass["helicopter_mass"],
        helicopter_yaw_inertia=mass["helicopter_yaw_inertia"],
        castor_mass=mass["castor_mass"],
        castor_yaw_inertia=mass["castor_yaw_inertia"],
        cm_height=mass["cm_height"],
        castor_pivot=_airframe_point(frame, ref, castor["pivot"]),
        castor_cm_from_pivot=cm_from_pivot,
        joint_friction=castor["joint_friction"],
        kingpin_radius=castor["kingpin_radius"],
        joint_friction_smoothing=castor["friction_smoothing"],
        joint_viscous_damping=castor["viscous_damping"],
        kingpin_inclination=math.radians(castor["kingpin_inclination_deg"]),
        lock_angles=locks,
        lock_capture=math.radians(castor["lock_capture_deg"]),
        lock_side_load_limit=castor["lock_side_load_limit"],
        tires=tuple(mounts),
        probe_position=_airframe_point(frame, ref, probe["position"]),
        probe_soft_stiffness=probe["soft_stiffness"],
        probe_clearance=probe["clearance"],
        probe_stiffness=probe["stiffness"],
        probe_damping=probe["damping"],
        drag_area=(drag["area_x"], drag["area_y"]),
        centre_of_pressure_x=_airframe_point(frame, ref, drag["centre_of_pressure_x"]),
        centre_of_pressure_y=_airframe_point(frame, ref, drag["centre_of_pressure_y"]),
        tail_probe_position=_airframe_point(frame, ref, tail_probe["position"]),
        tail_probe_stiffness=tail_probe["stiffness"],
        tail_probe_damping=tail_probe["damping"],
        outline_length=outline["length"],
        outline_width=outline["width"],
        outline_nose=outline["nose_ahead_of_cm"],
        source=source,
    )
    validate_aircraft(aircraft, gravity)
    return aircraft


def validate_aircraft(a: Aircraft, gravity: float = 9.81) -> None:
    """Physical checks beyond the types: positive masses, a determinate gear, loads in the tire range."""
    src = a.source or "<aircraft>"
    for name in ("helicopter_mass", "helicopter_yaw_inertia", "castor_mass", "castor_yaw_inertia"):
        v = getattr(a, name)
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"{src}: mass.{name} = {v!r} is invalid: must be positive")
    seen = [t.name for t in a.tires]
    duplicates = sorted({n for n in seen if seen.count(n) > 1})
    if duplicates:
        raise ParameterError(f"{src}: tire name {duplicates[0]!r} is given to {seen.count(duplicates[0])} tires: every "
                             "tire needs its own name")
    if not 0.0 < a.outline_nose < a.outline_length:
        raise ParameterError(f"{src}: outline.nose_ahead_of_cm = {a.outline_nose!r} is invalid: the c.m. must lie "
                             f"inside the folded outline, 0 < nose_ahead_of_cm < outline.length = {a.outline_length!r}")
    if not abs(a.kingpin_inclination) < math.pi / 2:
        raise ParameterError(f"{src}: castor.kingpin_inclination_deg = {math.degrees(a.kingpin_inclination)!r} is "
                             "invalid: must lie strictly between -90 and 90")
    for name in ("probe_soft_stiffness", "probe_stiffness", "probe_damping", "probe_clearance"):
        v = getattr(a, name)
        if any(not (math.isfinite(c) and c > 0) for c in v):
            raise ParameterError(f"{src}: probe.{name.removeprefix('probe_')} = {v!r} is invalid: both components must "
                                 "be positive")
    if any(s < k for s, k in zip(a.probe_stiffness, a.probe_soft_stiffness)):
        raise ParameterError(f"{src}: probe.stiffness = {a.probe_stiffness} must not be below "
                             f"probe.soft_stiffness = {a.probe_soft_stiffness} (bilinear spring, Eq 32)")
    if not any(t.on_castor for t in a.tires):
        raise ParameterError(f"{src}: no tail tire: the castor assembly needs at least one")
    loads = a.static_tire_loads(gravity)
    for tire, load in zip(a.tires, loads):
        if not load > 0:  # also NaN, from a degenerate gear
            raise ParameterError(
                f"{src}: tire {tire.name!r} gets a static load of {load:.1f} N: the c.m. lies outside the "
                "support triangle of the gear; move the gear or the c.m. so that every station carries load")
        if not load <= tire.tire.max_load():
            raise ParameterError(
                f"{src}: tire {tire.name!r} static load {load:.0f} N is outside the Smiley-Horne range "
                f"(at most {tire.tire.max_load():.0f} N for this tire, d_z/2r <= 0.2)")
        state = tire.tire.at_load(float(load))
        if not all(math.isfinite(v) and v > 0 for v in astuple(state)):
            raise ParameterError(
                f"{src}: tire {tire.name!r} ({tire.tire.width} m x {tire.tire.radius} m at {load:.0f} N) gives "
                "non-finite or non-positive Smiley-Horne properties: check its width, radius and pressures")


def load_aircraft(name_or_path: str | Path = "sh60b") -> Aircraft:
    """Aircraft from a packaged name ("sh60b") or a .toml path."""
    data, source = read_toml("aircraft", name_or_path)
    return parse_aircraft(data, source)


