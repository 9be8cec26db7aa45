"""Which states bound the integrator's step: eigenvalues of the linearised plant (docs/model.md, "Integration").

For the aircraft at rest and towed straight at 0.1 and 0.25 m/s forward and aft, castor free and locked
(heliman_env.model.systems.steady_tow: the batched plant settled to the steady tow), the Jacobian A of the
plant's own derivative (dynamics.derivatives, through systems.PlantRows; every state, the tires' pre-rolling
deflections z included, the tire loads solved for the operating point and held, as over a step) by central
differences, and per eigenvalue:

- the participation factors p_k = |v_k w_k| / sum_j |v_j w_j| of the states k (v the right eigenvector, w the
  left one, the row of V^-1): how much of the mode lives in each state, independent of the states' units;
- the longest RK4 step for which the mode stays inside RK4's stability region, h_max = sup{h : |R(h lambda)| <= 1}
  with R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 (2.785 / |lambda| on the negative real axis, 2.828 / |lambda| on
  the imaginary axis; none for a mode with Re lambda >= 0, which is physical: a neutral translation, the
  towed aircraft's heading divergence).

It names the states of the fastest modes and the step they allow, and cross-checks them with the adaptive
integrator: on the representative tow of `heliman speed` (castor free, swinging round to trail) it counts,
over its internal steps, which state component's error estimate bounded the step.

The plant is not smooth: the pre-rolling resistance is clipped at its level (its damper acts at rest and is
clipped off in steady rolling), the tire transient switches between building and relaxing at d = d_ss and holds
a sliding tire, the probe spring has its knee at the clearance, |u| and sign terms enter the tire and joint laws.
Each operating point's linearisation describes the modes inside the branch it sits in (stated per point); the
text of docs/stiffness_table.md says where the bound changes between branches.

Run from the repository root:  python -m benchmarks.stiffness
Writes docs/stiffness_table.md and benchmarks/results/stiffness.json.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from heliman_env.model import Plant, load_aircraft, load_deck
from heliman_env.model.systems import PlantRows, steady_tow
from heliman_env.model.tire import PRE_ROLLING_MIN_TIME

SPEEDS = (0.0, 0.1, 0.25, -0.1, -0.25)
CASTORS = ("free", "locked")
FAST_MODES = 4  # modes listed per operating point, fastest first
NEUTRAL_RATE = 1e-6  # 1/s: a mode decaying slower than this is neutral (no step limit)
ROOT = Path(__file__).resolve().parent.parent
STATE_LABELS = {"x_dot": "x'", "y_dot": "y'", "psi_dot": "psi'", "gamma_dot": "gamma'"}


def rk4_amplification(z: complex) -> float:
    return abs(1 + z + z * z / 2 + z**3 / 6 + z**4 / 24)


def rk4_step_limit(lam: complex) -> float:
    """Longest step h, s, with |R(h lambda)| <= 1 for every shorter step (inf for Re lambda >= 0)."""
    if lam.real >= -NEUTRAL_RATE:
        return math.inf
    r = abs(lam)
    hi = 3.0 / r  # RK4's region lies within |z| < 2.9 in the left half-plane
    grid = np.linspace(0.0, hi, 3001)[1:]
    outside = [h for h in grid if rk4_amplification(h * lam) > 1.0 + 1e-12]
    if not outside:
        return hi
    lo, hi = grid[0] * 0.0, outside[0]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if rk4_amplification(mid * lam) > 1.0 + 1e-12:
            hi = mid
        else:
            lo = mid
    return lo


def jacobian(rows: PlantRows, x0: np.ndarray, u0: np.ndarray) -> np.ndarray:
    """Central differences of the plant's derivative in every state (steps 1e-6 of a state's magnitude, at
    least 1e-7, SI)."""
    n = len(x0)
    a = np.zeros((n, n))
    for j in range(n):
        h = max(1e-7, 1e-6 * abs(x0[j]))
        e = np.zeros(n)
        e[j] = h
        a[:, j] = (rows.derivative(x0 + e, u0) - rows.derivative(x0 - e, u0)) / (2 * h)
    return a


def modes(a: np.ndarray, names: list[str]) -> list[dict[str, Any]]:
    """Eigenvalues fastest first, each with its participation factors and RK4 step limit."""
    lam, v = np.linalg.eig(a)
    w = np.linalg.inv(v)
    out = []
    for k in np.argsort(-np.abs(lam)):
        if lam[k].imag < -1e-9:  # a conjugate pair is listed once, with + j omega
            continue
        p = np.abs(v[:, k] * w[k, :])
        p = p / p.sum()
        order = np.argsort(-p)
        out.append({"eigenvalue": [float(lam[k].real), float(lam[k].imag)], "modulus": float(abs(lam[k])),
                    "participation": {names[i]: float(p[i]) for i in order if p[i] >= 0.05},
                    "rk4_step_limit_s": rk4_step_limit(complex(lam[k]))})
    return out


def branch_note(rows: PlantRows, point: Any) -> str:
    """Which branch of the non-smooth laws the operating point sits in."""
    speed = point.speed
    if speed == 0.0:
        return ("at rest: the pre-rolling deflections are springs (z' = u) and the pre-rolling damper acts "
                "(the resistance is below its level); the lateral deflections follow their hubs (d' = -v); probe "
                "in its soft branch (claw under the probe)")
    return ("rolling: the pre-rolling deflections sit at their level (the resistance is clipped there, its damper "
            "off, z relaxing at |u| / z_max); the lateral transient at its building/relaxing corner (d = 0); "
            "probe past its clearance knee (large stiffness)")


def operating_points() -> list[dict[str, Any]]:
    a, d = load_aircraft(), load_deck()
    results = []
    for castor in CASTORS:
        for speed in SPEEDS:
            point = steady_tow(speed, castor)
            rows = PlantRows(a, d, castor)
            x0 = rows.state_vector(point)
            u0 = point.input_vector()
            rows.derivative(x0, u0)  # the tire loads solved for the operating point (its castor angle) ...
            rows.follow_loads = False  # ... and held, as over a step of the plant
            found = modes(jacobian(rows, x0, u0), list(rows.states))
            bounded = [m for m in found if math.isfinite(m["rk4_step_limit_s"])]
            binding = min(bounded, key=lambda m: m["rk4_step_limit_s"])
            results.append({"castor": castor, "speed": speed, "branch": branch_note(rows, point), "modes": found,
                            "rk4_step_limit_s": binding["rk4_step_limit_s"], "binding_mode": binding})
            print(f"castor {castor:6s} {speed:+.2f} m/s: RK4 step limit {1e3 * binding['rk4_step_limit_s']:.1f} ms "
                  f"({_mode_text(binding)})", flush=True)
    return results


def adaptive_limiting_states(duration: float = 20.0) -> dict[str, Any]:
    """The adaptive integrator on the representative tow of `heliman speed` (heliman_env.speed.moving_plant,
    16 envs): the share of internal steps each state component's error estimate bounded, and the mean step."""
    from heliman_env.speed import moving_plant

    seed, snap = moving_plant(16)
    plant = Plant(seed.aircraft, seed.deck, num_envs=16, integrator="adaptive")
    plant.restore(snap)
    plant.step(round(duration / plant.dt))
    stats = plant.integrator_statistics
    counts = {name: float(c.sum()) for name, c in stats["limiting"].items()}
    total = sum(counts.values())
    share = {name: c / total for name, c in sorted(counts.items(), key=lambda kv: -kv[1]) if c > 0}
    return {"duration_s": duration, "envs": 16, "share_of_steps_bounded_by": share,
            "mean_internal_step_s": float(duration * 16 / stats["accepted"].sum()),
            "rejected_per_accepted": float(stats["rejected"].sum() / stats["accepted"].sum()),
            "evaluations_per_s": float(stats["evaluations"].mean() / duration)}


