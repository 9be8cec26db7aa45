"""`heliman play`: fly the RSD interactively, as the ASIST operator does (paper section II.B.1).

A gamepad (pygame joystick: left stick, buttons 0 float and 1 steer) is used when present, else the
keyboard: arrow keys are the joystick axes (up: toward the hangar, left: to port), SPACE holds float,
S is the steer button, ESC or Q ends. The joystick goes through the Fig 14 profile. The run is paced in
real time (or faster with --speed), shows the top-down view with a live panel of forces and tire
deflections, and records the inputs, one row per control period, to `inputs.csv` in the joystick table
form: `heliman simulate SCENARIO --controls OUT/inputs.csv` replays the same trajectory bit for bit.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import NonFiniteError
from ..io import RunFolder
from ..model.params import ParameterError
from .controls import ControlCommand, joystick_velocity, write_joystick_table
from .loop import Hook, PlantStepper, RecorderHook, run_loop
from .recorder import HistoryRecorder
from .scenario import build_plant, check_duration, load_scenario
from .simulate import command_line_record, nonfinite_message, print_summary, write_outputs


@dataclass
class InputState:
    """The operator's joystick and buttons; keyboard keys held are tracked from KEYDOWN/KEYUP events (so
    scripted events work under the SDL dummy driver too)."""

    jx: float = 0.0
    jy: float = 0.0
    float_button: bool = False
    steer_button: bool = False
    quit: bool = False
    keys: set[int] = field(default_factory=set)

    def handle(self, event: object, pygame: object) -> None:
        pg = pygame
        if event.type == pg.QUIT:
            self.quit = True
        elif event.type == pg.KEYDOWN:
            if event.key in (pg.K_ESCAPE, pg.K_q):
                self.quit = True
            self.keys.add(event.key)
        elif event.type == pg.KEYUP:
            self.keys.discard(event.key)
        k = self.keys
        self.jx = (1.0 if pg.K_UP in k else 0.0) - (1.0 if pg.K_DOWN in k else 0.0)
        self.jy = (1.0 if pg.K_LEFT in k else 0.0) - (1.0 if pg.K_RIGHT in k else 0.0)
        self.float_button = pg.K_SPACE in k
        self.steer_button = pg.K_s in k

    def read_gamepad(self, pad: object) -> None:
        # Left stick: up (negative axis 1) toward the hangar, left (negative axis 0) to port.
        self.jx = -float(pad.get_axis(1))
        self.jy = -float(pad.get_axis(0))
        self.float_button = bool(pad.get_numbuttons() > 0 and pad.get_button(0))
        self.steer_button = bool(pad.get_numbuttons() > 1 and pad.get_button(1))


class JoystickSource:
    """The operator's joystick as a control source: pygame events (or scripted ones) and a gamepad when
    present, through Fig 14; every command issued is logged for the replay table. None ends the run."""

    def __init__(self, pygame: Any, scenario_tail_probe: bool, script: list[tuple[float, object]]) -> None:
        self.pygame = pygame
        self.tail_probe = scenario_tail_probe
        self.script = script
        self.state = InputState()
        self.pad = None
        if pygame.joystick.get_count() > 0:
            self.pad = pygame.joystick.Joystick(0)
            self.pad.init()
        self.log: dict[str, list[float]] = {"t": [], "jx": [], "jy": [], "float_button": [], "steer_button": []}

    def command(self, t: float, plant: Any) -> ControlCommand | None:
        state = self.state
        while self.script and self.script[0][0] <= t + 1e-9:
            state.handle(self.script.pop(0)[1], self.pygame)
        for event in self.pygame.event.get():
            state.handle(event, self.pygame)
        if self.pad is not None:
            state.read_gamepad(self.pad)
        if state.quit:
            return None
        jx, jy = float(np.clip(state.jx, -1, 1)), float(np.clip(state.jy, -1, 1))
        vmax = plant.rsd_max_speed[0]
        vx, vy = joystick_velocity(jx, jy, float(vmax[0]), float(vmax[1]))
        for name, v in (("t", t), ("jx", jx), ("jy", jy), ("float_button", float(state.float_button)),
                        ("steer_button", float(state.steer_button))):
            self.log[name].append(v)
        return ControlCommand("rsd", vx=float(vx), vy=float(vy), float_on=state.float_button,
                              steer=state.steer_button, tail_probe=self.tail_probe)


class WindowHook(Hook):
    """The live top-down window with the joystick read-out, paced to `speed` simulated seconds per wall
    second (unless headless)."""

    def __init__(self, renderer: Any, source: JoystickSource, speed: float, headless: bool) -> None:
        self.renderer = renderer
        self.source = source
        self.speed = speed
        self.headless = headless
        self.t_wall0 = time.perf_counter()

    def start(self, stepper: Any) -> None:
        self.t_wall0 = time.perf_counter()

    def after_step(self, stepper: Any, k: int) -> None:
        log = self.source.log
        lines = ["arrows: joystick  SPACE: float  S: steer  ESC: quit",
                 f"joystick x {log['jx'][-1]:+.1f}  y {log['jy'][-1]:+.1f}"]
        frame = self.renderer.draw(stepper.plant, 0, extra_lines=lines)
        self.renderer.show(frame)
        if not self.headless:
            lag = (k + 1) * stepper.control_period / self.speed - (time.perf_counter() - self.t_wall0)
            if lag > 0:
                time.sleep(lag)


def run_play(scenario_name: str, out: str, force: bool = False, duration: float | None = None,
             speed: float = 1.0, scripted_events: Iterable[tuple[float, object]] | None = None,
             headless: bool = False, command_line: dict[str, Any] | None = None) -> int:
    """Run the interactive session; `scripted_events` (time, pygame event) replace the operator (tests)."""
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not (math.isfinite(speed) and speed > 0):
        raise ParameterError(f"--speed {speed}: must be a positive finite number")
    scenario = load_scenario(scenario_name)
    if duration is not None:
        check_duration(duration, scenario.control_period, "--duration")
    if headless:
        os.environ["SDL_VIDEODRIVER"] = "dummy"
    import pygame

    from ..view.render import TopDownRenderer

    with RunFolder(out, force=force) as folder:
        plant = build_plant(scenario)
        renderer = TopDownRenderer(plant.aircraft, plant.deck, render_mode="human", follow=False)
        pygame.init()
        source = JoystickSource(pygame, scenario.initial.tail_probe, sorted(scripted_events or [], key=lambda e: e[0]))
        rec = HistoryRecorder(plant, path=folder / "history.csv")
        n_steps = max(1, round((duration if duration is not None else scenario.duration) / scenario.control_period))
        window = WindowHook(renderer, source, speed, headless)
        stepper = PlantStepper(plant, source, scenario.control_period)
        try:
            run_loop(stepper, n_steps, [RecorderHook(rec, round(scenario.output_interval / scenario.control_period)),
                                        window])
        finally:
            rec.close()
        renderer.close()
        wall = time.perf_counter() - window.t_wall0
        log = source.log
        write_joystick_table(folder / "inputs.csv", log["t"], log["jx"], log["jy"], log["float_button"],
                             log["steer_button"])
        write_outputs(folder, scenario, plant, rec, wall, plot=True, source_name="play (joystick)",
                      duration=duration, command_line=command_line)
    print_summary(scenario, rec, wall, out)
    if rec.nonfinite is not None:
        raise NonFiniteError(f"{scenario.source}: {nonfinite_message(rec, f'{out}/history.csv')}")
    # The replay runs the scenario's duration unless told otherwise: give it the session's own length when
    # the session ended early (ESC) or ran for --duration.
    length = len(log["t"]) * scenario.control_period
    until = "" if abs(length - scenario.duration) < 1e-9 else f" --duration {length:g}"
    print(f"  inputs recorded to {out}/inputs.csv: replay with heliman simulate {scenario_name} "
          f"--controls {out}/inputs.csv{until}")
    return 0


def run_play_cli(args: argparse.Namespace) -> int:
    return run_play(args.scenario, args.out, args.force, args.duration, args.speed, headless=args.headless,
                    command_line=command_line_record(args))
