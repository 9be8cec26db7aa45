"""Versioned benchmark scenario suites (heliman_env/data/suites/<version>.toml).

A suite is (task, condition): `episodes` scenarios, scenario k drawn by the task's reset distribution
from the seed base_seed + k (see the suite file's header for the scheme). The tasks come from the task
registry (every registered task of the suite's task version), the conditions from the conditions file."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from ..envs.conditions import get_condition, load_conditions
from ..envs.registry import TASKS, get_task
from ..model.params import ParameterError, integer, short_repr
from ..model.params.schema import parse_toml_text, read_toml_file

DEFAULT_VERSION = "v4"
DEFAULT_FORCE_BUDGET = 0.6
"""Safe success's force budget, a fraction of the RSD force limit, where a suite file sets none
(docs/benchmarks.md "Safe success")."""
MAX_EPISODES = 10_000  # scenarios of a suite: 100 times the shipped suites' (a bench run keeps each in memory)
MAX_SEED_OFFSET = 2**31  # a condition's seed offset (the shipped ones are below 10**6): seeds stay 64-bit


@dataclass(frozen=True)
class Suite:
    """One task under one condition of a suite version."""

    version: str
    task: str
    condition: str
    env_id: str
    base_seed: int
    episodes: int
    disturbance: str
    description: str = ""
    force_budget_fraction: float = 0.6  # of the RSD limit: safe success's peak probe force budget

    def seeds(self, episodes: int | None = None) -> list[int]:
        """Seeds of scenarios 0 .. episodes-1 (all of the suite's by default)."""
        n = self.episodes if episodes is None else episodes
        if integer(n) is None or n < 1:
            raise ParameterError(f"episodes={short_repr(n)}: must be a positive integer")
        if n > self.episodes:
            raise ParameterError(f"episodes={n}: suite {self.version}/{self.task}/{self.condition} has only "
                                 f"{self.episodes} scenarios")
        return [self.base_seed + k for k in range(n)]

    def env_kwargs(self) -> dict[str, Any]:
        return {"disturbance": self.disturbance}

    @property
    def name(self) -> str:
        return f"{self.version}/{self.task}/{self.condition}"


def available_versions() -> list[str]:
    folder = resources.files("heliman_env") / "data" / "suites"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def read_suite_file(version_or_path: str | Path = DEFAULT_VERSION) -> dict[str, Any]:
    """A suite file (packaged version or .toml path), checked: version (str), episodes and task_version
    (integers >= 1 and >= 0), [conditions.NAME] tables with an integer seed_offset >= 0."""
    p = Path(version_or_path)
    if p.suffix == ".toml":
        data, source = read_toml_file(p, "suite file"), str(p)
    else:
        packaged = resources.files("heliman_env") / "data" / "suites" / f"{version_or_path}.toml"
        if not str(version_or_path).replace("_", "").isalnum() or not packaged.is_file():
            raise ParameterError(f"suite version {short_repr(str(version_or_path))} not found: use one of "
                                 f"{available_versions()} or a .toml path")
        source = f"suites/{version_or_path}.toml"
        data = parse_toml_text(packaged.read_text(encoding="utf-8"), source)
    unknown = sorted(set(data) - {"version", "episodes", "task_version", "conditions", "force_budget_fraction"})
    if unknown:
        raise ParameterError(f"{source}: unknown key {short_repr(unknown[0])}; allowed: version, episodes, "
                             "task_version, conditions, force_budget_fraction")
    if not isinstance(data.get("version", ""), str):
        raise ParameterError(f"{source}: version = {short_repr(data['version'])} is invalid: a string")
    for key, low, high in (("episodes", 1, MAX_EPISODES), ("task_version", 0, 10**6)):
        if key in data and (integer(data[key]) is None or not low <= data[key] <= high):
            raise ParameterError(f"{source}: {key} = {short_repr(data[key])} is invalid: an integer from {low} to "
                                 f"{high}")
    conds = data.get("conditions", {})
    if not isinstance(conds, dict) or not conds:
        raise ParameterError(f"{source}: [conditions] must hold at least one [conditions.NAME] table")
    for name, c in conds.items():
        if (not isinstance(c, dict) or "seed_offset" not in c or not set(c) <= {"seed_offset", "disturbance"}
                or integer(c["seed_offset"]) is None or not 0 <= c["seed_offset"] <= MAX_SEED_OFFSET
                or not isinstance(c.get("disturbance", ""), str)):
            raise ParameterError(f"{source}: [conditions.{name}] = {short_repr(c)} is invalid: a table with the key "
                                 f"seed_offset, an integer from 0 to {MAX_SEED_OFFSET}, and optionally disturbance, "
                                 "the name of a condition of heliman_env/data/conditions.toml (default: the table's "
                                 "own name)")
    if "force_budget_fraction" in data:
        f = data["force_budget_fraction"]
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not 0.0 < f <= 1.0:
            raise ParameterError(f"{source}: force_budget_fraction = {short_repr(f)} is invalid: a fraction of the "
                                 "RSD force limit in (0, 1]")
    return data


def conditions(version: str | Path = DEFAULT_VERSION) -> list[str]:
    """The conditions a suite version scores."""
    return list(read_suite_file(version)["conditions"])


def tasks(version: str | Path = DEFAULT_VERSION) -> list[str]:
    """The short names of the registered tasks that a suite version scores."""
    v = int(read_suite_file(version).get("task_version", 0))
    return [t.name for t in TASKS.values() if t.version == v]


def version_scoring(task: str) -> str:
    """The newest packaged suite version that scores the registered task `task` (its latest version): the
    default version where it does, so a task with no suite of its version yet is still benched."""
    newest = get_task(task).version
    scoring = [v for v in available_versions() if int(read_suite_file(v).get("task_version", 0)) == newest]
    if DEFAULT_VERSION in scoring or not scoring:
        return DEFAULT_VERSION
    return max(scoring, key=lambda v: int(v[1:]))


def load_suite(task: str, condition: str, version: str | Path = DEFAULT_VERSION) -> Suite:
    """The suite of `task` (a registered task's name) under `condition` (calm, windy, sea_state)."""
    data = read_suite_file(version)
    task_version = int(data.get("task_version", 0))
    names = tasks(version)
    if not names:
        raise ParameterError(f"suite {data.get('version', version)} scores the tasks of version {task_version}, which "
                             f"this release does not register (it has {list(TASKS)}): use suite {DEFAULT_VERSION}")
    if task not in names:
        raise ParameterError(f"task {task!r}: the suite {data.get('version', version)} scores {names}")
    conds = data.get("conditions", {})
    if condition not in conds:
        raise ParameterError(f"suite {condition!r}: allowed {list(conds)}")
    spec = get_task(f"HeliMan/{get_task(task).title}-v{task_version}")
    defined = load_conditions()
    disturbance = conds[condition].get("disturbance", condition)
    c = get_condition(disturbance, defined)
    return Suite(version=str(data.get("version", version)), task=task, condition=condition, env_id=spec.env_id,
                 base_seed=spec.suite_seed + int(conds[condition]["seed_offset"]),
                 episodes=int(data.get("episodes", 100)), disturbance=disturbance, description=c.description,
                 force_budget_fraction=float(data.get("force_budget_fraction", DEFAULT_FORCE_BUDGET)))
