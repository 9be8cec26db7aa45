"""The simulation loop: one loop for `heliman simulate` (any control source), `heliman play`, the validation
cases and the controller-in-the-loop runs, with pluggable steppers and per-step hooks.

A stepper advances one control period at a time:

- `PlantStepper`: a one-env plant driven by a control source (`command(t, plant) -> ControlCommand`:
  constant commands, a control table, the interactive joystick), the commands applied by `Driver`;
- `TaskStepper`: a task environment driven by a controller or policy (heliman_env.controllers), which
  reads the task's observations and may end the run (success or failure).

Hooks see the stepper at the start, after every control period and at the end: the history recorder, the
video writer, the live window and real-time pacing of `heliman play`, the progress bar, the task outcome.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from ..controllers import ControllerError, controller_name, make_controller, setup_controller
from ..envs import get_task
from ..envs.wrappers import JoystickActions
from ..errors import HeliManInputError
from ..model import Plant
from .controls import ControlCommand
from .recorder import HistoryRecorder


class ControlSource(Protocol):
    """Anything that gives the command for the control period starting at time t (None: stop the run)."""

    def command(self, t: float, plant: Plant) -> ControlCommand | None: ...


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
            n_locks = int(p.lock_angle_count[0])
            p.set_castor_mode((int(p.selected_castor_mode[0]) + 1) % (n_locks + 1))
        self.steer_prev = cmd.steer
        p.set_tail_probe(cmd.tail_probe)


class Stepper(Protocol):
    plant: Plant
    control_period: float
    terminated: bool  # the task ended (success or failure)
    stopped: bool  # the run ends: terminated, truncated, or the control source asked to stop

    def start(self) -> None: ...

    def advance(self, k: int) -> bool:
        """Simulate control period k; False if nothing was simulated (the run stops)."""


class PlantStepper:
    """A one-env plant under a control source, one control period (`substeps` RK4 steps) per advance."""

    def __init__(self, plant: Plant, source: ControlSource, control_period: float) -> None:
        self.plant = plant
        self.source = source
        self.control_period = float(control_period)
        self.substeps = round(control_period / plant.dt)
        self.driver = Driver(plant)
        self.terminated = False
        self.stopped = False

    def _apply(self, t: float) -> bool:
        cmd = self.source.command(t, self.plant)
        if cmd is None:
            self.stopped = True
            return False
        self.driver.apply(cmd)
        return True

    def start(self) -> None:
        """Time 0: the first command applied and the outputs read with it."""
        self._apply(0.0)
        self.plant.update_outputs()

    def advance(self, k: int) -> bool:
        """Control period k (its command was applied by `start` for k = 0)."""
        if self.stopped or (k > 0 and not self._apply(k * self.control_period)):
            return False
        self.plant.step(self.substeps)
        return True


class _SingleAsVector:
    """What a batched controller's setup(env) reads, for a single env: num_envs, spaces, unwrapped.core."""

    def __init__(self, env: Any) -> None:
        self.num_envs = 1
        self.unwrapped = self
        self.core = env.unwrapped.core
        self.single_observation_space = env.observation_space
        self.single_action_space = env.action_space


def _batched(info: dict[str, Any]) -> dict[str, np.ndarray]:
    return {k: np.asarray([v]) for k, v in info.items()}


class TaskStepper:
    """A task environment (one aircraft) under a batched controller of heliman_env.controllers."""

    def __init__(self, task: str, controller: Any, *, aircraft: Any, deck: Any, control_period: float,
                 physics_dt: float, seed: int, reset_options: dict[str, Any], options: dict | None = None,
                 allow_files: bool = False) -> None:
        self.controller = make_controller(controller, options, allow_files=allow_files)
        self.label = controller_name(self.controller, controller)
        self.task = get_task(task)
        from ..envs.registry import ENV_CLASSES

        env_class = ENV_CLASSES[self.task.env_id][0]
        env = env_class(aircraft=aircraft, deck=deck, control_period=control_period, physics_dt=physics_dt,
                        actions=getattr(self.controller, "actions", "full"), max_episode_steps=10**9)
        self.env = JoystickActions(env) if getattr(self.controller, "action_mode", "velocity") == "joystick" else env
        self.plant = env.core.plant
        self.control_period = float(control_period)
        self.seed = int(seed)
        self.reset_options = dict(reset_options)
        self.terminated = False
        self.stopped = False
        self.obs: np.ndarray | None = None
        self.info: dict[str, Any] = {}

    def start(self) -> None:
        self.obs, self.info = self.env.reset(seed=self.seed, options=self.reset_options)
        c = self.controller
        setup_controller(c, _SingleAsVector(self.env), self.label)
        if hasattr(c, "reset"):
            c.reset(np.ones(1, dtype=bool))

    def advance(self, k: int) -> bool:
        if k == 0:  # a controller that does not fit the env (another observation space) fails here
            try:
                action = np.asarray(self.controller(self.obs[None, :], _batched(self.info)))[0]
            except HeliManInputError:
                raise
            except ValueError as exc:
                raise ControllerError(f"controller {self.label!r} fails on its first observation of shape "
                                      f"{self.obs.shape}: {exc}") from exc
        else:
            action = np.asarray(self.controller(self.obs[None, :], _batched(self.info)))[0]
        self.obs, _, terminated, truncated, self.info = self.env.step(action)
        self.terminated = bool(terminated)
        self.stopped = bool(terminated or truncated)
        return True


