"""HeliMan/Straighten-v1: align a landed, yawed aircraft with the deck track."""

from __future__ import annotations

import math
from dataclasses import replace

from ..model._jit import jit
from . import quantities as Q
from .observation import HANDLING_OBSERVATION_V1, HANDLING_OBSERVATION_V2
from .task import Start, Task, TaskDocs, goal_straight_ahead
from .terms import HANDLING_COSTS_V1, HANDLING_COSTS_V2, HANDLING_FAILURES, HANDLING_REWARD_V1, HANDLING_REWARD_V2

HEADING_TOLERANCE = math.radians(1.0)  # rad
LATERAL_TOLERANCE = 0.05  # m, probe from the track
CASTOR_TOLERANCE = math.radians(5.0)  # rad, from trailing
SIDE_FORCE_TOLERANCE = 0.1  # |F_y| / (mu F_z) of every tire
LATERAL_SCALE = 1.0  # m: the potential's lateral term is 1 with the main axle 1 m off the track
PROBE_WEIGHT = 0.25  # of the probe's lateral offset beside the main axle's
CASTOR_WEIGHT = 0.1  # of (1 - cos castor) / 2
HEADING_SCALE = math.radians(120.0)  # rad: 0.25 at a 30 deg heading error
SIDE_FORCE_WEIGHT = 0.25  # of the largest tire side-force ratio
PRECISION_WEIGHT = 0.5  # of the finish term: heading and probe offset within PRECISION_BAND tolerances
PRECISION_BAND = 3.0  # tolerances over which the finish term rises from 0 to its full weight


@jit
def alignment(q):
    """(|axle y| + 0.25 |probe y|) / 1 m + |heading error| / 120 deg + 0.1 (1 - cos castor) / 2 + 0.25 x the
    largest tire side-force ratio, dimensionless, of task quantity row q: what a straightening removes
    (Stow's potential counts it too).

    The aircraft pivots about its main wheels: towed aft it trails them like a trailer, and while the free
    castor swings round in the roll-out the heading and the probe swing with it but the main axle hardly
    moves. So the main axle's offset from the track measures the progress of a straightening, and the
    probe's offset, the heading, the castor's angle and the tires' side forces finish it."""
    lateral = abs(q[Q.AXLE_LATERAL]) + PROBE_WEIGHT * abs(q[Q.PROBE_LATERAL])
    return (lateral / LATERAL_SCALE + abs(q[Q.HEADING_ERROR]) / HEADING_SCALE
            + CASTOR_WEIGHT * 0.5 * (1.0 - math.cos(q[Q.CASTOR_ANGLE])) + SIDE_FORCE_WEIGHT * q[Q.MAX_SIDE_FORCE_RATIO])


@jit
def finish(q):
    """Straighten's finish term, dimensionless in [0, 1], of task quantity row q: 1 until the main axle is
    within 3 lateral tolerances (15 cm) of the track, and there blending into the mean of |heading error| /
    3 deg and |probe y| / 15 cm, each capped at 1. Near the goal the heading and probe tolerances (1 deg,
    5 cm) are where the last reward is, which the linear terms of `alignment` weigh at a few hundredths (a
    degree of heading is 0.008 of them). It is gated by the axle so that the aft tow, which first turns the
    heading away, does not fall in it."""
    near = 0.5 * (min(abs(q[Q.HEADING_ERROR]) / (PRECISION_BAND * HEADING_TOLERANCE), 1.0)
                  + min(abs(q[Q.PROBE_LATERAL]) / (PRECISION_BAND * LATERAL_TOLERANCE), 1.0))
    far = min(abs(q[Q.AXLE_LATERAL]) / (PRECISION_BAND * LATERAL_TOLERANCE), 1.0)
    return far + (1.0 - far) * near


@jit
def straighten_potential(q):
    """-(alignment(q) + 0.5 finish(q)): dimensionless, 0 when straight."""
    return -(alignment(q) + PRECISION_WEIGHT * finish(q))


@jit
def straight(q):
    """Heading, probe, castor and every tire's side-force ratio within their tolerances (task quantity row q)."""
    return (abs(q[Q.HEADING_ERROR]) < HEADING_TOLERANCE and abs(q[Q.PROBE_LATERAL]) < LATERAL_TOLERANCE
            and abs(q[Q.CASTOR_ANGLE]) < CASTOR_TOLERANCE and q[Q.MAX_SIDE_FORCE_RATIO] < SIDE_FORCE_TOLERANCE)


@jit
def straighten_goal(quantities, env_ids, potential, goal_met):
    for i in env_ids:
        potential[i] = straighten_potential(quantities[i])
        goal_met[i] = straight(quantities[i])


