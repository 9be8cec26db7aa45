"""Directional stability of the towed aircraft (docs/model.md, "Stability of the towed aircraft").

For the eight ways to tow it (castor free or locked, towed forward or aft at 0.25 m/s, the probe held
laterally by the claw or floated) this study gives, side by side:

- the eigenvalues of the plant's own linearisation about the steady tow (heliman_env.model.linear:
  `trim`, `OperatingPoint.eigenvalues` on the tires' building branch; the largest real part is the
  divergence (> 0) or slowest decay (< 0) rate of the heading), and the same at the trim's corner, the
  central differences the LQR design uses;
- a hand quasi-static rate where one exists (heliman_env/sim/validation/hand.py, hand_towed_heading_rate:
  tires as steady cornering springs, no inertia, the held probe a lateral spring and damper; floated, the
  claw's pull along the deck turning with the heading);
- the rate measured on the full nonlinear plant, started from the steady tow with the heading 0.05 deg off:
  the slope of log|psi| over the window where it is linear (or, neutral, the heading change after 60 s).

Run from the repository root:  python -m benchmarks.stability   (writes docs/stability_table.md)
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from heliman_env.model import load_aircraft, load_deck
from heliman_env.model.linear import OperatingPoint, trim
from heliman_env.model.params import Deck
from heliman_env.sim.validation.hand import hand_towed_heading_rate

SPEED = 0.25  # m/s, the RSD's fore-aft speed
PERTURBATION = math.radians(0.05)  # rad of heading at the start of the measured runs
LONG_TRAVEL = (-3.0, 400.0)  # m: the study's RSD travel, so that slow modes can be followed for minutes


@dataclass
class Row:
    castor: str
    speed: float
    floated: bool
    eigenvalues: np.ndarray  # building branch, sorted by real part
    heading: complex  # the heading mode among them
    corner: complex  # the largest at the trim's corner (central differences)
    hand: float | None  # hand quasi-static rate, 1/s
    measured: float  # 1/s (nan if not measured)
    measured_how: str


def study_deck() -> Deck:
    """The frigate deck with a long RSD travel (an analytical setting: the modes outlast the real track)."""
    return load_deck().replace(rsd_travel_x=LONG_TRAVEL)


def heading_mode(op: OperatingPoint) -> complex:
    """The heading mode among the building branch's eigenvalues: of the slow ones (|s| < 0.5 /s), the one whose
    eigenvector moves the heading most (a floated tow's lateral translation, y and claw_y together, is an
    exactly neutral mode with no heading in it)."""
    a, names = op.state_matrix(branch="build")
    lam, vec = np.linalg.eig(a)
    k = names.index("psi")
    share = np.abs(vec[k]) / np.linalg.norm(vec, axis=0)
    share[np.abs(lam) >= 0.5] = -1.0
    return complex(lam[int(np.argmax(share))])


def measured_rate(op: OperatingPoint, expected: float) -> tuple[float, str]:
    """The heading's growth (> 0) or decay rate on the nonlinear plant from the steady tow with the heading
    PERTURBATION off, 1/s, and how it was read."""
    plant = op.plant(heading_offset=PERTURBATION)
    t_start = float(plant.time[0])
    if abs(expected) < 1e-4:  # neutral: how much the heading changes in 60 s
        plant.step(6000)
        change = (plant.q[0, 2] - PERTURBATION) / PERTURBATION
        return change / 60.0, f"heading x{1 + change:.4f} in 60 s"
    horizon = min(4.0 / abs(expected), 300.0)
    t, psi = [], []
    while plant.time[0] - t_start < horizon - 1e-9:
        plant.step(10)
        t.append(plant.time[0] - t_start)
        psi.append(plant.q[0, 2])
    t, psi = np.array(t), np.abs(np.array(psi))
    skip = min(10.0, 0.25 * horizon)  # the fast modes die out first
    sel = (t >= skip) & (psi > 0)
    rate = float(np.polyfit(t[sel], np.log(psi[sel]), 1)[0])
    return rate, f"slope of log abs(psi), {skip:.0f}-{horizon:.0f} s"


def locked_held_from(heading_deg: float, duration: float) -> tuple[float, float, float, float]:
    """Locked castor, probe held, the steady forward tow with the heading `heading_deg` off: (heading after
    `duration` s, deg; mean rate, 1/s; time the RSD force limit is first reached, s, or nan; mean rate until
    then, 1/s)."""
    op = trim(SPEED, load_aircraft(), study_deck(), castor="locked")
    plant = op.plant(heading_offset=math.radians(heading_deg))
    t_limit = math.nan
    rate_before = math.nan
    for k in range(round(duration / 0.1)):
        plant.step(10)
        if math.isnan(t_limit) and plant.force_limited[0]:
            t_limit = (k + 1) * 0.1
            rate_before = math.log(math.degrees(plant.q[0, 2]) / heading_deg) / t_limit
    final = math.degrees(plant.q[0, 2])
    return final, math.log(final / heading_deg) / duration, t_limit, rate_before


def rows() -> list[Row]:
    a, d = load_aircraft(), study_deck()
    out = []
    for castor in ("free", "locked"):
        for speed in (SPEED, -SPEED):
            for floated in (False, True):
                op = trim(speed, a, d, castor=castor, floated=floated)
                lam = op.eigenvalues(branch="build")
                mode = heading_mode(op)
                corner = op.eigenvalues(branch=None)[0]
                rate, how = measured_rate(op, mode.real)
                hand = None if (floated and castor == "free") else hand_towed_heading_rate(
                    a, d, speed, castor == "locked", floated)
                out.append(Row(castor, speed, floated, lam, mode, complex(corner), hand, rate, how))
    return out


def table(results: list[Row]) -> str:
    def c(z: complex) -> str:
        real = f"{z.real:+.1e}" if abs(z.real) < 1e-3 else f"{z.real:+.4f}"
        return real + (f" {z.imag:+.3f}j" if abs(z.imag) > 1e-9 else "")

    lines = ["| castor | tow | probe | largest eigenvalues, building branch (1/s) | heading mode | at the trim's "
             "corner | hand quasi-static | measured, nonlinear (0.05 deg start) | heading |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        lead = r.heading.real
        verdict = "neutral" if abs(lead) < 1e-4 else ("diverges" if lead > 0 else "converges")
        eig = ", ".join(c(z) for z in r.eigenvalues[:3])
        hand = f"{r.hand:+.2e}" if r.hand is not None and abs(r.hand) < 1e-3 else (
            f"{r.hand:+.4f}" if r.hand is not None else "-")
        measured = f"{r.measured:+.2e}" if abs(r.measured) < 1e-3 else f"{r.measured:+.4f}"
        lines.append(f"| {r.castor} | {'forward' if r.speed > 0 else 'aft'} | {'floated' if r.floated else 'held'} "
                     f"| {eig} | {c(r.heading)} | {c(r.corner)} | {hand} | {measured} ({r.measured_how}) "
                     f"| {verdict} |")
    return "\n".join(lines)


def main() -> int:
    results = rows()
    final, rate, t_limit, rate_before = locked_held_from(2.0, 90.0)
    text = (f"Heading modes of the aircraft towed straight at {SPEED} m/s (`python -m benchmarks.stability`; "
            "eigenvalues sorted by real part; the heading mode is the slow one whose eigenvector turns the heading "
            "most).\n\n" + table(results) + "\n\n"
            "Locked castor, probe held, the steady forward tow started 2 deg off its heading: "
            f"{final:.2f} deg after 90 s (mean rate {rate:.4f} /s); the RSD force limit (25 kN) is first reached "
            f"at {t_limit:.1f} s (mean rate until then {rate_before:.4f} /s), after which the yielding claw no "
            "longer holds the probe.\n")
    print(text)
    out = Path(__file__).resolve().parent.parent / "docs" / "stability_table.md"
    out.write_text("# Stability of the towed aircraft\n\n" + text)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
