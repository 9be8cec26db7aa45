"""The observation specification: declarative features (name, quantity, transform, scale, unit, meaning),
from which the observation kernel's index arrays, the docs tables and `decode_observation` are built.

Each feature is a transform of one task quantity (quantities.py): divided by a scale (a number, or a
per-env plant limit such as the RSD's force limit), its sine or cosine, a 0/1 flag, or a claw position
mapped over the RSD's travel to [-1, 1]. A task declares the tuple of feature names it observes (part of
its version: a new feature in the catalogue changes no task); per-tire features expand to one column per
tire. Observations are float32, never NaN or inf,
clipped to +-OBS_BOUND.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model._jit import jit
from . import quantities as Q

OBS_BOUND = 10.0
TRANSFORMS = ("scale", "sin", "cos", "travel_x", "travel_y", "flag")
SCALE, SIN, COS, TRAVEL_X, TRAVEL_Y, FLAG = range(len(TRANSFORMS))
PLANT_SCALES = ("rsd_max_force", "rsd_max_speed_x", "rsd_max_speed_y", "rsd_travel_length_x")


@dataclass(frozen=True)
class Feature:
    """One observation component: `transform` of task quantity `quantity` (see the module docstring)."""

    name: str
    quantity: str
    meaning: str
    unit: str
    transform: str = "scale"
    scale: float | str = 1.0  # divisor of the "scale" transform: a number or one of PLANT_SCALES
    per_tire: bool = False

    def __post_init__(self) -> None:
        if self.transform not in TRANSFORMS:
            raise ValueError(f"feature {self.name!r}: transform={self.transform!r}, allowed {list(TRANSFORMS)}")
        if isinstance(self.scale, str) and self.scale not in PLANT_SCALES:
            raise ValueError(f"feature {self.name!r}: scale={self.scale!r}, allowed a number or {list(PLANT_SCALES)}")
        if not isinstance(self.scale, str) and not (np.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f"feature {self.name!r}: scale={self.scale!r} must be a positive number")

    def scale_text(self) -> str:
        """The scaling as the docs table states it."""
        if self.transform in ("sin", "cos"):
            return "1"
        if self.transform == "flag":
            return "0/1"
        if self.transform.startswith("travel"):
            return "-1 .. 1 over the travel"
        if isinstance(self.scale, str):
            return {"rsd_max_force": "/ RSD max force", "rsd_max_speed_x": "/ RSD max speed x",
                    "rsd_max_speed_y": "/ RSD max speed y",
                    "rsd_travel_length_x": "/ RSD fore-aft travel (24 m on the frigate)"}[self.scale]
        return "1" if self.scale == 1.0 else f"/ {self.scale:g}"


FEATURES: tuple[Feature, ...] = (
    Feature("x_to_goal", "x_to_goal", "goal x minus c.m. x (deck)", "m", scale="rsd_travel_length_x"),
    Feature("probe_lateral", "probe_lateral", "probe y minus goal y (deck)", "m", scale=1.5),
    Feature("axle_lateral", "axle_lateral", "main-axle centre y minus goal y (deck)", "m", scale=1.5),
    Feature("sin_heading_error", "heading_error", "sin(heading - goal heading)", "-", "sin"),
    Feature("cos_heading_error", "heading_error", "cos(heading - goal heading)", "-", "cos"),
    Feature("forward_speed", "forward_speed", "c.m. velocity along the helicopter x axis", "m/s", scale=0.25),
    Feature("side_speed", "side_speed", "c.m. velocity along the helicopter y axis", "m/s", scale=0.1),
    Feature("yaw_rate", "yaw_rate", "heading rate", "rad/s", scale=0.05),
    Feature("sin_castor", "castor_angle", "sin(castor angle), 0 = trailing", "-", "sin"),
    Feature("cos_castor", "castor_angle", "cos(castor angle)", "-", "cos"),
    Feature("castor_rate", "castor_rate", "castor angle rate", "rad/s", scale=0.5),
    Feature("probe_deflection_x", "probe_dx", "claw minus probe, deck x", "m", scale=0.02),
    Feature("probe_deflection_y", "probe_dy", "claw minus probe, deck y", "m", scale=0.02),
    Feature("probe_force_x", "probe_fx_h", "probe force, helicopter x", "N", scale="rsd_max_force"),
    Feature("probe_force_y", "probe_fy_h", "probe force, helicopter y", "N", scale="rsd_max_force"),
    Feature("claw_vx", "claw_vx", "claw velocity, deck x", "m/s", scale="rsd_max_speed_x"),
    Feature("claw_vy", "claw_vy", "claw velocity, deck y", "m/s", scale="rsd_max_speed_y"),
    Feature("claw_x", "claw_x", "claw x within its travel", "m", "travel_x"),
    Feature("claw_y", "claw_y", "claw y within its travel", "m", "travel_y"),
    Feature("castor_locked", "castor_locked", "tail-wheel lock engaged", "-", "flag"),
    Feature("lock_armed", "lock_armed", "a lock is selected but not yet engaged", "-", "flag"),
    Feature("float_on", "float", "float engaged", "-", "flag"),
    Feature("wind_x", "wind_x_h", "apparent wind, helicopter x", "m/s", scale=20.0),
    Feature("wind_y", "wind_y_h", "apparent wind, helicopter y", "m/s", scale=20.0),
    Feature("clearance", "clearance", "signed clearance of the folded outline to deck edges and hangar", "m",
            scale=2.0),
    Feature("time", "elapsed", "elapsed time / the task's episode time", "-"),
    Feature("deck_roll", "roll", "deck roll", "rad", scale=0.1),
    Feature("deck_pitch", "pitch", "deck pitch", "rad", scale=0.1),
    Feature("hold", "hold", "steps the success condition has held / steps required", "-"),
    Feature("side_force", "side_force_ratio", "tire lateral force / (mu F_z), signed, one per tire", "-",
            per_tire=True),
    Feature("deck_force_x", "specific_force_x_h", "in-plane specific force of the moving deck at the c.m., "
            "helicopter x (gravity less the ship's acceleration)", "m/s^2"),
    Feature("deck_force_y", "specific_force_y_h", "in-plane specific force of the moving deck at the c.m., "
            "helicopter y", "m/s^2"),
    Feature("deck_force_z", "specific_force_z", "specific force normal to the deck / g (-1 on a still deck)", "-",
            scale=9.81),
    Feature("peak_force", "episode_peak_force_fraction", "the episode's largest probe force so far / the RSD "
            "force limit", "-"),
)
"""The feature catalogue."""

FEATURE_NAMES = tuple(f.name for f in FEATURES)

HANDLING_OBSERVATION_V1 = (
    "x_to_goal", "probe_lateral", "axle_lateral", "sin_heading_error", "cos_heading_error", "forward_speed",
    "side_speed", "yaw_rate", "sin_castor", "cos_castor", "castor_rate", "probe_deflection_x", "probe_deflection_y",
    "probe_force_x", "probe_force_y", "claw_vx", "claw_vy", "claw_x", "claw_y", "castor_locked", "lock_armed",
    "float_on", "wind_x", "wind_y", "clearance", "time", "deck_roll", "deck_pitch", "hold", "side_force",
)  # fmt: skip
"""The observation of the v1 tasks (Straighten-v1, Traverse-v1, Stow-v1): 29 features + one per tire."""

HANDLING_OBSERVATION_V2 = (*HANDLING_OBSERVATION_V1, "deck_force_x", "deck_force_y", "deck_force_z", "peak_force")
"""The observation of the v2 tasks: v1's, the moving deck's specific force at the c.m. (what an inertial
sensor on deck reads) and the episode's running peak probe force (which the v2 reward charges)."""
_BY_NAME = {f.name: f for f in FEATURES}


