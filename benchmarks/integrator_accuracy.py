"""Accuracy of the plant's integrators against a fine RK4 reference (docs/model.md, "Integration").

Every shipped scenario (heliman_env/data/scenarios/*.toml and heliman_env/data/validation/case*.toml, the
golden set of tests/golden/outputs.py) and the 60 s convergence trajectory of benchmarks/convergence.py are
run with

- the reference: rk4 at REFERENCE_DT = 1.25 ms, and rk4 at half of it (the reference's own spread: where the
  two differ by more than the bound the scenario cannot check it);
- rk4 at 0.01 s, today's default, and at 0.02 s (the fixed step doubled);
- the adaptive integrator at its default step (0.1 s; the convergence trajectory, sampled every 0.04 s, at
  0.04 s).

For each signal s of SIGNALS the error is max_t |s(t) - s_ref(t)| / max(range(s_ref), floor_s), over the
samples the scenario records (its output interval; for a controller scenario, the samples both runs have:
a task that ends one control period apart is compared up to the earlier end). The floor (FLOORS: 1 cm,
1 mrad, 100 N) stands in for the range of a signal the scenario hardly moves (the heading of a straight tow,
the lateral force of a floated one), so that it is still compared, on a physical scale. A scenario's error is
its worst signal's; the bound is BOUND = 0.05 %.

Run from the repository root:  python -m benchmarks.integrator_accuracy
Writes docs/integrator_accuracy.md and benchmarks/results/integrator_accuracy.json.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks import convergence
from heliman_env.model import INTEGRATORS
from heliman_env.sim.loop import RecorderHook, TaskStepper, run_loop
from heliman_env.sim.recorder import HistoryRecorder
from heliman_env.sim.scenario import (
    Scenario,
    build_plant,
    check_initial_pose,
    load_scenario,
    scenario_aircraft,
    scenario_deck,
)
from heliman_env.sim.simulate import run_scenario
from tests.golden.outputs import shipped_scenarios

SIGNALS = ("x", "y", "psi", "castor", "probe_fx", "probe_fy")
FLOORS = {"x": 0.01, "y": 0.01, "psi": 1e-3, "castor": 1e-3, "probe_fx": 100.0, "probe_fy": 100.0}
"""Signal ranges below these (m, rad, N) are replaced by them in the relative error."""
BOUND = 5e-4
REFERENCE_DT = 0.00125
CANDIDATES = (("rk4", 0.01), ("rk4", 0.02), ("adaptive", INTEGRATORS["adaptive"].default_dt))
TRAJECTORY_ADAPTIVE_DT = 0.04  # s: the convergence trajectory is sampled every 0.04 s
ROOT = Path(__file__).resolve().parent.parent


def _run_controller_scenario(scenario: Scenario, integrator: str) -> tuple[HistoryRecorder, Any]:
    """The controller run of `heliman simulate` (sim.simulate.run_controller), its plant switched to the
    integrator before the first step."""
    s = scenario.initial
    reset_options = {"x": s.x, "y": s.y, "heading_deg": float(np.degrees(s.heading)),
                     "castor_deg": float(np.degrees(s.castor_angle)), "castor_mode": s.castor_mode,
                     "wind": tuple(scenario.wind)}
    aircraft, deck = scenario_aircraft(scenario), scenario_deck(scenario)
    check_initial_pose(scenario, aircraft, deck)
    stepper = TaskStepper(scenario.control.task, scenario.resolve_controller(scenario.control.controller),
                          aircraft=aircraft, deck=deck, control_period=scenario.control_period,
                          physics_dt=scenario.dt, seed=scenario.seed, reset_options=reset_options)
    stepper.plant.set_integrator(integrator)
    rec = HistoryRecorder(stepper.plant)
    n_steps = max(1, round(scenario.duration / scenario.control_period))
    run_loop(stepper, n_steps, [RecorderHook(rec, round(scenario.output_interval / scenario.control_period))])
    return rec, stepper.plant


def scenario_run(name: str, integrator: str, dt: float) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    """A shipped scenario's recorded signals (t and SIGNALS) with the integrator at step dt, and its cost:
    simulated time, wall time and (adaptive) derivative evaluations."""
    scenario = dataclasses.replace(load_scenario(name), dt=dt)
    t0 = time.perf_counter()
    if scenario.control.type == "controller":
        rec, plant = _run_controller_scenario(scenario, integrator)
    else:
        plant = build_plant(scenario)
        plant.set_integrator(integrator)
        plant, rec = run_scenario(scenario, plant=plant, progress=False)
    wall = time.perf_counter() - t0
    history = rec.to_arrays()
    simulated = float(plant.time[0])
    evaluations = (float(plant.integrator_statistics["evaluations"][0]) if integrator == "adaptive"
                   else 4.0 * round(simulated / dt))
    cost = {"simulated_s": simulated, "wall_s": wall, "evaluations_per_s": evaluations / simulated}
    return {k: np.asarray(history[k], dtype=float) for k in ("t", *SIGNALS)}, cost


def signal_errors(run: dict[str, np.ndarray], reference: dict[str, np.ndarray]) -> dict[str, float]:
    """Per signal: max |run - reference| / max(range(reference), floor) over the samples both have."""
    m = min(len(run["t"]), len(reference["t"]))
    errors = {}
    for name in SIGNALS:
        ref = reference[name][:m]
        scale = max(float(np.max(ref) - np.min(ref)), FLOORS[name])
        diff = run[name][:m] - ref
        errors[name] = float(np.max(np.abs(diff))) / scale if np.all(np.isfinite(diff)) else math.inf
    return errors


def worst(errors: dict[str, float]) -> tuple[str, float]:
    name = max(errors, key=lambda k: errors[k])
    return name, errors[name]


def trajectory_errors() -> dict[str, Any]:
    """The convergence trajectory (benchmarks/convergence.py): reference, spread and each candidate."""
    from heliman_env.model import load_aircraft, load_deck

    aircraft, deck = load_aircraft(), load_deck()
    reference = convergence.run_trajectory(REFERENCE_DT, aircraft, deck)
    finer = convergence.run_trajectory(REFERENCE_DT / 2, aircraft, deck)
    result: dict[str, Any] = {"spread": _trajectory_signal_errors(finer, reference)}
    for integrator, dt in CANDIDATES:
        step = TRAJECTORY_ADAPTIVE_DT if integrator == "adaptive" else dt
        run = convergence.run_trajectory(step, aircraft, deck, integrator=integrator)
        result[label(integrator, dt)] = {"dt": step, "errors": _trajectory_signal_errors(run, reference)}
    return result


def label(integrator: str, dt: float) -> str:
    return f"{integrator} {dt:g} s"


def _trajectory_signal_errors(run: dict[str, np.ndarray], reference: dict[str, np.ndarray]) -> dict[str, float]:
    renamed = {"t": run["t"], **{k: run[k] for k in convergence.SIGNALS}}
    ref = {"t": reference["t"], **{k: reference[k] for k in convergence.SIGNALS}}
    renamed["castor"], ref["castor"] = renamed.pop("gamma"), ref.pop("gamma")
    return signal_errors(renamed, ref)


def study(names: list[str]) -> dict[str, Any]:
    rows = {}
    for name in names:
        reference, _ = scenario_run(name, "rk4", REFERENCE_DT)
        finer, _ = scenario_run(name, "rk4", REFERENCE_DT / 2)
        row: dict[str, Any] = {"spread": signal_errors(finer, reference), "reference_end_s": float(reference["t"][-1])}
        for integrator, dt in CANDIDATES:
            run, cost = scenario_run(name, integrator, dt)
            row[label(integrator, dt)] = {"integrator": integrator, "dt": dt, "errors": signal_errors(run, reference),
                                          "end_s": float(run["t"][-1]), **cost}
        rows[Path(name).stem] = row
        print(f"{Path(name).stem:22s} " + "  ".join(
            f"{k}: {100 * worst(row[k]['errors'])[1]:.4f} % ({worst(row[k]['errors'])[0]})" for k in _labels())
              + f"  spread {100 * worst(row['spread'])[1]:.4f} %", flush=True)
    return rows


def _labels() -> list[str]:
    return [label(i, dt) for i, dt in CANDIDATES]


def pct(v: float) -> str:
    return "diverged" if not math.isfinite(v) else f"{100 * v:.3g} %"


def markdown(rows: dict[str, Any], trajectory: dict[str, Any]) -> str:
    adaptive = label("adaptive", INTEGRATORS["adaptive"].default_dt)
    labels = _labels()
    lines = [
        f"Worst relative error over the signals {', '.join(SIGNALS)} (max_t |s - s_ref| / max(range(s_ref), floor), "
        f"floors 1 cm, 1 mrad, 100 N) against rk4 at {REFERENCE_DT * 1e3:g} ms, sampled at each scenario's "
        f"output interval; in brackets the signal. Bound: {100 * BOUND:g} %. \"Reference spread\": rk4 at "
        f"{REFERENCE_DT * 1e3:g} ms against rk4 at half that step, the reference's own uncertainty. Evaluations: "
        "of the plant's derivative (dynamics.derivatives) per simulated second (rk4 at 0.01 s: 400). A controller "
        "scenario whose task ends a control period earlier or later is compared up to the earlier end.",
        "",
        "| scenario | reference spread | " + " | ".join(labels) + " | adaptive: evaluations per s | adaptive within "
        f"{100 * BOUND:g} % |",
        "|---|---|" + "---|" * len(labels) + "---|---|",
    ]

    def cell(errors: dict[str, float]) -> str:
        name, value = worst(errors)
        return f"{pct(value)} ({name})"

    for name, row in rows.items():
        spread = worst(row["spread"])[1]
        ok = worst(row[adaptive]["errors"])[1] <= BOUND
        verdict = "yes" if ok else ("no (the reference spread is larger)" if spread > BOUND else "no")
        lines.append(f"| {name} | {cell(row['spread'])} | " + " | ".join(cell(row[k]["errors"]) for k in labels)
                     + f" | {row[adaptive]['evaluations_per_s']:.0f} | {verdict} |")
    t = trajectory
    lines.append(f"| convergence trajectory (60 s, benchmarks/convergence.py; adaptive at {t[adaptive]['dt']:g} s) | "
                 f"{cell(t['spread'])} | " + " | ".join(cell(t[k]["errors"]) for k in labels) + " | - | "
                 f"{'yes' if worst(t[adaptive]['errors'])[1] <= BOUND else 'no'} |")
    within = {k: sum(worst(r[k]["errors"])[1] <= BOUND for r in rows.values()) for k in labels}
    mean_evaluations = float(np.mean([r[adaptive]["evaluations_per_s"] for r in rows.values()]))
    lines += ["", f"Scenarios within {100 * BOUND:g} % (of {len(rows)}): "
              + ", ".join(f"{k} {v}" for k, v in within.items())
              + f". Mean adaptive evaluations per simulated second over the scenarios: {mean_evaluations:.0f}."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", action="append", default=None,
                    help="only the shipped scenarios whose name contains this (repeatable)")
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)
    names = shipped_scenarios()
    if args.scenario:
        names = [n for n in names if any(k in Path(n).stem for k in args.scenario)]
    rows = study(names)
    trajectory = trajectory_errors()
    print("convergence trajectory: " + "  ".join(f"{k}: {pct(worst(trajectory[k]['errors'])[1])}" for k in _labels()))
    text = markdown(rows, trajectory)
    print(text)
    if not args.no_write and not args.scenario:
        (ROOT / "docs" / "integrator_accuracy.md").write_text(
            "# Accuracy of the integrators\n\n`python -m benchmarks.integrator_accuracy` (docs/model.md, "
            "\"Integration\").\n\n" + text)
        results = ROOT / "benchmarks" / "results" / "integrator_accuracy.json"
        results.write_text(json.dumps({"bound": BOUND, "reference_dt": REFERENCE_DT, "floors": FLOORS,
                                       "candidates": _labels(), "scenarios": rows,
                                       "convergence_trajectory": trajectory}, indent=1, sort_keys=True) + "\n")
        print(f"wrote docs/integrator_accuracy.md and {results.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
