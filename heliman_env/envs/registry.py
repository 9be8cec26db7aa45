"""The task registry: the one list of tasks, their environment classes and their Gymnasium registration.

A task is defined once, as a `Task` (envs/task.py) in a task file that lists its versions in a module
constant `TASKS`. `SHIPPED_TASK_MODULES` names the shipped task files; importing heliman_env.envs
registers every task of them, in that order, with `register_task`: the task enters `TASKS`, its single and
native vector environment classes are made (attributes of this module, so they pickle by name) and both
are registered with Gymnasium. Everything that lists tasks iterates this registry: the native vector
entry point, the SB3 adapter, the benchmark suites and campaigns, the baselines' phases, train.py's
choices, rl-zoo3's hyperparameters, the leaderboard, the golden outputs and the docs generator.

A new task is a task file plus its module's name in `SHIPPED_TASK_MODULES`.
"""

from __future__ import annotations

from importlib import import_module

from ..model.params import ParameterError, short_repr
from .base import HeliManEnv, HeliManVectorEnv
from .docs import env_docstring
from .task import Task

SHIPPED_TASK_MODULES = ("heliman_env.envs.straighten", "heliman_env.envs.traverse", "heliman_env.envs.stow")
"""The task files whose `TASKS` are registered when heliman_env.envs is imported, in this order."""

TASKS: dict[str, Task] = {}
"""Registered tasks by env id, in registration order."""

ENV_CLASSES: dict[str, tuple[type, type]] = {}
"""(single env class, native vector env class) by env id."""


def register_task(task: Task) -> tuple[type, type]:
    """Register a task: enter it in `TASKS`, make its env classes (`<Title>V<version>Env` and
    `<Title>V<version>VectorEnv`, attributes of this module) and register the Gymnasium id with its entry
    point and native vector entry point. Registering the same task again returns its classes."""
    from gymnasium.envs.registration import register, registry

    if task.env_id in TASKS:
        if TASKS[task.env_id] is not task:
            raise ValueError(f"task {task.env_id} is registered already")
        return ENV_CLASSES[task.env_id]
    doc = env_docstring(task)
    stem = f"{task.title}V{task.version}"
    single = type(f"{stem}Env", (HeliManEnv,), {"task": task, "__module__": __name__,
                                                "__doc__": f"{task.summary} (single env)." + doc})
    vector = type(f"{stem}VectorEnv", (HeliManVectorEnv,), {
        "task": task, "__module__": __name__,
        "__doc__": f"{task.summary} Native vector env: N aircraft in one batched plant." + doc})
    globals()[single.__name__] = single
    globals()[vector.__name__] = vector
    TASKS[task.env_id] = task
    ENV_CLASSES[task.env_id] = (single, vector)
    if task.env_id not in registry:
        # No max_episode_steps: the env truncates itself at the episode time (its horizon follows the
        # control period), and a TimeLimit counted in steps would not.
        register(id=task.env_id, entry_point=f"{__name__}:{single.__name__}",
                 vector_entry_point=f"{__name__}:{vector.__name__}")
    return single, vector


def unregister_task(task: Task) -> None:
    """Remove a task registered by `register_task` (its env classes and its Gymnasium id)."""
    from gymnasium.envs.registration import registry

    if TASKS.get(task.env_id) is not task:
        raise ValueError(f"task {task.env_id} is not registered")
    single, vector = ENV_CLASSES.pop(task.env_id)
    del TASKS[task.env_id]
    globals().pop(single.__name__, None)
    globals().pop(vector.__name__, None)
    registry.pop(task.env_id, None)


def register_module(module: str) -> list[Task]:
    """Register every task of a task file (its module constant `TASKS`), in order."""
    tasks = list(import_module(module).TASKS)
    for task in tasks:
        register_task(task)
    return tasks


def register_shipped() -> None:
    for module in SHIPPED_TASK_MODULES:
        register_module(module)


def task_names() -> list[str]:
    """The short names of the registered tasks (each once, registration order)."""
    return list(dict.fromkeys(t.name for t in TASKS.values()))


def latest_tasks() -> list[Task]:
    """The latest registered version of each task, in registration order of the names."""
    return [get_task(name) for name in task_names()]


def get_task(name_or_id: str | Task) -> Task:
    """A task by env id ("HeliMan/Traverse-v1") or short name ("traverse": its latest registered version)."""
    if isinstance(name_or_id, Task):
        return name_or_id
    if isinstance(name_or_id, str) and name_or_id in TASKS:
        return TASKS[name_or_id]
    versions = [t for t in TASKS.values() if t.name == name_or_id]
    if not versions:
        raise ParameterError(f"task {short_repr(name_or_id)}: allowed {task_names()} or an id of {list(TASKS)}")
    return max(versions, key=lambda t: t.version)


def env_classes(name_or_id: str | Task) -> tuple[type, type]:
    """(single, native vector) env classes of a task (a short name means its latest version)."""
    return ENV_CLASSES[get_task(name_or_id).env_id]