def feature(name: str) -> Feature:
    if name not in _BY_NAME:
        raise ValueError(f"unknown observation feature {name!r}: allowed {list(FEATURE_NAMES)}")
    return _BY_NAME[name]


class ObservationSpec:
    """The observation of one task on one aircraft: its columns, and the index and scale arrays of the
    compiled observation kernel."""

    def __init__(self, names: tuple[str, ...] | list[str], tire_names: tuple[str, ...] | list[str]) -> None:
        self.tire_names = tuple(tire_names)
        self.features = tuple(feature(n) for n in names)
        columns: list[tuple[str, Feature, str]] = []  # (column name, feature, quantity name)
        for f in self.features:
            if f.per_tire:
                columns += [(f"{f.name}_{t}", f, f"{f.quantity}_{t}") for t in self.tire_names]
            else:
                columns.append((f.name, f, f.quantity))
        self.columns = tuple(c[0] for c in columns)
        self._column_features = tuple(c[1] for c in columns)
        self.quantity_index = np.array([Q.index(c[2], self.tire_names) for c in columns], dtype=np.int64)
        self.transform = np.array([TRANSFORMS.index(c[1].transform) for c in columns], dtype=np.int64)
        self.size = len(columns)

    def index(self, column: str) -> int:
        if column not in self.columns:
            raise ValueError(f"observation column {column!r}: allowed {list(self.columns)}")
        return self.columns.index(column)

    def scale_arrays(self, plant: Any) -> tuple[np.ndarray, np.ndarray]:
        """Per-env (N, columns) arrays a, b of the kernel: the divisor of "scale" columns, the travel (a, b)
        of "travel" columns, from the plant's current parameter rows."""
        n = plant.num_envs
        a = np.ones((n, self.size))
        b = np.ones((n, self.size))
        travel = plant.rsd_travel
        limits = {"rsd_max_force": plant.rsd_max_force, "rsd_max_speed_x": plant.rsd_max_speed[:, 0],
                  "rsd_max_speed_y": plant.rsd_max_speed[:, 1],
                  "rsd_travel_length_x": travel[:, 0, 1] - travel[:, 0, 0]}
        for k, f in enumerate(self._column_features):
            if f.transform == "scale":
                a[:, k] = limits[f.scale] if isinstance(f.scale, str) else f.scale
            elif f.transform in ("travel_x", "travel_y"):
                axis = 0 if f.transform == "travel_x" else 1
                a[:, k] = travel[:, axis, 0]
                b[:, k] = travel[:, axis, 1]
        return a, b

    def decode(self, obs: np.ndarray, a: np.ndarray, b: np.ndarray) -> dict[str, np.ndarray]:
        """Task quantities (SI, (N,) arrays) recovered from observations (N, columns) with the scale arrays of
        the same envs: every scaled or flag column inverted, and angles from their sine and cosine."""
        o = np.asarray(obs, dtype=np.float64)
        out: dict[str, np.ndarray] = {}
        sines: dict[str, np.ndarray] = {}
        cosines: dict[str, np.ndarray] = {}
        for k, f in enumerate(self._column_features):
            quantity = f.quantity if not f.per_tire else f"{f.quantity}_{self.columns[k][len(f.name) + 1:]}"
            v = o[:, k]
            if f.transform == "scale":
                out[quantity] = v * a[:, k]
            elif f.transform in ("travel_x", "travel_y"):
                out[quantity] = a[:, k] + (v + 1) / 2 * (b[:, k] - a[:, k])
            elif f.transform == "flag":
                out[quantity] = v > 0.5
            elif f.transform == "sin":
                sines[quantity] = v
            else:
                cosines[quantity] = v
        for quantity in sines.keys() & cosines.keys():
            out[quantity] = np.arctan2(sines[quantity], cosines[quantity])
        return out

    def table_rows(self) -> list[tuple[str, str, str, str, str]]:
        """(index, name, meaning, unit, scale) rows for the docs, one row per feature (per-tire features as
        one row "k+t")."""
        rows = []
        k = 0
        for f in self.features:
            if f.per_tire:
                names = ", ".join(self.tire_names)
                rows.append((f"{k}+t", f"{f.name}_t", f"{f.meaning} ({names})", f.unit, f.scale_text()))
                k += len(self.tire_names)
            else:
                rows.append((str(k), f.name, f.meaning, f.unit, f.scale_text()))
                k += 1
        return rows


@jit
def observe(quantities, quantity_index, transform, a, b, env_ids, obs):
    """Rows env_ids of `obs` (float32): each column the transform of its task quantity, NaN or inf as 0,
    clipped to +-OBS_BOUND."""
    for i in env_ids:
        q = quantities[i]
        for k in range(quantity_index.shape[0]):
            v = q[quantity_index[k]]
            t = transform[k]
            if t == SCALE:
                v = v / a[i, k]
            elif t == SIN:
                v = math.sin(v)
            elif t == COS:
                v = math.cos(v)
            elif t == TRAVEL_X or t == TRAVEL_Y:
                v = 2.0 * (v - a[i, k]) / (b[i, k] - a[i, k]) - 1.0
            if not math.isfinite(v):
                v = 0.0
            obs[i, k] = min(max(v, -OBS_BOUND), OBS_BOUND)
