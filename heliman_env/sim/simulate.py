"""`heliman simulate`: run a scenario on the plant from a control source, record its time history, write
CSV, metadata, plots and optionally an animation of the top-down view.

Control sources (paper section II.B) share one interface, `command(t, plant) -> ControlCommand`, sampled at
the start of every control period: constant commands, a table file (controls.ControlTable), or the
interactive joystick (`heliman play`). A controller or trained policy (`--controller NAME`, or a scenario
with `control.type = "controller"`) drives the task environment named by `control.task` instead, whose
observations it reads; the run then also ends when the task does (success or failure). Either way one loop
(loop.run_loop) runs it and the same hooks record it.
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..io import RunFolder, write_json
from ..model import Plant, load_aircraft, load_deck
from ..model.params import Aircraft, Deck
from ..view.plots import plot_history
from .controls import ControlCommand, ControlTable
from .loop import ControlSource, Hook, OutcomeHook, PlantStepper, ProgressHook, RecorderHook, TaskStepper, run_loop
from .recorder import HistoryRecorder
from .scenario import Scenario, load_scenario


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
        limits = plant.rsd_max_speed[0]
        return self.table.command(t, (float(limits[0]), float(limits[1])), self.tail_probe)


def scenario_deck(scenario: Scenario) -> Deck:
    """The scenario's deck file, with its side-load rolling-resistance model when the scenario selects one."""
    deck = load_deck(scenario.resolve(scenario.deck))
    if scenario.side_load_rolling is not None:
        deck = deck.replace(side_load_rolling=scenario.side_load_rolling)
    return deck


def build_plant(scenario: Scenario, aircraft: Aircraft | None = None, deck: Deck | None = None) -> Plant:
    """A one-env plant set to the scenario's initial state and wind (aircraft, deck: override the
    scenario's files; the scenario's side_load_rolling, when given, overrides the deck's)."""
    aircraft = aircraft or load_aircraft(scenario.resolve(scenario.aircraft))
    deck = deck or scenario_deck(scenario)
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
                claw_offset=s.claw_offset, tire_deflections=np.array(s.tire_deflections) if s.tire_deflections else 0.0)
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


VIDEO_FORMATS = ("gif", "mp4")


class VideoHook(Hook):
    """Frames of the top-down view every `interval` s of simulated time, written as an animated GIF
    (`video_format="gif"`, the default) or an H.264 MP4 (`"mp4"`, imageio's ffmpeg writer, the
    imageio-ffmpeg package of the [render] extra)."""

    def __init__(self, plant: Plant, label: str, interval: float = 0.5, size: tuple[int, int] = (640, 480),
                 video_format: str = "gif") -> None:
        if video_format not in VIDEO_FORMATS:
            raise ValueError(f"--video-format {video_format!r}: allowed {list(VIDEO_FORMATS)}")
        # Checked before the run, so a missing package costs no simulation time.
        needed = ("pygame", "imageio", *(("imageio_ffmpeg",) if video_format == "mp4" else ()))
        missing = [m for m in needed if importlib.util.find_spec(m) is None]
        if missing:
            names = [m.replace("_", "-") for m in missing]
            raise ValueError(f"--video needs {' and '.join(names)}: pip install {' '.join(names)} (or the "
                             "project's [render] extra)")
        self.video_format = video_format
        from ..view.render import TopDownRenderer

        self.renderer = TopDownRenderer(plant.aircraft, plant.deck, width=size[0], height=size[1])
        self.label = label
        self.interval = interval
        self.next_time = 0.0
        self.frames: list[np.ndarray] = []

    def _capture(self, stepper: Any) -> None:
        plant = stepper.plant
        if plant.time[0] + 1e-9 >= self.next_time:
            self.frames.append(self.renderer.draw(plant, 0, extra_lines=[self.label]))
            self.next_time += self.interval

    def start(self, stepper: Any) -> None:
        self._capture(stepper)

    def after_step(self, stepper: Any, k: int) -> None:
        self._capture(stepper)

    def write(self, path_stem: Path) -> Path:
        import imageio.v2 as imageio

        self.renderer.close()
        fps = 10
        path = path_stem.with_suffix(f".{self.video_format}")
        if self.video_format == "mp4":  # frame sides multiples of 16 (640x480): no resizing by the encoder
            imageio.mimwrite(path, self.frames, fps=fps, codec="libx264", quality=7, macro_block_size=16)
        else:
            imageio.mimwrite(path, self.frames, duration=1000 / fps, loop=0)
        return path


def _n_steps(scenario: Scenario, duration: float | None) -> int:
    return round((duration if duration is not None else scenario.duration) / scenario.control_period)