def _eig_text(m: dict[str, Any]) -> str:
    re, im = m["eigenvalue"]
    return f"{re:.1f}" + (f" ± {im:.1f}j" if abs(im) > 1e-6 else "")


def _mode_text(m: dict[str, Any]) -> str:
    parts = ", ".join(f"{STATE_LABELS.get(k, k)} {v:.2f}" for k, v in list(m["participation"].items())[:4])
    return f"{_eig_text(m)} /s: {parts}"


def _limit_text(h: float) -> str:
    return "none (neutral or unstable)" if not math.isfinite(h) else f"{1e3 * h:.1f} ms"


def markdown(points: list[dict[str, Any]], adaptive: dict[str, Any]) -> str:
    lines = [
        "Eigenvalues of the plant linearised about rest and steady straight tows (`python -m benchmarks.stiffness`; "
        "every state, the tire loads held), the fastest first (a conjugate pair once, + j omega). Participation "
        "factors |v_k w_k| (summing to 1 over the states; shares of 0.05 or more listed); RK4 step limit: the "
        "longest step with |R(h lambda)| <= 1 (2.785 / |lambda| on the real axis, 2.828 / |lambda| on the "
        "imaginary axis).",
        "",
        "| castor | tow (m/s) | mode (1/s) | states (participation) | RK4 step limit |",
        "|---|---|---|---|---|",
    ]
    for pt in points:
        for k, m in enumerate(pt["modes"][:FAST_MODES]):
            parts = ", ".join(f"{STATE_LABELS.get(s, s)} {v:.2f}" for s, v in list(m["participation"].items())[:4])
            castor, speed = (pt["castor"], f"{pt['speed']:+.2f}") if k == 0 else ("", "")
            lines.append(f"| {castor} | {speed} | {_eig_text(m)} | {parts} | {_limit_text(m['rk4_step_limit_s'])} |")
    lines += ["", "The step each operating point allows RK4 (its binding mode), and the branch of the non-smooth laws "
              "it sits in:", "", "| castor | tow (m/s) | RK4 step limit | binding mode | branch |",
              "|---|---|---|---|---|"]
    for pt in points:
        lines.append(f"| {pt['castor']} | {pt['speed']:+.2f} | {_limit_text(pt['rk4_step_limit_s'])} | "
                     f"{_mode_text(pt['binding_mode'])} | {pt['branch']} |")
    dahl = 1.0 / PRE_ROLLING_MIN_TIME
    lines += [
        "",
        "Rolling, each pre-rolling deflection sits at its level z_max, a corner of Dahl's law (z is held within "
        "+-z_max): from inside it relaxes at |u| / z_max (25 /s at 0.25 m/s, z_max = 1 cm), from outside it is "
        "held, so central differences there give half that rate (the z rows: -12.5 to -13.0 /s at 0.25 m/s, "
        "-5.0 to -5.2 /s at 0.1 m/s, z_max following each tire's load).",
        "",
        f"Not at these operating points: the pre-rolling relaxation |u| / z_max grows with the hub's rolling speed, "
        f"capped at {dahl:.0f} /s (tire.PRE_ROLLING_MIN_TIME, reached at 2 m/s of hub speed with z_max = 1 cm), "
        f"RK4 step limit {1e3 * 2.785 / dahl:.1f} ms; at the 0.25 m/s tow it is 25 /s on the tires that roll "
        "(the z rows above), on a tail tire swivelling with the castor it is 0.22 m x |gamma'| / z_max.",
        "",
        f"Cross-check with the adaptive integrator: on the representative tow of `heliman speed` (16 envs, "
        f"{adaptive['duration_s']:.0f} s, castor free swinging round to trail, claw towing at 0.25 m/s with lateral "
        f"motion) its mean internal step was {1e3 * adaptive['mean_internal_step_s']:.1f} ms "
        f"({adaptive['evaluations_per_s']:.0f} derivative evaluations per simulated second, "
        f"{100 * adaptive['rejected_per_accepted']:.0f} % of steps rejected), and the state components whose error "
        "estimate bounded its steps were: "
        + ", ".join(f"{STATE_LABELS.get(k, k)} {100 * v:.0f} %"
                    for k, v in list(adaptive["share_of_steps_bounded_by"].items())[:8]) + ".",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)
    points = operating_points()
    adaptive = adaptive_limiting_states()
    text = markdown(points, adaptive)
    print(text)
    if not args.no_write:
        (ROOT / "docs" / "stiffness_table.md").write_text("# Which states bound the integrator's step\n\n" + text)
        out = ROOT / "benchmarks" / "results" / "stiffness.json"
        out.write_text(json.dumps({"operating_points": points, "adaptive_on_the_representative_tow": adaptive},
                                  indent=1, sort_keys=True) + "\n")
        print(f"wrote docs/stiffness_table.md and {out.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
