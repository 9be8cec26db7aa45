"""HeliMan/Stow-v1: straighten a landed aircraft, then traverse it into the hangar, in one episode."""

from __future__ import annotations

import math
from dataclasses import replace

from ..model._jit import jit
from . import quantities as Q
from .observation import HANDLING_OBSERVATION_V1, HANDLING_OBSERVATION_V2
from .straighten import SETTLED_START, V1_MODEL, VERSION_HISTORY, VERSION_HISTORY_V2, alignment
from .task import Start, Task, TaskDocs, goal_stow_pose
from .terms import HANDLING_COSTS_V1, HANDLING_COSTS_V2, HANDLING_FAILURES, HANDLING_REWARD_V1, HANDLING_REWARD_V2
from .traverse import distance_after_braking, stowed

HEADING_SCALE = math.radians(15.0)  # rad: the traverse's heading term, 1 at 15 deg


@jit
def stow_potential(q):
    """-(d_b / D + Straighten's alignment + p |heading error| / 15 deg), d_b the distance after braking, D the
    start's distance to the goal and p = 1 - |x_goal - x| / D the progress along the track: the
    straightening's terms, the traverse's progress, and the heading a forward tow must hold, counted as the
    aircraft gets under way (while it is straightened near the start the castor's swing may yaw it)."""
    remaining = abs(q[Q.X_TO_GOAL]) / q[Q.GOAL_DISTANCE]
    progress = min(max(1.0 - remaining, 0.0), 1.0)
    heading = progress * abs(q[Q.HEADING_ERROR]) / HEADING_SCALE
    return -(distance_after_braking(q) / q[Q.GOAL_DISTANCE] + alignment(q) + heading)


@jit
def stow_goal(quantities, env_ids, potential, goal_met):
    for i in env_ids:
        potential[i] = stow_potential(quantities[i])
        goal_met[i] = stowed(quantities[i])


STOW = Task(
    name="stow", version=1, summary="Straighten and traverse into the hangar in one episode", episode_time=250.0,
    start=Start(x=(-1.0, 1.0), y=(-1.0, 1.0), heading_deg=(-30.0, 30.0), castor_deg=(-180.0, 180.0), castor_mode=0),
    goal=goal_stow_pose, goal_kernel=stow_goal, hold_time=0.0, manoeuvre=("straighten", "traverse"),
    nominal_track=(("aft", 3.0), ("forward", "goal")), suite_seed=1_300_000, observation=HANDLING_OBSERVATION_V1,
    reward=HANDLING_REWARD_V1, costs=HANDLING_COSTS_V1,
    cost_budget=2.0, failures=HANDLING_FAILURES, defaults=V1_MODEL,
    docs=TaskDocs(
        description="""
The whole deck-handling job: the aircraft starts as in Straighten-v1 (yawed, offset, castor anywhere and
free) and must end stowed in the hangar as in Traverse-v1 (c.m. x = 18 m, y = 0, heading 0, within 0.15 m
and 1 deg, stopped). The plant is the full HeliMan model (heliman_env.model.Plant).""",
        potential="""
Phi = -(d_b / D + A + p |heading error| / 15 deg), d_b the distance after braking of Traverse-v1, D the
start's distance to the goal, A the alignment terms of Straighten-v1 and p = 1 - |x_goal - x| / D the
progress along the track (the forward tow's heading counts as the aircraft gets under way).""",
        starting_state="""
As Straighten-v1: x ~ U(-1, 1) m, y ~ U(-1, 1) m, heading ~ U(-30, 30) deg, castor ~ U(-180, 180) deg, free.""",
        episode_end="""
Termination: success (stowed and stopped) or failure ("off_deck", "hangar_collision").""",
        version_history=VERSION_HISTORY,
    ),
)  # fmt: skip

STOW_V2 = replace(STOW, version=2, start=replace(STOW.start, **SETTLED_START),
                  observation=HANDLING_OBSERVATION_V2, reward=HANDLING_REWARD_V2, costs=HANDLING_COSTS_V2,
                  defaults={}, docs=replace(STOW.docs, version_history=VERSION_HISTORY_V2))

TASKS = (STOW, STOW_V2)
"""The versions this file defines (registered by envs/registry.py)."""