def run_scenario(scenario: Scenario, source: ControlSource | None = None, duration: float | None = None,
                 progress: bool = True, plant: Plant | None = None, video: VideoHook | None = None,
                 extra_hooks: tuple[Hook, ...] = ()) -> tuple[Plant, HistoryRecorder]:
    """Run a scenario to its end; returns the plant and the history recorded every output_interval."""
    plant = plant or build_plant(scenario)
    stepper = PlantStepper(plant, source or source_for(scenario), scenario.control_period)
    rec = HistoryRecorder(plant)
    n_steps = _n_steps(scenario, duration)
    hooks: list[Hook] = [RecorderHook(rec, round(scenario.output_interval / scenario.control_period))]
    if video is not None:
        hooks.append(video)
    if progress:
        hooks.append(ProgressHook(n_steps, scenario.name))
    run_loop(stepper, n_steps, [*hooks, *extra_hooks])
    return plant, rec


def run_controller(scenario: Scenario, controller: str | Any, duration: float | None = None, video: bool = False,
                   options: dict | None = None, allow_files: bool = False, video_format: str = "gif",
                   ) -> tuple[Plant, HistoryRecorder, dict[str, Any], VideoHook | None]:
    """Run the scenario with a controller on the task `scenario.control.task`; returns the plant, its history,
    the task outcome and the video."""
    s = scenario.initial
    reset_options = {"x": s.x, "y": s.y, "heading_deg": float(np.degrees(s.heading)),
                     "castor_deg": float(np.degrees(s.castor_angle)), "castor_mode": s.castor_mode,
                     "wind": tuple(scenario.wind)}
    aircraft = load_aircraft(scenario.resolve(scenario.aircraft))
    stepper = TaskStepper(scenario.control.task, controller, aircraft=aircraft,
                          deck=scenario_deck(scenario), control_period=scenario.control_period,
                          physics_dt=scenario.dt, seed=scenario.seed, reset_options=reset_options,
                          options=options, allow_files=allow_files)
    rec = HistoryRecorder(stepper.plant)
    outcome = OutcomeHook(scenario.control.task, str(controller))
    writer = VideoHook(stepper.plant, f"{scenario.name}: {controller}", video_format=video_format) if video else None
    hooks: list[Hook] = [RecorderHook(rec, round(scenario.output_interval / scenario.control_period)), outcome]
    if writer is not None:
        hooks.append(writer)
    run_loop(stepper, _n_steps(scenario, duration), hooks)
    return stepper.plant, rec, outcome.outcome, writer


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


def run_simulate_cli(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    if args.duration is not None and not args.duration > 0:
        raise ValueError(f"--duration {args.duration}: must be positive")
    controller = args.controller or (scenario.control.controller if scenario.control.type == "controller" else None)
    video_format = getattr(args, "video_format", "gif")
    if video_format not in VIDEO_FORMATS:
        raise ValueError(f"--video-format {video_format!r}: allowed {list(VIDEO_FORMATS)}")
    t0 = time.perf_counter()
    with RunFolder(args.out, force=args.force) as out:
        if controller is not None:
            plant, rec, outcome, video = run_controller(scenario, controller, args.duration, video=args.video,
                                                        allow_files=args.controller is not None,
                                                        video_format=video_format)
            source_name, extra = f"controller:{controller}", {"outcome": outcome}
        else:
            plant = build_plant(scenario)
            video = VideoHook(plant, scenario.name, video_format=video_format) if args.video else None
            plant, rec = run_scenario(scenario, source_for(scenario, args.controls), args.duration, plant=plant,
                                      video=video)
            source_name, extra = (f"table:{args.controls}" if args.controls else scenario.control.type), None
        wall = time.perf_counter() - t0
        h = write_outputs(out, scenario, plant, rec, wall, not args.no_plot, source_name, extra_meta=extra)
        if video is not None:
            video.write(out / "animation")
    print_summary(scenario, h, wall, args.out)
    if controller is not None:
        result = "success" if outcome["is_success"] else (outcome["failure"] or "not finished")
        print(f"  {outcome['task']} with {controller}: {result} after {outcome['time_s']:.1f} s; peak probe force "
              f"{outcome['peak_probe_force_kN']:.1f} kN ({outcome['peak_probe_force_pct']:.0f} % of the RSD limit), "
              f"peak tire side-force ratio {outcome['peak_side_force_ratio']:.2f}, min hangar clearance "
              f"{outcome['min_hangar_clearance_m']:.2f} m, cost {outcome['cost']:.0f}")
    return 0
