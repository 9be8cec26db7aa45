"""`heliman simulate`: run a scenario on the plant, record its time history, write CSV, metadata, plots."""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict

import numpy as np

from .. import __version__
from ..model import Plant, load_aircraft, load_deck
from .plots import plot_history
from .recorder import HistoryRecorder, RunFolder, write_json
from .scenario import Scenario, load_scenario


def build_plant(scenario: Scenario) -> Plant:
    """A one-env plant set to the scenario's initial state and wind."""
    plant = Plant(load_aircraft(scenario.resolve(scenario.aircraft)), load_deck(scenario.resolve(scenario.deck)),
                  num_envs=1, dt=scenario.dt)
    s = scenario.initial
    plant.reset(x=s.x, y=s.y, heading=s.heading, castor_angle=s.castor_angle, castor_mode=s.castor_mode)
    plant.set_wind(*scenario.wind)
    return plant


def run_scenario(
    scenario: Scenario, duration: float | None = None, progress: bool = True
) -> tuple[Plant, HistoryRecorder]:
    """Run a scenario to its end; returns the plant and the recorded history (every output_interval)."""
    plant = build_plant(scenario)
    rec = HistoryRecorder(plant)
    rec.sample()
    substeps = round(scenario.output_interval / scenario.dt)
    n_rows = round((duration or scenario.duration) / scenario.output_interval)
    c = scenario.control
    plant.set_rsd_velocity(*c.rsd_velocity)
    plant.set_float(c.float_on)
    plant.set_castor_mode(scenario.initial.castor_mode)
    bar = None
    if progress and n_rows * substeps > 20_000:
        from tqdm import tqdm

        bar = tqdm(total=n_rows, unit="row", desc=scenario.name, leave=False)
    for _ in range(n_rows):
        plant.step(substeps)
        rec.sample()
        if bar is not None:
            bar.update()
    if bar is not None:
        bar.close()
    return plant, rec


def run_simulate_cli(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    if args.duration is not None and not args.duration > 0:
        raise ValueError(f"--duration {args.duration}: must be positive")
    t0 = time.perf_counter()
    with RunFolder(args.out, force=args.force) as out:
        plant, rec = run_scenario(scenario, args.duration)
        wall = time.perf_counter() - t0
        rec.write_csv(out / "history.csv")
        h = rec.to_arrays()
        meta = {
            "heliman_version": __version__,
            "scenario": {k: v for k, v in asdict(scenario).items() if k not in ("base_dir",)},
            "dt": scenario.dt,
            "output_interval": scenario.output_interval,
            "seed": scenario.seed,
            "aircraft": plant.aircraft.source,
            "deck": plant.deck.source,
            "wall_time_s": wall,
            "columns": rec.columns,
        }
        write_json(out / "meta.json", meta)
        if not args.no_plot:
            plot_history(h, plant.tire_names, out / "history.png", title=f"{scenario.name}: {scenario.description}")
    print(f"scenario {scenario.name!r}: {h['t'][-1]:.1f} s simulated in {wall:.2f} s wall -> {args.out}")
    print(f"  final pose x = {h['x'][-1]:.3f} m, y = {h['y'][-1]:.3f} m, heading = {np.degrees(h['psi'][-1]):.2f} deg,"
          f" castor = {np.degrees(h['castor'][-1]):.2f} deg")
    print(f"  probe force (helicopter frame) at the end: x = {h['probe_fx_h'][-1] / 1e3:.3f} kN, "
          f"y = {h['probe_fy_h'][-1] / 1e3:.3f} kN; "
          f"peak |F| = {np.max(np.hypot(h['probe_fx'], h['probe_fy'])) / 1e3:.2f} kN")
    return 0