class StopRun(Exception):
    """Raised by a hook to end the run after the current control period (the end hooks still run): the
    recorder raises it when the run goes non-finite."""


class Hook:
    """Called by `run_loop` at the start, after every control period k and at the end (no-ops by default);
    `start` or `after_step` may raise StopRun to end the run there."""

    def start(self, stepper: Stepper) -> None: ...

    def after_step(self, stepper: Stepper, k: int) -> None: ...

    def end(self, stepper: Stepper) -> None: ...


def run_loop(stepper: Stepper, n_steps: int, hooks: Sequence[Hook] = ()) -> int:
    """Run up to n_steps control periods; returns the number run (fewer when the stepper stops or a hook
    raises StopRun)."""
    stepper.start()
    done = 0
    try:
        for h in hooks:
            h.start(stepper)
        for k in range(n_steps):
            if not stepper.advance(k):
                break
            done = k + 1
            for h in hooks:
                h.after_step(stepper, k)
            if stepper.stopped:
                break
    except StopRun:
        pass
    for h in hooks:
        h.end(stepper)
    return done


class RecorderHook(Hook):
    """Samples the plant's history row at the start, every `every` control periods and when a task ends.
    Checks the state every control period: a run that goes non-finite stops there (StopRun), its history
    holding the rows up to the last finite one and the recorder saying where (`recorder.nonfinite`). Put it
    first among the hooks, so that no other hook sees the non-finite step."""

    def __init__(self, recorder: HistoryRecorder, every: int) -> None:
        self.recorder = recorder
        self.every = int(every)

    def start(self, stepper: Stepper) -> None:
        if not self.recorder.sample():
            raise StopRun

    def after_step(self, stepper: Stepper, k: int) -> None:
        rec = self.recorder
        if not rec.state_is_finite():
            rec.note_nonfinite("the integrated state")
            raise StopRun
        if ((k + 1) % self.every == 0 or stepper.terminated) and not rec.sample():
            raise StopRun


class ProgressHook(Hook):
    """A tqdm bar, shown only once the run has taken 2 s of wall time (short runs print nothing)."""

    def __init__(self, total: int, label: str) -> None:
        self.total = total
        self.label = label
        self.bar = None

    def start(self, stepper: Stepper) -> None:
        from tqdm import tqdm

        self.bar = tqdm(total=self.total, unit="step", desc=self.label, leave=False, delay=2.0)

    def after_step(self, stepper: Stepper, k: int) -> None:
        self.bar.update()

    def end(self, stepper: Stepper) -> None:
        if self.bar is not None:  # None when an earlier hook stopped the run at its start
            self.bar.close()


class OutcomeHook(Hook):
    """The task outcome of a TaskStepper run: success or failure, time, peak probe force and side-force ratio,
    least clearance, cumulative cost (read from the env's info after every step)."""

    def __init__(self, task: str, controller: str) -> None:
        self.outcome: dict[str, Any] = {"task": task, "controller": controller, "is_success": False,
                                        "failure": "", "steps": 0}
        self.peak_force = 0.0
        self.peak_ratio = 0.0
        self.min_clearance = np.inf
        self.cost = 0.0

    def start(self, stepper: TaskStepper) -> None:
        self.min_clearance = float(stepper.info["hangar_clearance"])

    def after_step(self, stepper: TaskStepper, k: int) -> None:
        info = stepper.info
        self.peak_force = max(self.peak_force, float(info["peak_probe_force"]))
        self.peak_ratio = max(self.peak_ratio, float(np.max(info["tire_side_force_ratio"])))
        self.min_clearance = min(self.min_clearance, float(info["hangar_clearance"]))
        self.cost += float(info["cost"])
        self.outcome["steps"] = k + 1
        if stepper.stopped:
            self.outcome["is_success"] = bool(info["is_success"])
            self.outcome["failure"] = str(info["failure"])

    def end(self, stepper: TaskStepper) -> None:
        limit = float(stepper.plant.rsd_max_force[0])
        self.outcome.update({
            "time_s": self.outcome["steps"] * stepper.control_period, "peak_probe_force_kN": self.peak_force / 1e3,
            "peak_probe_force_pct": 100.0 * self.peak_force / limit, "peak_side_force_ratio": self.peak_ratio,
            "min_hangar_clearance_m": self.min_clearance, "cost": self.cost})
