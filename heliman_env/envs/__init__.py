"""Gymnasium environments: the task registry and one file per task family (straighten, traverse, stow).

Importing this package registers the shipped tasks (registry.SHIPPED_TASK_MODULES) with Gymnasium. The
env classes of a task's latest version are also this package's attributes `<Title>Env` and
`<Title>VectorEnv` (`TraverseEnv`, `StowVectorEnv`, ...)."""

from pathlib import Path
from typing import Any

from ..model._jit import MODEL_FOLDER, guard_compiled_folder

# before any kernel of this package compiles: the task kernels inline the model's functions
guard_compiled_folder(Path(__file__).resolve().parent, depends_on=(MODEL_FOLDER,))

from .core import TaskCore  # noqa: E402
from .registry import TASKS, env_classes, get_task, register_shipped, register_task, task_names  # noqa: E402
from .task import Start, Task, TaskDocs  # noqa: E402
from .terms import Condition, CostTerm, Failure, RewardTerm  # noqa: E402
from .wrappers import JoystickActions, JoystickVectorActions  # noqa: E402

register_shipped()


def __getattr__(name: str) -> Any:
    """`TraverseEnv`, `TraverseVectorEnv`, ...: the env classes of a registered task's latest version."""
    for task_name in task_names():
        title = get_task(task_name).title
        if name in (f"{title}Env", f"{title}VectorEnv"):
            single, vector = env_classes(task_name)
            return vector if name.endswith("VectorEnv") else single
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "TASKS",
    "Condition",
    "CostTerm",
    "Failure",
    "JoystickActions",
    "JoystickVectorActions",
    "RewardTerm",
    "Start",
    "Task",
    "TaskCore",
    "TaskDocs",
    "env_classes",
    "get_task",
    "register_task",
    "task_names",
]
