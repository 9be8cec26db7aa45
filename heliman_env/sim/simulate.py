"""`heliman simulate`: run a scenario on the plant from a control source, record its time history, write
CSV, metadata, plots and optionally an animation of the top-down view.

Control sources (paper section II.B) share one interface, `command(t, plant) -> ControlCommand`, sampled
at the start of every control period: constant commands, a table file (controls.ControlTable), a
controller (a baseline by name, wired in by the CLI), or the interactive joystick (`heliman play`).
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from dataclasses import asdict
from pathlib import Path
from typing import Protocol

import numpy as np

from .. import __version__
from ..model import Plant, load_aircraft, load_deck
from ..model import layout as L
from ..model.params import Aircraft, Deck
from .controls import ControlCommand, ControlTable
from .plots import plot_history
from .recorder import HistoryRecorder, RunFolder, write_json
from .scenario import Scenario, load_scenario


class ControlSource(Protocol):
    """Anything that gives the command for the control period starting at time t."""

    def command(self, t: float, plant: Plant) -> ControlCommand: ...


class ConstantSource:
    """The scenario's constant claw velocity and float."""

    def __init__(self, scenario: Scenario) -> None:
        c = scenario.control
        self.cmd = ControlCommand("rsd", vx=c.rsd_velocity[0], vy=c.rsd_velocity[1], float_on=c.float_on,
                                  tail_probe=scenario.initial.tail_probe)

    def command(self, t: float, plant: Plant) -> ControlCommand:
        return self.cmd


class TableSource:
    """A control table file (RSD velocities, joystick through Fig 14, or probe forces). `tail_probe`: the
    engagement when the table has no tail_probe column (the scenario's initial.tail_probe)."""

    def __init__(self, table: ControlTable, tail_probe: bool = False) -> None:
        self.table = table
        self.tail_probe = bool(tail_probe)

    def command(self, t: float, plant: Plant) -> ControlCommand:
        return self.table.command(t, (plant.deck.rsd_max_speed[0], plant.deck.rsd_max_speed[1]), self.tail_probe)


class Driver:
    """Applies commands to a one-env plant: RSD or probe-force mode, float, the steer button's rising edge
    stepping the castor mode (free -> lock 1 -> ... -> free), tail probe."""

    def __init__(self, plant: Plant) -> None:
        self.plant = plant
        self.steer_prev = False

    def apply(self, cmd: ControlCommand) -> None:
        p = self.plant
        if cmd.mode == "probe_force":
            p.set_probe_force(cmd.fx, cmd.fy)
        else:
            p.set_rsd_velocity(cmd.vx, cmd.vy)
            p.set_float(cmd.float_on)
        if cmd.steer and not self.steer_prev:
            n_locks = len(p.aircraft.lock_angles)
            mode = int(p.inputs[0, L.U_CASTOR_MODE])
            p.set_castor_mode((mode + 1) % (n_locks + 1))
        self.steer_prev = cmd.steer
        p.set_tail_probe(cmd.tail_probe)


def build_plant(scenario: Scenario, aircraft: Aircraft | None = None, deck: Deck | None = None) -> Plant:
    """A one-env plant set to the scenario's initial state and wind (aircraft, deck: override the
    scenario's files, e.g. a deck with the axle friction of Eq 42 switched on)."""
    aircraft = aircraft or load_aircraft(scenario.resolve(scenario.aircraft))
    deck = deck or load_deck(scenario.resolve(scenario.deck))
    plant = Plant(aircraft, deck, num_envs=1, dt=scenario.dt)
    s = scenario.initial
    n_locks = len(aircraft.lock_angles)
    if s.castor_mode > n_locks:
        raise ValueError(f"{scenario.source}: initial.castor_mode = 'lock{s.castor_mode}' but the aircraft "
                         f"{aircraft.name!r} has {n_locks} lock angle(s): allowed 'free' or lock1..lock{n_locks}")
    if s.tire_deflections and len(s.tire_deflections) != plant.num_tires:
        raise ValueError(f"{scenario.source}: initial.tire_deflections has {len(s.tire_deflections)} values, the "
                         f"aircraft has {plant.num_tires} tires {list(plant.tire_names)} (one value each, m)")
    plant.reset(x=s.x, y=s.y, heading=s.heading, castor_angle=s.castor_angle, castor_mode=s.castor_mode,
                claw=None if s.claw_offset is None else plant.probe_position[0] + np.array(s.claw_offset),
                tire_deflections=np.array(s.tire_deflections) if s.tire_deflections else 0.0)
    plant.set_wind(*scenario.wind)
    plant.set_tail_probe(s.tail_probe)
    return plant


def source_for(scenario: Scenario, controls: str | Path | None = None) -> ControlSource:
    """The scenario's own control source, or a table file given on the command line."""
    tail = scenario.initial.tail_probe
    if controls is not None:
        return TableSource(ControlTable(controls), tail)
    c = scenario.control
    if c.type == "table":
        return TableSource(ControlTable(scenario.resolve_path(c.table)), tail)
    if c.type == "constant":
        return ConstantSource(scenario)
    raise ValueError(f"{scenario.source}: control.type = {c.type!r} needs a controller: run it with "
                     "`heliman simulate SCENARIO --controller NAME`")


