"""The free-castor floor: the lateral probe force that the wind and the deck's roll put on the probe, whatever
the controller, while the tail wheel is free and the aircraft rolls.

A free castor carries no side load in steady rolling (it swivels until its tires' side force has no moment
about the pivot), and rolling main tires give way laterally only at V x their slip angle (a few mm/s for
these loads). So, quasi-statically, the aircraft turns about its main axle and the probe alone balances the
moment of the side loads about it (moment balance about the main-axle centre, yaw inertia neglected):

    F_probe,y = -[ x_m / (x_m - x_p) m g_y + 0.5 (x_m - x_B) / (x_m - x_p) m_c g_y + (x_m - x_cp) / (x_m - x_p) D_y ]

with x_m = +1.50 m the main axle, x_p = +0.10 m the probe, x_cp = -1.00 m the lateral centre of pressure and
x_B = -3.33 m the castor pivot (helicopter frame, from the c.m.); g_y the deck-frame lateral gravity of the
deck's roll and pitch turned to the helicopter frame, D_y = 0.5 rho w_y |w_y| (C_D A)_y the side drag of the
apparent wind, m the helicopter's and m_c the castor's mass (half the castor's weight reaches the pivot: its
c.m. is halfway to its tires). For the SH-60B-class aircraft the probe carries 1.07 times the weight's side
component and 1.79 times the side drag: more than the whole load, the main tires pushing the other way. The
load transfer across the main track adds a rolling-resistance yaw moment (mu_rr times the roll moment, 2.7 %
of the probe force at 3 deg of roll, tests/model/test_castor.py), left out here.

This script plays a controller on a suite and compares, at every control step with the castor free after the
first `--settle` s, the plant's lateral probe force with that floor (a least-squares slope and correlation),
and gives each scenario's largest floor: a controller that keeps the castor free along the track cannot keep
the probe force below it (letting the yaw inertia take 30 % of a 14 kN load at a 10 s roll period would
take yaw swings of about 0.2 rad about the main axle: a probe sway at nearly twice the RSD's lateral speed).
With `--line` the scenarios whose floor is above a force line are counted.

    python benchmarks/free_castor_floor.py --task traverse --condition sea_state --controller pid --line 11.0
    python benchmarks/free_castor_floor.py --cells traverse/windy:11.5,traverse/sea_state:11.0 \\
        --controller pid,mpc --out benchmarks/results/free_castor_floor.json
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import heliman_env  # noqa: F401
from heliman_env.bench.runner import bench_suite
from heliman_env.controllers import controller_name, make_controller, setup_controller
from heliman_env.io import write_json
from heliman_env.model import readout as R
from heliman_env.model.aero import drag_force
from heliman_env.model.deck_motion import gravity_in_deck_frame


def levers(aircraft: Any) -> dict[str, float]:
    """The moment-balance factors of the floor (see the module docstring), from the aircraft's geometry."""
    mains = float(np.mean([t.position[0] for t in aircraft.tires if not t.on_castor]))
    arm = mains - float(aircraft.probe_position[0])
    return {"weight": mains / arm, "castor_weight": 0.5 * (mains - float(aircraft.castor_pivot[0])) / arm,
            "side_drag": (mains - float(aircraft.centre_of_pressure_y[0])) / arm}


def floor_force(readout: np.ndarray, aircraft: Any, deck: Any) -> np.ndarray:
    """The free-castor floor of the lateral probe force, helicopter frame, N, of readout rows (N,): the
    plant's own deck gravity (deck_motion.gravity_in_deck_frame) and side drag (aero.drag_force, Eq 39)."""
    k = levers(aircraft)
    psi = readout[:, R.HEADING]
    g_deck = np.array([gravity_in_deck_frame(roll, pitch, deck.gravity)[:2]
                       for roll, pitch in readout[:, [R.ROLL, R.PITCH]]]).reshape(-1, 2)
    gy_h = -np.sin(psi) * g_deck[:, 0] + np.cos(psi) * g_deck[:, 1]
    drag_y = np.array([drag_force(w, deck.air_density, aircraft.drag_area[1])
                       for w in readout[:, R.WIND_Y_H] - readout[:, R.SIDE_SPEED]])
    load = (k["weight"] * aircraft.helicopter_mass + k["castor_weight"] * aircraft.castor_mass) * gy_h
    return -(load + k["side_drag"] * drag_y)


