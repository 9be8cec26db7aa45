"""The vocabulary a task declares its reward, costs and failures in: each term a named transform of one task
quantity (quantities.py), the way observation.py declares features.

- `RewardTerm`: one signed contribution to the step's reward, reported as `info["reward_<name>"]`. It pays
  the change of the task's shaping potential (`pays="potential"`), a rate per second of simulated time
  (`"per_second"`, times the control period, so the reward does not change with it), an amount per step
  (`"per_step"`), or once, on the step that ends the episode in success (`"on_success"`) or in a failure
  (`"on_failure"`). A per-second or per-step term is `weight x transform(quantity)`:

      linear     quantity / scale
      magnitude  |quantity| / scale
      excess     max(0, quantity - threshold) / scale
      above      1 while quantity > threshold, else 0
      below      1 while quantity < threshold, else 0
      constant   1 (a time cost)
      rise       max(0, quantity - its largest value so far in the episode) / scale: paid per step, the
                 terms of an episode sum to (the episode's largest value - its value at the reset) / scale

  `scale` is a number or "num_tires" (the aircraft's tire count). A penalty has `sign = -1`: the term's
  magnitude is subtracted and reported negative.
- `CostTerm`: an indicator (1 while its condition holds), reported as `info["cost_<name>"]`; their sum
  times the control period accumulates into `info["episode_cost"]`, the seconds of constraint violation
  the task's `cost_budget` bounds.
- `Failure`: a condition that ends the episode (`info["failure"]` is its name). The first that holds, in
  the order declared, names the failure. Every task also fails, before any of its own conditions, on a
  plant state that is no longer finite ("numerical").

`compile_terms` turns a task's declarations into the float tables the compiled episode kernel reads
(kernels.finish_step): one row per term, no Python per env.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.params import ParameterError, finite_number, short_repr
from . import quantities as Q

PAYS = ("potential", "per_second", "on_success", "on_failure", "per_step")
PAYS_POTENTIAL, PAYS_PER_SECOND, PAYS_ON_SUCCESS, PAYS_ON_FAILURE, PAYS_PER_STEP = range(len(PAYS))
TRANSFORMS = ("linear", "magnitude", "excess", "above", "below", "constant", "rise")
LINEAR, MAGNITUDE, EXCESS, ABOVE, BELOW, CONSTANT, RISE = range(len(TRANSFORMS))
OPERATORS = (">", "<", ">=", "<=")
GT, LT, GE, LE = range(len(OPERATORS))
SCALES = ("num_tires",)
NUMERICAL = "numerical"
"""The failure every task has first: the plant state is no longer finite."""

# columns of the compiled tables
T_PAYS, T_QUANTITY, T_TRANSFORM, T_THRESHOLD, T_SCALE, T_SIGN, T_WEIGHT = range(7)
NT = 7
C_QUANTITY, C_OPERATOR, C_THRESHOLD = range(3)
NCOND = 3


def _quantity(owner: str, name: str | None) -> None:
    if name is None:
        raise ValueError(f"{owner}: needs a task quantity")
    Q.index(name, ("t",) if name.startswith(("side_force_ratio_", "sliding_")) else ())


@dataclass(frozen=True)
class Condition:
    """`quantity operator threshold`, e.g. Condition("clearance", "<", 0.1)."""

    quantity: str
    operator: str
    threshold: float

    def __post_init__(self) -> None:
        if self.operator not in OPERATORS:
            raise ValueError(f"condition on {self.quantity!r}: operator {self.operator!r}, allowed {list(OPERATORS)}")
        if not math.isfinite(self.threshold):
            raise ValueError(f"condition on {self.quantity!r}: threshold {self.threshold!r} must be finite")
        _quantity(f"condition {self.quantity!r}", self.quantity)

    def text(self) -> str:
        return f"{self.quantity} {self.operator} {self.threshold:g}"


@dataclass(frozen=True)
class RewardTerm:
    """One reward term (see the module docstring); `meaning` is its line in the docs. A terminal term
    ("on_success", "on_failure") pays its weight, or with transform "below" / "above" and a quantity its
    weight only if the quantity is below / above the threshold on that step."""

    name: str
    weight: float
    pays: str
    meaning: str
    quantity: str | None = None
    transform: str = "constant"
    threshold: float = 0.0
    scale: float | str = 1.0
    sign: float = -1.0

    def __post_init__(self) -> None:
        where = f"reward term {self.name!r}"
        if not self.name.isidentifier():
            raise ValueError(f"{where}: the name must be an identifier")
        if self.pays not in PAYS:
            raise ValueError(f"{where}: pays={self.pays!r}, allowed {list(PAYS)}")
        if self.transform not in TRANSFORMS:
            raise ValueError(f"{where}: transform={self.transform!r}, allowed {list(TRANSFORMS)}")
        if self.sign not in (1.0, -1.0):
            raise ValueError(f"{where}: sign={self.sign!r}, allowed 1 (a reward) or -1 (a penalty)")
        if isinstance(self.scale, str):
            if self.scale not in SCALES:
                raise ValueError(f"{where}: scale={self.scale!r}, allowed a positive number or {list(SCALES)}")
        elif not (math.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f"{where}: scale={self.scale!r} must be a positive number")
        if not (math.isfinite(self.weight) and math.isfinite(self.threshold)):
            raise ValueError(f"{where}: weight and threshold must be finite")
        if self.pays in ("per_second", "per_step") and self.transform != "constant":
            _quantity(where, self.quantity)
        if self.pays in ("on_success", "on_failure") and self.transform != "constant":
            if self.transform not in ("below", "above"):
                raise ValueError(f"{where}: a terminal term's transform is 'constant', 'below' or 'above'")
            _quantity(where, self.quantity)
        if self.pays == "potential" and self.transform != "constant":
            raise ValueError(f"{where}: the potential term has no transform")
        if self.transform == "rise" and self.pays != "per_step":
            raise ValueError(f"{where}: transform 'rise' is paid per step (pays='per_step')")

    def formula(self) -> str:
        """The term's magnitude before its weight, as the docs state it."""
        if self.pays == "potential":
            return "Phi' - Phi (the change of the shaping potential)"
        if self.pays in ("on_success", "on_failure"):
            event = "succeeds" if self.pays == "on_success" else "fails"
            if self.transform == "constant":
                return f"1 on the step the episode {event}"
            op = "<" if self.transform == "below" else ">"
            return f"1 on the step the episode {event}, if `{self.quantity}` {op} {self.threshold:g}"
        scale = "the number of tires" if self.scale == "num_tires" else f"{self.scale:g}"
        q = f"`{self.quantity}`"
        if self.transform == "rise":
            return f"the rise of `{self.quantity}` above its largest value so far" + (
                "" if self.scale == 1.0 else f", / {scale}")
        return {"linear": f"{q}" if self.scale == 1.0 else f"{q} / {scale}",
                "magnitude": f"abs({q})" if self.scale == 1.0 else f"abs({q}) / {scale}",
                "excess": f"max(0, {q} - {self.threshold:g}) / {scale}",
                "above": f"1 while {q} > {self.threshold:g}",
                "below": f"1 while {q} < {self.threshold:g}",
                "constant": "1"}[self.transform]