VERSION_HISTORY = """- v1 (HeliMan-Gym 0.2): the episode lasts the task's time at any control period (no TimeLimit in
  steps); float and steer are switch positions held for `switch_time` (no rising-edge toggle, so
  exploration noise does not chatter them), with `actions="rsd"` for the reduced problem; penalties are
  rates per second with a time cost, success pays 50; the shaping potential follows the kinematics of
  straightening (main-axle and probe offsets); distances are scaled by the deck (x to goal by the RSD
  travel, progress by the start distance); the observation gains `axle_lateral`; the joystick is the
  `JoystickActions` wrapper; gusts act continuously over the control period; Traverse starts with the
  tail wheel free (v0: locked); the default control period is 0.5 s (v0: 0.1 s); suites v2. Before the
  0.2 release Straighten's potential gained its finish term (heading and probe offset near the
  tolerances, gated by the main axle's offset), which changes Straighten-v1's returns, not its success or
  dynamics (Stow's potential is unchanged).
- v0 (HeliMan-Gym 0.1): first release: rising-edge steer toggle, `castor_policy`, per-step penalties and
  no time cost, a TimeLimit of a fixed number of steps (episodes longer than the task's time at control
  periods above 0.1 s). Removed in 0.2."""

V1_MODEL = {"hangar_shelter": False}
"""The plant options the v1 tasks keep, so that their published results reproduce (docs/model.md)."""

STRAIGHTEN = Task(
    name="straighten", version=1, summary="Straighten a yawed aircraft on the deck track", episode_time=120.0,
    start=Start(x=(-1.0, 1.0), y=(-1.0, 1.0), heading_deg=(-30.0, 30.0), castor_deg=(-180.0, 180.0), castor_mode=0),
    goal=goal_straight_ahead, goal_kernel=straighten_goal, hold_time=2.0, manoeuvre=("straighten",),
    suite_seed=1_100_000, observation=HANDLING_OBSERVATION_V1, reward=HANDLING_REWARD_V1, costs=HANDLING_COSTS_V1,
    nominal_track=(("aft", 3.0), ("forward", 1.0)), cost_budget=1.0, failures=HANDLING_FAILURES, defaults=V1_MODEL,
    docs=TaskDocs(
        description="""
A helicopter has landed near the landing spot (x = 0) with a heading error and a lateral offset, its probe
held by the RSD claw. The controller moves the claw (fore-aft and lateral velocity), floats it and locks or
frees the castor to bring the aircraft straight on the track: heading within 1 deg, the probe within 5 cm
of the centreline, the castor trailing, and the tire side forces relieved, all held for 2 s. The plant is
the full HeliMan model (heliman_env.model.Plant). Pushing a free-castored aircraft forward from a probe
behind its main gear is directionally unstable; towing it aft aligns it, and a short forward roll-out
then swings the castor round to trail.""",
        potential="""
Phi = -((|main axle y| + 0.25 |probe y|) / 1 m + |heading error| / 120 deg + 0.1 (1 - cos castor) / 2
+ 0.25 max_k |F_y,k| / (mu F_z,k) + 0.5 (a + (1 - a) f)), with a = min(|main axle y| / 15 cm, 1) and the
finish f = (min(|heading error| / 3 deg, 1) + min(|probe y| / 15 cm, 1)) / 2: the main axle is the point
the aircraft pivots about, so its offset falls steadily during the aft tow and stays put while the castor
swings round in the roll-out; once the axle is on the track, the finish term pays for the last degrees of
heading and centimetres of probe offset that the tolerances ask for (docs/training.md shows the PID
baseline's episodes rising in it).""",
        starting_state="""
c.m. x ~ U(-1, 1) m, y ~ U(-1, 1) m, heading ~ U(-30, 30) deg, castor angle ~ U(-180, 180) deg, castor
free, at rest, claw under the probe. Disturbances and randomisation as configured.""",
        episode_end="""
Termination: success (above), or failure: any point of the folded outline leaves the deck ("off_deck") or
touches the hangar face or walls ("hangar_collision").""",
        version_history=VERSION_HISTORY,
    ),
)  # fmt: skip

VERSION_HISTORY_V2 = """- v2 (HeliMan-Gym 0.3): the benchmark's v2. An episode starts in its conditions: at rest in the
  held static equilibrium of its wind and deck attitude at t = 0, the probe preloaded and the main tires deflected
  (model/equilibrium.py; v1 stepped them onto an aircraft at rest, and every controller's peak carried that
  start transient). The deck moves as a ship does (the `ship_sea_state` condition: rigid-body motion
  about the ship's motion centre with its inertial loads on both bodies; v1's `sea_state` rotated gravity
  only). The wind fades across the hangar door. The reward charges the rise of the episode's peak probe
  force (term `peak_force`: the episode pays its whole peak) beside v1's terms; the probe-force cost counts
  the step's peak against the force budget, 60 % of the RSD limit (v1: 90 % of the limit, end-of-step
  force). The observation gains the deck's specific force at the c.m. (x, y, normal) and the episode's
  running peak force (37 columns for the default aircraft; v1 policies do not fit and are refused). Suite v4.
""" + VERSION_HISTORY
SETTLED_START = {"in_equilibrium": True}
"""The v2 tasks' start in their conditions (task.Start)."""

STRAIGHTEN_V2 = replace(STRAIGHTEN, version=2, start=replace(STRAIGHTEN.start, **SETTLED_START),
                        observation=HANDLING_OBSERVATION_V2, reward=HANDLING_REWARD_V2, costs=HANDLING_COSTS_V2,
                        defaults={}, docs=replace(STRAIGHTEN.docs, version_history=VERSION_HISTORY_V2))

TASKS = (STRAIGHTEN, STRAIGHTEN_V2)
"""The versions this file defines (registered by envs/registry.py)."""
