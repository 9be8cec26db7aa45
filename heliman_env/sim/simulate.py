"""`heliman simulate`: run a scenario on the plant from a control source, record its time history, write
CSV, metadata, plots and optionally an animation of the top-down view.

Control sources (paper section II.B) share one interface, `command(t, plant) -> ControlCommand`, sampled at
the start of every control period: constant commands, a table file (controls.ControlTable), or the
interactive joystick (`heliman play`). A controller or trained policy (`--controller NAME`, or a scenario
with `control.type = "controller"`) drives the task environment named by `control.task` instead, whose
observations it reads; the run then also ends when the task does (success or failure). Either way one loop
(loop.run_loop) runs it and the same hooks record it. sim/scenario.py reads the scenario and builds its
plant.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import NonFiniteError
from ..io import RunFolder, write_json
from ..model import Plant
from ..model.params import ParameterError
from ..view.plots import plot_history
from .controls import ControlCommand, ControlTable
from .loop import ControlSource, Hook, OutcomeHook, PlantStepper, ProgressHook, RecorderHook, TaskStepper, run_loop
from .recorder import HistoryRecorder
from .scenario import (
    Scenario,
    build_plant,
    check_controller_run,
    check_duration,
    check_initial_pose,
    control_steps,
    effective_duration,
    load_scenario,
    scenario_aircraft,
    scenario_deck,
)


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


def source_for(scenario: Scenario, controls: str | Path | None = None, plant: Plant | None = None) -> ControlSource:
    """The scenario's own control source, or a table file given on the command line (checked against the
    plant's RSD, when given: a probe-force table's forces at most PROBE_FORCE_FACTOR times its force limit)."""
    tail = scenario.initial.tail_probe
    c = scenario.control
    if controls is not None or c.type == "table":
        table = ControlTable(controls if controls is not None else scenario.resolve_path(c.table))
        if plant is not None:
            table.check_force_limit(float(plant.rsd_max_force[0]))
        return TableSource(table, tail)
    if c.type == "constant":
        return ConstantSource(scenario)
    raise ParameterError(f"{scenario.source}: control.type = {c.type!r} needs a controller: run it with "
                         "`heliman simulate SCENARIO --controller NAME`")


VIDEO_FORMATS = ("gif", "mp4")


def check_video(video_format: str, packages: bool = True) -> None:
    """The video format is known and, with `packages`, what writes it is installed (checked before the run, so
    a missing package costs no simulation time)."""
    if video_format not in VIDEO_FORMATS:
        raise ParameterError(f"--video-format {video_format!r}: allowed {list(VIDEO_FORMATS)}")
    if not packages:
        return
    needed = ("pygame", "imageio", *(("imageio_ffmpeg",) if video_format == "mp4" else ()))
    missing = [m.replace("_", "-") for m in needed if importlib.util.find_spec(m) is None]
    if missing:
        raise ParameterError(f"--video needs {' and '.join(missing)}: pip install {' '.join(missing)} (or the "
                             "project's [render] extra)")


MAX_VIDEO_DURATION = 600.0
"""Longest run `--video` records, s: 1200 frames of 640x480, about 1.1 GB held until written (the default
scenario's 250 s take 0.45 GB)."""


class VideoHook(Hook):
    """Frames of the top-down view every `interval` s of simulated time, written as an animated GIF
    (`video_format="gif"`, the default) or an H.264 MP4 (`"mp4"`, imageio's ffmpeg writer, the
    imageio-ffmpeg package of the [render] extra)."""

    def __init__(self, plant: Plant, label: str, interval: float = 0.5, size: tuple[int, int] = (640, 480),
                 video_format: str = "gif") -> None:
        check_video(video_format)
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


def run_scenario(scenario: Scenario, source: ControlSource | None = None, duration: float | None = None,
                 progress: bool = True, plant: Plant | None = None, video: VideoHook | None = None,
                 extra_hooks: tuple[Hook, ...] = (), history: Path | None = None) -> tuple[Plant, HistoryRecorder]:
    """Run a scenario to its end; returns the plant and the history recorded every output_interval (streamed
    to the file `history` if given). A run that goes non-finite stops there (`recorder.nonfinite` says where)."""
    plant = plant or build_plant(scenario)
    stepper = PlantStepper(plant, source or source_for(scenario, plant=plant), scenario.control_period)
    rec = HistoryRecorder(plant, path=history)
    n_steps = control_steps(scenario, duration)
    hooks: list[Hook] = [RecorderHook(rec, round(scenario.output_interval / scenario.control_period))]
    if video is not None:
        hooks.append(video)
    if progress:
        hooks.append(ProgressHook(n_steps, scenario.name))
    try:
        run_loop(stepper, n_steps, [*hooks, *extra_hooks])
    finally:
        rec.close()
    return plant, rec


def run_controller(scenario: Scenario, controller: str | Any, duration: float | None = None, video: bool = False,
                   options: dict | None = None, allow_files: bool = False, history: Path | None = None,
                   video_format: str = "gif") -> tuple[Plant, HistoryRecorder, dict[str, Any], VideoHook | None]:
    """Run the scenario with a controller on the task `scenario.control.task`; returns the plant, its history
    (streamed to the file `history` if given), the task outcome and the video."""
    check_controller_run(scenario, f"the controller {controller!r}")
    s = scenario.initial
    reset_options = {"x": s.x, "y": s.y, "heading_deg": float(np.degrees(s.heading)),
                     "castor_deg": float(np.degrees(s.castor_angle)), "castor_mode": s.castor_mode,
                     "wind": tuple(scenario.wind)}
    aircraft, deck = scenario_aircraft(scenario), scenario_deck(scenario)
    check_initial_pose(scenario, aircraft, deck)
    stepper = TaskStepper(scenario.control.task, controller, aircraft=aircraft, deck=deck,
                          control_period=scenario.control_period,
                          physics_dt=scenario.dt, seed=scenario.seed, reset_options=reset_options,
                          options=options, allow_files=allow_files)
    rec = HistoryRecorder(stepper.plant, path=history)
    outcome = OutcomeHook(scenario.control.task, str(controller))
    writer = VideoHook(stepper.plant, f"{scenario.name}: {controller}", video_format=video_format) if video else None
    hooks: list[Hook] = [RecorderHook(rec, round(scenario.output_interval / scenario.control_period)), outcome]
    if writer is not None:
        hooks.append(writer)
    try:
        run_loop(stepper, control_steps(scenario, duration), hooks)
    finally:
        rec.close()
    return stepper.plant, rec, outcome.outcome, writer


def nonfinite_message(rec: HistoryRecorder, where: str) -> str:
    """The one-line report of a run that went non-finite (rec.nonfinite is set)."""
    nf = rec.nonfinite or {}
    last = nf.get("last_finite_row_t")
    kept = "no row was finite" if last is None else f"{where} holds the rows up to t = {last:.6g} s"
    return (f"the run went non-finite at t = {nf.get('t', math.nan):.6g} s ({nf.get('what')} is NaN or infinite): the "
            f"inputs are outside what the model can integrate; {kept}")


def write_outputs(out: Path, scenario: Scenario, plant: Plant, rec: HistoryRecorder, wall: float, plot: bool,
                  source_name: str, extra_meta: dict | None = None, duration: float | None = None,
                  command_line: dict[str, Any] | None = None) -> dict[str, np.ndarray]:
    """history.csv (unless it was streamed there), meta.json and history.png into the folder `out`; returns the
    history's columns (read back, at most recorder.PLOT_ROWS rows, for a streamed one). `duration`: the
    --duration override (None: the scenario's); `command_line`: the options the run was started with."""
    if rec.path is None:
        rec.write_csv(out / "history.csv")
    else:
        rec.close()
    h = rec.to_arrays()
    meta = {
        "heliman_version": __version__,
        "scenario": {k: v for k, v in asdict(scenario).items() if k != "base_dir"},
        "control_source": source_name,
        "duration": effective_duration(scenario, duration),
        "duration_from": "--duration" if duration is not None else "scenario",
        "simulated_time_s": None if rec.last is None else rec.last[0],
        "rows": rec.count,
        "dt": scenario.dt,
        "control_period": scenario.control_period,
        "output_interval": scenario.output_interval,
        "seed": scenario.seed,
        "aircraft": plant.aircraft.source,
        "deck": plant.deck.source,
        "wall_time_s": wall,
        "columns": rec.columns,
        "complete": rec.nonfinite is None,
        **({"command_line": command_line} if command_line is not None else {}),
        **(extra_meta or {}),
    }
    if rec.nonfinite is not None:
        meta["stopped"] = {**rec.nonfinite, "reason": "non-finite", "message": nonfinite_message(rec, "history.csv")}
    write_json(out / "meta.json", meta)
    if plot and rec.count:
        plot_history(h, plant.tire_names, out / "history.png", title=f"{scenario.name}: {scenario.description}",
                     deck=plant.deck)
    return h


def print_summary(scenario: Scenario, rec: HistoryRecorder, wall: float, out: str | Path) -> None:
    """The run's last row and peak probe force (exact, whatever the duration) on stdout."""
    if rec.last is None:
        print(f"scenario {scenario.name!r}: no finite row recorded -> {out}")
        return
    last = dict(zip(rec.columns, rec.last))
    print(f"scenario {scenario.name!r}: {last['t']:.1f} s simulated in {wall:.2f} s wall -> {out}")
    print(f"  final pose x = {last['x']:.3f} m, y = {last['y']:.3f} m, "
          f"heading = {np.degrees(last['psi']):.2f} deg, "
          f"castor = {np.degrees((last['castor'] + np.pi) % (2 * np.pi) - np.pi):.2f} deg")
    print(f"  probe force (helicopter frame) at the end: x = {last['probe_fx_h'] / 1e3:.3f} kN, "
          f"y = {last['probe_fy_h'] / 1e3:.3f} kN; peak |F| = {rec.peak_probe_force / 1e3:.2f} kN")


def command_line_record(args: argparse.Namespace) -> dict[str, Any]:
    """The parsed command line as meta.json records it (every option, defaults included)."""
    return {k: v for k, v in sorted(vars(args).items()) if k != "func"}


def run_simulate_cli(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    if args.duration is not None:
        check_duration(args.duration, scenario.control_period, "--duration")
    # --controls replaces the scenario's control, a controller too; --controller replaces any (argparse keeps
    # the two apart)
    own = (scenario.resolve_controller(scenario.control.controller)
           if scenario.control.type == "controller" and args.controls is None else None)
    controller = args.controller or own
    if controller is not None:
        check_controller_run(scenario, f"--controller {controller}" if args.controller else "a controller")
    duration = args.duration if args.duration is not None else scenario.duration
    if args.video and duration > MAX_VIDEO_DURATION:
        raise ParameterError(f"--video: a {duration:g} s run: at most {MAX_VIDEO_DURATION:g} s with --video (its "
                             "frames are held in memory until the animation is written, 2 per simulated second, "
                             "0.9 MB each); give --duration or run without --video")
    video_format = getattr(args, "video_format", "gif")
    check_video(video_format, packages=args.video)  # before the output folder is claimed
    t0 = time.perf_counter()
    with RunFolder(args.out, force=args.force) as out:
        history = out / "history.csv"
        if controller is not None:
            plant, rec, outcome, video = run_controller(scenario, controller, args.duration, video=args.video,
                                                        allow_files=args.controller is not None, history=history,
                                                        video_format=video_format)
            source_name, extra = f"controller:{controller}", {"outcome": outcome}
        else:
            plant = build_plant(scenario)
            source = source_for(scenario, args.controls, plant=plant)
            video = VideoHook(plant, scenario.name, video_format=video_format) if args.video else None
            plant, rec = run_scenario(scenario, source, args.duration, plant=plant, video=video, history=history)
            source_name, extra = (f"table:{args.controls}" if args.controls else scenario.control.type), None
        wall = time.perf_counter() - t0
        write_outputs(out, scenario, plant, rec, wall, not args.no_plot, source_name, extra_meta=extra,
                      duration=args.duration, command_line=command_line_record(args))
        if video is not None and video.frames:
            video.write(out / "animation")
    print_summary(scenario, rec, wall, args.out)
    if rec.nonfinite is not None:
        raise NonFiniteError(f"{scenario.source}: {nonfinite_message(rec, f'{args.out}/history.csv')} (meta.json "
                             "says so too)")
    if controller is not None:
        result = "success" if outcome["is_success"] else (outcome["failure"] or "not finished")
        print(f"  {outcome['task']} with {controller}: {result} after {outcome['time_s']:.1f} s; peak probe force "
              f"{outcome['peak_probe_force_kN']:.1f} kN ({outcome['peak_probe_force_pct']:.0f} % of the RSD limit), "
              f"peak tire side-force ratio {outcome['peak_side_force_ratio']:.2f}, min hangar clearance "
              f"{outcome['min_hangar_clearance_m']:.2f} m, cost {outcome['cost']:.0f}")
    return 0