def measure(controller: str, task: str, condition: str, *, episodes: int | None = None, version: str = "v2",
            settle: float = 5.0, seed_offset: int = 0) -> dict[str, Any]:
    """Play `controller` on the suite's first `episodes` scenarios (one native vector env) and compare the
    lateral probe force with the floor at every control step with the castor free after `settle` s."""
    spec = bench_suite(task, condition, version, seed_offset)
    seeds = spec.seeds(episodes)
    n = len(seeds)
    ctrl = make_controller(controller, {}, allow_files=True)
    name = controller_name(ctrl, controller)
    kw = spec.env_kwargs()
    kw["actions"] = getattr(ctrl, "actions", "full")
    env = gym.make_vec(spec.env_id, num_envs=n, vectorization_mode="vector_entry_point",
                       autoreset_mode="same_step", **kw)
    try:
        setup_controller(ctrl, env, name)
        core = env.unwrapped.core
        plant, aircraft, deck = core.plant, core.aircraft, core.deck
        obs, info = env.reset(seed=list(seeds))
        ctrl.reset(np.ones(n, dtype=bool))
        live = np.ones(n, dtype=bool)
        measured, floor, owner = [], [], []
        while live.any():
            obs, _r, terminated, truncated, info = env.step(np.asarray(ctrl(obs, info), dtype=np.float32))
            done = terminated | truncated
            # a finished env has been reset: its readout is the next episode's start
            keep = live & ~done & (plant.readout[:, R.CASTOR_LOCKED] < 0.5) & (plant.readout[:, R.TIME] > settle)
            ids = np.flatnonzero(keep)
            measured.append(plant.readout[ids, R.PROBE_FY_H].copy())
            floor.append(floor_force(plant.readout[ids], aircraft, deck))
            owner.append(ids)
            live &= ~done
    finally:
        env.close()
    fy, fl, who = np.concatenate(measured), np.concatenate(floor), np.concatenate(owner)
    per_measured = np.array([np.abs(fy[who == i]).max(initial=0.0) for i in range(n)]) / 1e3
    per_floor = np.array([np.abs(fl[who == i]).max(initial=0.0) for i in range(n)]) / 1e3
    return {"controller": name, "task": task, "condition": condition, "version": version, "episodes": n,
            "settle_s": settle, "samples": int(fy.size), "levers": levers(aircraft),
            "slope": float(np.sum(fy * fl) / np.sum(fl * fl)), "correlation": float(np.corrcoef(fy, fl)[0, 1]),
            "largest_floor_kN": float(per_floor.max()), "largest_measured_kN": float(per_measured.max()),
            "floor_kN": [round(float(v), 3) for v in per_floor],
            "measured_kN": [round(float(v), 3) for v in per_measured]}


def summary_line(row: dict[str, Any], line: float | None) -> str:
    text = (f"{row['controller']} {row['task']}/{row['condition']}: lateral probe force = {row['slope']:.3f} x floor "
            f"(correlation {row['correlation']:.3f}, {row['samples']} steps); "
            f"largest floor {row['largest_floor_kN']:.1f} "
            f"kN, largest measured {row['largest_measured_kN']:.1f} kN")
    if line is not None:
        over = [i for i, v in enumerate(row["floor_kN"]) if v > line]
        text += f"; floor above {line:g} kN in {len(over)} scenarios {over}"
    return text


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--task", default="traverse")
    p.add_argument("--condition", default="sea_state")
    p.add_argument("--cells", help="task/condition[:line kN], comma-separated (instead of --task/--condition/--line)")
    p.add_argument("--controller", default="pid", help="controller(s), comma-separated")
    p.add_argument("--episodes", type=int, default=None)
    p.add_argument("--suite-version", default="v2")
    p.add_argument("--settle", type=float, default=5.0, help="s: steps before this are left out (the start)")
    p.add_argument("--line", type=float, default=None, help="kN: count the scenarios whose floor is above it")
    p.add_argument("--out", type=Path, help="JSON file for the rows")
    args = p.parse_args(argv)
    cells = []
    for item in (args.cells.split(",") if args.cells else [f"{args.task}/{args.condition}"]):
        cell, _, line = item.partition(":")
        task, _, condition = cell.partition("/")
        cells.append((task, condition, float(line) if line else args.line))
    rows = []
    for controller in args.controller.split(","):
        for task, condition, line in cells:
            row = measure(controller, task, condition, episodes=args.episodes, version=args.suite_version,
                          settle=args.settle)
            row["line_kN"] = line
            if line is not None:
                row["floor_above_line"] = [i for i, v in enumerate(row["floor_kN"]) if v > line]
            rows.append(row)
            print(summary_line(row, line), flush=True)
    if args.out:
        write_json(args.out, {"rows": rows})
    return 0 if all(math.isfinite(r["slope"]) for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
