"""Control sources for the simulator (paper section II.B): a table file, the joystick profile of Fig 14,
and the command record/replay format.

A control table is CSV with a time column `t` (s, strictly increasing) and one column set:
- RSD velocities: `rsd_vx, rsd_vy` (m/s, deck frame) and optional buttons `float, steer`;
- joystick: `jx, jy` (-1..1, through the Fig 14 profile) and optional buttons `float_button, steer_button`;
- probe forces: `probe_fx, probe_fy` (N, deck frame, applied directly in place of the RSD).
Continuous columns are interpolated linearly (held at the end values outside the table); buttons are held
from one row to the next (zero-order hold). A `steer`/`steer_button` rising edge steps the castor mode
(free -> lock 1 -> ... -> free), as the real steer button does. Optional `tail_probe` (0/1, held; without
that column the scenario's initial.tail_probe holds throughout). Lines starting with '#' are comments; the
row numbers in error messages are the file's line numbers.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..envs.wrappers import JOYSTICK_DEADBAND, joystick_profile
from ..errors import HeliManInputError

TIME_TOLERANCE = 1e-9  # s: sampling times this close before a table row count as at the row
FORMS = {
    "rsd": (("rsd_vx", "rsd_vy"), ("float", "steer")),
    "joystick": (("jx", "jy"), ("float_button", "steer_button")),
    "probe_force": (("probe_fx", "probe_fy"), ()),
}
OPTIONAL_BUTTONS = ("tail_probe",)
MAX_TABLE_BYTES = 256 * 2**20
"""Largest control table read (256 MiB: 24 h of 0.1 s rows in any form fits many times)."""
PROBE_FORCE_FACTOR = 10.0
"""A probe-force table's forces are at most this many times the deck's RSD force limit (250 kN on the frigate,
about three times the aircraft's weight): beyond it a table is a typing error, not a study."""


def joystick_velocity(jx: ArrayLike, jy: ArrayLike, max_speed_x: ArrayLike, max_speed_y: ArrayLike,
                      deadband: float = JOYSTICK_DEADBAND) -> tuple[np.ndarray, np.ndarray]:
    """Claw velocity commanded by the joystick, m/s: the paper's Fig 14 profile (envs.wrappers.joystick_profile)
    times the RSD's speed limits (scalars or arrays; axes clipped to [-1, 1])."""
    vx, vy = joystick_profile(jx, jy, deadband)
    return vx * max_speed_x, vy * max_speed_y


class ControlTableError(HeliManInputError):
    """A control table is invalid; the message names the file, row, column and value."""


@dataclass(frozen=True)
class ControlCommand:
    """Commands for one control interval (deck frame, SI)."""

    mode: str  # "rsd" or "probe_force"
    vx: float = 0.0
    vy: float = 0.0
    float_on: bool = False
    steer: bool = False  # button state (a rising edge steps the castor mode)
    fx: float = 0.0
    fy: float = 0.0
    tail_probe: bool = False


class ControlTable:
    """A parsed control table: `command(t)` gives the command at time t, s."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise ControlTableError(f"control table {str(self.path)!r} does not exist")
        rows, lines = self._read_rows()
        if len(rows) < 2:
            raise ControlTableError(f"{self.path}: needs a header row and at least one data row")
        header = [h.strip() for h in rows[0]]
        if any(len(h) > 64 for h in header):
            raise ControlTableError(f"{self.path}: row {lines[0]}: a column name of more than 64 characters")
        if header[0] != "t":
            raise ControlTableError(f"{self.path}: the first column must be 't' (s), got {header[0]!r}")
        if len(set(header)) != len(header):
            raise ControlTableError(f"{self.path}: duplicate column names in {header}")
        form = next((f for f, (cont, _) in FORMS.items() if set(cont) <= set(header)), None)
        if form is None:
            raise ControlTableError(
                f"{self.path}: columns {header[1:]} match no control form; give t plus one of "
                + "; ".join(f"{', '.join(c + b)}" for c, b in FORMS.values()))
        continuous, buttons = FORMS[form]
        allowed = {"t", *continuous, *buttons, *OPTIONAL_BUTTONS}
        for name in header:
            if name not in allowed:
                raise ControlTableError(f"{self.path}: unknown column {name!r} for the {form} form; "
                                        f"allowed: {', '.join(sorted(allowed))}")
        data = np.zeros((len(rows) - 1, len(header)))
        for k, row in enumerate(rows[1:]):
            r = lines[k + 1]
            if len(row) != len(header):
                raise ControlTableError(f"{self.path}: row {r} has {len(row)} values, the header {len(header)}")
            for c, text in enumerate(row):
                try:
                    v = float(text) if len(text) <= 64 else math.nan
                except ValueError:
                    raise ControlTableError(f"{self.path}: row {r}, column {header[c]!r}: {text[:40]!r} is not a "
                                            "number") from None
                if not math.isfinite(v):
                    raise ControlTableError(f"{self.path}: row {r}, column {header[c]!r}: {text[:40]!r}: values must "
                                            "be finite numbers (at most 64 characters)")
                data[k, c] = v
        t = data[:, 0]
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            r = lines[bad[0] + 2]
            raise ControlTableError(f"{self.path}: row {r}, column 't': time must increase strictly: "
                                    f"t = {float(t[bad[0] + 1])!r} after {float(t[bad[0]])!r}")
        self.form = form
        self.columns = {name: data[:, k] for k, name in enumerate(header)}
        self.t = t
        self.continuous = continuous
        self.buttons = tuple(b for b in (*buttons, *OPTIONAL_BUTTONS) if b in self.columns)

    def _read_rows(self) -> tuple[list[list[str]], list[int]]:
        """The non-comment, non-blank rows with their line numbers in the file (comment lines start with '#'),
        so every error names the line a text editor shows. The file must be UTF-8 (a byte-order mark is
        allowed), each field at most csv.field_size_limit() characters."""
        try:
            size = self.path.stat().st_size
            if size > MAX_TABLE_BYTES:
                raise ControlTableError(f"{self.path}: {size} bytes: a control table is at most {MAX_TABLE_BYTES} "
                                        "bytes")
            rows, lines = [], []
            with open(self.path, newline="", encoding="utf-8-sig") as fh:
                reader = csv.reader(fh)
                try:
                    for r in reader:
                        if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#"):
                            rows.append(r)
                            lines.append(reader.line_num)
                except csv.Error as exc:
                    raise ControlTableError(f"{self.path}: row {reader.line_num}: not a CSV row: {exc} (a field is "
                                            f"at most {csv.field_size_limit()} characters, no NUL bytes)") from None
        except UnicodeDecodeError as exc:
            raise ControlTableError(f"{self.path}: not UTF-8 text (byte {exc.start}): control tables must be UTF-8 "
                                    "CSV") from None
        except OSError as exc:
            raise ControlTableError(f"{self.path}: cannot read the control table: {exc.strerror or exc}") from None
        return rows, lines

    def check_force_limit(self, rsd_max_force: float) -> None:
        """A probe-force table's forces must stay within PROBE_FORCE_FACTOR times the RSD force limit, N."""
        if self.form != "probe_force":
            return
        limit = PROBE_FORCE_FACTOR * rsd_max_force
        for name in ("probe_fx", "probe_fy"):
            values = self.columns[name]
            k = int(np.argmax(np.abs(values)))
            if abs(values[k]) > limit:
                raise ControlTableError(f"{self.path}: column {name!r}: {float(values[k])!r} N at t = "
                                        f"{float(self.t[k])!r} s is beyond {limit:g} N ({PROBE_FORCE_FACTOR:g} times "
                                        "the deck's RSD force limit)")

    @property
    def end_time(self) -> float:
        return float(self.t[-1])

    def _held(self, name: str, t: float) -> float:
        # A row applies from its own time on; sample times within 1 ns before it (k * control_period in
        # floating point) count as at it, so a button never switches one control period late.
        k = int(np.searchsorted(self.t, t + TIME_TOLERANCE, side="right")) - 1
        return float(self.columns[name][max(k, 0)])

    def _interp(self, name: str, t: float) -> float:
        return float(np.interp(t, self.t, self.columns[name]))

    def command(self, t: float, max_speed: tuple[float, float] = (0.25, 0.10),
                tail_probe: bool = False) -> ControlCommand:
        """The command at time t, s; `max_speed` scales the joystick form (Fig 14); `tail_probe` is the
        engagement used when the table has no tail_probe column (the scenario's initial.tail_probe)."""
        tail = self._held("tail_probe", t) > 0.5 if "tail_probe" in self.columns else tail_probe
        if self.form == "probe_force":
            return ControlCommand("probe_force", fx=self._interp("probe_fx", t), fy=self._interp("probe_fy", t),
                                  tail_probe=tail)
        if self.form == "joystick":
            vx, vy = (float(v) for v in joystick_velocity(self._interp("jx", t), self._interp("jy", t), *max_speed))
            f = self._held("float_button", t) if "float_button" in self.columns else 0.0
            s = self._held("steer_button", t) if "steer_button" in self.columns else 0.0
        else:
            vx, vy = self._interp("rsd_vx", t), self._interp("rsd_vy", t)
            f = self._held("float", t) if "float" in self.columns else 0.0
            s = self._held("steer", t) if "steer" in self.columns else 0.0
        return ControlCommand("rsd", vx=vx, vy=vy, float_on=f > 0.5, steer=s > 0.5, tail_probe=tail)


def write_joystick_table(path: Path, times: list[float], jx: list[float], jy: list[float],
                         float_button: list[float], steer_button: list[float]) -> None:
    """Write recorded joystick inputs (one row per control step) in the table format; `repr` keeps every
    float exact, so a replay samples the very same values at the same times."""
    from ..io import atomic_file

    with atomic_file(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t", "jx", "jy", "float_button", "steer_button"])
        for row in zip(times, jx, jy, float_button, steer_button):
            w.writerow([repr(float(v)) for v in row])
