"""The `info` of a step, built in one compiled pass: every numeric entry of every env written into one
preallocated float row per env (from the plant's readout and pose, and the task core's success, failure,
cost and reward buffers), then handed out as fresh arrays (the vector env) or Python scalars (the single
env). The keys and values are those documented in docs/environments.md ("Episode End", "Rewards").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model._jit import jit
from . import quantities as Q

SCALARS = ("time", "x", "y", "heading", "castor_angle", "castor_mode", "castor_locked", "float")
"""The first columns, in order; then rsd_position (2), probe_force (2), probe_force_helicopter (2),
probe_force_magnitude, peak_probe_force, the tires' side-force ratios and sliding flags, lock_side_load,
travel_limit_hit, lock_overload, hangar_clearance, wind_speed, is_success, the failure code, cost,
episode_cost, then each cost term and each reward term."""
BOOLEAN = ("castor_locked", "float", "tire_sliding", "travel_limit_hit", "lock_overload", "is_success")
INTEGER = ("castor_mode",)


@dataclass(frozen=True)
class InfoLayout:
    """Where each info entry lies in the row: name -> (first column, width; width 0 for a scalar)."""

    columns: dict[str, tuple[int, int]]
    size: int

    @classmethod
    def of(cls, n_tires: int, cost_names: tuple[str, ...], reward_names: tuple[str, ...]) -> InfoLayout:
        entries: list[tuple[str, int]] = [(name, 0) for name in SCALARS]
        entries += [("rsd_position", 2), ("probe_force", 2), ("probe_force_helicopter", 2),
                    ("probe_force_magnitude", 0), ("peak_probe_force", 0), ("tire_side_force_ratio", n_tires),
                    ("tire_sliding", n_tires), ("lock_side_load", 0), ("travel_limit_hit", 0), ("lock_overload", 0),
                    ("hangar_clearance", 0), ("wind_speed", 0), ("is_success", 0), ("failure", 0), ("cost", 0),
                    ("episode_cost", 0)]
        entries += [(f"cost_{n}", 0) for n in cost_names] + [(f"reward_{n}", 0) for n in reward_names]
        columns, k = {}, 0
        for name, width in entries:
            columns[name] = (k, width)
            k += max(width, 1)
        return cls(columns, k)


@jit
def fill_info(readout, pose, success, failure, cost_terms, reward_terms, episode_cost, n_tires, env_ids, rows):
    """Rows env_ids of `rows` (InfoLayout's order) from the plant's readout and pose (x, y, heading, castor
    angle, as integrated: not wrapped) and the task core's buffers."""
    for i in env_ids:
        r = readout[i]
        row = rows[i]
        row[0] = r[Q.TIME]
        for k in range(4):
            row[1 + k] = pose[i, k]
        row[5] = r[Q.CASTOR_MODE]
        row[6] = r[Q.CASTOR_LOCKED]
        row[7] = r[Q.FLOAT]
        row[8] = r[Q.CLAW_X]
        row[9] = r[Q.CLAW_Y]
        row[10] = r[Q.PROBE_FX]
        row[11] = r[Q.PROBE_FY]
        row[12] = r[Q.PROBE_FX_H]
        row[13] = r[Q.PROBE_FY_H]
        row[14] = r[Q.PROBE_FORCE]
        row[15] = r[Q.PEAK_PROBE_FORCE]
        c = 16
        for k in range(n_tires):
            row[c + k] = abs(r[Q.SIDE_FORCE_RATIO + k])
            row[c + n_tires + k] = r[Q.SLIDING + k]
        c += 2 * n_tires
        row[c] = r[Q.LOCK_SIDE_LOAD]
        row[c + 1] = r[Q.TRAVEL_LIMIT_HIT]
        row[c + 2] = r[Q.LOCK_OVERLOAD]
        row[c + 3] = r[Q.CLEARANCE]
        row[c + 4] = np.hypot(r[Q.WIND_X_H], r[Q.WIND_Y_H])
        row[c + 5] = 1.0 if success[i] else 0.0
        row[c + 6] = failure[i]
        total = 0.0
        for k in range(cost_terms.shape[1]):
            total += cost_terms[i, k]
        row[c + 7] = total
        row[c + 8] = episode_cost[i]
        c += 9
        for k in range(cost_terms.shape[1]):
            row[c + k] = cost_terms[i, k]
        c += cost_terms.shape[1]
        for k in range(reward_terms.shape[1]):
            row[c + k] = reward_terms[i, k]


def vector_info(layout: InfoLayout, rows: np.ndarray, ids: Any, failure_names: np.ndarray,
                conditions: np.ndarray) -> dict[str, np.ndarray]:
    """Fresh (len(ids), ...) arrays of every entry (the vector env's info)."""
    out: dict[str, np.ndarray] = {}
    block = rows[ids]
    for name, (k, width) in layout.columns.items():
        if name == "is_success":
            out["condition"] = conditions[ids].copy()
        if name == "failure":
            out[name] = failure_names[block[:, k].astype(np.int64)]
            continue
        column = block[:, k] if width == 0 else block[:, k:k + width]
        if name in BOOLEAN:
            out[name] = column > 0.5
        elif name in INTEGER:
            out[name] = column.astype(int)
        else:
            out[name] = column.copy()
    return out


def single_info(layout: InfoLayout, row: np.ndarray, failure_names: np.ndarray, condition: str) -> dict[str, Any]:
    """The entries of one env as Python scalars (arrays for the vector entries): the single env's info."""
    values = row.tolist()
    out: dict[str, Any] = {}
    for name, (k, width) in layout.columns.items():
        if name == "is_success":
            out["condition"] = condition
        if width:
            out[name] = np.array(values[k:k + width], dtype=bool if name in BOOLEAN else float)
        elif name == "failure":
            out[name] = str(failure_names[int(values[k])])
        elif name in BOOLEAN:
            out[name] = values[k] > 0.5
        elif name in INTEGER:
            out[name] = int(values[k])
        else:
            out[name] = values[k]
    return out