@dataclass(frozen=True)
class CostTerm:
    """A safety cost: 1 per step while `condition` holds (see the module docstring)."""

    name: str
    condition: Condition
    meaning: str

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ValueError(f"cost term {self.name!r}: the name must be an identifier")


@dataclass(frozen=True)
class Failure:
    """A failure: the episode ends, with this name, on the step `condition` holds."""

    name: str
    condition: Condition
    meaning: str

    def __post_init__(self) -> None:
        if not self.name.isidentifier() or self.name == NUMERICAL:
            raise ValueError(f"failure {self.name!r}: an identifier other than {NUMERICAL!r} (every task has it)")


def check_names(kind: str, names: Sequence[str]) -> None:
    dup = sorted({n for n in names if list(names).count(n) > 1})
    if dup:
        raise ValueError(f"{kind} {dup[0]!r} is declared twice")


@dataclass(frozen=True)
class CompiledTerms:
    """A task's declarations as the episode kernel's tables, for one aircraft and control period."""

    reward: np.ndarray  # (terms, NT)
    costs: np.ndarray  # (costs, NCOND)
    failures: np.ndarray  # (failures, NCOND)
    nonfinite_reward: float  # the reward of a step whose sum is not finite: minus the failure weight


def reward_weights(reward: Sequence[RewardTerm], overrides: Any) -> dict[str, float]:
    """The weight of each term by name: the declared ones with `overrides` (a mapping of term name to a
    finite number) replacing them. ParameterError naming a bad key or value."""
    weights = {t.name: t.weight for t in reward}
    if overrides is None:
        return weights
    if not isinstance(overrides, Mapping):
        raise ParameterError(f"reward_weights={short_repr(overrides)}: give a dict of term name -> weight, names "
                             f"{list(weights)}")
    for key, value in overrides.items():
        if key not in weights:
            raise ParameterError(f"reward_weights key {short_repr(key)}: allowed {list(weights)}")
        if finite_number(value) is None:
            raise ParameterError(f"reward_weights[{key!r}] = {short_repr(value)} is invalid: must be a finite number")
        weights[key] = float(value)
    return weights


