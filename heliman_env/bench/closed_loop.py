"""A controller in the loop of the engineering simulator (paper section II.B.3): `heliman simulate SCENARIO
--controller NAME`, or a scenario whose control is `type = "controller"`.

The scenario's aircraft, deck, initial state, wind and step sizes are given to the task environment named
by `control.task` (its observations are what controllers read); the controller drives it until the task
ends (success or failure) or the scenario's duration runs out, and the time history of the plant is
recorded and written exactly as for the other control sources, with the task's metrics printed.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from ..envs import StowEnv, StraightenEnv, TraverseEnv
from ..envs import kernels as K
from ..model import load_aircraft, load_deck
from ..model.plant import Plant
from ..sim.recorder import HistoryRecorder, RunFolder
from ..sim.scenario import Scenario, load_scenario
from ..sim.simulate import VideoWriter, print_summary, write_outputs
from .controller import make_controller

TASK_ENVS = {"straighten": StraightenEnv, "traverse": TraverseEnv, "stow": StowEnv}


def _batched_info(info: dict[str, Any]) -> dict[str, np.ndarray]:
    return {k: np.asarray([v]) for k, v in info.items()}


def run_closed_loop(scenario: Scenario, controller: str | Any, duration: float | None = None,
                    video: bool = False, options: dict | None = None) -> tuple[Plant, HistoryRecorder,
                                                                                dict[str, Any], VideoWriter | None]:
    """Run the scenario with the controller; returns the plant, its history, the task outcome, the video."""
    ctrl = make_controller(controller, options)
    task = scenario.control.task
    env = TASK_ENVS[task](
        aircraft=load_aircraft(scenario.resolve(scenario.aircraft)), deck=load_deck(scenario.resolve(scenario.deck)),
        control_period=scenario.control_period, physics_dt=scenario.dt,
        castor_policy=getattr(ctrl, "castor_policy", "agent"), action_mode=getattr(ctrl, "action_mode", "velocity"),
        max_episode_steps=10**9,
    )
    s = scenario.initial
    reset_options = {"x": s.x, "y": s.y, "heading_deg": float(np.degrees(s.heading)),
                     "castor_deg": float(np.degrees(s.castor_angle)), "castor_mode": s.castor_mode}
    obs, info = env.reset(seed=scenario.seed, options=reset_options)
    core = env.core
    core.task[0, K.K_WIND_X], core.task[0, K.K_WIND_Y] = scenario.wind  # the scenario's steady wind
    K.apply_wind(core.plant.state, core.task, core.plant.inputs)
    core.observe_reset(np.array([0]))
    obs, info = core.buf["obs"][0].copy(), env.core.info_arrays()
    info = {k: v[0] for k, v in info.items()}
    if hasattr(ctrl, "setup"):
        ctrl.setup(_SingleAsVector(env))
    if hasattr(ctrl, "reset"):
        ctrl.reset(np.ones(1, dtype=bool))
    plant = core.plant
    rec = HistoryRecorder(plant)
    rec.sample()
    writer = VideoWriter(plant) if video else None
    if writer is not None:
        writer.maybe_capture(plant, f"{scenario.name}: {controller}")
    record_every = round(scenario.output_interval / scenario.control_period)
    n_steps = round((duration if duration is not None else scenario.duration) / scenario.control_period)
    outcome = {"task": task, "controller": str(controller), "is_success": False, "failure": "", "steps": 0}
    peak_force = 0.0
    peak_ratio = 0.0
    min_clearance = float(info["hangar_clearance"])
    cost = 0.0
    for k in range(n_steps):
        action = np.asarray(ctrl(obs[None, :], _batched_info(info)))[0]
        obs, _, terminated, truncated, info = env.step(action)
        peak_force = max(peak_force, float(info["probe_force_magnitude"]))
        peak_ratio = max(peak_ratio, float(np.max(info["tire_side_force_ratio"])))
        min_clearance = min(min_clearance, float(info["hangar_clearance"]))
        cost += float(info["cost"])
        if (k + 1) % record_every == 0 or terminated:
            rec.sample()
        if writer is not None:
            writer.maybe_capture(plant, f"{scenario.name}: {controller}")
        outcome["steps"] = k + 1
        if terminated or truncated:
            outcome["is_success"] = bool(info["is_success"])
            outcome["failure"] = str(info["failure"])
            break
    outcome.update({"time_s": outcome["steps"] * scenario.control_period, "peak_probe_force_kN": peak_force / 1e3,
                    "peak_probe_force_pct": 100.0 * peak_force / plant.deck.rsd_max_force,
                    "peak_side_force_ratio": peak_ratio, "min_hangar_clearance_m": min_clearance, "cost": cost})
    return plant, rec, outcome, writer


class _SingleAsVector:
    """What a batched controller's setup(env) reads, for a single env: num_envs, spaces, unwrapped.core."""

    def __init__(self, env: Any) -> None:
        self.num_envs = 1
        self.unwrapped = self
        self.core = env.core
        self.single_observation_space = env.observation_space
        self.single_action_space = env.action_space


def run_closed_loop_cli(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    controller = args.controller or scenario.control.controller
    if args.duration is not None and not args.duration > 0:
        raise ValueError(f"--duration {args.duration}: must be positive")
    t0 = time.perf_counter()
    with RunFolder(args.out, force=args.force) as out:
        plant, rec, outcome, writer = run_closed_loop(scenario, controller, args.duration, video=args.video)
        wall = time.perf_counter() - t0
        h = write_outputs(out, scenario, plant, rec, wall, not args.no_plot, f"controller:{controller}",
                          extra_meta={"outcome": outcome})
        if writer is not None:
            writer.write(out / "animation")
    print_summary(scenario, h, wall, args.out)
    result = "success" if outcome["is_success"] else (outcome["failure"] or "not finished")
    print(f"  {outcome['task']} with {controller}: {result} after {outcome['time_s']:.1f} s; peak probe force "
          f"{outcome['peak_probe_force_kN']:.1f} kN ({outcome['peak_probe_force_pct']:.0f} % of the RSD limit), "
          f"peak tire side-force ratio {outcome['peak_side_force_ratio']:.2f}, min hangar clearance "
          f"{outcome['min_hangar_clearance_m']:.2f} m, cost {outcome['cost']:.0f}")
    return 0
