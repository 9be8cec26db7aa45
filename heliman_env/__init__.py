"""HeliMan-Gym: shipboard helicopter deck-handling simulator and Gymnasium benchmark.

`import heliman_env` registers every task of the registry (heliman_env.envs.registry.TASKS) with Gymnasium:
HeliMan/Straighten-v1, HeliMan/Traverse-v1 and HeliMan/Stow-v1. The plant as python-control systems for
control design (heliman_env.model.systems, docs/control.md): `nonlinear_system`, `steady_tow`, `linearize`,
`reduce_model`."""

from . import envs  # noqa: F401  (registers the tasks)
from ._version import __version__
from .errors import HeliManInputError
from .model.systems import linearize, nonlinear_system, reduce_model, steady_tow

__all__ = ["HeliManInputError", "__version__", "linearize", "nonlinear_system", "reduce_model", "steady_tow"]
