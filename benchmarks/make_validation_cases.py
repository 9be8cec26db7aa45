"""Write the control tables of the paper's six full-scale validation cases (Linn and Langlois 2006, section
III.C) to heliman_env/data/validation/caseN.csv.

The measured inputs of the paper are not published, so each table is a synthetic input that follows the
paper's description of the test; the scenario files next to the tables (caseN.toml, written by hand) give
the initial state. Every table is in the RSD-velocity form (t, rsd_vx, rsd_vy, float), deck frame, m/s.

Piecewise-constant segments are written as two rows per segment (its start, and one control period before
the next segment starts), so that the commands sampled at the start of every control period (0.1 s) are
exactly the segment values. Case 3's quarter circle is a smooth profile sampled every 0.5 s and
interpolated linearly. The tables are committed; rerun this script only after changing a schedule:

    python benchmarks/make_validation_cases.py
"""

from __future__ import annotations

import math
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "heliman_env" / "data" / "validation"
PERIOD = 0.1  # s, the scenarios' control period

# Each segment: (start time s, rsd_vx m/s, rsd_vy m/s, float 0/1[, "ramp"]); the last entry is the end time.
# A segment is held until the next one starts; a "ramp" segment changes linearly into the next one.
CASES: dict[int, dict] = {
    1: {
        "title": "lateral stiffness: claw moved laterally back and forth, float at 60 s and 80 s",
        "segments": [
            (0.0, 0.0, 0.0, 0),
            (3.0, 0.0, 0.010, 0),  # to port 3.0 cm: lateral probe force builds
            (6.0, 0.0, 0.0, 0),
            (12.0, 0.0, -0.010, 0),  # back to starboard 6.0 cm: the force reverses
            (18.0, 0.0, 0.0, 0),
            (24.0, 0.0, 0.010, 0),  # to port 5.0 cm
            (29.0, 0.0, 0.0, 0),
            (36.0, 0.0, -0.010, 0),  # to starboard 4.0 cm
            (40.0, 0.0, 0.0, 0),
            (47.0, 0.0, 0.010, 0),  # to port 4.0 cm: the force left built up
            (51.0, 0.0, 0.0, 0),
            (60.0, 0.0, 0.0, 1),  # float: the built-up lateral force is dissipated
            (66.0, 0.0, 0.0, 0),
            (68.0, 0.0, -0.010, 0),  # claw to starboard 3.0 cm
            (71.0, 0.0, 0.0, 0),
            (80.0, 0.0, 0.0, 1),  # float again
            (86.0, 0.0, 0.0, 0),
            92.0,
        ],
    },
    2: {
        "title": "traversing while yawed 13 deg, castor locked, lateral float on",
        "segments": [
            (0.0, 0.0, 0.0, 1),
            (2.0, 0.25, 0.0, 1),  # tow toward the hangar 5 m: the aircraft rolls along its own heading
            (22.0, 0.0, 0.0, 1),
            (26.0, -0.25, 0.0, 1),  # and back 4 m
            (42.0, 0.0, 0.0, 1),
            46.0,
        ],
    },
    4: {
        "title": "yawing back to aligned from 90 deg with free float: fore-aft tow aft, float on",
        "segments": [
            (0.0, 0.0, 0.0, 1),
            (2.0, 0.0, 0.0, 1, "ramp"),  # ramp up over 3 s (0.083 m/s^2), as an operator eases the joystick
            (5.0, -0.25, 0.0, 1),  # tow aft: the main wheels swing round to trail the probe, the heading decays
            (53.0, 0.0, 0.0, 1),
            58.0,
        ],
    },
    5: {
        "title": "castor rotated by 180 deg: tow forward (castor trails), then reverse the tow, castor free",
        "segments": [
            (0.0, 0.0, 0.0, 0),
            (1.0, 0.25, 0.0, 0),  # forward 2.5 m: the castor, started at 10 deg, trails aft
            (11.0, 0.0, 0.0, 0),
            (13.0, -0.25, 0.0, 0),  # reversed 5 m: the castor swings round to trail forward (180 deg)
            (33.0, 0.0, 0.0, 0),
            38.0,
        ],
    },
    6: {
        "title": "traversing with initial lateral tire deflections and the tail probe engaged",
        "segments": [
            (0.0, 0.0, 0.0, 0),  # at rest: the deflected tires push against the probe and tail probe
            (3.0, 0.25, 0.0, 0),  # tow 7.5 m along the track: the deflections relax as the tires roll
            (33.0, 0.0, 0.0, 0),
            36.0,
        ],
    },
}

# Case 2 run without float (the paper's text does not say whether float was used; docs/validation.md): the
# claw steered along the aircraft's heading (13 deg to starboard: lateral speed -0.25 tan 13 deg), both axes
# ramped together over 2 s so that the claw's path keeps that direction; and the same with the path 1 deg off
# the heading (tan 12 deg), the mismatch an operator steering by eye can leave, which drags the tires sideways.
CASE2_HEADING = math.radians(13.0)