def _condition_row(c: Condition, tire_names: Sequence[str]) -> list[float]:
    return [float(Q.index(c.quantity, tuple(tire_names))), float(OPERATORS.index(c.operator)), c.threshold]


def compile_terms(reward: Sequence[RewardTerm], costs: Sequence[CostTerm], failures: Sequence[Failure],
                  weights: Mapping[str, float], control_period: float, tire_names: Sequence[str]) -> CompiledTerms:
    """The tables of kernels.finish_step: per-second weights times the control period (paid per step)."""
    rows = []
    for t in reward:
        w = weights[t.name] * control_period if t.pays == "per_second" else weights[t.name]
        scale = float(max(len(tire_names), 1)) if t.scale == "num_tires" else float(t.scale)
        quantity = Q.index(t.quantity, tuple(tire_names)) if t.quantity is not None else 0
        rows.append([PAYS.index(t.pays), quantity, TRANSFORMS.index(t.transform), t.threshold, scale, t.sign, w])
    failure_weight = sum(weights[t.name] for t in reward if t.pays == "on_failure")
    return CompiledTerms(reward=np.array(rows, dtype=float).reshape(-1, NT),
                         costs=np.array([_condition_row(c.condition, tire_names) for c in costs]).reshape(-1, NCOND),
                         failures=np.array([_condition_row(f.condition, tire_names) for f in failures]
                                           ).reshape(-1, NCOND),
                         nonfinite_reward=-failure_weight)


# ---- the deck-handling terms shared by the v1 tasks -----------------------------------------------------

FORCE_PENALTY_ONSET = 0.7  # of the RSD force limit: the v1 force penalty's onset
FORCE_COST_FRACTION = 0.9  # of the RSD force limit: a step over it costs 1 (`cost_probe_force`)
CLEARANCE_COST = 0.1  # m: a step with the outline's clearance under it costs 1 (`cost_hangar_clearance`)

