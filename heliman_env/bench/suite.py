"""Versioned benchmark scenario suites (heliman_env/data/suites/<version>.toml).

A suite is (task, condition): `episodes` scenarios, scenario k drawn by the task's reset distribution
from the seed base_seed + k (see the suite file's header for the scheme)."""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

DEFAULT_VERSION = "v1"
TASKS = ("straighten", "traverse", "stow")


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
    randomisation: dict[str, Any] = field(default_factory=dict)
    description: str = ""

    def seeds(self, episodes: int | None = None) -> list[int]:
        """Seeds of scenarios 0 .. episodes-1 (all of the suite's by default)."""
        n = self.episodes if episodes is None else episodes
        if not isinstance(n, int) or n < 1:
            raise ValueError(f"episodes={n!r}: must be a positive integer")
        if n > self.episodes:
            raise ValueError(f"episodes={n}: suite {self.version}/{self.task}/{self.condition} has only "
                             f"{self.episodes} scenarios")
        return [self.base_seed + k for k in range(n)]

    def env_kwargs(self) -> dict[str, Any]:
        kw: dict[str, Any] = {"disturbance": self.disturbance}
        if self.randomisation:
            kw["randomisation"] = dict(self.randomisation)
        return kw

    @property
    def name(self) -> str:
        return f"{self.version}/{self.task}/{self.condition}"


def available_versions() -> list[str]:
    folder = resources.files("heliman_env") / "data" / "suites"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def read_suite_file(version_or_path: str | Path = DEFAULT_VERSION) -> dict[str, Any]:
    p = Path(version_or_path)
    if p.suffix == ".toml":
        if not p.is_file():
            raise FileNotFoundError(f"suite file {str(p)!r} does not exist")
        return tomllib.loads(p.read_text())
    packaged = resources.files("heliman_env") / "data" / "suites" / f"{version_or_path}.toml"
    if not packaged.is_file():
        raise ValueError(f"suite version {str(version_or_path)!r} not found: use one of {available_versions()} "
                         "or a .toml path")
    return tomllib.loads(packaged.read_text())


def conditions(version: str | Path = DEFAULT_VERSION) -> list[str]:
    return list(read_suite_file(version)["conditions"])


def load_suite(task: str, condition: str, version: str | Path = DEFAULT_VERSION) -> Suite:
    """The suite of `task` (straighten, traverse, stow) under `condition` (calm, windy, sea_state)."""
    data = read_suite_file(version)
    tasks = data.get("tasks", {})
    conds = data.get("conditions", {})
    if task not in tasks:
        raise ValueError(f"task {task!r}: the suite {data.get('version', version)} has {sorted(tasks)}")
    if condition not in conds:
        raise ValueError(f"suite {condition!r}: allowed {list(conds)}")
    t, c = tasks[task], conds[condition]
    seeds = t.get("base_seed", {})
    if condition not in seeds:
        raise ValueError(f"suite file: tasks.{task}.base_seed has no seed for {condition!r}")
    return Suite(version=str(data.get("version", version)), task=task, condition=condition, env_id=t["env_id"],
                 base_seed=int(seeds[condition]), episodes=int(t.get("episodes", data.get("episodes", 100))),
                 disturbance=c.get("disturbance", "calm"), randomisation=dict(c.get("randomisation", {})),
                 description=c.get("description", ""))
