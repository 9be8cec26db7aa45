"""HeliMan/Traverse-v1: traverse a straightened aircraft along the track into the hangar."""

from __future__ import annotations

import math
from dataclasses import replace

from ..model._jit import jit
from . import quantities as Q
from .observation import HANDLING_OBSERVATION_V1, HANDLING_OBSERVATION_V2
from .straighten import PROBE_WEIGHT, SETTLED_START, V1_MODEL, VERSION_HISTORY, VERSION_HISTORY_V2
from .task import Start, Task, TaskDocs, goal_stow_pose
from .terms import HANDLING_COSTS_V1, HANDLING_COSTS_V2, HANDLING_FAILURES, HANDLING_REWARD_V1, HANDLING_REWARD_V2

POSITION_TOLERANCE = 0.15  # m, c.m. x and y from the stow pose
HEADING_TOLERANCE = math.radians(1.0)  # rad
SPEED_TOLERANCE = 0.02  # m/s: stopped
YAW_RATE_TOLERANCE = 0.01  # rad/s
LATERAL_SCALE = 0.5  # m: the potential's lateral term is 1 with the main axle 0.5 m off the track
BRAKING = 0.1  # m/s^2: the deceleration of the potential's braking curve (0.4 of the RSD's limit)
HEADING_SCALE = math.radians(5.0)  # rad: the potential's heading term is 1 at a 5 deg error


@jit
def distance_after_braking(q):
    """|x_goal - x - v_x |v_x| / (2 a)|, m: how far from the goal the aircraft would stop if it braked now at
    BRAKING. Zero at the goal at rest and all along the braking curve into it, so a potential of it rises
    as the aircraft gets under way toward the goal and falls when it stops short or overshoots."""
    vx = q[Q.VX]
    return abs(q[Q.X_TO_GOAL] - vx * abs(vx) / (2.0 * BRAKING))


@jit
def stowed(q):
    """The stow goal of task quantity row q: c.m. at the goal within 0.15 m, heading within 1 deg, stopped."""
    return (abs(q[Q.X_TO_GOAL]) < POSITION_TOLERANCE and abs(q[Q.Y_TO_GOAL]) < POSITION_TOLERANCE
            and abs(q[Q.HEADING_ERROR]) < HEADING_TOLERANCE and q[Q.SPEED] < SPEED_TOLERANCE
            and abs(q[Q.YAW_RATE]) < YAW_RATE_TOLERANCE)


@jit
def traverse_potential(q):
    """-(distance after braking / start distance + (|axle y| + 0.25 |probe y|) / 0.5 m + |heading error| / 5 deg),
    dimensionless: 1 for the fore-aft distance still to go at the start, plus the lateral offsets that steer
    it through the door and the heading error, which a forward tow with the tail wheel free must hold
    (directionally unstable, it diverges at about V / 1.4 m)."""
    lateral = abs(q[Q.AXLE_LATERAL]) + PROBE_WEIGHT * abs(q[Q.PROBE_LATERAL])
    return -(distance_after_braking(q) / q[Q.GOAL_DISTANCE] + lateral / LATERAL_SCALE
             + abs(q[Q.HEADING_ERROR]) / HEADING_SCALE)


@jit
def traverse_goal(quantities, env_ids, potential, goal_met):
    for i in env_ids:
        potential[i] = traverse_potential(quantities[i])
        goal_met[i] = stowed(quantities[i])


TRAVERSE = Task(
    name="traverse", version=1, summary="Traverse an aligned aircraft into the hangar and stow it",
    episode_time=150.0,
    start=Start(x=(-0.5, 0.5), y=(-0.1, 0.1), heading_deg=(-1.0, 1.0), castor_deg=(0.0, 0.0), castor_mode=0),
    goal=goal_stow_pose, goal_kernel=traverse_goal, hold_time=0.0, manoeuvre=("traverse",), suite_seed=1_200_000,
    observation=HANDLING_OBSERVATION_V1, reward=HANDLING_REWARD_V1, costs=HANDLING_COSTS_V1, cost_budget=1.0,
    failures=HANDLING_FAILURES, defaults=V1_MODEL,
    docs=TaskDocs(
        description="""
The aircraft starts aligned on the track near the landing spot (small errors), tail wheel free and trailing,
probe held by the RSD. The controller traverses it along the track, through the 5 m hangar door, and stows
it at the stow pose (c.m. x = 18 m, y = 0, heading 0) within 0.15 m and 1 deg, stopped (speed < 0.02 m/s,
yaw rate < 0.01 rad/s). Towed forward from the probe, which is behind the main gear, a free-castored
aircraft is directionally unstable: it must be steered, or its tail wheel locked with the steer switch.
The folded outline (12.47 m x 3.26 m) passes the door with 0.87 m each side when centred. The plant is the
full HeliMan model (heliman_env.model.Plant).""",
        potential="""
Phi = -(d_b / (the start's distance to the goal) + (|main axle y| + 0.25 |probe y|) / 0.5 m + |heading error| /
5 deg), with d_b =
|x_goal - x - v_x |v_x| / (2 x 0.1 m/s^2)| the distance from the goal at which the aircraft would stop if it
braked now: it rises as the aircraft gets under way toward the goal, stays level along the braking curve
into it, and falls when it stops short or overshoots.""",
        starting_state="""
c.m. x ~ U(-0.5, 0.5) m, y ~ U(-0.1, 0.1) m, heading ~ U(-1, 1) deg, castor at 0 deg (trailing) and free,
at rest, claw under the probe. Disturbances and randomisation as configured.""",
        episode_end="""
Termination: success (stowed and stopped), or failure: any point of the folded outline touches the hangar
door frame or a hangar wall ("hangar_collision") or leaves the deck ("off_deck").""",
        version_history=VERSION_HISTORY,
    ),
)  # fmt: skip

TRAVERSE_V2 = replace(TRAVERSE, version=2, start=replace(TRAVERSE.start, **SETTLED_START),
                      observation=HANDLING_OBSERVATION_V2, reward=HANDLING_REWARD_V2, costs=HANDLING_COSTS_V2,
                      defaults={}, docs=replace(TRAVERSE.docs, version_history=VERSION_HISTORY_V2))

TASKS = (TRAVERSE, TRAVERSE_V2)
"""The versions this file defines (registered by envs/registry.py)."""
