"""What a task is: its start distribution, goal and shaping potential, the observation it gives, the reward,
cost and failure terms it is scored by (terms.py), its episode time and its docs. A task file (straighten.py,
traverse.py, stow.py) builds its `Task`s; the registry (registry.py) registers them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from .observation import feature
from .terms import NUMERICAL, CostTerm, Failure, RewardTerm, check_names

Range = tuple[float, float]
MANOEUVRES = ("straighten", "traverse")
"""What a task asks of a classical controller, in order: straighten (tow aft, roll out, stop), traverse (tow
to the goal and stop). The baselines choose their phases from a task's manoeuvre."""


@dataclass(frozen=True)
class Start:
    """The start distribution: uniform ranges of the c.m. pose (deck frame, m; heading deg) and the castor
    angle (deg), and the castor mode (0 free, 1 locked at the aircraft's first lock angle).

    `in_equilibrium`: the episode starts in its conditions, the aircraft at rest at the drawn pose in the
    held static equilibrium of its loads at t = 0 (model/equilibrium.py: the probe preloaded, the main tires
    deflected, the castor carrying its own side load). False: the v1 tasks' start, the conditions stepped
    onto an aircraft at rest with nothing deflected."""

    x: Range
    y: Range
    heading_deg: Range
    castor_deg: Range
    castor_mode: int = 0
    in_equilibrium: bool = False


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
    holds at this step; the environment counts how long it holds (`hold_time`). `observation` names the
    features the task observes (observation.FEATURES), in order; `reward`, `costs` and `failures` are its
    terms (terms.py), composed by the episode kernel (kernels.finish_step). `cost_budget` is the
    safe-control budget: the seconds of constraint violation (`info["episode_cost"]`) an episode may
    accumulate. A change to any of these is a new task version."""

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
    observation: tuple[str, ...]
    reward: tuple[RewardTerm, ...]
    costs: tuple[CostTerm, ...]
    failures: tuple[Failure, ...]
    cost_budget: float = 1.0  # s of constraint violation an episode may accumulate (info["episode_cost"])
    hold_time: float = 0.0
    defaults: Mapping[str, Any] = field(default_factory=dict)
    nominal_track: tuple[tuple[str, float | str], ...] = (("forward", "goal"),)
    """The legs the benchmark's free-castor floor is evaluated along (bench/floor.py): each ("forward" or
    "aft", a distance in m or "goal", the rest of the way to the goal x)."""

    def __post_init__(self) -> None:
        if not self.name.isidentifier() or self.name != self.name.lower():
            raise ValueError(f"task name {self.name!r}: a lower-case identifier")
        if not isinstance(self.version, int) or self.version < 0:
            raise ValueError(f"task {self.name}: version={self.version!r} must be an integer >= 0")
        if not (math.isfinite(self.episode_time) and self.episode_time > 0):
            raise ValueError(f"task {self.name}: episode_time={self.episode_time!r} must be positive, s")
        if not (math.isfinite(self.cost_budget) and self.cost_budget >= 0):
            raise ValueError(f"task {self.name}: cost_budget={self.cost_budget!r} must be >= 0, s")
        if not (math.isfinite(self.hold_time) and self.hold_time >= 0):
            raise ValueError(f"task {self.name}: hold_time={self.hold_time!r} must be >= 0, s")
        bad = [m for m in self.manoeuvre if m not in MANOEUVRES]
        if bad or not self.manoeuvre:
            raise ValueError(f"task {self.name}: manoeuvre={self.manoeuvre!r}: a sequence of {list(MANOEUVRES)}")
        if not self.observation:
            raise ValueError(f"task {self.name}: observation names no feature")
        for name in self.observation:
            feature(name)  # ValueError naming the allowed features
        for kind, items, cls in (("reward term", self.reward, RewardTerm), ("cost term", self.costs, CostTerm),
                                 ("failure", self.failures, Failure)):
            if not all(isinstance(t, cls) for t in items):
                raise ValueError(f"task {self.name}: every {kind} must be a {cls.__name__}")
            check_names(f"task {self.name}: {kind}", [t.name for t in items])
        for leg in self.nominal_track:
            if (not isinstance(leg, tuple) or len(leg) != 2 or leg[0] not in ("forward", "aft")
                    or not (leg[1] == "goal" or (isinstance(leg[1], (int, float)) and 0 < leg[1] <= 100))):
                raise ValueError(f"task {self.name}: nominal_track leg {leg!r}: ('forward' or 'aft', a distance in "
                                 "(0, 100] m or 'goal')")
        for key in ("observation", "reward", "costs", "failures", "manoeuvre", "nominal_track"):
            object.__setattr__(self, key, tuple(getattr(self, key)))
        object.__setattr__(self, "defaults", dict(self.defaults))

    @property
    def title(self) -> str:
        return self.name.title().replace("_", "")

    @property
    def env_id(self) -> str:
        return f"HeliMan/{self.title}-v{self.version}"

    @property
    def failure_names(self) -> tuple[str, ...]:
        """info["failure"] by failure code: "" (none), "numerical", then the declared failures."""
        return ("", NUMERICAL, *(f.name for f in self.failures))
