"""A toy task in one file, as a new task is written: "park" (tow an aligned aircraft 3 m along the track and
stop there). Its reward adds a term of its own to the v1 terms (a per-second penalty on the lateral offset
of the probe), so the one file also shows a task-specific reward term. tests/envs/test_registry.py adds it
to the shipped set by the one registry line (registry.SHIPPED_TASK_MODULES)."""

from __future__ import annotations

from numba import njit

from heliman_env.envs import quantities as Q
from heliman_env.envs.observation import HANDLING_OBSERVATION_V1
from heliman_env.envs.task import Start, Task, TaskDocs
from heliman_env.envs.terms import HANDLING_COSTS_V1, HANDLING_FAILURES, HANDLING_REWARD_V1, RewardTerm

PARK_DISTANCE = 3.0  # m along the track
TOLERANCE = 0.2  # m
STOPPED = 0.02  # m/s


def goal_ahead(x: float, y: float, heading: float, deck: object) -> tuple[float, float, float]:
    return x + PARK_DISTANCE, 0.0, 0.0


@njit
def park_goal(quantities, env_ids, potential, goal_met):
    for i in env_ids:
        q = quantities[i]
        potential[i] = -abs(q[Q.X_TO_GOAL]) / PARK_DISTANCE
        goal_met[i] = abs(q[Q.X_TO_GOAL]) < TOLERANCE and q[Q.SPEED] < STOPPED


PROBE_OFFSET = RewardTerm("probe_offset", 2.0, "per_second", "the probe's lateral offset from the track, per m",
                          "probe_lateral", "magnitude")

PARK = Task(
    name="park", version=1, summary="Tow an aligned aircraft 3 m along the track and stop", episode_time=40.0,
    start=Start(x=(-0.2, 0.2), y=(-0.05, 0.05), heading_deg=(-0.5, 0.5), castor_deg=(0.0, 0.0), castor_mode=1),
    goal=goal_ahead, goal_kernel=park_goal, manoeuvre=("traverse",), suite_seed=800_000, hold_time=1.0,
    observation=HANDLING_OBSERVATION_V1, reward=(*HANDLING_REWARD_V1, PROBE_OFFSET), costs=HANDLING_COSTS_V1,
    failures=HANDLING_FAILURES,
    docs=TaskDocs(description="Tow 3 m and stop.", potential="-|x_goal - x| / 3 m.", starting_state="Aligned.",
                  episode_end="Termination: parked and stopped for 1 s.", version_history="- v1: a test task."),
)  # fmt: skip

TASKS = (PARK,)
