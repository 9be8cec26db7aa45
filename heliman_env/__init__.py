"""HeliMan-Gym: shipboard helicopter deck-handling simulator and Gymnasium benchmark.

`import heliman_env` registers every task of the registry (heliman_env.envs.registry.TASKS) with Gymnasium:
HeliMan/Straighten-v0, HeliMan/Traverse-v0 and HeliMan/Stow-v0."""

from . import envs  # noqa: F401  (registers the tasks)
from ._version import __version__
from .errors import HeliManInputError

__all__ = ["HeliManInputError", "__version__"]
