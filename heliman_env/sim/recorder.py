"""Time-history recording of one env of a Plant (files are written through heliman_env/io.py).

Columns (SI; angles in rad, deck frame unless marked _h for the helicopter frame):
t, x, y, psi, castor, vx, vy, yaw_rate, castor_rate, rsd_x, rsd_y, rsd_vx, rsd_vy, probe_fx, probe_fy,
probe_fx_h, probe_fy_h, probe_dx, probe_dy, joint_fx, joint_fy, joint_moment, lock_side_load, drag_x_h,
drag_y_h, tail_probe_fy, castor_mode, castor_locked, float, force_limited, travel_limit_hit, then per tire
<name>_fz, <name>_fx, <name>_fy, <name>_dy, <name>_slip, <name>_sliding.

A recorder given a `path` streams every row to that CSV file as it is sampled (the run folder's
history.csv in its staging folder), so memory stays bounded for any duration; without one it keeps the
rows in memory (the validation cases, tests). Either way a row that is not finite is never recorded: the
recorder notes where the run went non-finite (`nonfinite`) and the run stops there.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import IO

import numpy as np

from ..io import write_csv
from ..model.plant import Plant

BASE_COLUMNS = (
    "t", "x", "y", "psi", "castor", "vx", "vy", "yaw_rate", "castor_rate", "rsd_x", "rsd_y", "rsd_vx", "rsd_vy",
    "probe_fx", "probe_fy", "probe_fx_h", "probe_fy_h", "probe_dx", "probe_dy", "joint_fx", "joint_fy",
    "joint_moment", "lock_side_load", "drag_x_h", "drag_y_h", "tail_probe_fy", "castor_mode", "castor_locked",
    "float", "force_limited", "travel_limit_hit",
)  # fmt: skip
TIRE_FIELDS = ("fz", "fx", "fy", "dy", "slip", "sliding")
PLOT_ROWS = 20_000
"""`to_arrays` of a streamed history reads back at most this many rows (evenly spaced, the last one always
included): enough for any plot, and bounded memory whatever the duration."""


def history_columns(plant: Plant) -> list[str]:
    return [*BASE_COLUMNS, *(f"{n}_{f}" for n in plant.tire_names for f in TIRE_FIELDS)]


def sample_row(plant: Plant, i: int = 0) -> list[float]:
    """One history row for env i at the plant's current state."""
    q, qd = plant.q[i], plant.qd[i]
    row = [
        plant.time[i], *q, *qd, *plant.claw_position[i], *plant.claw_velocity[i], *plant.probe_force[i],
        *plant.probe_force_helicopter[i], *plant.probe_deflection[i], *plant.joint_reaction[i],
        plant.joint_moment[i], plant.lock_side_load[i], *plant.drag_force[i], plant.tail_probe_force[i],
        plant.castor_mode[i], float(plant.castor_locked[i]), float(plant.float_engaged[i]),
        float(plant.force_limited[i]), float(plant.travel_limit_hit[i]),
    ]  # fmt: skip
    tires = np.stack([plant.tire_normal_load[i], plant.tire_longitudinal_force[i], plant.tire_lateral_force[i],
                      plant.tire_lateral_deflection[i], plant.tire_slip_angle[i],
                      plant.tire_sliding[i].astype(float)], axis=1)
    row.extend(tires.ravel().tolist())
    return row


class HistoryRecorder:
    """Samples history rows of env `env_index`; streams them to `path` (a CSV file, written as
    `heliman_env.io.write_csv` writes, bit for bit) or keeps them in memory (`rows`)."""

    def __init__(self, plant: Plant, env_index: int = 0, path: Path | None = None) -> None:
        self.plant = plant
        self.env_index = env_index
        self.columns = history_columns(plant)
        self.rows: list[list[float]] = []  # in memory only (no path)
        self.path = Path(path) if path is not None else None
        self.count = 0
        self.last: list[float] | None = None
        self.peak_probe_force = 0.0  # N, the largest |F_P| of the recorded rows (the summary's, at any duration)
        self.nonfinite: dict[str, object] | None = None  # where the run went non-finite, if it did
        self._force_columns = (self.columns.index("probe_fx"), self.columns.index("probe_fy"))
        self._fh: IO[str] | None = None
        self._writer = None
        if self.path is not None:
            self._fh = open(self.path, "w", newline="")  # closed by close(), once the run ends
            self._writer = csv.writer(self._fh)
            self._writer.writerow(self.columns)

    def state_is_finite(self) -> bool:
        """The plant's integrated state of the env is finite (checked every control period by the loop)."""
        return bool(self.plant.finite[self.env_index])

    def note_nonfinite(self, what: str) -> None:
        """Record the first place the run went non-finite: the time and what was not finite."""
        if self.nonfinite is None:
            t = float(self.plant.time[self.env_index])
            last = None if self.last is None else self.last[0]
            self.nonfinite = {"t": t, "what": what, "last_finite_row_t": last}

    def sample(self) -> bool:
        """Record the current row; False (and nothing recorded) if the state or any output is not finite."""
        if not self.state_is_finite():
            self.note_nonfinite("the integrated state")
            return False
        row = sample_row(self.plant, self.env_index)
        bad = [c for c, v in zip(self.columns, row) if not math.isfinite(v)]
        if bad:
            self.note_nonfinite(f"the output {bad[0]}" + (f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""))
            return False
        if self._writer is not None:
            self._writer.writerow([repr(float(v)) for v in row])
        else:
            self.rows.append(row)
        self.count += 1
        self.last = row
        fx, fy = self._force_columns
        self.peak_probe_force = max(self.peak_probe_force, math.hypot(row[fx], row[fy]))
        return True

    def close(self) -> None:
        """Flush and close the streamed file (no-op in memory)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None
            self._writer = None

    def to_arrays(self, max_rows: int | None = PLOT_ROWS) -> dict[str, np.ndarray]:
        """The history as a dict of columns: in memory, every row; streamed, the file read back, at most
        `max_rows` rows evenly spaced (the first and last always included; None: every row)."""
        if self.path is None:
            data = np.asarray(self.rows, dtype=float).reshape(-1, len(self.columns))
            return {c: data[:, k] for k, c in enumerate(self.columns)}
        if self._fh is not None:
            self._fh.flush()
        n = self.count
        keep = None
        if max_rows is not None and n > max_rows:
            keep = set(np.unique(np.linspace(0, n - 1, max_rows).round().astype(int)).tolist())
        data = np.empty((n if keep is None else len(keep), len(self.columns)))
        k = 0
        with open(self.path, newline="") as fh:
            reader = csv.reader(fh)
            next(reader)
            for j, row in enumerate(reader):
                if keep is None or j in keep:
                    data[k] = [float(v) for v in row]
                    k += 1
        return {c: data[:k, m] for m, c in enumerate(self.columns)}

    def write_csv(self, path: Path) -> None:
        """The recorded rows as a history.csv (heliman_env.io.write_csv); a streamed history is there already."""
        if self.path is not None:
            self.close()
            if Path(path) != self.path:
                raise ValueError(f"history streamed to {self.path}, not {path}")
            return
        write_csv(path, self.columns, self.rows)

    def __del__(self) -> None:
        self.close()