def case2_held_segments(path_angle: float) -> list:
    """Case 2's tow (toward the hangar and back) without float, the claw moving at `path_angle` to starboard."""
    vy = -0.25 * math.tan(path_angle)
    return [
        (0.0, 0.0, 0.0, 0),
        (2.0, 0.0, 0.0, 0, "ramp"),
        (4.0, 0.25, vy, 0),  # toward the hangar along the path: 4.5 m with the ramps
        (20.0, 0.25, vy, 0, "ramp"),
        (22.0, 0.0, 0.0, 0),
        (26.0, 0.0, 0.0, 0, "ramp"),
        (28.0, -0.25, -vy, 0),  # and back 3.5 m
        (40.0, -0.25, -vy, 0, "ramp"),
        (42.0, 0.0, 0.0, 0),
        46.0,
    ]


VARIANTS: dict[str, dict] = {
    "case2_held": {"case": 2, "title": "traversing while yawed 13 deg, castor locked, no float: the claw steered "
                   "along the heading", "segments": case2_held_segments(CASE2_HEADING)},
    "case2_misaligned": {"case": 2, "title": "traversing while yawed 13 deg, castor locked, no float: the claw's "
                         "path 1 deg off the heading",
                         "segments": case2_held_segments(CASE2_HEADING - math.radians(1.0))},
}

# Case 3: the probe driven round a quarter circle of radius R about the main-axle centre (1.5 m ahead of the
# c.m.; the probe is 0.1 m ahead of it, so R = 1.4 m), yawing the aircraft 90 deg to port. Probe velocity
# R w (sin phi, -cos phi) at phi = w (t - T0): its lateral part peaks at R w, kept under the RSD's
# 0.10 m/s lateral speed; the fore-aft part stays under 0.25 m/s.
CASE3_RADIUS = 1.4
CASE3_RATE = 0.095 / CASE3_RADIUS  # rad/s: peak lateral claw speed 0.095 m/s
CASE3_START = 1.0
CASE3_RAMP = 2.0  # s: the sweep rate ramps up (and down) over this time
CASE3_END_TIME = 32.0
CASE3_SAMPLE = 0.5


def _fmt(v: float) -> str:
    return f"{v:.6g}" if v != 0.0 else "0"


def segment_rows(segments: list) -> list[tuple[float, float, float, int]]:
    *segs, end = segments
    rows = []
    for k, (t0, vx, vy, fl, *ramp) in enumerate(segs):
        t1 = segs[k + 1][0] if k + 1 < len(segs) else end
        rows.append((t0, vx, vy, fl))
        last = round(t1 - PERIOD, 6)
        if last > t0 + 1e-9 and not ramp:
            rows.append((last, vx, vy, fl))
    rows.append((end, *segs[-1][1:4]))
    return rows


def case3_phase(tau: float) -> tuple[float, float]:
    """Angle phi (rad) swept round the quarter circle and its rate at time tau after the start: the rate
    ramps linearly up over CASE3_RAMP, holds CASE3_RATE, and ramps down again (no jerk on the castor)."""
    w, r = CASE3_RATE, CASE3_RAMP
    total = (math.pi / 2) / w + r
    if tau <= 0.0:
        return 0.0, 0.0
    if tau < r:
        return 0.5 * w * tau * tau / r, w * tau / r
    if tau <= total - r:
        return 0.5 * w * r + w * (tau - r), w
    if tau < total:
        left = total - tau
        return math.pi / 2 - 0.5 * w * left * left / r, w * left / r
    return math.pi / 2, 0.0


def case3_rows() -> list[tuple[float, float, float, int]]:
    duration = (math.pi / 2) / CASE3_RATE + CASE3_RAMP
    rows = [(0.0, 0.0, 0.0, 0), (CASE3_START - PERIOD, 0.0, 0.0, 0)]
    n = math.ceil(duration / CASE3_SAMPLE)
    for k in range(n + 1):
        tau = min(k * CASE3_SAMPLE, duration)
        phi, rate = case3_phase(tau)
        rows.append((CASE3_START + tau, CASE3_RADIUS * rate * math.sin(phi), -CASE3_RADIUS * rate * math.cos(phi), 0))
    rows.append((CASE3_END_TIME, 0.0, 0.0, 0))
    return rows


def write(name: str, case: int, title: str, rows: list, notes: list[str], out: Path = OUT) -> Path:
    """The control table `name`.csv of validation case `case`."""
    path = out / f"{name}.csv"
    lines = [f"# HeliMan validation case {case}: {title}",
             "# Synthetic input following Linn and Langlois (2006) section III.C; generated by",
             "# benchmarks/make_validation_cases.py. RSD claw velocity commands, deck frame (m/s), float 0/1.",
             *(f"# {n}" for n in notes),
             "t,rsd_vx,rsd_vy,float"]
    lines += [f"{_fmt(round(t, 6))},{_fmt(vx)},{_fmt(vy)},{fl}" for t, vx, vy, fl in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def main(out: Path = OUT) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for case, spec in CASES.items():
        print(write(f"case{case}", case, spec["title"], segment_rows(spec["segments"]), [], out))
    for name, spec in VARIANTS.items():
        print(write(name, spec["case"], spec["title"], segment_rows(spec["segments"]), [], out))
    print(write("case3", 3, "yawing 90 deg to port from aligned, castor free", case3_rows(),
                [f"Probe driven round a quarter circle of radius {CASE3_RADIUS} m about the main-axle centre: claw",
                 f"velocity R phi' (sin phi, -cos phi), phi' ramping over {CASE3_RAMP:g} s to {CASE3_RATE:.5f} rad/s "
                 "and back,", "sampled every 0.5 s and interpolated linearly."], out))


if __name__ == "__main__":
    main()