class VideoWriter:
    """Frames of the top-down view every `interval` s of simulated time, written as an animated GIF (or MP4
    when imageio's ffmpeg plugin is installed)."""

    def __init__(self, plant: Plant, interval: float = 0.5, size: tuple[int, int] = (640, 480)) -> None:
        # Checked before the run, so a missing package costs no simulation time.
        missing = [m for m in ("pygame", "imageio") if importlib.util.find_spec(m) is None]
        if missing:
            raise ValueError(f"--video needs {' and '.join(missing)}: pip install {' '.join(missing)} (or the "
                             "project's [render] extra)")
        from .render import TopDownRenderer

        self.renderer = TopDownRenderer(plant.aircraft, plant.deck, width=size[0], height=size[1])
        self.interval = interval
        self.next_time = 0.0
        self.frames: list[np.ndarray] = []

    def maybe_capture(self, plant: Plant, label: str) -> None:
        if plant.time[0] + 1e-9 >= self.next_time:
            self.frames.append(self.renderer.draw(plant, 0, extra_lines=[label]))
            self.next_time += self.interval

    def write(self, path_stem: Path) -> Path:
        import imageio.v2 as imageio

        self.renderer.close()
        fps = 10
        try:
            import imageio_ffmpeg  # noqa: F401

            path = path_stem.with_suffix(".mp4")
            imageio.mimwrite(path, self.frames, fps=fps, macro_block_size=8)
        except ImportError:
            path = path_stem.with_suffix(".gif")
            imageio.mimwrite(path, self.frames, duration=1000 / fps, loop=0)
        return path


def run_scenario(scenario: Scenario, source: ControlSource | None = None, duration: float | None = None,
                 progress: bool = True, plant: Plant | None = None,
                 video: VideoWriter | None = None) -> tuple[Plant, HistoryRecorder]:
    """Run a scenario to its end; returns the plant and the history recorded every output_interval."""
    plant = plant or build_plant(scenario)
    source = source or source_for(scenario)
    driver = Driver(plant)
    rec = HistoryRecorder(plant)
    substeps = round(scenario.control_period / scenario.dt)
    record_every = round(scenario.output_interval / scenario.control_period)
    n_steps = round((duration if duration is not None else scenario.duration) / scenario.control_period)
    # Outputs at t = 0 with the first command applied.
    driver.apply(source.command(0.0, plant))
    plant._refresh(np.array([0]))
    rec.sample()
    if video is not None:
        video.maybe_capture(plant, scenario.name)
    bar = None
    if progress:
        from tqdm import tqdm

        # Shown only once the run has taken 2 s of wall time (short runs print nothing).
        bar = tqdm(total=n_steps, unit="step", desc=scenario.name, leave=False, delay=2.0)
    for k in range(n_steps):
        if k > 0:
            driver.apply(source.command(k * scenario.control_period, plant))
        plant.step(substeps)
        if (k + 1) % record_every == 0:
            rec.sample()
        if video is not None:
            video.maybe_capture(plant, scenario.name)
        if bar is not None:
            bar.update()
    if bar is not None:
        bar.close()
    return plant, rec


def write_outputs(out: Path, scenario: Scenario, plant: Plant, rec: HistoryRecorder, wall: float, plot: bool,
                  source_name: str, extra_meta: dict | None = None) -> dict[str, np.ndarray]:
    rec.write_csv(out / "history.csv")
    h = rec.to_arrays()
    meta = {
        "heliman_version": __version__,
        "scenario": {k: v for k, v in asdict(scenario).items() if k != "base_dir"},
        "control_source": source_name,
        "dt": scenario.dt,
        "control_period": scenario.control_period,
        "output_interval": scenario.output_interval,
        "seed": scenario.seed,
        "aircraft": plant.aircraft.source,
        "deck": plant.deck.source,
        "wall_time_s": wall,
        "columns": rec.columns,
        **(extra_meta or {}),
    }
    write_json(out / "meta.json", meta)
    if plot:
        plot_history(h, plant.tire_names, out / "history.png", title=f"{scenario.name}: {scenario.description}")
    return h


def print_summary(scenario: Scenario, h: dict[str, np.ndarray], wall: float, out: str | Path) -> None:
    peak = np.max(np.hypot(h["probe_fx"], h["probe_fy"])) / 1e3
    print(f"scenario {scenario.name!r}: {h['t'][-1]:.1f} s simulated in {wall:.2f} s wall -> {out}")
    print(f"  final pose x = {h['x'][-1]:.3f} m, y = {h['y'][-1]:.3f} m, "
          f"heading = {np.degrees(h['psi'][-1]):.2f} deg, "
          f"castor = {np.degrees((h['castor'][-1] + np.pi) % (2 * np.pi) - np.pi):.2f} deg")
    print(f"  probe force (helicopter frame) at the end: x = {h['probe_fx_h'][-1] / 1e3:.3f} kN, "
          f"y = {h['probe_fy_h'][-1] / 1e3:.3f} kN; peak |F| = {peak:.2f} kN")


def run_simulate_cli(args: argparse.Namespace, source: ControlSource | None = None, plant: Plant | None = None,
                     source_name: str | None = None) -> int:
    scenario = load_scenario(args.scenario)
    if args.duration is not None and not args.duration > 0:
        raise ValueError(f"--duration {args.duration}: must be positive")
    if source is None:
        source = source_for(scenario, args.controls)
        source_name = f"table:{args.controls}" if args.controls else scenario.control.type
    t0 = time.perf_counter()
    with RunFolder(args.out, force=args.force) as out:
        plant = plant or build_plant(scenario)
        video = VideoWriter(plant) if args.video else None
        plant, rec = run_scenario(scenario, source, args.duration, plant=plant, video=video)
        wall = time.perf_counter() - t0
        h = write_outputs(out, scenario, plant, rec, wall, not args.no_plot, source_name or "")
        if video is not None:
            video.write(out / "animation")
    print_summary(scenario, h, wall, args.out)
    return 0
