"""Convergence of the HeliMan plant with the RK4 time step (docs/model.md, "Integration" and "Time-step
convergence study").

A 60 s validation-like deck-handling trajectory (yawed start, the claw moving laterally to straighten the
aircraft, float relief, a fore-aft traverse with float toggles and a lateral correction, then back along the
track with float; castor free throughout) is run at dt = 0.04, 0.02, 0.01, 0.005, 0.0025 s against a
reference at 0.00125 s. For each signal the relative error is

    e(dt) = max_t |s_dt(t) - s_ref(t)| / (max_t s_ref - min_t s_ref),

taken over the samples every 0.04 s (the coarsest step, so every run is sampled at its own step ends).
The observed order between successive steps is log2(e(dt) / e(dt/2)).

Run from the repository root:  python benchmarks/convergence.py
Writes docs/convergence_table.md and docs/img/convergence.png.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from heliman_env.model import Plant, load_aircraft, load_deck

DURATION = 60.0
SAMPLE = 0.04  # s: the coarsest step; every run is sampled at multiples of it
STEPS = (0.04, 0.02, 0.01, 0.005, 0.0025)
REFERENCE_STEP = 0.00125
SIGNALS = ("x", "y", "psi", "gamma", "probe_fx", "probe_fy")
LABELS = {"x": "x", "y": "y", "psi": "psi", "gamma": "gamma", "probe_fx": "F_P,x", "probe_fy": "F_P,y"}

# Input schedule: (start time s, RSD vx m/s, RSD vy m/s, float on). Times are multiples of SAMPLE, so
# every step size applies the same inputs over the same intervals.
SCHEDULE = (
    (0.0, 0.0, 0.0, False),  # settle on the tires: 10 deg yawed, castor at 20 deg
    (2.0, 0.0, 0.10, False),  # claw to port: yaws the aircraft about its main wheels toward the track
    (4.8, 0.0, 0.0, True),  # float: relieve the lateral probe and tire loads
    (8.0, 0.25, 0.0, False),  # traverse forward, claw held laterally
    (16.0, 0.25, 0.0, True),  # traverse forward with float
    (20.0, 0.0, 0.0, True),  # stop the claw
    (24.0, -0.25, 0.0, True),  # back along the track with float: the castor swings round to 180 deg
    (36.0, -0.25, -0.05, False),  # float off, lateral correction while backing
    (40.0, -0.25, 0.0, True),  # float again
    (44.0, 0.0, 0.0, True),  # stop the claw (inside its travel: no impact at a travel limit)
    (50.0, 0.0, 0.0, False),  # float off, rest
)
INITIAL = {"x": 0.0, "y": 0.0, "heading": math.radians(10.0), "castor_angle": math.radians(20.0),
           "castor_mode": 0}


def run_trajectory(dt: float, aircraft=None, deck=None, integrator: str = "rk4") -> dict[str, np.ndarray]:
    """The signals of the convergence trajectory at step dt with the named integrator (Plant's INTEGRATORS),
    sampled every SAMPLE s (first sample t = 0)."""
    aircraft = aircraft or load_aircraft("sh60b")
    deck = deck or load_deck("frigate")
    per_sample = SAMPLE / dt
    n_sub = round(per_sample)
    if abs(per_sample - n_sub) > 1e-9:
        raise ValueError(f"dt={dt} s must divide the sample interval {SAMPLE} s")
    plant = Plant(aircraft, deck, num_envs=1, dt=dt, integrator=integrator)
    plant.reset(**INITIAL)
    n_samples = round(DURATION / SAMPLE)
    starts = [round(t / SAMPLE) for t, *_ in SCHEDULE]
    out = {name: np.empty(n_samples + 1) for name in ("t", *SIGNALS)}

    def record(k: int) -> None:
        out["t"][k] = plant.time[0]
        q = plant.q[0]
        out["x"][k], out["y"][k], out["psi"][k], out["gamma"][k] = q
        out["probe_fx"][k], out["probe_fy"][k] = plant.probe_force[0]

    record(0)
    segment = -1
    for k in range(n_samples):
        if segment + 1 < len(SCHEDULE) and k == starts[segment + 1]:
            segment += 1
            _, vx, vy, float_on = SCHEDULE[segment]
            plant.set_rsd_velocity(vx, vy)
            plant.set_float(float_on)
        plant.step(n_sub)
        record(k + 1)
    return out


def relative_errors(run: dict[str, np.ndarray], reference: dict[str, np.ndarray]) -> dict[str, float]:
    """max |run - reference| over the trajectory divided by the reference signal's range, per signal."""
    errors = {}
    for name in SIGNALS:
        ref = reference[name]
        span = float(np.max(ref) - np.min(ref))
        diff = run[name] - ref
        errors[name] = float(np.max(np.abs(diff))) / span if np.all(np.isfinite(diff)) else math.inf
    return errors


def main() -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    root = Path(__file__).resolve().parent.parent
    aircraft, deck = load_aircraft("sh60b"), load_deck("frigate")
    reference = run_trajectory(REFERENCE_STEP, aircraft, deck)
    errors = {dt: relative_errors(run_trajectory(dt, aircraft, deck), reference) for dt in STEPS}

    def cell(v: float) -> str:
        return "diverged" if not math.isfinite(v) else f"{100 * v:.3g} %"

    lines = [
        f"Relative error max|s_dt - s_ref| / range(s_ref) over the 60 s convergence trajectory "
        f"(reference dt = {REFERENCE_STEP} s); observed order log2(e(dt)/e(dt/2)) in brackets.",
        "",
        "| dt (s) | " + " | ".join(LABELS[s] for s in SIGNALS) + " | worst |",
        "|---|" + "---|" * (len(SIGNALS) + 1),
    ]
    for i, dt in enumerate(STEPS):
        row = [f"{dt:g}"]
        for s in SIGNALS:
            text = cell(errors[dt][s])
            if i + 1 < len(STEPS):
                a, b = errors[dt][s], errors[STEPS[i + 1]][s]
                if math.isfinite(a) and math.isfinite(b) and a > 0 and b > 0:
                    text += f" ({math.log2(a / b):.2f})"
            row.append(text)
        row.append(cell(max(errors[dt].values())))
        lines.append("| " + " | ".join(row) + " |")
    ok = [dt for dt in STEPS if max(errors[dt].values()) < 0.005]
    lines += [
        "",
        f"Steps meeting the 0.5 % criterion: {', '.join(f'{dt:g} s' for dt in ok) or 'none'}.",
        "",
        "Notes: at dt = 0.04 s RK4 is outside its stability region for the castor's yaw mode on its tail",
        "tires (about 80 rad/s about the pivot, omega dt = 3.2 > 2.83): the run stays finite (the tail tires",
        "reach their sliding limit) but is wrong. The rolling resistance's pre-rolling law relaxes at",
        "|u| / z_max (z_max = 1 cm), capped at 200 /s (tire.PRE_ROLLING_MIN_TIME), and its damper swivels the",
        "castor on its tail tires at 180 /s: RK4 holds both for dt <= 13.9 ms, not at 0.02 s (where the",
        "trajectory fails on the probe force). Below about 1e-4 the errors level off near 1e-5 of the",
        "signal ranges: the non-smooth parts of the model (|u| and sign terms of the tire and joint laws,",
        "limits applied at the step ends) make the scheme locally low order there, so the orders in that",
        "range are not meaningful; they are far below the criterion.",
    ]
    table = "\n".join(lines) + "\n"
    print(table)

    docs = root / "docs"
    (docs / "img").mkdir(parents=True, exist_ok=True)
    (docs / "convergence_table.md").write_text("# Time-step convergence of the plant\n\n" + table)

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    dts = np.array(STEPS)
    for s in SIGNALS:
        e = np.array([errors[dt][s] for dt in STEPS])
        good = np.isfinite(e) & (e > 0)
        ax.loglog(dts[good], 100 * e[good], "o-", label=LABELS[s])
    anchor = max(errors[STEPS[1]].values())  # slope guides through the worst error at the second step
    for order, style in ((2, ":"), (4, "--")):
        ax.loglog(dts, 100 * anchor * (dts / dts[1]) ** order, "k" + style, lw=0.8, label=f"order {order}")
    ax.axhline(0.5, color="r", lw=0.8, label="0.5 % criterion")
    ax.set_xticks(dts, [f"{dt:g}" for dt in dts])
    ax.minorticks_off()
    ax.set_xlabel("time step dt (s)")
    ax.set_ylabel("max error / signal range (%)")
    ax.set_title(f"RK4 convergence, 60 s trajectory (reference dt = {REFERENCE_STEP} s)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(docs / "img" / "convergence.png", dpi=120)
    print(f"wrote {docs / 'convergence_table.md'} and {docs / 'img' / 'convergence.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
