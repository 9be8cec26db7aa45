"""The task registry: every task is defined once, as a `Task` in one file, and everything that lists tasks
iterates `TASKS` (Gymnasium registration, the native vector entry point, the SB3 adapter, the benchmark
suites, the baselines' phases, train.py's choices, the leaderboard, the docs generator).

A task file builds a `Task` (id, episode time, start distribution, goal, success, shaping potential,
observation features, default arguments, suite seed, docs) and calls `register_task(task, __name__)`
(envs/base.py), which enters it here, returns its single and native vector environment classes and
registers both with Gymnasium.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..model.params import ParameterError, short_repr
from .observation import FEATURE_NAMES, feature

Range = tuple[float, float]
MANOEUVRES = ("straighten", "traverse")
"""What a task asks of a classical controller, in order: straighten (tow aft, roll out, stop), traverse (tow
to the goal and stop). The baselines choose their phases from a task's manoeuvre."""


@dataclass(frozen=True)
class Start:
    """The start distribution: uniform ranges of the c.m. pose (deck frame, m; heading deg) and the castor
    angle (deg), and the castor mode (0 free, 1 locked at the aircraft's first lock angle)."""

    x: Range
    y: Range
    heading_deg: Range
    castor_deg: Range
    castor_mode: int = 0


@dataclass(frozen=True)
class TaskDocs:
    """The parts of the Gymnasium docstring that only the task can say (markdown)."""

    description: str
    potential: str  # the shaping potential, as a formula
    starting_state: str
    episode_end: str
    version_history: str


GoalFunction = Callable[[float, float, float, Any], tuple[float, float, float]]
"""(start x, start y, start heading, deck) -> the goal pose (x, y, heading), deck frame."""


def goal_straight_ahead(x: float, y: float, heading: float, deck: Any) -> tuple[float, float, float]:
    """Aligned with the track where the aircraft starts: (x, 0, 0)."""
    return x, 0.0, 0.0


def goal_stow_pose(x: float, y: float, heading: float, deck: Any) -> tuple[float, float, float]:
    """The deck's stow pose in the hangar."""
    return tuple(deck.stow_pose)


@dataclass(frozen=True, eq=False)
class Task:
    """One task (see the module docstring); tasks compare by identity.

    `goal_kernel(quantities, env_ids, potential, goal_met)` writes, for the rows env_ids of the task
    quantities (quantities.py), the shaping potential (<= 0, dimensionless) and whether the goal condition
    holds at this step; the environment counts how long it holds (`hold_time`) and handles failure, costs
    and the reward terms common to every task. `cost_budget` is the safe-control budget: the seconds of
    constraint violation (`info["episode_cost"]`) an episode may accumulate."""

    name: str
    version: int
    summary: str
    episode_time: float
    start: Start
    goal: GoalFunction
    goal_kernel: Callable[..., None]
    manoeuvre: tuple[str, ...]
    suite_seed: int
    docs: TaskDocs
    hold_time: float = 0.0
    observation: tuple[str, ...] = FEATURE_NAMES
    defaults: Mapping[str, Any] = field(default_factory=dict)
    cost_budget: float = 1.0  # s of constraint violation an episode may accumulate (info["episode_cost"])

    def __post_init__(self) -> None:
        if not self.name.isidentifier() or self.name != self.name.lower():
            raise ValueError(f"task name {self.name!r}: a lower-case identifier")
        if not (math.isfinite(self.episode_time) and self.episode_time > 0):
            raise ValueError(f"task {self.name}: episode_time={self.episode_time!r} must be positive, s")
        if not (math.isfinite(self.cost_budget) and self.cost_budget >= 0):
            raise ValueError(f"task {self.name}: cost_budget={self.cost_budget!r} must be >= 0, s")
        if not (math.isfinite(self.hold_time) and self.hold_time >= 0):
            raise ValueError(f"task {self.name}: hold_time={self.hold_time!r} must be >= 0, s")
        bad = [m for m in self.manoeuvre if m not in MANOEUVRES]
        if bad or not self.manoeuvre:
            raise ValueError(f"task {self.name}: manoeuvre={self.manoeuvre!r}: a sequence of {list(MANOEUVRES)}")
        for name in self.observation:
            feature(name)  # ValueError naming the allowed features
        object.__setattr__(self, "defaults", dict(self.defaults))

    @property
    def title(self) -> str:
        return self.name.title().replace("_", "")

    @property
    def env_id(self) -> str:
        return f"HeliMan/{self.title}-v{self.version}"


TASKS: dict[str, Task] = {}
"""Registered tasks by env id, in registration order."""

ENV_CLASSES: dict[str, tuple[type, type]] = {}
"""(single env class, native vector env class) by env id."""


def task_names() -> list[str]:
    """The short names of the registered tasks (each once, registration order)."""
    return list(dict.fromkeys(t.name for t in TASKS.values()))


def get_task(name_or_id: str | Task) -> Task:
    """A task by env id ("HeliMan/Traverse-v0") or short name ("traverse": its latest registered version)."""
    if isinstance(name_or_id, Task):
        return name_or_id
    if isinstance(name_or_id, str) and name_or_id in TASKS:
        return TASKS[name_or_id]
    versions = [t for t in TASKS.values() if t.name == name_or_id]
    if not versions:
        raise ParameterError(f"task {short_repr(name_or_id)}: allowed {task_names()} or an id of {list(TASKS)}")
    return max(versions, key=lambda t: t.version)