HANDLING_REWARD_V1: tuple[RewardTerm, ...] = (
    RewardTerm("progress", 10.0, "potential", "potential-based shaping toward the goal", sign=1.0),
    RewardTerm("force", 10.0, "per_second", "probe force above 70 % of the RSD limit", "probe_force_fraction",
               "excess", threshold=FORCE_PENALTY_ONSET, scale=0.3),
    RewardTerm("sliding", 5.0, "per_second", "the fraction of tires sliding", "tires_sliding", "linear",
               scale="num_tires"),
    RewardTerm("travel", 5.0, "per_second", "the claw stopped at a travel limit", "travel_limit_hit", "above",
               threshold=0.5),
    RewardTerm("lock", 10.0, "per_second", "the tail-wheel lock side load above its limit", "lock_overload",
               "above", threshold=0.5),
    RewardTerm("clearance", 5.0, "per_second", "the outline's clearance under 0.1 m", "clearance", "below",
               threshold=CLEARANCE_COST),
    RewardTerm("effort", 0.1, "per_second", "half the squared RSD velocity command (fractions of the speed limits)",
               "rsd_command_squared", "linear", scale=2.0),
    RewardTerm("time", 0.05, "per_second", "a time cost: a timeout is not free, stopping short costs the time "
               "it wastes", transform="constant"),
    RewardTerm("success", 50.0, "on_success", "more than any run of time costs, so finishing beats stopping "
               "short", sign=1.0),
    RewardTerm("failure", 50.0, "on_failure", "larger than any run of penalties, so failing never pays"),
)
"""The v1 reward: shaping, penalties as rates per second, terminal bonus and penalty."""

HANDLING_COSTS_V1: tuple[CostTerm, ...] = (
    CostTerm("probe_force", Condition("probe_force_fraction", ">", FORCE_COST_FRACTION),
             "probe force above 90 % of the RSD limit"),
    CostTerm("tire_sliding", Condition("tires_sliding", ">", 0.0), "a tire sliding"),
    CostTerm("travel_limit", Condition("travel_limit_hit", ">", 0.5), "the claw at a travel limit"),
    CostTerm("lock_side_load", Condition("lock_overload", ">", 0.5), "the tail-wheel lock side load exceeded"),
    CostTerm("hangar_clearance", Condition("clearance", "<", CLEARANCE_COST), "the outline's clearance under 0.1 m"),
)
"""The v1 safety costs (each an indicator per step)."""

HANDLING_FAILURES: tuple[Failure, ...] = (
    Failure("hangar_collision", Condition("hangar_contact", ">", 0.5),
            "any point of the folded outline touches the hangar door frame or a hangar wall"),
    Failure("off_deck", Condition("deck_edge_contact", ">", 0.5), "any point of the folded outline leaves the deck"),
)
"""The failures of every deck-handling task besides the numerical one."""


# ---- the deck-handling terms of the v2 tasks -------------------------------------------------------------

FORCE_BUDGET_FRACTION = 0.6
"""Of the RSD force limit: the force budget of the v2 tasks (a step whose peak probe force exceeds it costs
1, `cost_probe_force`; docs/benchmarks.md "Safe success" gives the reason for the value)."""

HANDLING_REWARD_V2: tuple[RewardTerm, ...] = (
    HANDLING_REWARD_V1[0],
    RewardTerm("peak_force", 40.0, "per_step", "the rise of the episode's peak probe force (over every physics "
               "step) as a fraction of the RSD limit: the episode pays its whole peak above the start's hold force",
               "peak_probe_force_fraction", "rise"),
    *HANDLING_REWARD_V1[1:],
    RewardTerm("safe_success", 25.0, "on_success", "success within the force budget (60 % of the RSD limit), "
               "the benchmark's safe success (whose cost budget the costs below count)",
               "episode_peak_force_fraction", "below", threshold=FORCE_BUDGET_FRACTION, sign=1.0),
)
"""The v2 reward: v1's terms, the peak's rise (an episode pays for its peak probe force over the whole range)
and a bonus for success within the force budget, so that the return ranks as the benchmark's safe success
does (the weights: docs/training.md, "The v2 reward")."""

HANDLING_COSTS_V2: tuple[CostTerm, ...] = (
    CostTerm("probe_force", Condition("peak_probe_force_fraction", ">", FORCE_BUDGET_FRACTION),
             "the step's peak probe force above the force budget, 60 % of the RSD limit"),
    *HANDLING_COSTS_V1[1:],
)
"""The v2 safety costs: the probe force counted against the force budget, at its peak over the step."""
