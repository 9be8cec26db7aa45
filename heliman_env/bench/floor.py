"""The free-castor floor of a scenario: the largest lateral probe force that its wind and deck motion put
on the probe while the tail wheel is free and the aircraft rolls along the task's nominal track, whatever
the controller (docs/benchmarks.md, "The floor"). The force at one instant is model/floor.py's.

The nominal track of a task (Task.nominal_track) is a list of legs, each forward or aft, a distance or to
the goal, flown at the RSD's top speed after its acceleration; the floor of a leg is the largest |F_probe,y|
over its time, the wind and the deck motion read at that time of the scenario's own record (the times of
the episode: the nominal track starts at t = 0). A scenario's floor is the largest over its legs;
`floor_forward` and `floor_aft` split it by direction (0 where the task has no leg that way).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..model.floor import floor_force, levers

SAMPLE = 0.5
"""s: the floor is evaluated along the nominal track at this interval (the gusts' shortest period is 3 s)."""


def track_times(distance: float, speed: float, acceleration: float) -> float:
    """s: the time of a leg of `distance` m at the RSD's top speed after its acceleration and braking."""
    ramp = speed / acceleration
    if distance <= speed * ramp:
        return 2.0 * math.sqrt(distance / acceleration)
    return distance / speed + ramp


def leg_positions(distance: float, speed: float, acceleration: float, times: np.ndarray) -> np.ndarray:
    """m along a leg at `times` from its start (trapezoidal speed profile, symmetric)."""
    total = track_times(distance, speed, acceleration)
    ramp = min(speed / acceleration, total / 2.0)
    top = acceleration * ramp
    out = np.empty_like(times)
    for k, t in enumerate(times):
        if t <= ramp:
            out[k] = 0.5 * acceleration * t * t
        elif t >= total - ramp:
            left = max(total - t, 0.0)
            out[k] = distance - 0.5 * acceleration * left * left
        else:
            out[k] = 0.5 * acceleration * ramp * ramp + top * (t - ramp)
    return out


def scenario_floors(plant: Any, task: Any, goals: np.ndarray, starts: np.ndarray, env_ids: np.ndarray,
                    speed: float, acceleration: float) -> np.ndarray:
    """(len(env_ids), 2) floors, N: forward and aft, of the envs' scenarios as drawn (their parameter and
    input rows at the reset), along the task's nominal track from each env's start (x, y) to its goal x."""
    lev = levers(plant.aircraft)
    out = np.zeros((len(env_ids), 2))
    for row, i in enumerate(env_ids):
        p, u = plant.params[i], plant.inputs[i]
        t0, x0 = 0.0, float(starts[row, 0])
        y0 = float(starts[row, 1])
        for direction_name, distance in task.nominal_track:
            direction = 1.0 if direction_name == "forward" else -1.0
            length = abs(float(goals[row]) - x0) if distance == "goal" else float(distance)
            if length <= 0.0:
                continue
            span = track_times(length, speed, acceleration)
            times = np.arange(0.0, span + 1e-9, SAMPLE)
            xs = x0 + direction * leg_positions(length, speed, acceleration, times)
            force = max(abs(floor_force(p, u, lev, t0 + t, x, y0, direction, speed)) for t, x in zip(times, xs,
                                                                                                 strict=True))
            column = 0 if direction > 0 else 1
            out[row, column] = max(out[row, column], force)
            t0 += span
            x0 = float(xs[-1])
    return out
